"""Small pieces the person-facing activities share: screens, answers, options, file URLs.

Threads: ``on_tick`` runs in the runtime's thread, ``handle``/``screens``/``state`` in the
server's. Screens are pushed from the runtime thread and drained by the server; answers arrive
on the server thread and are taken by the runtime thread at its next tick, so only the runtime
thread ever writes the session log. Both hand over through :class:`collections.deque`, whose
``append``/``popleft`` are atomic.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from teleoplab.errors import ConfigError, InputError


class ScreenQueue:
    """Screens to push (``{"id", "kind", "data"}``) and the answers to them."""

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self._n = 0
        self._out: deque[dict[str, Any]] = deque()
        self._answers: deque[tuple[str, dict[str, Any]]] = deque()
        self.open: dict[str, str] = {}  # screen id -> kind, for screens that expect an answer

    def push(self, kind: str, data: dict[str, Any], *, expects_answer: bool = False) -> str:
        self._n += 1
        screen_id = f"{self.prefix}-{kind}-{self._n}"
        if expects_answer:
            self.open[screen_id] = kind
        self._out.append({"id": screen_id, "kind": kind, "data": data})
        return screen_id

    def drain(self) -> list[dict[str, Any]]:
        out = []
        while self._out:
            out.append(self._out.popleft())
        return out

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

    def take_answers(self) -> list[tuple[str, str, dict[str, Any]]]:
        """(screen id, kind, data) of answers that arrived since the last call (runtime thread)."""
        out = []
        while self._answers:
            screen_id, data = self._answers.popleft()
            kind = self.open.pop(screen_id, None)
            if kind is not None:  # a second answer to the same screen is ignored
                out.append((screen_id, kind, data))
        return out


def file_url(session_dir: Path, path: Path) -> str:
    """``/files/<session>/<path>`` of a file under the session folder (console protocol)."""
    rel = Path(path).resolve().relative_to(Path(session_dir).resolve())
    return f"/files/{Path(session_dir).name}/{rel.as_posix()}"


def next_run_path(out_dir: Path, activity: str) -> Path:
    """``<out_dir>/<activity>-<n>.mcap`` with the first ``n`` (from 1) not used yet."""
    n = 1
    while (out_dir / f"{activity}-{n}.mcap").exists() or (out_dir / f"{activity}-{n}").exists():
        n += 1
    return out_dir / f"{activity}-{n}.mcap"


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

    def names(self, name: str, default: tuple[str, ...], allowed: Iterable[str]) -> tuple[str, ...]:
        value = self.given.get(name, list(default))
        allowed = tuple(allowed)
        if not isinstance(value, list | tuple) or not value or not all(v in allowed for v in value):
            raise ConfigError(
                f"{self.activity}: {name} must be a non-empty list of "
                f"{', '.join(allowed)}; got {value!r}"
            )
        return tuple(dict.fromkeys(value))


__all__ = ["Options", "ScreenQueue", "file_url", "next_run_path"]
