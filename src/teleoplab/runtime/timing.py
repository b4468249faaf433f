"""Per-tick timing of the loop: lateness, stage durations, deadline misses, percentiles.

Every tick records its lateness (how long after its deadline it started) and how long each
stage took. ``summary()`` gives p50/p95/p99/max per figure over the whole run, ``live()`` the
same over the last second, cheaply enough to print while the loop runs.
"""

from __future__ import annotations

import numpy as np

from teleoplab.validation import FloatArray

STAGES = ("tracker", "mapping", "safety", "arm", "haptics", "log")
FIGURES = ("lateness", "tick", *STAGES)


class LoopTiming:
    """Growable per-tick records of :data:`FIGURES` [s]; a miss is a tick whose work ended
    after the next tick's deadline (its lateness plus its duration exceeded one period)."""

    def __init__(self, period_s: float, capacity: int = 4096, *, deadlines: bool = True) -> None:
        self.period_s = float(period_s)
        self.deadlines = deadlines  # False in simulated time, where work takes no time
        self._rows: FloatArray = np.zeros((capacity, len(FIGURES)))
        self.n = 0
        self.misses = 0
        self.skipped_ticks = 0
        self.flush_s = 0.0  # session-log flushes, done after each tick's commands
        self.stalls = 0  # times the loop woke a whole period or more late
        self.longest_stall_s = 0.0

    def reserve(self, ticks: int) -> None:
        """Make room for ``ticks`` rows now, so recording never allocates (and, with the
        process's memory locked, never faults pages in) while the loop runs."""
        if ticks > len(self._rows):
            grown = np.zeros((ticks, len(FIGURES)))
            grown[: self.n] = self._rows[: self.n]
            self._rows = grown

    def stall(self, lateness_s: float, skipped: int) -> None:
        """The loop woke ``lateness_s`` late and skips ``skipped`` ticks to keep its phase."""
        self.stalls += 1
        self.skipped_ticks += skipped
        self.longest_stall_s = max(self.longest_stall_s, lateness_s)

    def record(self, lateness_s: float, stage_s: tuple[float, ...]) -> FloatArray:
        """Store one tick (``stage_s`` in :data:`STAGES` order); return its row."""
        if self.n == len(self._rows):
            self._rows = np.concatenate([self._rows, np.zeros_like(self._rows)])
        row: FloatArray = self._rows[self.n]
        tick_s = sum(stage_s)
        row[0] = lateness_s
        row[1] = tick_s
        row[2:] = stage_s
        if self.deadlines and lateness_s + tick_s > self.period_s:
            self.misses += 1
        self.n += 1
        return row

    @property
    def rows(self) -> FloatArray:
        return self._rows[: self.n]

    def summary(self) -> dict[str, float]:
        """Percentiles [ms] of every figure, the miss count and the miss rate [%]."""
        out = _percentiles(self.rows, self.n, self.misses, self.skipped_ticks)
        out["log_flush_total_s"] = self.flush_s
        out["stalls"] = float(self.stalls)
        out["longest_stall_ms"] = self.longest_stall_s * 1e3
        return out

    def live(self, window_ticks: int = 1000) -> dict[str, float]:
        rows = self.rows[-window_ticks:]
        late = (rows[:, 0] + rows[:, 1] > self.period_s) & self.deadlines
        return _percentiles(rows, len(rows), int(late.sum()), 0)


def _percentiles(rows: FloatArray, n: int, misses: int, skipped: int) -> dict[str, float]:
    """Misses count late ticks and skipped ones; the rate is over all scheduled ticks."""
    out: dict[str, float] = {
        "ticks": float(n),
        "skipped_ticks": float(skipped),
        "deadline_misses": float(misses + skipped),
    }
    out["miss_pct"] = 100.0 * (misses + skipped) / (n + skipped) if n else 0.0
    if n == 0:
        return out
    q = np.percentile(rows, [50, 95, 99], axis=0) * 1e3
    peak = rows.max(axis=0) * 1e3
    for j, name in enumerate(FIGURES):
        out[f"{name}_p50_ms"] = float(q[0, j])
        out[f"{name}_p95_ms"] = float(q[1, j])
        out[f"{name}_p99_ms"] = float(q[2, j])
        out[f"{name}_max_ms"] = float(peak[j])
    return out


__all__ = ["FIGURES", "STAGES", "LoopTiming"]
