"""Fault injection for hand trackers: dropouts, invalid and NaN samples, jumps, stalls.

:class:`FaultyTracker` wraps any tracker and corrupts its samples inside given time windows,
so each safety path can be exercised end to end (tests, demos, drills before a real session).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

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


__all__ = ["Faults", "FaultyTracker"]
