"""Event horizons: how the virtual clock steps the one chain in blocks.

Each stage of the chain says how long its output stays as it is (its *event horizon*): a
tracker until its next sample, the safety supervisor while it is running and its command has
reached the target within the speed cap (not during a ramp, a rate-limited move or once a
dropout timer runs out), a protocol until its next event. The virtual clock runs a full tick
(every stage) at the tracker's and the protocol's earliest horizon. On the ticks before it only
the supervisor may act: where it does (its horizon is due), the efferent chain runs alone; the
others send the command of the tick before, so only the robot's physics moves, and they are
*coasted*: the robot is advanced over them in one call (MuJoCo steps in C), on to the next
tick's time, and their rows are logged as a block. Either way the bits are those of ticking
them one by one (``tests/runtime/test_one_chain.py``).

A stage without a horizon (a tracker that does not say, the haptic chain, a protocol's
``on_tick`` that does not say, an output sink) keeps the loop ticking one by one: blocks are an
optimisation that never changes a sample.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from teleoplab.runtime.readings import ArmState

#: A horizon within this share of a period before a tick counts as that tick: stages compute
#: their horizons in their own float arithmetic (a 120 Hz sample time in ms is not exact), and
#: stopping one tick early is always safe (a full tick at which nothing is due does nothing).
_EARLY_TICKS = 1e-6


@runtime_checkable
class HasHorizon(Protocol):
    """A stage that knows when it next acts (trackers, protocols, the supervisor)."""

    def horizon_s(self, now_s: float) -> float:
        """After the tick at ``now_s``: the earliest session time [s] at which a tick may find
        this stage acting otherwise than at a tick where nothing is due (a new sample, an
        event, a timer); ``inf`` if never. A time at or before ``now_s`` means the next tick."""
        ...


@dataclass(frozen=True, slots=True)
class ArmStates:
    """A planar arm's readings at the ticks of a block, a row a tick: at ``t_s[k]``,
    ``rows[k]`` is ``(x_m, y_m, q0_rad, q1_rad, valid)`` (the hand [m], the joint angles
    [rad], the flag; the fields of the log's ``robot_hand`` stream, in its order): what
    ``read(t_s[k])`` gives (:class:`~teleoplab.runtime.readings.ArmState`) without an object
    per tick."""

    t_s: Sequence[float]
    rows: Sequence[tuple[float, float, float, float, float]]

    def __len__(self) -> int:
        return len(self.t_s)

    def last(self) -> ArmState:
        x, y, q0, q1, valid = self.rows[-1]
        return ArmState(self.t_s[-1], q0, q1, x, y, bool(valid))


@runtime_checkable
class Coasting(Protocol):
    """A robot that can hold its command over many ticks in one call (simulated arms)."""

    def coast(self, t_s: Sequence[float], next_s: float | None = None) -> ArmStates:
        """``advance(t)`` then ``read(t)`` at each tick time of ``t_s`` (rising) under the
        command last sent: the states, bit for bit those of the per-tick calls. ``next_s``:
        also ``advance`` to the next tick, which the loop runs next, before it sends a new
        command (a tick advances its robot first); its own ``advance`` then has nothing to do."""
        ...


class TickGrid:
    """The ticks ``k * period_s`` for ``k`` in ``[k0, k_end)`` (a run of a given duration)."""

    def __init__(self, k0: int, k_end: int, period_s: float) -> None:
        self.k0, self.k_end, self.period_s = k0, k_end, period_s

    def __len__(self) -> int:
        return max(0, self.k_end - self.k0)

    def time(self, i: int) -> float:
        return (self.k0 + i) * self.period_s

    def times(self, i: int, j: int) -> list[float]:
        k0, period = self.k0, self.period_s
        return [(k0 + m) * period for m in range(i, j)]

    def first_at(self, i: int, horizon_s: float) -> int:
        """The index of the first tick from ``i`` on that is at or after ``horizon_s``
        (within :data:`_EARLY_TICKS` of a period); ``len(self)`` if none."""
        if not horizon_s < math.inf:
            return len(self)
        k = math.ceil(horizon_s / self.period_s - _EARLY_TICKS)
        return min(max(i, k - self.k0), len(self))


class TickList:
    """Given tick times (a replay runs the ticks its log recorded), rising."""

    def __init__(self, times_s: Sequence[float], period_s: float) -> None:
        self._t = [float(t) for t in times_s]
        self._early_s = _EARLY_TICKS * period_s

    def __len__(self) -> int:
        return len(self._t)

    def time(self, i: int) -> float:
        return self._t[i]

    def times(self, i: int, j: int) -> list[float]:
        return self._t[i:j]

    def first_at(self, i: int, horizon_s: float) -> int:
        if not horizon_s < math.inf:
            return len(self._t)
        return bisect.bisect_left(self._t, horizon_s - self._early_s, lo=i)


def end_tick(end_s: float, period_s: float) -> int:
    """The first tick index ``k`` with ``k * period_s >= end_s - 1e-12`` (the loop's end)."""
    stop = end_s - 1e-12
    k = max(0, math.ceil(stop / period_s))
    while k > 0 and (k - 1) * period_s >= stop:
        k -= 1
    while k * period_s < stop:
        k += 1
    return k


def horizon_stages(*stages: object) -> list[HasHorizon] | None:
    """The stages whose horizons bound a block; None if one of them (not None) has none, so
    the loop must tick one by one."""
    out: list[HasHorizon] = []
    for stage in stages:
        if stage is None:
            continue
        if not isinstance(stage, HasHorizon):
            return None
        out.append(stage)
    return out


__all__ = [
    "ArmStates",
    "Coasting",
    "HasHorizon",
    "TickGrid",
    "TickList",
    "end_tick",
    "horizon_stages",
]
