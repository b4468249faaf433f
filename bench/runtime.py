"""The real-time runtime: a wall-clock run at 1 kHz with the full haptic renderer and logging.

A 120 Hz hand stream is published over LSL (loopback) by another process, the way a motion-
capture system streams; the runtime follows it with the sim robot, gripper and device, the
HapticRenderer with grip, contact and vibration feedback, the safety supervisor and the
session log all on. Reported: tick time p50/p99 (the work of one tick), start lateness p99,
deadline misses (a tick whose work ended after the next deadline, or a skipped tick), the
end-to-end latency from an LSL sample's timestamp to the robot command that used it, and the
session log's share of the 1 ms budget. The loop runs under ``SCHED_FIFO`` on the last core
(the publisher, liblsl's threads and the session-log process on the others).

``--floor S`` then runs :mod:`stall_floor`'s probe for S seconds: the same schedule, core,
priority and idle polling with a stand-in tick that does a fixed amount of arithmetic, as long
as the measured median tick (``--work compute``: a vCPU the host slows makes it longer, as it
does the runtime's tick), so the misses the machine itself causes (vCPU preemption by the
host, interrupts) are reported next to the runtime's (``floor_miss_pct``). ``--repeat N``
alternates N such rounds and pools them. Run it alone: anything else on the machine (even a
shell polling for the result) shows up as misses.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _harness import emit, parse_args
from stall_floor import probe

SRC = Path(__file__).parents[1] / "src"
sys.path.insert(0, str(SRC))

from teleoplab.runtime.lsl_config import ensure_lsl_config  # noqa: E402

TARGETS = {
    "lateness_p99_ms": "<= 0.5",
    "miss_pct": "<= 0.1",
    "e2e_latency_p99_ms": "<= 2",
    "log_share_of_budget_pct": "<= 5",
}


def run(
    duration_s: float, rt_priority: int | None, spin_s: float = 6e-4, cpu: int | None = None
) -> dict[str, float]:
    """One benchmark run; ``cpu``: the loop's core (default: the last)."""
    global _LOOP_CPU
    _LOOP_CPU = _loop_cpu(cpu)
    from teleoplab.runtime.session import SessionConfig, run_session

    name = f"teleoplab_bench_{os.getpid()}"
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    publisher = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "teleoplab.runtime.lsl_source",
            "--name",
            name,
            "--duration",
            str(duration_s + 30),
            "--rt-priority",
            str(rt_priority or 0),
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        preexec_fn=_off_the_loops_core,  # it stands in for the mocap PC: not on the loop's core
    )
    try:
        with tempfile.TemporaryDirectory() as tmp:
            config = SessionConfig(
                tracker="lsl",
                clock="wall",
                duration_s=duration_s,
                rt_priority=rt_priority,
                rt_cpu=_LOOP_CPU,
                spin_s=spin_s,
                options={"tracker": {"name": name, "resolve_timeout_s": 20}},
            )
            start = time.perf_counter()
            result = run_session(config, Path(tmp) / "bench.mcap")
            wall_s = time.perf_counter() - start
    finally:
        publisher.kill()
        publisher.wait()
    t = result.timing
    e2e = result.e2e_latency_s * 1e3
    return {
        "duration_s": wall_s,
        "ticks": t["ticks"],
        "tick_p50_ms": t["tick_p50_ms"],
        "tick_p99_ms": t["tick_p99_ms"],
        "lateness_p99_ms": t["lateness_p99_ms"],
        "deadline_misses": t["deadline_misses"],
        "skipped_ticks": t["skipped_ticks"],
        "stalls": t["stalls"],
        "longest_stall_ms": t["longest_stall_ms"],
        "miss_pct": t["miss_pct"],
        "haptics_p50_ms": t["haptics_p50_ms"],
        "haptics_p99_ms": t["haptics_p99_ms"],
        "e2e_latency_p50_ms": float(np.percentile(e2e, 50)),
        "e2e_latency_p99_ms": float(np.percentile(e2e, 99)),
        "log_p99_ms": t["log_p99_ms"],
        "log_share_of_budget_pct": _log_share(result),
    }


_LOOP_CPU = -1


def _loop_cpu(cpu: int | None) -> int:
    """The given core, or the one a session would take (the last no other loop holds)."""
    from teleoplab.runtime.realtime import free_cpu

    chosen = free_cpu() if cpu is None else cpu
    return sorted(os.sched_getaffinity(0))[-1] if chosen is None else chosen


def _off_the_loops_core() -> None:
    others = os.sched_getaffinity(0) - {_LOOP_CPU}
    if others:
        os.sched_setaffinity(0, others)


def _log_share(result: object) -> float:
    """Mean time per tick spent logging (writes in the tick plus the flushes done after it),
    as % of the 1 ms budget."""
    rows = result.timing_rows  # type: ignore[attr-defined]  # FIGURES order: log is last
    flush_s = result.timing["log_flush_total_s"]  # type: ignore[attr-defined]
    return float((rows[:, -1].sum() + flush_s) / len(rows) / 1e-3 * 100)


