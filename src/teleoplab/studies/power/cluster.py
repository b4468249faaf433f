"""Where a power run's studies run: a Dask cluster, local or not, by one code path.

Without an address the run starts a ``LocalCluster`` of worker processes on 127.0.0.1 (one
per core, one thread each, no dashboard); with ``tcp://HOST:PORT`` it joins that cluster's
scheduler instead; either way it submits one task per study and takes the results as they
finish (``distributed.as_completed``). A worker lost mid-run (killed, out of memory, its
machine gone) costs only the studies it held: the scheduler gives them to another worker, and
the studies that had finished are already back and stored. ``workers=0`` runs the studies in
this process, one after the other, without Dask (for debugging).
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeAlias, TypeVar

from teleoplab.errors import ConfigError

T = TypeVar("T")
R = TypeVar("R")

#: How long to wait for a Dask scheduler to answer before giving up.
CONNECT_TIMEOUT_S = 10.0

#: (task, its result, None) or (task, None, the error's traceback), as tasks finish.
Finished: TypeAlias = tuple[T, R | None, str | None]


def stream(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    *,
    names: Callable[[T], str],
    scheduler: str | None = None,
    workers: int | None = None,
) -> Iterator[Finished[T, R]]:
    """``fn(task)`` for every task, yielded as each finishes; a failing task is yielded with
    its error and the others go on. ``names`` gives each task's key on the scheduler."""
    if workers is not None and workers < 0:
        raise ConfigError(f"--workers must be 0 or more, got {workers}")
    if workers == 0 and scheduler is None:
        yield from _inline(fn, tasks)
        return
    with dask_client(scheduler, workers, len(tasks)) as client:
        from distributed import as_completed

        futures = {client.submit(fn, t, key=f"power-{names(t)}", pure=False): t for t in tasks}
        for future in as_completed(futures, loop=client.loop):  # type: ignore[no-untyped-call]
            task = futures[future]
            error = future.exception()
            if error is None:
                yield task, future.result(), None
            else:
                text = "".join(traceback.format_exception(type(error), error, error.__traceback__))
                yield task, None, text
            future.release()


def _inline(fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[Finished[T, R]]:
    for task in tasks:
        try:
            result = fn(task)
        except Exception:
            yield task, None, traceback.format_exc()
        else:
            yield task, result, None


@contextmanager
def dask_client(scheduler: str | None, workers: int | None, n_tasks: int) -> Iterator[Any]:
    """A ``distributed.Client`` of the scheduler at ``scheduler``, or of a new LocalCluster on
    127.0.0.1 with ``workers`` processes (default: one per core, at most one per task)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - depends on the environment
        raise ConfigError(
            "a power run runs its studies on Dask, which is not installed; "
            "pip install 'teleoplab[power]' (or pass --workers 0 to run them in this process)"
        ) from None
    if scheduler is not None:
        if not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
            raise ConfigError(f"--scheduler takes an address like tcp://127.0.0.1:8786, got "
                              f"{scheduler!r}")  # fmt: skip
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)  # type: ignore[no-untyped-call]
        except OSError as exc:
            raise ConfigError(f"could not reach the Dask scheduler at {scheduler}: {exc}") from None
        with client:
            yield client
        return
    n = workers or max(1, min(n_tasks, os.cpu_count() or 1))
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,  # type: ignore[no-untyped-call]
                           host="127.0.0.1", dashboard_address=None)  # fmt: skip
    with cluster, Client(cluster, set_as_default=False) as client:  # type: ignore[no-untyped-call]
        yield client


__all__ = ["CONNECT_TIMEOUT_S", "dask_client", "stream"]
