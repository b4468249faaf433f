"""The chapter 2 study's files: ``results.json``, CSVs and the figures (Fig. 2.3, Fig. 2.10)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.analysis.results_json import anova_json, clean
from teleoplab.studies.mimicry.figures import plot_errors_by_test, plot_vs_warps
from teleoplab.studies.mimicry.metrics import gap_counts, lags_s
from teleoplab.studies.mimicry.statistics import MimicryResults, rotation_slope_rad_per_m

DISSERTATION_ANOVAS = {
    1: {"F": 26.96, "df": [3, 35], "p": "< 0.0001", "eta_squared": 0.2717},
    2: {"F": 17.33, "df": [3, 35], "p": "< 0.0001", "eta_squared": 0.1462},
    3: {"F": 4.76, "df": [3, 35], "p": 0.0096, "eta_squared": 0.0168},
    4: {"F": 1.58, "df": [3, 35], "p": 0.2201, "eta_squared": None},
}
"""2.5's reported statistics, for side-by-side reading (not used in any computation)."""
TEST_NAMES = {1: "same data", 2: "first half -> second half", 3: "leave one recording out",
              4: "leave one subject out"}  # fmt: skip


def results_dict(results: MimicryResults) -> dict[str, Any]:
    """JSON-safe summary: per test the mean error per model and the ANOVA with post-hoc."""
    means = results.mean_errors_m()
    tests = {}
    for test in means.index:
        anova = results.anovas.get(int(test))
        tests[str(int(test))] = {
            "name": TEST_NAMES.get(int(test), str(test)),
            "mean_error_m": {m: float(v) for m, v in means.loc[test].items()},
            "anova": anova_json(anova),
            "eta_squared": results.eta_squared.get(int(test)),
            "dissertation": DISSERTATION_ANOVAS.get(int(test)),
        }
    lags = np.array(lags_s(results.subjects))
    return clean({
        "study": "mimicry-ch2",
        "settings": results.settings,
        "n_subjects": len(results.subjects),
        "n_recordings": sum(len(s.recordings) for s in results.subjects),
        "tests": tests,
        "variable_similarity_rotation": _rotation_summary(results),
        "preprocessing": {"lag_s_median": float(np.median(lags)), "lag_s_min": float(lags.min()),
                          "lag_s_max": float(lags.max()), **gap_counts(results.subjects)},
    })  # fmt: skip


def _rotation_summary(results: MimicryResults) -> dict[str, Any]:
    """Fig. 2.10's reading: does each subject's mapping turn CCW more to the right?"""
    from teleoplab.mapping.geometry import inversion_points_m

    per = {}
    for s in results.subjects:
        points = inversion_points_m(s.vs_mapping, s.arm_length_m)
        per[s.subject] = {
            "a_theta_rad_per_m": rotation_slope_rad_per_m(s.vs_mapping),
            "inversion_points_m": list(points),
        }
    slopes = [v["a_theta_rad_per_m"] for v in per.values()]
    return {"per_subject": per, "share_positive_slope": float(np.mean(np.array(slopes) > 0))}


def write_outputs(results: MimicryResults, out_dir: Path) -> dict[str, Path]:
    """Write every file of the study into ``out_dir``; return them by role."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        "results": out_dir / "results.json",
        "per_subject_csv": out_dir / "per_subject_errors.csv",
        "rows_csv": out_dir / "validation_rows.csv",
        "fig_2_3": out_dir / "fig_2_3_errors.png",
        "fig_2_10": out_dir / "fig_2_10_variable_similarity.png",
    }
    paths["results"].write_text(json.dumps(results_dict(results), indent=2), encoding="utf-8")
    results.per_subject.to_csv(paths["per_subject_csv"], index=False)
    results.rows.to_csv(paths["rows_csv"], index=False)
    plot_errors_by_test(results, paths["fig_2_3"])
    plot_vs_warps(results, paths["fig_2_10"])
    return paths


__all__ = ["DISSERTATION_ANOVAS", "results_dict", "write_outputs"]
