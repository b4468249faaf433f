"""3.5.3: trials inside the workspace all three mappings reach."""

from __future__ import annotations

import numpy as np
import pandas as pd

from teleoplab.analysis.common_workspace import in_common_workspace
from teleoplab.studies.targeting.statistics import analyze_targeting

from .synthetic_study import MAPPINGS, trial_table


class _Shift:
    def __init__(self, dx: float) -> None:
        self.d = np.array([dx, 0.0])

    def transform(self, xy: np.ndarray) -> np.ndarray:
        return np.asarray(xy) + self.d


SHIFTS = {"cartesian": _Shift(0.0), "population": _Shift(0.1), "individual": _Shift(-0.1)}


def test_only_lines_inside_every_mapped_workspace_count() -> None:
    # Semicircles of radius 0.6 m centred at x = -0.1, 0, 0.1: common part |x| <= 0.5 (roughly).
    trials = pd.DataFrame({
        "subject": ["a"] * 4,
        "start_x_m": [0.0, 0.45, 0.0, -0.2],
        "start_y_m": [0.3, 0.1, 0.45, 0.2],
        "target_x_m": [0.1, 0.58, 0.0, 0.2],
        "target_y_m": [0.4, 0.1, 0.595, 0.2],
    })  # fmt: skip
    inside = in_common_workspace(trials, {"a": SHIFTS}, {"a": 0.6})
    # inside all; crosses x = 0.5; (0, 0.595) is inside the centred semicircle but 0.603 m from
    # the shifted centres; inside all
    assert list(inside) == [True, False, False, True]


def test_analysis_repeats_the_tests_in_the_common_workspace() -> None:
    table = trial_table(4, n_subjects=12, effect_sd={"min_jerk_error_m": 1.0})
    rng = np.random.default_rng(0)
    table["target_x_m"] = rng.uniform(-0.7, 0.7, len(table))  # about half outside
    subjects = table["subject"].unique()
    results = analyze_targeting(
        table,
        subject_mappings={s: dict(zip(MAPPINGS, SHIFTS.values(), strict=True)) for s in subjects},
        individual_fits={s: (SHIFTS["individual"], 0.6) for s in subjects},
        metrics=("min_jerk_error_m",),
    )
    assert results.common_workspace is not None
    n_inside, tests = results.common_workspace
    assert 0.2 * len(table) < n_inside < 0.8 * len(table)
    assert tests["min_jerk_error_m"].effects["mapping"].significant  # type: ignore[union-attr]
    assert results.to_json()["common_workspace"]["trials"] == n_inside
