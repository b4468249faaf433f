"""Pick-and-place benchmarks (issue 6; the speed goals of issue 19, item 4).

- one trial (rigid block, all three feedback modes on) of the study's block on the chain:
  simulated time over the process's CPU time (the per-core speed: on a shared machine the
  wall time also counts the time other processes held the core), the wall time beside it,
  and where a 1 kHz tick's time goes (the haptic renderer, against everything else); the
  same trial with the cup;
- the whole 30-subject study (2,400 trials): its wall time on both cores, estimated from the
  measured per-core speed of the block and the cup trial (``--full`` runs it for real
  instead, and also reports the CPU time of the study's processes);
- the ``--quick`` study the demo runs (2 subjects x 8 conditions x 1 trial), end to end with
  analysis and figures.

Run: ``python bench/pick_and_place.py [--json] [--skip-quick] [--full] [--repeats N]``
(the trial is timed ``N`` times, default 3, and the one of least CPU time kept).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from _harness import emit, parse_args
from teleoplab.haptics import HapticModes
from teleoplab.io.sessionlog import SessionLogWriter
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.studies.pick_and_place.live import PickPlaceOnRuntime, RuntimeTrials, run_block
from teleoplab.studies.pick_and_place.trial import session_streams

STUDY_TRIALS = 30 * 8 * 10
RENDERER_CALLS = ("step",)  # what the haptic chain calls on the renderer per tick


def _one_trial(object_name: str = "block") -> tuple[float, float, float, float]:
    """(simulated s, wall s, process CPU s, renderer share of the CPU time) for one trial of
    the study's block on the chain (``live.run_block``: supervisor, haptic chain, grasp
    station, the virtual clock)."""
    modes = HapticModes(True, True, True)
    spec = RuntimeTrials(object_name=object_name, modes=modes, trials=1, max_trial_s=30.0)
    protocol = PickPlaceOnRuntime(spec, GraspTraits(), np.random.default_rng(0))
    renderer, spent = protocol.world.renderer, [0.0]

    def timed(method):  # the renderer's front end, whichever halves the chain calls
        def run(*a: object) -> object:
            t0 = time.thread_time()
            out = method(*a)
            spent[0] += time.thread_time() - t0
            return out

        return run

    for name in RENDERER_CALLS:
        setattr(renderer, name, timed(getattr(renderer, name)))
    with tempfile.TemporaryDirectory() as tmp, SessionLogWriter(Path(tmp) / "t.mcap", {}) as log:
        recorder = RuntimeRecorder(log, 1000.0, 100.0, dims=3)
        for stream in session_streams(False):
            log.add_stream(stream)
        t0, c0 = time.perf_counter(), time.process_time()
        run_block(recorder, protocol)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return protocol.times[0], wall, cpu, spent[0] / cpu


def _best_trial(repeats: int, object_name: str = "block") -> tuple[float, float, float, float]:
    """The cheapest (in CPU time) of ``repeats`` identical trials: on a shared machine the
    others' load only ever adds time (cache and memory contention, even to CPU time), so the
    minimum is the closest to the code's own cost."""
    return min((_one_trial(object_name) for _ in range(repeats)), key=lambda r: r[2])


def _quick_study() -> float:
    from teleoplab.studies.pick_and_place.study import STUDY, PickAndPlaceStudyConfig

    config = PickAndPlaceStudyConfig.quick(seed=0, progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        STUDY.report(STUDY.analyze(STUDY.run(config, Path(tmp)), config), Path(tmp))
        return time.perf_counter() - t0


def _full_study() -> tuple[float, float]:
    """(wall s, CPU s of this process and its finished children) of the 30-subject run."""
    from teleoplab.studies.pick_and_place.study import STUDY, PickAndPlaceStudyConfig

    def cpu_s() -> float:
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system

    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), cpu_s()
        STUDY.run(PickAndPlaceStudyConfig(subjects=30, seed=0), Path(tmp))
        return time.perf_counter() - t0, cpu_s() - c0


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__)
    extra.add_argument("--skip-quick", action="store_true", help="do not time the quick study")
    extra.add_argument("--full", action="store_true", help="run the 2,400-trial study for real")
    extra.add_argument("--repeats", type=int, default=3, help="time the trial this many times")
    args = parse_args(__doc__ or "", extra)
    sim_s, wall_s, cpu_s, renderer_share = _best_trial(max(args.repeats, 1))
    cup_sim_s, _, cup_cpu_s, _ = _best_trial(max(args.repeats, 1), "cup")
    per_core = sim_s / cpu_s  # simulated time per second of CPU: the speed of one core
    cup_per_core = cup_sim_s / cup_cpu_s
    cores = min(os.cpu_count() or 1, 2)
    ticks = sim_s * 1000
    # half the subjects handle the cup (its two compliant walls make MuJoCo's step dearer)
    study_per_core = 2 / (1 / per_core + 1 / cup_per_core)
    figures = {
        "trial_sim_s": sim_s,
        "trial_wall_s": wall_s,
        "trial_cpu_s": cpu_s,
        "trial_realtime_x_per_core": per_core,  # on CPU time
        "trial_realtime_x_wall": sim_s / wall_s,  # what the wall clock saw (shared machine)
        "cup_trial_realtime_x_per_core": cup_per_core,
        "cup_trial_cpu_s": cup_cpu_s,
        "renderer_share_of_tick_pct": 100 * renderer_share,
        "tick_cpu_us": 1e6 * cpu_s / ticks,
        "cup_tick_cpu_us": 1e6 * cup_cpu_s / (cup_sim_s * 1000),
        "renderer_in_loop_us_per_tick": 1e6 * cpu_s * renderer_share / ticks,
        "study_estimate_min": STUDY_TRIALS * sim_s / (study_per_core * cores) / 60,
    }
    if args.full:
        study_wall_s, study_cpu_s = _full_study()
        figures["study_wall_min"] = study_wall_s / 60
        figures["study_cpu_min"] = study_cpu_s / 60
    if not args.skip_quick:
        figures["quick_study_wall_s"] = _quick_study()
    emit(
        "pick-and-place (issues 6, 19)",
        figures,
        {
            "trial_realtime_x_per_core": ">= 50",  # issue 19
            "cup_trial_realtime_x_per_core": ">= 50",
            "study_estimate_min": "<= 5",
            "study_wall_min": "<= 5",
            "quick_study_wall_s": "<= 60",
        },
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
