"""The targeting study's statistics (3.4): from per-trial metrics to tests per metric.

Per-trial metrics → trials with any of the thirteen metrics beyond 1.5 SD (per subject and
mapping) dropped → per-subject means → per metric an additive two-way ANOVA (subject, mapping)
→ Tukey-Kramer between mappings when the mapping effect is significant (3.4.1). Alongside:
the NASA-TLX three-way ANOVAs (3.4.2), the washout distances (3.4.3), the final preferences
(3.4.4) and the geometric comparison of individual and population fits (3.5).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.analysis.common_workspace import in_common_workspace
from teleoplab.analysis.geometry_comparison import (
    GeometryTest,
    compare_geometry,
    geometry_of_fits,
)
from teleoplab.analysis.outliers import drop_outlier_trials
from teleoplab.analysis.reach_score import METRIC_NAMES
from teleoplab.analysis.subject_anova import AnovaResult, additive_anova, anova_with_posthoc
from teleoplab.analysis.washout import WashoutRecording, washout_errors
from teleoplab.errors import InputError
from teleoplab.studies.targeting.metrics import COMMAND_METRICS
from teleoplab.studies.targeting.survey_stats import preference_counts, tlx_anovas

if TYPE_CHECKING:
    from teleoplab.mapping import MappingModel
    from teleoplab.mapping.geometry import RobotWorkspace

#: A subject's individually fitted mapping and their arm length [m] (3.5, Fig. 3.4).
IndividualFit = tuple["MappingModel", float]

THIRTEEN = tuple(m for m in METRIC_NAMES if m != "direction_correction_deg")
"""The thirteen metrics of 3.4.1 (outliers are judged on these)."""
CANONICAL_MAPPINGS = (
    "cartesian",
    "population_vs",
    "population",
    "individual_vs",
    "individual",
)
"""Preferred display order when the study uses these names (Figs. 3.6 to 3.14 order)."""


@dataclass
class TargetingResults:
    """Everything the targeting report shows; :meth:`to_json` is results.json."""

    mappings: list[str]
    trials: pd.DataFrame
    kept_trials: pd.DataFrame
    subject_means: pd.DataFrame
    metric_tests: dict[str, AnovaResult | str]
    tlx: pd.DataFrame | None = None
    tlx_tests: dict[str, AnovaResult | str] = field(default_factory=dict)
    preferences: dict[str, int] | None = None
    washout: pd.DataFrame | None = None
    washout_test: AnovaResult | str | None = None
    geometry: dict[str, GeometryTest] = field(default_factory=dict)
    individual_fits: dict[str, IndividualFit] = field(default_factory=dict)
    """Subject → (individually-fit mapping, arm length m), for Fig. 3.4; not in results.json."""
    common_workspace: tuple[int, dict[str, AnovaResult | str]] | None = None
    """3.5.3: (trials inside all three mappings' workspaces, the tests on those alone)."""
    robot_workspace: RobotWorkspace | None = None
    """The robot's workspace (``teleoplab.mapping.geometry.RobotWorkspace``) drawn in Fig. 3.4."""
    command_tests: dict[str, AnovaResult | str] = field(default_factory=dict)
    """The robot's metrics scored on the commanded hand (``metrics.COMMAND_METRICS``), tested
    as the hand's are, on the same kept trials."""

    def to_json(self) -> dict[str, object]:
        from teleoplab.studies.targeting.results_json import results_to_json

        return results_to_json(self)


def mapping_levels(names: Iterable[str]) -> list[str]:
    """Mapping names in the canonical order when known, else in order of appearance."""
    seen = list(dict.fromkeys(names))
    known = [m for m in CANONICAL_MAPPINGS if m in seen]
    return known + [m for m in seen if m not in known]


def _safe(run: Callable[[], AnovaResult]) -> AnovaResult | str:
    """An ANOVA, or the reason it could not be computed (kept in results.json)."""
    try:
        return run()
    except InputError as exc:
        return f"not computed: {exc}"


def metric_tests(
    means: pd.DataFrame, levels: Sequence[str], metrics: Sequence[str] = METRIC_NAMES
) -> dict[str, AnovaResult | str]:
    """Two-way ANOVA (subject, mapping) per metric, Tukey-Kramer when mapping matters."""
    return {
        m: _safe(partial(anova_with_posthoc, means, m, ("subject", "mapping"), "mapping", levels))
        for m in metrics
    }


def metric_pipeline(
    scored: pd.DataFrame, levels: Sequence[str], metrics: Sequence[str] = METRIC_NAMES
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, AnovaResult | str]]:
    """3.4.1 on scored trials: (kept trials, per-subject means, tests per metric)."""
    kept, _ = drop_outlier_trials(scored, THIRTEEN)
    command = [c for c in COMMAND_METRICS if c in kept]
    means = kept.groupby(["subject", "mapping"], as_index=False)[
        [*METRIC_NAMES, "threshold_m_s", *command]
    ].mean()
    return kept, means, metric_tests(means, levels, metrics)


