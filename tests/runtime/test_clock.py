"""The wall clock: deadlines met by sleeping then spinning, and never a loop without idle time
(a SCHED_FIFO thread that never sleeps is throttled by the kernel for 50 ms a second)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from teleoplab.errors import ConfigError
from teleoplab.runtime.clock import WallClock
from teleoplab.runtime.realtime import _held_cpus, free_cpu, realtime_process


def _busy(seconds: float) -> None:
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


@pytest.mark.slow
def test_the_spin_leaves_the_idle_time_whatever_it_is_set_to():
    clock = WallClock(spin_s=0.09, min_idle_s=2e-4)  # a spin longer than the whole period
    cpus = sorted(os.sched_getaffinity(0))
    priority = 50 if os.geteuid() == 0 else None  # as a lab runs it (root here and in CI)
    with realtime_process(priority, cpu=cpus[-1] if len(cpus) > 1 else None) as fifo:
        clock.start()
        cpu0, wall0, late, k = time.thread_time(), time.perf_counter(), [], 0
        while k < 400:
            late.append(clock.wait_until(k * 1e-3))
            k += 1 + int(late[-1] // 1e-3)  # the runtime's rule: a preempted loop skips ticks
            _busy(4e-4)
        cpu_share = (time.thread_time() - cpu0) / (time.perf_counter() - wall0)
    # 0.4 ms of work and at most 1 - 0.2 - 0.4 = 0.4 ms of spin per 1 ms: <= 80 % of a core
    # (preemption on a loaded machine only lowers it)
    assert cpu_share < 0.9
    # and the deadlines are still met (to the wake-up latency of a loaded machine without FIFO)
    assert sorted(late)[len(late) // 2] < (1e-4 if fifo else 1e-3)


def test_bad_clock_settings_are_refused():
    with pytest.raises(ConfigError, match="spin_s"):
        WallClock(spin_s=-1.0)
    with pytest.raises(ConfigError, match="min_idle_s"):
        WallClock(min_idle_s=0.5)


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two cores")
def test_a_second_session_takes_a_core_no_other_loop_holds():
    cpus = sorted(os.sched_getaffinity(0))
    holder = "import sys, time\nfrom teleoplab.runtime.realtime import pinned\n"
    holder += "with pinned(int(sys.argv[1])):\n    print('pinned', flush=True)\n    time.sleep(30)"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-c", holder, str(cpus[-1])], stdout=subprocess.PIPE, text=True, env=env
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "pinned"
        held = _held_cpus()  # (other agents' sessions may hold cores too on a shared machine)
        assert cpus[-1] in held  # the other session's loop is seen on its core ...
        free = [c for c in cpus if c not in held]
        assert free_cpu() == (free[-1] if free else cpus[-1])  # ... and that core avoided
    finally:
        proc.kill()
        proc.wait()
