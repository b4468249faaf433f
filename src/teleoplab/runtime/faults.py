"""Fault injection for hand trackers: dropouts, invalid and NaN samples, jumps, stalls.

:class:`FaultyTracker` wraps any tracker and corrupts its samples inside given time windows,
so each safety path can be exercised end to end (tests, demos, drills before a real session).
:func:`parse_faults` reads the command line's form (``teleoplab run --fault dropout@1.0:0.5``:
KIND@START_S:DURATION_S, optionally ``=VALUE``, the jump in metres or the stall in seconds),
which :class:`~teleoplab.runtime.session_config.SessionConfig` keeps as ``faults``.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

from teleoplab.errors import ConfigError
from teleoplab.runtime.blocks import HasHorizon
from teleoplab.runtime.clock import Clock
from teleoplab.runtime.devices import HandSample, HandTracker, HandTrackerProtocol, OperatorInput

Window = tuple[float, float]


@dataclass
class Faults:
    """Time windows [s, s) on the session clock.

    ``dropout``: no samples arrive. ``invalid``: samples arrive flagged invalid. ``nan``:
    samples arrive with NaN coordinates. ``jump``: samples shifted by ``jump_m`` in x.
    ``stall``: the tracker's read blocks ``stall_s`` of wall-clock time once (a stuck driver).
    """

    dropout: list[Window] = field(default_factory=list)
    invalid: list[Window] = field(default_factory=list)
    nan: list[Window] = field(default_factory=list)
    jump: list[Window] = field(default_factory=list)
    jump_m: float = 0.2
    stall: list[Window] = field(default_factory=list)
    stall_s: float = 0.1


KINDS = ("dropout", "invalid", "nan", "jump", "stall")
_SPEC = re.compile(r"^(?P<kind>[a-z]+)@(?P<start>[^:=]+):(?P<length>[^:=]+)(=(?P<value>.+))?$")
MAX_JUMP_M = 2.0  # beyond the PR2 arm's reach (1.0 m) a jump says nothing more
MAX_STALL_S = 5.0


def parse_faults(specs: Iterable[str]) -> Faults:
    """``KIND@START_S:DURATION_S[=VALUE]`` for each spec (KIND in :data:`KINDS`); VALUE is the
    jump [m] (one for all jumps) or the stall [s]. Raises :class:`ConfigError` naming the
    spec and the form."""
    faults = Faults()
    for spec in specs:
        kind, window, value = _parse_one(spec)
        getattr(faults, kind).append(window)
        if value is not None and kind == "jump":
            faults.jump_m = _bounded(spec, value, -MAX_JUMP_M, MAX_JUMP_M)
        elif value is not None and kind == "stall":
            faults.stall_s = _bounded(spec, value, 0.0, MAX_STALL_S)
        elif value is not None:
            raise ConfigError(f"fault {spec!r}: only jump (m) and stall (s) take =VALUE")
    return faults


def _parse_one(spec: str) -> tuple[str, Window, str | None]:
    form = "KIND@START_S:DURATION_S[=VALUE], e.g. dropout@1.0:0.5"
    match = _SPEC.match(str(spec).strip())
    if match is None:
        raise ConfigError(f"fault {spec!r}: expected {form}")
    kind = match["kind"]
    if kind not in KINDS:
        raise ConfigError(f"fault {spec!r}: the kind must be one of {list(KINDS)}")
    start = _bounded(spec, match["start"], 0.0, 1e6)
    length = _bounded(spec, match["length"], 0.0, 1e6)
    if length == 0.0:
        raise ConfigError(f"fault {spec!r}: the duration must be > 0 s")
    return kind, (start, start + length), match["value"]


def _bounded(spec: str, text: str, lo: float, hi: float) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ConfigError(f"fault {spec!r}: {text!r} is not a number") from None
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ConfigError(f"fault {spec!r}: {text} must be in [{lo}, {hi}]")
    return value


def _inside(t: float, windows: list[Window]) -> bool:
    return any(a <= t < b for a, b in windows)


class FaultyTracker(HandTracker):
    """``inner`` with ``faults``; its ``dims``, ``received`` and operator inputs pass through
    as they are (faults corrupt samples, not the operator's buttons)."""

    def __init__(self, inner: HandTrackerProtocol, faults: Faults) -> None:
        super().__init__()
        self.inner = inner
        self.faults = faults
        self._stalled: set[Window] = set()
        self._inner_horizon = inner.horizon_s if isinstance(inner, HasHorizon) else None

    def horizon_s(self, now_s: float) -> float:
        """The inner tracker's (faults corrupt its samples, they make none), or a stall's
        start; the next tick if the inner tracker does not say."""
        h = self._inner_horizon(now_s) if self._inner_horizon is not None else now_s
        for w in self.faults.stall:
            if w not in self._stalled and w[1] > now_s:
                h = min(h, max(w[0], now_s))
        return h

    def _open(self) -> None:
        self.inner.connect()

    def _close(self) -> None:
        self.inner.close()

    def advance(self, now_s: float) -> None:
        self.inner.advance(now_s)

    def on_start(self, clock: Clock) -> None:
        self.inner.on_start(clock)

    @property
    def dims(self) -> int | None:
        return self.inner.dims

    @property
    def received(self) -> int | None:
        return self.inner.received

    @property
    def oriented(self) -> bool:
        return bool(getattr(self.inner, "oriented", False))

    def operator_inputs(self, now_s: float) -> list[OperatorInput]:
        return self.inner.operator_inputs(now_s)

    def read(self, now_s: float) -> HandSample | None:
        f = self.faults
        for w in f.stall:
            if w[0] <= now_s < w[1] and w not in self._stalled:
                self._stalled.add(w)
                time.sleep(f.stall_s)
        sample = self.inner.read(now_s)
        if sample is None or _inside(now_s, f.dropout):
            return None
        if _inside(now_s, f.invalid):
            return replace(sample, valid=False)
        if _inside(now_s, f.nan):
            return replace(sample, x_m=float("nan"), y_m=float("nan"))
        if _inside(now_s, f.jump):
            return replace(sample, x_m=sample.x_m + f.jump_m)
        return sample


__all__ = ["KINDS", "Faults", "FaultyTracker", "parse_faults"]
