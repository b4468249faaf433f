"""Pick-and-place benchmarks (issue 6).

- one trial (rigid block, all three feedback modes on) of the study's block on the chain:
  simulated time over wall time, and where a 1 kHz tick's time goes (the haptic renderer,
  against everything else); the same trial with the cup;
- the whole 30-subject study (2,400 trials): its wall time on both cores, estimated from the
  measured throughput of the block and the cup trial (``--full`` runs it for real instead);
- the ``--quick`` study the demo runs (2 subjects x 8 conditions x 1 trial), end to end with
  analysis and figures.

Run: ``python bench/pick_and_place.py [--json] [--skip-quick] [--full] [--repeats N]``
(the trial is timed ``N`` times, default 3, and the fastest kept).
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
    """(simulated s, wall s, thread CPU s, renderer share of the wall time) for one trial of
    the study's block on the chain (``live.run_block``: supervisor, haptic chain, grasp
    station, the virtual clock)."""
    modes = HapticModes(True, True, True)
    spec = RuntimeTrials(object_name=object_name, modes=modes, trials=1, max_trial_s=30.0)
    protocol = PickPlaceOnRuntime(spec, GraspTraits(), np.random.default_rng(0))
    renderer, spent = protocol.world.renderer, [0.0]

    def timed(method):  # the renderer's front end, whichever halves the chain calls
        def run(*a: object) -> object:
            t0 = time.perf_counter()
            out = method(*a)
            spent[0] += time.perf_counter() - t0
            return out

        return run

    for name in RENDERER_CALLS:
        setattr(renderer, name, timed(getattr(renderer, name)))
    with tempfile.TemporaryDirectory() as tmp, SessionLogWriter(Path(tmp) / "t.mcap", {}) as log:
        recorder = RuntimeRecorder(log, 1000.0, 100.0, dims=3)
        for stream in session_streams(False):
            log.add_stream(stream)
        t0, c0 = time.perf_counter(), time.thread_time()
        run_block(recorder, protocol)
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    return protocol.times[0], wall, cpu, spent[0] / wall


def _best_trial(repeats: int, object_name: str = "block") -> tuple[float, float, float, float]:
    """The fastest of ``repeats`` identical trials: on a shared machine the others' load only
    ever adds time, so the minimum is the closest to the code's own cost."""
    return min((_one_trial(object_name) for _ in range(repeats)), key=lambda r: r[1])


def _quick_study() -> float:
    from teleoplab.studies.pick_and_place.study import STUDY, PickAndPlaceStudyConfig

    config = PickAndPlaceStudyConfig.quick(seed=0, progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        STUDY.report(STUDY.analyze(STUDY.run(config, Path(tmp)), config), Path(tmp))
        return time.perf_counter() - t0


def _full_study() -> float:
    from teleoplab.studies.pick_and_place.study import STUDY, PickAndPlaceStudyConfig

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        STUDY.run(PickAndPlaceStudyConfig(subjects=30, seed=0), Path(tmp))
        return time.perf_counter() - t0


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__)
    extra.add_argument("--skip-quick", action="store_true", help="do not time the quick study")
    extra.add_argument("--full", action="store_true", help="run the 2,400-trial study for real")
    extra.add_argument("--repeats", type=int, default=3, help="time the trial this many times")
    args = parse_args(__doc__ or "", extra)
    sim_s, wall_s, cpu_s, renderer_share = _best_trial(max(args.repeats, 1))
    cup_sim_s, cup_wall_s, _, _ = _best_trial(max(args.repeats, 1), "cup")
    per_core = sim_s / wall_s
    cup_per_core = cup_sim_s / cup_wall_s
    cores = min(os.cpu_count() or 1, 2)
    ticks = sim_s * 1000
    # half the subjects handle the cup (its two compliant walls make MuJoCo's step dearer)
    study_per_core = 2 / (1 / per_core + 1 / cup_per_core)
    figures = {
        "trial_sim_s": sim_s,
        "trial_wall_s": wall_s,
        "trial_realtime_x_per_core": per_core,
        "cup_trial_realtime_x_per_core": cup_per_core,
        "renderer_share_of_tick_pct": 100 * renderer_share,
        "tick_us": 1e6 * wall_s / ticks,
        "tick_cpu_us": 1e6 * cpu_s / ticks,  # this thread's CPU: excludes preemption
        "renderer_in_loop_us_per_tick": 1e6 * wall_s * renderer_share / ticks,
        "study_estimate_min": STUDY_TRIALS * sim_s / (study_per_core * cores) / 60,
    }
    if args.full:
        figures["study_wall_min"] = _full_study() / 60
    if not args.skip_quick:
        figures["quick_study_wall_s"] = _quick_study()
    emit(
        "pick-and-place (issue 6)",
        figures,
        {
            "trial_realtime_x_per_core": ">= 20",
            "study_estimate_min": "<= 15",
            "study_wall_min": "<= 15",
            "quick_study_wall_s": "<= 60",
        },
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
