"""Clocks for the fixed-rate loop: simulated (as fast as possible) or wall-clock (real time).

Both count session time from ``start()``. ``wait_until(t_s)`` returns when the clock reads
``t_s`` and reports the lateness [s] (how long after the deadline it returned).
"""

from __future__ import annotations

import time
from typing import Protocol

from teleoplab.errors import ConfigError


class Clock(Protocol):
    """``realtime``: waits take wall-clock time (deadlines can be missed); ``origin``:
    ``time.perf_counter()`` at session time 0 for a real-time clock, None in simulated time
    (a device stamping with the machine's clock converts through it)."""

    @property
    def realtime(self) -> bool: ...

    @property
    def origin(self) -> float | None: ...

    def start(self) -> None: ...

    def now_s(self) -> float: ...

    def wait_until(self, t_s: float) -> float: ...


class SimClock:
    """Simulated time: waiting is instantaneous and never late, so runs are deterministic."""

    realtime = False
    origin = None  # no wall-clock instant corresponds to simulated time 0

    def __init__(self) -> None:
        self._now_s = 0.0

    def start(self) -> None:
        self._now_s = 0.0

    def now_s(self) -> float:
        return self._now_s

    def wait_until(self, t_s: float) -> float:
        self._now_s = max(self._now_s, t_s)
        return 0.0


class WallClock:
    """Real time on ``time.perf_counter``: sleep until ``spin_s`` before the deadline, then
    spin. The OS wakes a sleeping thread 50–100 µs late (more on a loaded machine), and in a
    virtual machine a vCPU that idles longer than the host's halt polling (~0.2 ms on KVM) is
    descheduled and may come back milliseconds later, its caches cold; spinning the last
    stretch meets the deadline to a few microseconds and keeps the core warm, at the cost of
    that much CPU. The spin never eats the last ``min_idle_s`` of a period's slack (measured
    from a running mean of the work between deadlines): a ``SCHED_FIFO`` loop that never
    sleeps is throttled by the kernel (``sched_rt_runtime_us``: 95 % of each second), which
    is a 50 ms stall.
    """

    realtime = True

    def __init__(self, spin_s: float = 6e-4, min_idle_s: float = 1e-4) -> None:
        if not 0.0 <= spin_s < 0.1:
            raise ConfigError(f"spin_s must be in [0, 0.1) s, got {spin_s}")
        if not 0.0 <= min_idle_s < 0.1:
            raise ConfigError(f"min_idle_s must be in [0, 0.1) s, got {min_idle_s}")
        self.spin_s = float(spin_s)
        self.min_idle_s = float(min_idle_s)
        self._t0 = time.perf_counter()
        self._last_t_s = 0.0
        self._woke = self._t0
        self._work_s = 0.0  # running mean of the work between a wake-up and the next wait

    def start(self) -> None:
        self._t0 = self._woke = time.perf_counter()
        self._last_t_s, self._work_s = 0.0, 0.0

    @property
    def origin(self) -> float:
        """``time.perf_counter()`` at session time 0."""
        return self._t0

    def now_s(self) -> float:
        return time.perf_counter() - self._t0

    def wait_until(self, t_s: float) -> float:
        deadline = self._t0 + t_s
        now = time.perf_counter()
        self._work_s += 0.01 * (now - self._woke - self._work_s)  # ~100-tick mean
        slack = t_s - self._last_t_s - self._work_s
        spin = min(self.spin_s, max(0.0, slack - self.min_idle_s))
        remaining = deadline - now
        if remaining > spin:
            time.sleep(remaining - spin)
        now = time.perf_counter()
        while now < deadline:
            now = time.perf_counter()
        self._woke, self._last_t_s = now, t_s
        return now - deadline


CLOCKS: dict[str, type[SimClock] | type[WallClock]] = {"sim": SimClock, "wall": WallClock}

__all__ = ["CLOCKS", "Clock", "SimClock", "WallClock"]
