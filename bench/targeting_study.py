"""Simulated time over wall time for the whole chapter 3 study (issue 4, simulation half).

Runs ``teleoplab study targeting`` as the library does: 12 subjects, each calibrated by eight
one-minute mimicry recordings, then 3 mappings × 3 sets × 40 targets through the MuJoCo PR2 arm
(PD at 1 kHz in C), two one-minute washout recordings after each mapping, TLX and preference;
subjects spread over the local cores; then every log read back, every reach scored
and the report written. Targets: at
least 200× real time for the simulation, the whole study under 2 minutes; per core (issue 19)
at least 3,000× real time, i.e. the twelve subjects in under 10 s of CPU time.

Per-core speed is simulated time over CPU time, never over summed wall times (on busy cores a
subject's wall time counts the other processes' turns): ``subject_cpu_s`` sums each subject's
own process CPU time (its worker's while it ran), ``run_cpu_s`` is the whole run's (this
process and its reaped workers, pool start-up and imports included).
``--physics mujoco`` runs the 1 ms MuJoCo reference arm instead of the compiled one.

``--subjects N``, ``--sets S``, ``--targets T`` make a smaller run (the targets then only hold
for the defaults). ``--profile`` runs one subject in this process under cProfile instead.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from _harness import emit, parse_args


def _args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--subjects", type=int, default=12)
    parser.add_argument("--sets", type=int, default=3)
    parser.add_argument("--targets", type=int, default=40)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=None, help="keep the study here")
    parser.add_argument("--profile", action="store_true", help="profile one subject")
    parser.add_argument("--physics", choices=("compiled", "mujoco"), default="compiled")
    return parse_args(__doc__ or "", parser)


def _profile(args: argparse.Namespace, out: Path) -> None:
    import cProfile
    import pstats

    from teleoplab.studies.targeting.protocol import plan_study, run_subject
    from teleoplab.studies.targeting.trial import TargetingConfig

    config = TargetingConfig(args.sets, args.targets)
    plan = plan_study(out, subjects=1, config=config, physics=args.physics)[0]
    profiler = cProfile.Profile()
    profiler.runcall(run_subject, plan)
    stats = pstats.Stats(profiler)
    stats.sort_stats("cumulative").print_stats(30)
    stats.sort_stats("tottime").print_stats(25)


def main() -> None:
    args = _args()
    import json

    from teleoplab.studies.targeting.study import STUDY, TargetingStudyConfig

    config = TargetingStudyConfig(
        subjects=args.subjects,
        sets=args.sets,
        targets_per_set=args.targets,
        seed=0,
        workers=args.workers,
        progress=False,
        physics=args.physics,
    )
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        if args.profile:
            _profile(args, out)
            return
        t0, cpu0 = time.perf_counter(), _cpu_s()
        logs = STUDY.run(config, out)
        t_run, run_cpu_s = time.perf_counter(), _cpu_s() - cpu0
        STUDY.report(STUDY.analyze(logs, config), out)
        total_s = time.perf_counter() - t0
        study = json.loads((out / "study.json").read_text())
    t = study["timing"]
    trials = sum(c["samples"] for s in study["subjects"] for c in s["chain_counts"].values())
    figures = {
        "simulated_s": t["simulated_s"],
        "simulation_wall_s": t["wall_subjects_s"],
        "realtime_factor": t["realtime_factor"],
        "subject_cpu_s": t["subject_cpu_s"],
        "run_cpu_s": run_cpu_s,
        "realtime_factor_per_core": t["simulated_s"] / t["subject_cpu_s"],
        "realtime_factor_per_core_run": t["simulated_s"] / run_cpu_s,
        "study_wall_s": total_s,
        "analysis_and_report_wall_s": total_s - (t_run - t0),
        "hand_samples": float(trials),
    }
    targets = {"realtime_factor": ">= 200", "study_wall_s": "<= 120",
               "realtime_factor_per_core": ">= 3000"}  # fmt: skip
    if args.subjects == 12 and (args.sets, args.targets) == (3, 40):
        targets["subject_cpu_s"] = "<= 10"
    emit("Targeting study (issues 4, 19)", figures, targets, as_json=args.json)


def _cpu_s() -> float:
    """CPU time of this process and of its children that have ended [s]."""
    import resource

    own, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


if __name__ == "__main__":
    main()
