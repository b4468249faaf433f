"""The machine's own deadline-miss floor for a 1 kHz loop: the runtime's schedule, no runtime.

Runs the runtime's wall-clock schedule (:class:`teleoplab.runtime.clock.WallClock`: sleep,
then spin the last ``--spin-us``; a tick woken a period or more late skips whole ticks) with
a stand-in tick that only busy-waits ``--work-us`` (or, with ``--work compute``, does the
fixed amount of arithmetic that took that long when the probe started, so that a vCPU slowed
by its host's other work makes it longer, as it does the runtime's tick), under the same
scheduling as the benchmark (``SCHED_FIFO``, the loop pinned to ``--cpu``), and counts misses
with the runtime's own :class:`teleoplab.runtime.timing.LoopTiming`. With ``--work-us 0``
every miss is the machine's: the hypervisor not running the vCPU, an interrupt storm, a
higher-priority task. ``--all-cpus`` runs one probe per CPU at once: a stall seen on every
vCPU within the same millisecond is the whole VM being paused. ``/proc/stat`` steal time is
reported too (Firecracker guests may report none even when the host is oversubscribed).

``stalls_at_one_phase_pct`` is the share of stalls that ended within 2 ms of the same phase
of a 100 ms cycle (the most common one): a host that gives its guest a CPU allowance per
100 ms period (Linux's CFS bandwidth control) deschedules a vCPU that used it up until the next
period begins, so those stalls all end at one phase of the wall clock. ``--poll-idle`` chooses
which CPUs poll instead of halting when idle (the runtime's default is ``loop``, the loop's
core alone; ``all`` polls every CPU; docs/benchmarks.md, "The host's 100 ms periods").

``python bench/stall_floor.py --duration 60 --work-us 400`` is the floor under the
runtime's load; ``--work-us 0`` the bare machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from contextlib import nullcontext
from pathlib import Path

import numpy as np

from _harness import emit, parse_args

SRC = Path(__file__).parents[1] / "src"
sys.path.insert(0, str(SRC))

from teleoplab.runtime.clock import WallClock  # noqa: E402
from teleoplab.runtime.realtime import cpus_awake, realtime_process  # noqa: E402
from teleoplab.runtime.timing import LoopTiming  # noqa: E402


def cpu_times() -> np.ndarray:
    """``/proc/stat``'s machine-wide jiffies: user nice system idle iowait irq softirq steal."""
    with open("/proc/stat") as f:
        return np.array([int(v) for v in f.readline().split()[1:9]])


POLL_IDLE = ("loop", "all", "none")
WORK = ("wait", "compute")


def _compute(steps: int) -> float:
    """``steps`` of scalar arithmetic: a fixed amount of work, unlike a timed busy-wait."""
    x = 1.0
    for _ in range(steps):
        x = x * 1.0000001 + 1e-9
    return x


def _steps_for(work_s: float, tries: int = 50, trial: int = 5000) -> int:
    """How many :func:`_compute` steps take ``work_s`` on this core now (median of tries)."""
    if work_s <= 0:
        return 0
    pc, took = time.perf_counter, []
    for _ in range(tries):
        start = pc()
        _compute(trial)
        took.append(pc() - start)
    return max(1, round(trial * work_s / float(np.median(took))))


