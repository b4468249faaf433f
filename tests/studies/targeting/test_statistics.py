"""Outlier removal, the two-way ANOVA with Tukey-Kramer, surveys and the 3.5 geometry tests."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from teleoplab.analysis.geometry_comparison import compare_geometry
from teleoplab.analysis.outliers import drop_outlier_trials
from teleoplab.analysis.subject_anova import AnovaResult, tukey_kramer
from teleoplab.studies.targeting.statistics import THIRTEEN, analyze_targeting
from teleoplab.studies.targeting.survey_stats import TLX_SCALES, preference_counts, tlx_anovas

from .synthetic_study import MAPPINGS, trial_table

PLANTED = "initial_direction_error_deg"


def test_outliers_are_the_trials_beyond_one_and_a_half_sd() -> None:
    table = trial_table(0, n_subjects=2, n_trials=30)
    table.loc[5, "min_jerk_error_m"] = 50.0  # far out for its subject and mapping
    kept, dropped = drop_outlier_trials(table, THIRTEEN)
    assert 5 in dropped.index and len(kept) + len(dropped) == len(table)
    for (_, _), group in table.groupby(["subject", "mapping"]):
        values = group[list(THIRTEEN)].to_numpy()
        z = np.abs(values - values.mean(0)) / values.std(0, ddof=1)
        expected = set(group.index[(z > 1.5).any(axis=1)])
        assert expected == set(dropped.index) & set(group.index)


def test_anova_finds_a_planted_mapping_effect() -> None:
    found = 0
    for seed in range(6):
        results = analyze_targeting(trial_table(seed, effect_sd={PLANTED: 0.6}), metrics=(PLANTED,))
        test = results.metric_tests[PLANTED]
        assert isinstance(test, AnovaResult)
        found += test.effects["mapping"].significant
        if test.effects["mapping"].significant:
            significant = {(p.a, p.b) for p in test.pairs if p.significant}
            assert significant <= {("cartesian", "population"), ("cartesian", "individual")}
    assert found >= 5


def test_anova_on_null_data_mostly_finds_nothing() -> None:
    hits = total = 0
    metrics = ("final_distance_error_m", "human_peak_speed_m_s", "robot_inefficiency")
    for seed in range(10):
        results = analyze_targeting(trial_table(100 + seed), metrics=metrics)
        for metric in metrics:
            test = results.metric_tests[metric]
            assert isinstance(test, AnovaResult)
            assert test.effects["mapping"].df == 2 and test.effects["mapping"].df_resid == 22
            hits += test.effects["mapping"].significant
            assert test.pairs == [] or test.effects["mapping"].significant
            total += 1
    assert hits <= 4  # α = 0.05 over 30 tests: about 1.5 expected


def test_tukey_kramer_matches_statsmodels_for_a_one_way_error_term() -> None:
    rng = np.random.default_rng(3)
    frame = pd.DataFrame({"m": np.repeat(list(MAPPINGS), [5, 7, 6])})
    frame["y"] = rng.normal(size=len(frame)) + (frame["m"] == "individual") * 1.5
    resid = frame["y"] - frame.groupby("m")["y"].transform("mean")
    mse = float((resid**2).sum() / (len(frame) - 3))
    ours = tukey_kramer(frame, "y", "m", mse=mse, df_resid=len(frame) - 3, levels=sorted(MAPPINGS))
    theirs = pairwise_tukeyhsd(frame["y"], frame["m"])
    assert [p.p for p in ours] == pytest.approx(list(theirs.pvalues), abs=1e-6)
    assert [p.mean_diff for p in ours] == pytest.approx(list(theirs.meandiffs))


def test_results_json_is_plain_and_complete() -> None:
    results = analyze_targeting(
        trial_table(1, n_subjects=4, effect_sd={PLANTED: 1.0}),
        preferences={"s00": "individual", "s01": None},
    )
    text = json.dumps(results.to_json(), allow_nan=False)
    data = json.loads(text)
    assert set(data["metrics"]) >= set(THIRTEEN)
    assert data["trials"]["total"] == 4 * 3 * 40
    assert data["trials"]["kept"] + data["trials"]["outliers_dropped"] == 4 * 3 * 40
    assert data["preferences"]["individual"] == 1 and data["preferences"]["not asked"] == 1


def _tlx(seed: int, shift: float = 0.0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(12):
        base = rng.uniform(20, 70)
        for position, mapping in enumerate(np.roll(MAPPINGS, s % 3), start=1):
            ratings = base + rng.normal(0, 8, len(TLX_SCALES)) + (mapping == "cartesian") * shift
            rows.append(
                {
                    "subject": f"s{s}",
                    "mapping": mapping,
                    "set": position,
                    **dict(zip(TLX_SCALES, np.clip(ratings, 0, 100), strict=True)),
                }
            )
    return pd.DataFrame(rows)


def test_tlx_three_way_anova_finds_planted_demand_and_has_the_right_dfs() -> None:
    tests = tlx_anovas(_tlx(0, shift=25.0))
    assert all(t.effects["mapping"].significant for t in tests.values())
    null = tlx_anovas(_tlx(1))
    assert sum(t.effects["mapping"].significant for t in null.values()) <= 2
    effects = null["effort"].effects
    assert (effects["mapping"].df, effects["set"].df, effects["subject"].df) == (2, 2, 11)


def test_preference_counts_refuse_unknown_names() -> None:
    counts = preference_counts({"a": "population", "b": "individual", "c": "individual"}, MAPPINGS)
    assert counts == {"cartesian": 0, "population": 1, "individual": 2, "not asked": 0}
    with pytest.raises(ValueError, match="unknown mapping"):
        preference_counts({"a": "mystery"}, MAPPINGS)


def _with_summary(mean: float, sd: float, n: int) -> np.ndarray:
    z = np.random.default_rng(n).normal(size=n)
    return mean + sd * (z - z.mean()) / z.std(ddof=1)


@pytest.mark.parametrize(
    ("quantity", "mean", "sd", "n", "population", "p_published"),
    [
        ("area_scale", 1.51, 0.70, 12, 1.38, 0.5185),
        ("inversion_point_m", 0.0122, 0.17, 10, 0.0512, 0.4830),
        ("overall_rotation_deg", -3.18, 11.30, 12, 1.17, 0.2077),
    ],
)
def test_geometry_t_tests_reproduce_the_published_p_values(
    quantity: str, mean: float, sd: float, n: int, population: float, p_published: float
) -> None:
    # 3.5 reports mean ± SD of the individual fits and the population's value; a one-sample
    # t-test on data with those summaries lands within rounding of the published p.
    individual = {f"s{i}": {quantity: v} for i, v in enumerate(_with_summary(mean, sd, n))}
    pop = {f"s{i}": {quantity: population} for i in range(n)}
    test = compare_geometry(individual, pop)[quantity]
    assert test.n == n and test.individual_mean == pytest.approx(mean)
    assert test.p == pytest.approx(p_published, abs=0.03)
