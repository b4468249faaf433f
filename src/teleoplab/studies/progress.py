"""A progress bar per subject: a subject's task calls :func:`report_progress` as it goes.

The executor gives each local worker process a queue (and sets which subject it is running);
a thread in the main process turns the messages into one tqdm bar per running subject. Where
no bar is listening (progress off, a Dask worker) :func:`report_progress` does nothing, so
tasks call it unconditionally.
"""

from __future__ import annotations

import multiprocessing
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, TypeAlias, TypeVar

from tqdm.auto import tqdm

if TYPE_CHECKING:
    from multiprocessing.queues import Queue

S = TypeVar("S")
R = TypeVar("R")
#: ``(subject index, steps done, steps in all)``, or None: the listener stops
ProgressQueue: TypeAlias = "Queue[tuple[int, int, int] | None]"

_sink: ProgressQueue | None = None  # the queue of this process, set by the executor
_index: int | None = None  # the subject this process is running


def report_progress(done: int, total: int) -> None:
    """Tell the subject's bar that ``done`` of ``total`` steps are finished."""
    if _sink is not None and _index is not None:
        _sink.put((_index, int(done), int(total)))


def init_worker(queue: ProgressQueue | None) -> None:
    """Process-pool initializer: this worker's progress goes to ``queue``."""
    global _sink
    _sink = queue


def call_as_subject(task: Callable[[S], R], index: int, spec: S) -> R:
    """Run ``task(spec)`` as subject ``index`` (what :func:`report_progress` reports for)."""
    global _index
    _index = index
    try:
        return task(spec)
    finally:
        _index = None


class SubjectBars:
    """The main process's side: a listener thread drawing one bar per reporting subject."""

    def __init__(self, desc: str, enabled: bool) -> None:
        self.desc, self.enabled = desc, enabled
        self.queue: ProgressQueue | None = (
            multiprocessing.get_context().Queue() if enabled else None
        )
        self._bars: dict[int, tqdm] = {}
        self._finished: set[int] = set()
        self._thread = threading.Thread(target=self._listen, daemon=True)

    def __enter__(self) -> SubjectBars:
        if self.enabled:
            init_worker(self.queue)  # inline subjects report through the same queue
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.queue is not None:  # enabled
            self.queue.put(None)
            self._thread.join(timeout=5.0)
            init_worker(None)
            for bar in self._bars.values():
                bar.close()

    def _listen(self) -> None:
        queue = self.queue
        while queue is not None and (message := queue.get()) is not None:
            index, done, total = message
            if index in self._finished:
                continue
            bar = self._bars.get(index)
            if bar is None:
                bar = tqdm(total=total, desc=f"  {self.desc} #{index}", position=index + 1,
                           leave=False, unit="step")  # fmt: skip
                self._bars[index] = bar
            bar.n = done
            bar.refresh()
            if done >= total:
                self._bars.pop(index).close()
                self._finished.add(index)


__all__ = ["SubjectBars", "call_as_subject", "init_worker", "report_progress"]