def probe(
    duration_s: float,
    work_s: float,
    spin_s: float,
    cpu: int | None,
    priority: int | None,
    poll_idle: str = "loop",
    work: str = "wait",
) -> dict[str, object]:
    """One probe loop; returns its figures and the wall-clock times (s) of its stalls.
    ``poll_idle``: the CPUs that poll when idle (:data:`POLL_IDLE`), as ``realtime_process``;
    ``work``: the stand-in tick busy-waits ``work_s`` or computes for it (:data:`WORK`)."""
    period = 1e-3
    clock, timing = WallClock(spin_s), LoopTiming(period, capacity=int(duration_s * 1e3) + 16)
    stall_at: list[float] = []
    pc = time.perf_counter
    every_cpu = cpus_awake(None) if poll_idle == "all" else nullcontext()
    with every_cpu, realtime_process(priority, cpu=cpu, poll_idle=poll_idle == "loop") as granted:
        steps = _steps_for(work_s) if work == "compute" else 0  # calibrated on the probe's core
        before = cpu_times()
        clock.start()
        k = 0
        while k * period < duration_s:
            lateness = clock.wait_until(k * period)
            if lateness >= period:  # the runtime's rule (Runtime._run_for)
                skip = int(lateness // period)
                k += skip
                timing.stall(lateness, skip)
                stall_at.append(time.time())
                lateness -= skip * period
            start = pc()
            if steps:
                _compute(steps)
            else:
                while pc() - start < work_s:
                    pass
            timing.record(lateness, (pc() - start,))
            k += 1
        jiffies = cpu_times() - before
    s = timing.summary()
    total = max(1, int(jiffies.sum()))
    return {
        "cpu": -1 if cpu is None else cpu,
        "fifo": float(granted),
        "ticks": s["ticks"],
        "late_ticks": s["deadline_misses"] - s["skipped_ticks"],
        "skipped_ticks": s["skipped_ticks"],
        "stalls": s["stalls"],
        "longest_stall_ms": s["longest_stall_ms"],
        "miss_pct": s["miss_pct"],
        "lateness_p99_ms": s["lateness_p99_ms"],
        "stalls_at_one_phase_pct": one_phase_pct(stall_at),
        "steal_pct": 100.0 * jiffies[7] / total,
        "machine_busy_pct": 100.0 * (1 - (jiffies[3] + jiffies[4]) / total),
        "stall_at": stall_at,
    }


def one_phase_pct(stall_at: list[float], cycle_s: float = 0.1, within_s: float = 2e-3) -> float:
    """The share of stalls [%] that ended within ``within_s`` of the most common phase of a
    ``cycle_s`` cycle of the wall clock (0 with fewer than 3 stalls)."""
    if len(stall_at) < 3:
        return 0.0
    phase = np.asarray(stall_at) % cycle_s
    gap = np.abs(phase[:, None] - phase[None, :])
    near = np.minimum(gap, cycle_s - gap) <= within_s  # the cycle wraps round
    return float(100.0 * near.sum(axis=1).max() / len(phase))


def _simultaneous(a: list[float], b: list[float], within_s: float = 2e-3) -> int:
    """Stalls of probe ``a`` that probe ``b`` also saw (wake times within ``within_s``)."""
    if not a or not b:
        return 0
    b_sorted = np.sort(np.asarray(b))
    idx = np.clip(np.searchsorted(b_sorted, a), 1, len(b_sorted) - 1)
    near = np.minimum(np.abs(b_sorted[idx] - a), np.abs(b_sorted[idx - 1] - a))
    return int((near <= within_s).sum())


def _all_cpus(args: argparse.Namespace) -> list[dict[str, object]]:
    """One probe process per CPU, started together; each prints its figures as JSON."""
    cmd = [sys.executable, __file__, "--child", "--duration", str(args.duration)]
    cmd += ["--work-us", str(args.work_us), "--spin-us", str(args.spin_us)]
    cmd += ["--rt-priority", str(args.rt_priority), "--poll-idle", args.poll_idle]
    cmd += ["--work", args.work]
    procs = [
        subprocess.Popen([*cmd, "--cpu", str(c)], stdout=subprocess.PIPE, text=True)
        for c in sorted(os.sched_getaffinity(0))
    ]
    return [json.loads(p.communicate()[0].splitlines()[-1]) for p in procs]


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__)
    extra.add_argument("--duration", type=float, default=60.0, help="seconds of wall clock")
    extra.add_argument("--work-us", type=float, default=0.0, help="busy work per tick, µs")
    extra.add_argument("--spin-us", type=float, default=600.0, help="spin before deadline, µs")
    extra.add_argument("--cpu", type=int, default=1, help="CPU to pin the probe to (-1: none)")
    extra.add_argument("--rt-priority", type=int, default=50, help="SCHED_FIFO (0: off)")
    extra.add_argument("--all-cpus", action="store_true", help="one probe per CPU at once")
    extra.add_argument(
        "--poll-idle",
        choices=POLL_IDLE,
        default="loop",
        help="CPUs that poll instead of halting when idle: the probe's core (as the runtime), "
        "every CPU, or none",
    )
    extra.add_argument(
        "--work",
        choices=WORK,
        default="wait",
        help="the stand-in tick busy-waits --work-us, or computes what took that long at start",
    )
    extra.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parse_args(__doc__ or "", extra)
    if args.all_cpus:
        results = _all_cpus(args)
    else:
        cpu = None if args.cpu < 0 else args.cpu
        prio = args.rt_priority or None
        work_s, spin_s = args.work_us * 1e-6, args.spin_us * 1e-6
        results = [probe(args.duration, work_s, spin_s, cpu, prio, args.poll_idle, args.work)]
    if args.child:
        print(json.dumps(results[0]))
        return
    figures: dict[str, float] = {}
    for r in results:
        tag = f"cpu{r['cpu']}_" if len(results) > 1 else ""
        figures |= {tag + k: float(v) for k, v in r.items() if not isinstance(v, list)}  # type: ignore[arg-type]
    if len(results) == 2:
        a, b = (r["stall_at"] for r in results)
        figures["stalls_on_both_cpus"] = float(_simultaneous(a, b))  # type: ignore[arg-type]
    title = (
        f"1 kHz schedule floor, {args.duration:.0f} s, {args.work} {args.work_us:.0f} µs/tick, "
        f"spin {args.spin_us:.0f} µs, SCHED_FIFO {args.rt_priority or 'off'}, idle polling "
        f"{args.poll_idle}"
    )
    targets = {k: "<= 0.1" for k in figures if k.endswith("miss_pct")}
    emit(title, figures, targets, as_json=args.json)


if __name__ == "__main__":
    main()
