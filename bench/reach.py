"""Cost of the targeting analysis for the whole 12-subject study (3.4).

Scores 12 × 3 × 120 = 4320 synthetic trials (1.6 s at 120 Hz each: a curved minimum-jerk
reach with a late correction and 0.05 mm tracker noise, the robot twice the hand), then runs
the statistics (outliers, 14 two-way ANOVAs with Tukey-Kramer) and writes the report (JSON,
CSVs, nine PNG figures). The study command must finish in under 2 minutes in all; the
analysis is given a tenth of that. Targets: scoring <= 5 ms per trial, statistics + report
<= 12 s.
"""

from __future__ import annotations

import tempfile
import time

import numpy as np

from _harness import emit, parse_args
from teleoplab.studies.targeting.metrics import TargetingTrial, score_trials
from teleoplab.studies.targeting.report import write_report
from teleoplab.studies.targeting.statistics import analyze_targeting

MAPPINGS = ("cartesian", "population", "individual")


def _trial(rng: np.random.Generator, subject: str, mapping: str, index: int) -> TargetingTrial:
    t = np.arange(0.0, 1.6, 1 / 120)
    tau = np.clip((t - 0.35) / rng.uniform(0.5, 0.9), 0, 1)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    angle = rng.uniform(0, 2 * np.pi)
    length = rng.choice([0.05, 0.1, 0.15, 0.2, 0.25]) / 2
    bend = rng.normal(0, 0.15) * np.sin(np.pi * s)
    start = np.array([0.0, 0.35])
    path = start + length * (
        s[:, None] * [np.cos(angle), np.sin(angle)]
        + bend[:, None] * [-np.sin(angle), np.cos(angle)]
    )
    human = path + rng.normal(0, 5e-5, path.shape)
    robot = 2 * path
    target = 2 * (start + length * np.array([np.cos(angle), np.sin(angle)]))
    return TargetingTrial(subject, mapping, 1 + index // 40, index, target, t, human, robot, robot)


def main() -> None:
    args = parse_args(__doc__ or "")
    rng = np.random.default_rng(0)
    trials = [
        _trial(rng, f"s{s:02d}", m, i) for s in range(12) for m in MAPPINGS for i in range(120)
    ]
    t0 = time.perf_counter()
    table = score_trials(trials)
    t1 = time.perf_counter()
    results = analyze_targeting(table)
    with tempfile.TemporaryDirectory() as out:
        t2 = time.perf_counter()
        write_report(results, out)
        t3 = time.perf_counter()
    figures = {
        "trials": float(len(trials)),
        "unscored_trials": float((table["error"] != "").sum()),
        "score_ms_per_trial": (t1 - t0) / len(trials) * 1000,
        "score_all_s": t1 - t0,
        "statistics_s": t2 - t1,
        "report_s": t3 - t2,
        "statistics_and_report_s": t3 - t1,
    }
    emit(
        "targeting analysis, 12-subject study",
        figures,
        {"score_ms_per_trial": "<= 5", "statistics_and_report_s": "<= 12"},
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
