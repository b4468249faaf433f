"""Small pieces the person-facing activities share: answers to screens, typed options.

Threads: answers arrive in ``handle`` on the server's thread and are taken by ``on_tick`` on
the runtime's at its next tick, so only the runtime thread acts on them and writes the log;
they hand over through :class:`collections.deque`, whose ``append``/``popleft`` are atomic.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable
from typing import Any

from teleoplab.errors import ConfigError, InputError


class Answers:
    """The screens waiting for an answer, and the answers that came (see the module)."""

    def __init__(self) -> None:
        self._answers: deque[tuple[str, dict[str, Any]]] = deque()
        self.open: dict[str, str] = {}  # screen id -> kind

    def expect(self, screen_id: str, kind: str) -> str:
        self.open[screen_id] = kind
        return screen_id

    def answer(self, msg: dict[str, Any]) -> None:
        """Queue an ``answer`` message (server thread); refuses answers to no open screen."""
        screen_id, data = msg.get("screen"), msg.get("data")
        if not isinstance(screen_id, str) or screen_id not in self.open:
            raise InputError(
                f"answer to screen {screen_id!r}, which is not waiting for one "
                f"(open: {sorted(self.open) or 'none'})"
            )
        if not isinstance(data, dict):
            raise InputError("an answer's data must be an object")
        self._answers.append((screen_id, data))

    def take(self) -> list[tuple[str, str, dict[str, Any]]]:
        """(screen id, kind, data) of answers that came since the last call (runtime thread)."""
        out = []
        while self._answers:
            screen_id, data = self._answers.popleft()
            kind = self.open.pop(screen_id, None)
            if kind is not None:  # a second answer to the same screen is ignored
                out.append((screen_id, kind, data))
        return out


class Options:
    """An activity's ``start`` options: typed look-ups with defaults; unknown names refused."""

    def __init__(self, activity: str, given: dict[str, Any] | None, known: Iterable[str]) -> None:
        self.activity = activity
        self.given = dict(given or {})
        unknown = sorted(set(self.given) - set(known))
        if unknown:
            raise ConfigError(
                f"{activity}: unknown option(s) {', '.join(unknown)}; known: {', '.join(known)}"
            )

    def number(self, name: str, default: float, *, low: float, high: float) -> float:
        value = self.given.get(name, default)
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not low <= value <= high
        ):
            raise ConfigError(
                f"{self.activity}: {name} must be a number in [{low}, {high}], got {value!r}"
            )
        return float(value)

    def integer(self, name: str, default: int, *, low: int, high: int) -> int:
        value = self.given.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise ConfigError(
                f"{self.activity}: {name} must be an integer in [{low}, {high}], got {value!r}"
            )
        return int(value)

    def optional_integer(self, name: str, *, low: int, high: int) -> int | None:
        return None if self.given.get(name) is None else self.integer(name, 0, low=low, high=high)

    def optional_number(self, name: str, *, low: float, high: float) -> float | None:
        return None if self.given.get(name) is None else self.number(name, 0.0, low=low, high=high)

    def text(self, name: str, default: str) -> str:
        value = self.given.get(name, default)
        if not isinstance(value, str) or not value or len(value) > 64:
            raise ConfigError(
                f"{self.activity}: {name} must be a non-empty string (<= 64), got {value!r}"
            )
        return value

    def flag(self, name: str, default: bool) -> bool:
        value = self.given.get(name, default)
        if not isinstance(value, bool):
            raise ConfigError(f"{self.activity}: {name} must be true or false, got {value!r}")
        return value

    def names(self, name: str, default: tuple[str, ...], allowed: Iterable[str]) -> tuple[str, ...]:
        value = self.given.get(name, list(default))
        allowed = tuple(allowed)
        if not isinstance(value, list | tuple) or not value or not all(v in allowed for v in value):
            raise ConfigError(
                f"{self.activity}: {name} must be a non-empty list of "
                f"{', '.join(allowed)}; got {value!r}"
            )
        return tuple(dict.fromkeys(value))


def start_when_the_person_arrives(runtime: Any, log: Any, t_s: float, new_samples: bool) -> None:
    """Before an activity's task begins: a supervisor STOPPED only because the person's first
    samples came after the dropout timeout (the page connects, the run starts, the pointer has
    not moved yet) starts afresh from where the robot is, running, with no clutch offset, as
    at the session's start. Only from STOPPED (never an e-stop), only with samples arriving,
    and logged as ``supervisor_restart``; once the task runs, the runtime's rules hold as they
    are (a dropout then needs the person's clutch)."""
    from teleoplab.runtime.safety import SafetyState

    sup = runtime.safety
    if not new_samples or sup.state is not SafetyState.STOPPED:
        return
    robot = runtime.devices.robot.read(t_s)
    sup.reset((robot.x_m, robot.y_m), t_s)
    log.event(t_s, "supervisor_restart", {"reason": "first samples after the dropout timeout",
                                          "robot_xy_m": [robot.x_m, robot.y_m]})  # fmt: skip


def run_isolated(fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Any:
    """``fn(*args, **kwargs)`` in a fresh process (``spawn``), waiting for its result.

    The 1 kHz loop shares this process's GIL: a fit or the results' statistics and figures
    in a thread here stall it for up to a second (imports, long C calls that keep the GIL),
    which its 50 ms watchdog turns into an e-stop. In its own process the work only shares
    the CPU. ``fn`` and its arguments must pickle; ``spawn``, not ``fork``, because this
    process has threads (the server's, the loop's); ``teleoplab console`` and ``python -m
    teleoplab`` are safe to re-import, a script that starts the console needs the usual
    ``if __name__ == "__main__":`` guard. If no process can be started the work runs here
    after all (slower loop, same result). Measured on the loaded 2-core machine (load 5-9):
    a 1 kHz sleeper's p99 gap 2 ms with the targeting results in a process, 10-23 ms with
    them in a thread (idle: 4 ms)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    _leave_the_loops_schedule()
    try:
        with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
            return pool.submit(fn, *args, **kwargs).result()
    except (BrokenProcessPool, OSError):
        return fn(*args, **kwargs)


def _leave_the_loops_schedule() -> None:
    """This thread to ``SCHED_OTHER`` on every core but the loop's.

    A worker thread started from ``on_tick`` inherits the 1 kHz loop's ``SCHED_FIFO`` priority
    and its pinned core, and a process spawned from it inherits both: a CPU-bound fit there
    would take the loop's core at the loop's priority for seconds (watchdog e-stops). A thread
    of ordinary scheduling is left as it is."""
    try:
        if os.sched_getscheduler(0) != os.SCHED_FIFO:
            return
        loop_cpus = os.sched_getaffinity(0)
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        every = set(range(os.cpu_count() or 1))
        os.sched_setaffinity(0, (every - loop_cpus) or every)
    except (AttributeError, OSError):  # not Linux, or not permitted: nothing to undo
        pass


__all__ = ["Answers", "Options", "run_isolated", "start_when_the_person_arrives"]