def _floor(
    duration_s: float, work_s: float, spin_s: float, priority: int | None
) -> dict[str, float]:
    """The machine's own misses on the loop's core under the same schedule and priority."""
    f = probe(duration_s, work_s, spin_s, _LOOP_CPU, priority, work="compute")
    return {
        "floor_duration_s": duration_s,
        "floor_work_ms": work_s * 1e3,
        "floor_miss_pct": float(f["miss_pct"]),  # type: ignore[arg-type]
        "floor_skipped_ticks": float(f["skipped_ticks"]),  # type: ignore[arg-type]
        "floor_late_ticks": float(f["late_ticks"]),  # type: ignore[arg-type]
        "floor_longest_stall_ms": float(f["longest_stall_ms"]),  # type: ignore[arg-type]
        "floor_stalls_at_one_phase_pct": float(f["stalls_at_one_phase_pct"]),  # type: ignore[arg-type]
        "steal_pct": float(f["steal_pct"]),  # type: ignore[arg-type]
    }


def _round(args: argparse.Namespace, spin_s: float) -> dict[str, float]:
    """One runtime run, then (with ``--floor``) the machine-floor probe right after it."""
    figures = run(args.duration, args.rt_priority or None, spin_s, args.cpu)
    if args.floor > 0:
        work_s = figures["tick_p50_ms"] * 1e-3
        figures |= _floor(args.floor, work_s, spin_s, args.rt_priority or None)
    return figures


COUNTS = ("ticks", "deadline_misses", "skipped_ticks", "stalls")
FLOOR_COUNTS = ("floor_skipped_ticks", "floor_late_ticks")


def pooled(rounds: list[dict[str, float]]) -> dict[str, float]:
    """Rounds taken together: counts summed, the miss rates over all their ticks (with the
    best and worst round's), every other figure the median round's, the longest stall the
    longest. The host's preemptions come in bursts minutes apart, so one minute says little."""
    if len(rounds) == 1:
        return rounds[0]
    out = {k: float(np.median([r[k] for r in rounds])) for k in rounds[0]}
    for k in (*COUNTS, *FLOOR_COUNTS):
        if k in rounds[0]:
            out[k] = float(sum(r[k] for r in rounds))
    scheduled = out["ticks"] + out["skipped_ticks"]
    out["miss_pct"] = 100.0 * out["deadline_misses"] / scheduled
    out["miss_pct_best"] = min(r["miss_pct"] for r in rounds)
    out["miss_pct_worst"] = max(r["miss_pct"] for r in rounds)
    out["longest_stall_ms"] = max(r["longest_stall_ms"] for r in rounds)
    if "floor_miss_pct" in rounds[0]:
        floor_ticks = len(rounds) * rounds[0]["floor_duration_s"] * 1e3
        floor_missed = out["floor_skipped_ticks"] + out["floor_late_ticks"]
        out["floor_miss_pct"] = 100.0 * floor_missed / floor_ticks
        out["floor_miss_pct_best"] = min(r["floor_miss_pct"] for r in rounds)
        out["floor_miss_pct_worst"] = max(r["floor_miss_pct"] for r in rounds)
        out["floor_longest_stall_ms"] = max(r["floor_longest_stall_ms"] for r in rounds)
    out["rounds"] = float(len(rounds))
    return out


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__)
    extra.add_argument("--duration", type=float, default=60.0, help="seconds of wall clock")
    extra.add_argument("--spin-us", type=float, default=300.0, help="spin before each deadline, µs")
    extra.add_argument(
        "--cpu", type=int, default=None, help="the loop's core (default: as a session picks)"
    )
    extra.add_argument(
        "--floor", type=float, default=0.0, help="seconds of the machine-floor probe after it"
    )
    extra.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="rounds of run (+ floor); the figures pool them (miss rates over all ticks)",
    )
    extra.add_argument(
        "--rt-priority",
        type=int,
        default=50,
        help="SCHED_FIFO priority of the loop (0: ordinary scheduling)",
    )
    args = parse_args(__doc__ or "", extra)
    if args.repeat < 1:
        raise SystemExit("--repeat must be >= 1")
    ensure_lsl_config()
    spin_s = args.spin_us * 1e-6
    rounds = []
    for k in range(args.repeat):
        rounds.append(_round(args, spin_s))
        if args.repeat > 1:
            r = rounds[-1]
            floor = f", floor {r['floor_miss_pct']:.3f} %" if "floor_miss_pct" in r else ""
            print(f"round {k + 1}/{args.repeat} at {time.strftime('%H:%M:%S')}: misses "
                  f"{r['miss_pct']:.3f} %{floor}", flush=True)  # fmt: skip
    title = (
        f"runtime 1 kHz, {args.repeat} x {args.duration:.0f} s wall clock, LSL tracker, full "
        f"haptics and logging, SCHED_FIFO {args.rt_priority or 'off'}"
    )
    emit(title, pooled(rounds), TARGETS, as_json=args.json)


if __name__ == "__main__":
    main()
