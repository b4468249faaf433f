"""The two clocks that step the one chain (:class:`teleoplab.runtime.loop.Runtime`).

The wall clock runs a live session in real time, one tick at a time. The virtual clock runs a
simulated study or a replay as fast as the machine allows, and in blocks: between the ticks at
which a stage can change its output (its event horizon, :mod:`teleoplab.runtime.blocks`) the
robot is advanced in one call, which gives the bits of stepping it tick by tick.

Both count session time from ``start(t0_s)``. ``wait_until(t_s)`` returns when the clock reads
``t_s`` and reports the lateness [s] (how long after the deadline it returned). ``blocks`` says
whether the loop may step the ticks between horizons in one call.
"""

from __future__ import annotations

import time
from typing import Protocol

from teleoplab.errors import ConfigError


class Clock(Protocol):
    """``realtime``: waits take wall-clock time (deadlines can be missed); ``blocks``: the loop
    may step the ticks between event horizons in one call (:mod:`teleoplab.runtime.blocks`);
    ``origin``: ``time.perf_counter()`` at session time 0 for a real-time clock, None in
    simulated time (a device stamping with the machine's clock converts through it)."""

    @property
    def realtime(self) -> bool: ...

    @property
    def blocks(self) -> bool: ...

    @property
    def origin(self) -> float | None: ...

    def start(self, t0_s: float = 0.0) -> None: ...

    def now_s(self) -> float: ...

    def wait_until(self, t_s: float) -> float: ...


class SimClock:
    """Virtual time: waiting is instantaneous and never late, so runs are deterministic.

    ``blocks``: step the ticks between event horizons in one call (the default); ``False``
    steps every tick through the per-tick path of the wall clock, on virtual time.
    """

    realtime = False
    origin = None  # no wall-clock instant corresponds to simulated time 0

    def __init__(self, *, blocks: bool = True) -> None:
        self.blocks = bool(blocks)
        self._now_s = 0.0

    def start(self, t0_s: float = 0.0) -> None:
        self._now_s = float(t0_s)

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
    blocks = False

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

    def start(self, t0_s: float = 0.0) -> None:
        """Session time ``t0_s`` is now."""
        self._woke = time.perf_counter()
        self._t0 = self._woke - t0_s
        self._last_t_s, self._work_s = float(t0_s), 0.0

    @property
    def origin(self) -> float:
        """``time.perf_counter()`` at session time 0 (before now if the session started later)."""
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
