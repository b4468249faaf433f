"""results.json of the mimicry study (2.5): per test the mean error of each model, the ANOVA
with its effect size beside the dissertation's, Fig. 2.10's rotation reading, preprocessing."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleoplab.analysis.results_json import anova_json, clean
from teleoplab.studies.mimicry.metrics import gap_counts, lags_s, rotation_slope_rad_per_m

if TYPE_CHECKING:
    from teleoplab.studies.mimicry.statistics import MimicryResults


DISSERTATION_ANOVAS = {
    1: {"F": 26.96, "df": [3, 35], "p": "< 0.0001", "eta_squared": 0.2717},
    2: {"F": 17.33, "df": [3, 35], "p": "< 0.0001", "eta_squared": 0.1462},
    3: {"F": 4.76, "df": [3, 35], "p": 0.0096, "eta_squared": 0.0168},
    4: {"F": 1.58, "df": [3, 35], "p": 0.2201, "eta_squared": None},
}
"""2.5's reported statistics, for side-by-side reading (not used in any computation)."""
TEST_NAMES = {1: "same data", 2: "first half -> second half", 3: "leave one recording out",
              4: "leave one subject out"}  # fmt: skip


def results_to_json(results: MimicryResults) -> dict[str, object]:
    """JSON-safe summary: per test the mean error per model and the ANOVA with post-hoc."""
    means = results.mean_errors_m()
    tests: dict[str, dict[str, object]] = {}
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
    doc: dict[str, object] = clean({
        "study": "mimicry-ch2",
        "settings": results.settings,
        "n_subjects": len(results.subjects),
        "n_recordings": sum(len(s.recordings) for s in results.subjects),
        "tests": tests,
        "variable_similarity_rotation": _rotation_summary(results),
        "preprocessing": {"lag_s_median": float(np.median(lags)), "lag_s_min": float(lags.min()),
                          "lag_s_max": float(lags.max()), **gap_counts(results.subjects)},
    })  # fmt: skip
    return doc


def _rotation_summary(results: MimicryResults) -> dict[str, object]:
    """Fig. 2.10's reading: does each subject's mapping turn CCW more to the right?"""
    from teleoplab.mapping.geometry import inversion_points_m

    per: dict[str, dict[str, object]] = {}
    slope: dict[str, float] = {}
    for s in results.subjects:
        points = inversion_points_m(s.vs_mapping, s.arm_length_m)
        slope[s.subject] = rotation_slope_rad_per_m(s.vs_mapping)
        per[s.subject] = {
            "a_theta_rad_per_m": slope[s.subject],
            "inversion_points_m": list(points),
        }
    slopes = list(slope.values())
    return {"per_subject": per, "share_positive_slope": float(np.mean(np.array(slopes) > 0))}


__all__ = ["DISSERTATION_ANOVAS", "TEST_NAMES", "results_to_json"]
