"""Run independent simulated subjects in parallel: local processes, or a Dask cluster.

A study's subjects do not talk to each other, so each is one call ``task(spec)``. Where a call
runs must not change its result: every subject derives its random numbers from
``(study seed, subject index)`` with :func:`subject_seed` (numpy ``SeedSequence``), never from
process state, and the results come back in the order of ``specs``.

A subject that fails does not take the others with it: every subject runs to the end, then
:class:`SubjectsFailedError` names each failed index with its error and carries the results of
the subjects that finished (``None`` where one failed).
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING, TypeAlias, TypeVar

import numpy as np
from tqdm.auto import tqdm

from teleoplab.errors import ConfigError, TeleoplabError
from teleoplab.studies.progress import SubjectBars, call_as_subject, init_worker

if TYPE_CHECKING:
    from teleoplab.studies.progress import ProgressQueue

S = TypeVar("S")
R = TypeVar("R")

#: How long to wait for a Dask scheduler to answer before giving up.
DASK_CONNECT_TIMEOUT_S = 10.0


class SubjectsFailedError(TeleoplabError, RuntimeError):
    """One or more subjects raised; ``failures`` maps index -> traceback text, ``results``
    holds the finished subjects' results in spec order (``None`` for the failed ones)."""

    def __init__(self, failures: dict[int, str], results: list[object]) -> None:
        self.failures = dict(sorted(failures.items()))
        self.results = results
        lines = [f"{len(self.failures)} of {len(results)} subject(s) failed:"]
        for index, text in self.failures.items():
            lines.append(f"  subject {index}: {text.strip().splitlines()[-1]}")
        lines.append("the finished subjects' results are in this error's .results")
        super().__init__("\n".join(lines))


def subject_seed(study_seed: int, index: int) -> np.random.SeedSequence:
    """The seed of subject ``index`` of a study, the same wherever the subject runs."""
    if index < 0:
        raise ConfigError(f"subject index must be >= 0, got {index}")
    return np.random.SeedSequence([int(study_seed), int(index)])


def subject_rng(study_seed: int, index: int) -> np.random.Generator:
    """A generator for subject ``index`` of a study (see :func:`subject_seed`)."""
    return np.random.default_rng(subject_seed(study_seed, index))


def run_subjects(
    task: Callable[[S], R],
    specs: Sequence[S],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    desc: str = "subjects",
) -> list[R]:
    """Run ``task(spec)`` for every spec; return the results in the order of ``specs``.

    task: a module-level function (it is pickled to the workers).
    scheduler: ``None`` for local processes, or a Dask scheduler address such as
        ``"tcp://127.0.0.1:8786"`` (needs the ``distributed`` extra).
    workers: local processes to use (default: one per core, at most one per subject);
        ``0`` runs every subject in this process, one after the other (for debugging).
    progress: one tqdm bar, one tick per finished subject; on local processes also a bar
        per running subject, fed by the task calling
        :func:`~teleoplab.studies.progress.report_progress`.
    """
    specs = list(specs)
    if workers is not None and workers < 0:
        raise ConfigError(f"workers must be >= 0, got {workers}")
    bar = tqdm(total=len(specs), desc=desc, unit="subject", disable=not progress)
    local_bars = SubjectBars(desc, progress and scheduler is None)
    with bar, local_bars:
        if scheduler is not None:
            outcomes = _run_dask(task, specs, scheduler, bar)
        elif workers == 0 or len(specs) <= 1:
            outcomes = _run_inline(task, specs, bar)
        else:
            outcomes = _run_processes(task, specs, workers, bar, local_bars.queue)
    return _collect(outcomes, len(specs))


# Each runner yields (index, result, None) or (index, None, error text) as subjects finish.
Outcome: TypeAlias = tuple[int, R, None] | tuple[int, None, str]


def _run_inline(task: Callable[[S], R], specs: list[S], bar: tqdm) -> list[Outcome[R]]:
    outcomes: list[Outcome[R]] = []
    for index, spec in enumerate(specs):
        try:
            outcomes.append((index, call_as_subject(task, index, spec), None))
        except Exception:
            outcomes.append((index, None, traceback.format_exc()))
        bar.update(1)
    return outcomes


def _run_processes(
    task: Callable[[S], R],
    specs: list[S],
    workers: int | None,
    bar: tqdm,
    queue: ProgressQueue | None,
) -> list[Outcome[R]]:
    n_workers = workers or min(len(specs), os.cpu_count() or 1)
    outcomes: list[Outcome[R]] = []
    with ProcessPoolExecutor(n_workers, initializer=init_worker, initargs=(queue,)) as pool:
        futures: dict[Future[R], int] = {
            pool.submit(call_as_subject, task, i, s): i for i, s in enumerate(specs)
        }
        for future in as_completed(futures):
            outcomes.append(_outcome(futures[future], future.result, future.exception))
            bar.update(1)
    return outcomes


def _run_dask(
    task: Callable[[S], R], specs: list[S], scheduler: str, bar: tqdm
) -> list[Outcome[R]]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:  # pragma: no cover - depends on the environment
        raise ConfigError(
            "scheduler given but dask.distributed is not installed; "
            "pip install 'teleoplab[distributed]'"
        ) from None
    try:
        # (distributed's Client and as_completed are not annotated)
        client = Client(scheduler, timeout=DASK_CONNECT_TIMEOUT_S, set_as_default=False)  # type: ignore[no-untyped-call]
    except OSError as exc:
        raise ConfigError(f"could not reach the Dask scheduler at {scheduler}: {exc}") from None
    with client:
        # pure=False: two equal specs are still two subjects.
        futures = client.map(task, specs, pure=False)
        index_of = {f.key: i for i, f in enumerate(futures)}
        outcomes: list[Outcome[R]] = []
        for future in dask_completed(futures, loop=client.loop):  # type: ignore[no-untyped-call]
            outcomes.append(_outcome(index_of[future.key], future.result, future.exception))
            bar.update(1)
        return outcomes


def _outcome(
    index: int, result: Callable[[], R], exception: Callable[[], BaseException | None]
) -> Outcome[R]:
    error = exception()
    if error is None:
        return index, result(), None
    text = "".join(traceback.format_exception(type(error), error, error.__traceback__))
    return index, None, text


def _collect(outcomes: Iterable[Outcome[R]], n: int) -> list[R]:
    finished: dict[int, R] = {}
    failures: dict[int, str] = {}
    for outcome in outcomes:
        if outcome[2] is None:
            finished[outcome[0]] = outcome[1]
        else:
            failures[outcome[0]] = outcome[2]
    if failures:
        raise SubjectsFailedError(failures, [finished.get(i) for i in range(n)])
    return [finished[i] for i in range(n)]


__all__ = ["SubjectsFailedError", "run_subjects", "subject_rng", "subject_seed"]
