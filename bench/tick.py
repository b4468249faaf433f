"""The work inside one 1 kHz runtime tick, stage by stage, on the simulated clock.

A simulated-clock session with everything a wall-clock run has but the clock: the sim hand
tracker, the Table 3.1 mapping, the safety supervisor, elbow-out IK and the MuJoCo PR2 arm, the
MuJoCo gripper on the block with its pressure-array and BMA150 models, the MuJoCo device on a
simulated operator, the full ``HapticRenderer`` (grip, contact, vibration) and the session log.
It runs twice per repeat: logging in process (``SessionLogWriter``, the sim-clock default) and
through the child log process (``runtime/log_process.py``, the wall-clock default). Reported
per stage (``runtime.timing.STAGES``) and for the whole tick: p50 / p99 in µs, the median over
``--repeats`` runs (this VM is shared, so single runs vary by ±20 %). A first short session
warms every cache (numba's compiled kernels, MuJoCo's models) and is not counted.

On a shared machine the wall-clock stage figures include the others' preemptions (their
p99 most of all), so each loop iteration's CPU time from the thread's own clock is reported
too (``iteration_cpu_*``: the tick plus its bookkeeping: timing row, log flush, ``on_tick``).
The figures are the tick's own work with a warm cache; a wall-clock tick, run cold after the
loop's sleep, costs about twice as much (``bench/runtime.py``).
"""

from __future__ import annotations

import argparse
import gc
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _harness import emit, parse_args

sys.path.insert(0, str(Path(__file__).parents[1] / "src"))

from teleoplab.runtime.session import SessionConfig, run_session
from teleoplab.runtime.timing import FIGURES

#: the wall-clock goal of issue 7 (tick p50 ≤ 0.12 ms, p99 ≤ 0.3 ms), here on the sim clock
TARGETS = {"tick_p50_us": "<= 120", "tick_p99_us": "<= 300"}
LOGS = {"": False, "process_log_": True}  # figure prefix -> log in a child process


def session_figures(duration_s: float, log_process: bool, seed: int = 0) -> dict[str, float]:
    """One session's per-stage p50 / p99 (µs), the thread CPU time of a loop iteration (µs)
    and the in-loop flushes per tick (µs)."""
    config = SessionConfig(
        tracker="sim", clock="sim", duration_s=duration_s, seed=seed, log_process=log_process
    )
    cpu_s: list[float] = []

    def iteration_cpu(runtime: object, t_s: float) -> None:  # on_tick: once per iteration
        cpu_s.append(time.thread_time())

    with tempfile.TemporaryDirectory() as tmp:
        gc.collect()
        gc.disable()  # as in a wall-clock run (runtime.realtime): no collector pauses
        try:
            result = run_session(config, Path(tmp) / "tick.mcap", on_tick=iteration_cpu)
        finally:
            gc.enable()
    rows = result.timing_rows * 1e6
    p50, p99 = np.percentile(rows, [50, 99], axis=0)
    out: dict[str, float] = {}
    for j, name in enumerate(FIGURES[1:], start=1):  # lateness is 0 on the sim clock
        out[f"{name}_p50_us"] = float(p50[j])
        out[f"{name}_p99_us"] = float(p99[j])
    # the thread's own clock: what another process's load cannot add (preemption)
    cpu_us = np.diff(cpu_s) * 1e6
    out["iteration_cpu_p50_us"] = float(np.percentile(cpu_us, 50))
    out["iteration_cpu_p99_us"] = float(np.percentile(cpu_us, 99))
    out["log_flush_us_per_tick"] = result.timing["log_flush_total_s"] * 1e6 / len(rows)
    return out


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__)
    extra.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    extra.add_argument("--repeats", type=int, default=3, help="runs per log kind (median)")
    args = parse_args(__doc__ or "", extra)
    session_figures(1.0, False)  # warm-up: compiled kernels, models, imports
    figures: dict[str, float] = {}
    for prefix, in_child in LOGS.items():
        runs = [session_figures(args.duration, in_child) for _ in range(args.repeats)]
        for name in runs[0]:
            figures[prefix + name] = float(np.median([r[name] for r in runs]))
    title = (
        f"runtime tick, sim clock, {args.duration:.0f} s x {args.repeats}, full haptics and "
        "logging (in process, then through the log process)"
    )
    emit(title, figures, TARGETS, as_json=args.json)


if __name__ == "__main__":
    main()