def analyze_targeting(
    trials: pd.DataFrame,
    *,
    tlx: pd.DataFrame | None = None,
    preferences: Mapping[str, str | None] | None = None,
    washout_recordings: Iterable[WashoutRecording] | None = None,
    subject_mappings: Mapping[str, Mapping[str, MappingModel]] | None = None,
    individual_geometry: Mapping[str, object] | None = None,
    population_geometry: Mapping[str, object] | None = None,
    individual_fits: Mapping[str, IndividualFit] | None = None,
    robot_workspace: RobotWorkspace | None = None,
    population_fit: MappingModel | None = None,
    metrics: Sequence[str] = METRIC_NAMES,
) -> TargetingResults:
    """Run the statistics of 3.4 on a per-trial table from :func:`score_trials`.

    Optional parts: TLX ratings (see :func:`tlx_anovas`), preferences (subject → mapping or
    None), washout recordings with each subject's three fitted mappings, geometry results of
    each subject's individual and population fits, and the individual fits themselves with the
    subjects' arm lengths and the robot's workspace (for Fig. 3.4). Given ``individual_fits``
    and the ``population_fit`` mapping but no geometry, the geometry of both is computed
    (:func:`geometry_of_fits`). Given ``subject_mappings`` and ``individual_fits`` (for the arm
    lengths), the tests are repeated on the trials inside the common workspace of the three
    mappings (3.5.3). ``metrics`` limits the ANOVAs (outliers are always judged
    on all thirteen metrics).
    """
    if trials.empty:
        raise InputError("no trials to analyze")
    levels = mapping_levels(trials["mapping"])
    scored = trials[trials["error"].fillna("") == ""]
    kept, means, tests = metric_pipeline(scored, levels, metrics)
    results = TargetingResults(levels, trials, kept, means, tests)
    command = [c for c in COMMAND_METRICS if c in means]
    results.command_tests = metric_tests(means, levels, command)
    if subject_mappings is not None and individual_fits:
        arms = {s: arm for s, (_, arm) in individual_fits.items()}
        inside = in_common_workspace(scored, subject_mappings, arms)
        results.common_workspace = (int(inside.sum()), metric_pipeline(
            scored[inside], levels, metrics)[2])  # fmt: skip
    if tlx is not None:
        results.tlx = tlx
        results.tlx_tests = _safe_tlx(tlx)
    if preferences is not None:
        results.preferences = preference_counts(preferences, levels)
    if washout_recordings is not None and subject_mappings is not None:
        results.washout = washout_errors(washout_recordings, subject_mappings)
        results.washout_test = _safe(
            lambda: additive_anova(
                results.washout, "mean_distance_m", ("transformed_by", "tested_before", "subject")
            )
        )
    if individual_geometry is None and individual_fits and population_fit is not None:
        individual_geometry, population_geometry = geometry_of_fits(
            individual_fits, population_fit, robot=robot_workspace
        )
    if individual_geometry is not None and population_geometry is not None:
        results.geometry = compare_geometry(individual_geometry, population_geometry)
    results.individual_fits = dict(individual_fits or {})
    results.robot_workspace = robot_workspace
    return results


def _safe_tlx(tlx: pd.DataFrame) -> dict[str, AnovaResult | str]:
    try:
        return dict(tlx_anovas(tlx))
    except InputError as exc:
        return {"all": f"not computed: {exc}"}
