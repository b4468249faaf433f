"""Simulated time over wall time for the whole chapter 3 study (issue 4, simulation half).

Runs ``teleoplab study targeting`` as the library does: 12 subjects, each calibrated by eight
one-minute mimicry recordings, then 3 mappings × 3 sets × 40 targets through the MuJoCo PR2 arm
(PD at 1 kHz in C), two one-minute washout recordings after each mapping, TLX and preference;
subjects spread over the local cores; then every log read back, every reach scored
and the report written. Targets: at
least 200× real time for the simulation, the whole study under 2 minutes.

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
    return parse_args(__doc__ or "", parser)


def _profile(args: argparse.Namespace, out: Path) -> None:
    import cProfile
    import pstats

    from teleoplab.studies.targeting.protocol import plan_study, run_subject
    from teleoplab.studies.targeting.trial import TargetingConfig

    plan = plan_study(out, subjects=1, config=TargetingConfig(args.sets, args.targets))[0]
    profiler = cProfile.Profile()
    profiler.runcall(run_subject, plan)
    pstats.Stats(profiler).sort_stats("tottime").print_stats(25)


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
    )
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        if args.profile:
            _profile(args, out)
            return
        t0 = time.perf_counter()
        logs = STUDY.run(config, out)
        t_run = time.perf_counter()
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
        "study_wall_s": total_s,
        "analysis_and_report_wall_s": total_s - (t_run - t0),
        "hand_samples": float(trials),
    }
    emit("Targeting study (issue 4)", figures,
         {"realtime_factor": ">= 200", "study_wall_s": "<= 120"}, as_json=args.json)  # fmt: skip


if __name__ == "__main__":
    main()
