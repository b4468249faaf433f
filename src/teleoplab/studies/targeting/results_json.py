"""results.json of the targeting study (3.4): trial counts, the tests per metric, TLX,
preferences, washout, geometry and the common-workspace check, as JSON-safe dictionaries."""

from __future__ import annotations

from dataclasses import asdict
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.analysis.results_json import anova_json, clean
from teleoplab.studies.targeting.metrics import ROBOT_METRICS, command_column

if TYPE_CHECKING:
    from teleoplab.studies.targeting.statistics import TargetingResults


COVERAGE_GRID_M = 0.02


def _coverage(r: TargetingResults) -> dict[str, dict[str, float]] | None:
    """3.5's calibration check, per individual fit: the share of the robot's reachable
    workspace its mapped workspace covers, and the share of the person's workspace that lands
    where the robot can reach (dissertation: 90.4 +- 8.4 % and 65.6 +- 12.4 %)."""
    if not r.individual_fits or r.robot_workspace is None:
        return None
    from teleoplab.mapping.coverage import coverage

    shares = np.array([coverage(fit, arm, r.robot_workspace, grid_step_m=COVERAGE_GRID_M)
                       for fit, arm in r.individual_fits.values()])  # fmt: skip
    sd = shares.std(axis=0, ddof=1) if len(shares) > 1 else np.full(2, np.nan)
    return {name: {"mean": 100 * float(shares[:, i].mean()), "sd": 100 * float(sd[i])}
            for i, name in enumerate(("robot_covered_pct", "human_used_pct"))}  # fmt: skip


def unscored_reason(message: str) -> str:
    """The reason a trial was not scored, without its measured numbers: the message up to its
    colon or its first parenthesis ("the hand never stops: its speed is still 0.038 m/s ..."
    -> "the hand never stops")."""
    return message.split(":", 1)[0].split(" (", 1)[0].strip() or "other"


def _command_and_hand(r: TargetingResults, metric: str) -> dict[str, dict[str, float]]:
    """Mean ``metric`` per mapping on the commanded and on the actual robot hand (kept
    trials): how much of it the arm adds."""
    kept, command = r.kept_trials, command_column(metric)
    if command not in kept:
        return {}
    by = kept.groupby("mapping")[[command, metric]].mean()
    return {str(m): {"command": float(row.iloc[0]), "hand": float(row.iloc[1])}
            for m, row in by.iterrows()}  # fmt: skip


def results_to_json(r: TargetingResults) -> dict[str, object]:
    scored = r.trials[r.trials["error"].fillna("") == ""]
    thresholds = scored["threshold_m_s"]
    out: dict[str, object] = {
        "mappings": r.mappings,
        "subjects": sorted(map(str, r.trials["subject"].unique())),
        "trials": {
            "total": len(r.trials),
            "unscored": len(r.trials) - len(scored),
            "outliers_dropped": len(scored) - len(r.kept_trials),
            "kept": len(r.kept_trials),
            "unscored_reasons": r.trials.loc[r.trials["error"].fillna("") != "", "error"]
            .value_counts()
            .to_dict(),
            "unscored_by_reason": r.trials.loc[r.trials["error"].fillna("") != "", "error"]
            .map(unscored_reason)
            .value_counts()
            .to_dict(),
        },
        "threshold_m_s": {"mean": thresholds.mean(), "sd": thresholds.std()},
        "metrics": {m: anova_json(t) for m, t in r.metric_tests.items()},
        "mapping_means": r.subject_means.groupby("mapping")[list(r.metric_tests)]
        .mean()
        .to_dict(orient="index"),
        "initial_direction_on_command_and_hand_deg": _command_and_hand(
            r, "initial_direction_error_deg"
        ),
        "command_and_hand": {m: _command_and_hand(r, m) for m in ROBOT_METRICS},
        "metrics_on_command": {m: anova_json(t) for m, t in r.command_tests.items()},
        "mapping_means_on_command": r.subject_means.groupby("mapping")[list(r.command_tests)]
        .mean()
        .to_dict(orient="index"),
        "surveys_answered_by": None
        if r.tlx is None or "answered_by" not in r.tlx
        else sorted(map(str, r.tlx["answered_by"].unique())),
        "tlx": {k: anova_json(v) for k, v in r.tlx_tests.items()},
        "preferences": r.preferences,
        "washout": None
        if r.washout is None
        else {
            "mean_distance_m": r.washout.groupby(["tested_before", "transformed_by"])[
                "mean_distance_m"
            ]
            .mean()
            .unstack()
            .to_dict(orient="index"),
            "anova": anova_json(r.washout_test),
        },
        "geometry": {k: asdict(v) for k, v in r.geometry.items()},
        "coverage": _coverage(r),
        "common_workspace": None
        if r.common_workspace is None
        else {
            "trials": r.common_workspace[0],
            "metrics": {m: anova_json(t) for m, t in r.common_workspace[1].items()},
        },
    }
    doc: dict[str, object] = clean(out)  # NaN as null, numpy numbers as Python's
    return doc
