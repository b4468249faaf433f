"""Figures and the report writer: brackets only for significant pairs; every file written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from teleoplab.analysis.boxplot_brackets import box_plot_with_brackets
from teleoplab.analysis.subject_anova import PairTest
from teleoplab.analysis.washout import WashoutRecording
from teleoplab.studies.targeting.report import write_report
from teleoplab.studies.targeting.statistics import analyze_targeting
from teleoplab.studies.targeting.survey_stats import TLX_SCALES

from .synthetic_study import MAPPINGS, trial_table


def test_brackets_are_drawn_only_for_significant_pairs() -> None:
    ax = Figure().subplots()
    groups = {m: np.arange(5.0) + i for i, m in enumerate(MAPPINGS)}
    pairs = [
        PairTest("cartesian", "population", 1.0, 0.003),
        PairTest("cartesian", "individual", 2.0, 0.2),
        PairTest("population", "individual", 1.0, 0.04),
    ]
    brackets = box_plot_with_brackets(ax, groups, pairs)
    assert [(b.a, b.b) for b in brackets] == [
        ("cartesian", "population"),
        ("population", "individual"),
    ]
    labels = [t.get_text() for t in ax.texts]
    assert labels == ["p = 0.003", "p = 0.040"]
    assert brackets[1].height > brackets[0].height  # stacked, not overlapping
    assert ax.get_ylim()[1] > brackets[1].height


class _Shift:
    def __init__(self, dx: float) -> None:
        self.dx = dx

    def transform(self, xy: np.ndarray) -> np.ndarray:
        return np.asarray(xy) + np.array([self.dx, 0.0])


def _inputs() -> dict:
    subjects = [f"s{i:02d}" for i in range(12)]
    rng = np.random.default_rng(5)
    tlx = pd.DataFrame(
        [
            {
                "subject": s,
                "mapping": m,
                "set": k + 1,
                **dict(zip(TLX_SCALES, rng.uniform(10, 90, 6), strict=True)),
            }
            for i, s in enumerate(subjects)
            for k, m in enumerate(np.roll(MAPPINGS, i))
        ]
    )
    human = rng.normal(0, 0.1, (200, 2))
    recordings = [
        WashoutRecording(s, m, human, human + np.array([0.01, 0.0]))
        for s in subjects
        for m in MAPPINGS
        for _ in range(2)
    ]
    mappings = {
        s: {"cartesian": _Shift(0.05), "population": _Shift(0.02), "individual": _Shift(0.01)}
        for s in subjects
    }
    return {
        "tlx": tlx,
        "preferences": dict.fromkeys(subjects[:3])
        | dict.fromkeys(subjects[3:10], "individual")
        | dict.fromkeys(subjects[10:], "population"),
        "washout_recordings": recordings,
        "subject_mappings": mappings,
    }


@pytest.mark.slow
def test_report_writes_json_tables_and_every_figure(tmp_path: Path) -> None:
    results = analyze_targeting(
        trial_table(2, effect_sd={"initial_direction_error_deg": 1.0}), **_inputs()
    )
    report = write_report(results, tmp_path / "out", dpi=50)
    data = json.loads(report.results_json.read_text())
    assert data["metrics"]["initial_direction_error_deg"]["effects"]["mapping"]["significant"]
    assert data["preferences"] == {"cartesian": 0, "population": 2, "individual": 7, "not asked": 3}
    washout = data["washout"]["mean_distance_m"]
    # The robot is the human shifted 1 cm: a mapping shifting by d misses it by |d − 1 cm|.
    assert washout["population"]["cartesian"] == pytest.approx(0.04)
    assert washout["cartesian"]["individual"] == pytest.approx(0.0, abs=1e-12)
    names = {f.path.stem for f in report.figures}
    assert names == {
        "fig3_6_final_errors",
        "fig3_7_initial_direction",
        "fig3_8_min_jerk",
        "fig3_9_efficiency",
        "fig3_10_speeds",
        "fig3_14_direction_correction",
        "fig3_11_tlx",
        "fig3_12_washout",
        "fig3_13_preference",
    }
    for figure in report.figures:
        assert figure.path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.sentence
    assert "initial direction error differed between mappings" in next(
        f.sentence for f in report.figures if f.path.stem == "fig3_7_initial_direction"
    )
    trials = pd.read_csv(report.tables["trials"])
    assert len(trials) == 12 * 3 * 40 and trials["kept"].sum() == data["trials"]["kept"]
    assert len(pd.read_csv(report.tables["subject_means"])) == 36
    reproduction = pd.read_csv(report.tables["reproduction"]).set_index("quantity")
    # the simulated initial direction effect is significant, as Fig. 3.7's is
    row = reproduction.loc["initial_direction_error_deg: ANOVA p (mapping)"]
    assert row.simulated < 0.05 and row.direction_agrees


def test_individual_warps_figure_uses_the_mapping_plot(tmp_path: Path) -> None:
    from teleoplab.analysis.warp_figure import warp_figure

    fits = {f"s{i}": (_Shift(0.01 * i), 0.6 + 0.02 * i) for i in range(5)}
    fig = warp_figure(fits)
    assert sum(ax.axison for ax in fig.axes) == 5  # one panel per subject, the rest hidden
    fig.savefig(tmp_path / "warps.png", dpi=60)
    assert (tmp_path / "warps.png").stat().st_size > 5_000


def test_geometry_of_the_fits_is_computed_and_compared() -> None:
    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.mapping import geometry, population_mapping
    from teleoplab.mapping.coverage import RobotWorkspace, coverage

    population = population_mapping()
    fits = {f"s{i}": (population, 0.55 + 0.02 * i) for i in range(4)}
    results = analyze_targeting(
        trial_table(3, n_subjects=3), individual_fits=fits, population_fit=population,
        robot_workspace=RobotWorkspace.from_arm(PR2_RIGHT_ARM),
    )  # fmt: skip
    scale = results.geometry["area_scale"]
    # 3.5's calibration check: every fit is the population's, so the shares agree exactly
    covered, used = coverage(population, 0.55, results.robot_workspace, grid_step_m=0.02)
    cover = results.to_json()["coverage"]
    assert cover["robot_covered_pct"]["mean"] == pytest.approx(
        100 * np.mean([coverage(population, a, results.robot_workspace, grid_step_m=0.02)[0]
                       for _, a in fits.values()]))  # fmt: skip
    assert 0.0 < covered <= 1.0 and 0.0 < used <= 1.0
    # Individual fits identical to the population fit: no difference, same values.
    expected = np.mean([geometry.analyze(population, arm).area_scale for _, arm in fits.values()])
    assert scale.individual_mean == pytest.approx(expected) == scale.population_mean


@pytest.mark.slow
def test_a_figure_that_fails_is_reported_and_the_rest_are_drawn(tmp_path: Path) -> None:
    # The example trial (Fig. 3.5-like; drawn for real by `metrics reach --plot`) here has a
    # hand that never moves, so its figure cannot be drawn.
    from teleoplab.studies.targeting.metrics import TargetingTrial
    from tests.analysis import reaches

    t = reaches.times()
    path = reaches.straight([0.1, 0.4], [0.25, 0.45], t)
    still = TargetingTrial("s00", "cartesian", 1, 0, path[-1], t, path * 0 + 0.3, path, path)
    results = analyze_targeting(trial_table(5, n_subjects=3), preferences={"s00": "individual"})
    report = write_report(results, tmp_path, dpi=40, example_trial=still)
    assert "never moves" in report.failures["fig3_5_example_trial"]
    assert "fig3_13_preference" in {f.path.stem for f in report.figures}
    assert len(report.figures) == 7 and report.results_json.exists()


def test_results_carry_sphericity_gg_p_and_effect_sizes() -> None:
    from teleoplab.studies.targeting.figures import figure_sentence
    from teleoplab.studies.targeting.results_json import results_to_json

    results = analyze_targeting(trial_table(2, effect_sd={"initial_direction_error_deg": 1.0}))
    metric = "initial_direction_error_deg"
    doc = results_to_json(results)["metrics"][metric]
    mapping = doc["effects"]["mapping"]
    assert 0.0 < mapping["partial_eta_sq"] < 1.0
    assert mapping["sphericity"]["p_gg"] >= mapping["p"]  # the correction never emboldens
    assert 0.5 <= mapping["sphericity"]["epsilon_gg"] <= 1.0  # 1 / (k - 1) .. 1 for 3 levels
    assert all(np.isfinite(p["d"]) for p in doc["tukey_kramer"])
    sentence = figure_sentence(results, (metric,))
    assert "GG p = " in sentence and "ηp² = " in sentence and "(d = " in sentence
