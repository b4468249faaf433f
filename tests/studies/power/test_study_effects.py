"""Each study's tested effects are the tests its own analysis ran: the same p values, one row
per effect, a planted effect found and the subject block never counted as an effect."""

import numpy as np
import pandas as pd
import pytest

from teleoplab.analysis.subject_anova import anova_with_posthoc
from teleoplab.studies import STUDIES
from teleoplab.studies.power.effects import EFFECT_COLUMNS
from tests.studies.targeting.synthetic_study import trial_table


def test_targeting_effects_are_its_mapping_tests():
    from teleoplab.studies.targeting.logs import TargetingAnalysis
    from teleoplab.studies.targeting.statistics import analyze_targeting

    shown = ("final_distance_error_m", "min_jerk_error_m", "human_peak_speed_m_s")
    planted = trial_table(3, n_subjects=4, n_trials=4, effect_sd={"final_distance_error_m": 2.0})
    stats = analyze_targeting(planted, metrics=shown)
    study = STUDIES["targeting"]
    analysis = TargetingAnalysis(stats, [], [], [])
    table = study.tested_effects(analysis)
    assert list(table.columns) == list(EFFECT_COLUMNS)
    effects = table.set_index("effect")
    assert list(effects.index) == [f"{m}: mapping" for m in shown]
    for metric in shown:
        test = stats.metric_tests[metric]
        assert effects.loc[f"{metric}: mapping", "p"] == test.effects["mapping"].p
    assert effects.loc["final_distance_error_m: mapping", "p"] < 0.05
    pd.testing.assert_frame_equal(study.subject_table(analysis), stats.subject_means)


def _pick_and_place_trials(seed=0, subjects=6, grip_effect_n=3.0):
    from teleoplab.studies.pick_and_place.metrics import FACTORS, METRICS

    rng = np.random.default_rng(seed)
    rows = []
    for s in range(subjects):
        for grip, contact, vibration in np.ndindex(2, 2, 2):
            values = rng.normal(size=len(METRICS)) + rng.normal()
            row = dict(zip(METRICS, values, strict=True))
            row["peak_grip_force_n"] += grip_effect_n * (1 - grip)  # feedback lowers grip force
            flags = dict(zip(FACTORS, map(bool, (grip, contact, vibration)), strict=True))
            rows.append(
                {
                    "group": "flexible" if s % 2 else "rigid",
                    "subject": f"S{s}",
                    "condition": f"{grip}{contact}{vibration}",
                    **flags,
                    "controller": "switching",
                    "physics_unstable": False,
                    **row,
                }
            )
    return pd.DataFrame(rows)


def test_pick_and_place_effects_are_table_5_1():
    from teleoplab.studies.pick_and_place.metrics import FACTORS, METRICS
    from teleoplab.studies.pick_and_place.statistics import (
        PickAndPlaceResults,
        factorial,
        remove_outliers,
        rm_anova_table,
    )

    trials = _pick_and_place_trials()
    anova = rm_anova_table(remove_outliers(factorial(trials)))
    empty = pd.DataFrame()
    results = PickAndPlaceResults(trials, anova, empty, empty, empty, empty, trials.iloc[:0])
    study = STUDIES["pick-and-place"]
    effects = study.tested_effects(results)
    assert len(effects) == len(METRICS) * 2 * len(FACTORS)
    np.testing.assert_array_equal(effects["p"], anova["p"])
    grip = effects.set_index("effect").loc["peak_grip_force_n [rigid]: grip"]
    assert grip["p"] < 0.05 and grip["effect_size"] > 0.5
    means = study.subject_table(results)
    assert len(means) == 6 * 8 and set(METRICS) <= set(means.columns)


def test_mimicry_effects_are_its_four_model_tests_and_a_missing_test_is_named():
    from teleoplab.studies.mimicry.statistics import MimicryResults

    rng = np.random.default_rng(1)
    per = pd.DataFrame([{"test": 1, "model": m, "subject": f"S{s}",
                         "error_m": 0.02 * i + rng.normal(0, 0.005)}
                        for s in range(5) for i, m in enumerate(("a", "b", "c"))])  # fmt: skip
    anova = anova_with_posthoc(per, "error_m", ["model", "subject"], posthoc="model")
    results = MimicryResults(per, per, {1: anova}, {1: 0.5}, [])
    effects = STUDIES["mimicry"].tested_effects(results)
    assert len(effects) == 4
    assert effects["p"].iloc[0] == anova.effects["model"].p < 0.05
    assert effects["p"].iloc[1:].isna().all()
    assert effects["not_computed"].iloc[1:].str.contains("fewer than two subjects").all()


@pytest.mark.slow
def test_power_of_the_real_mimicry_study_from_the_command_line(tmp_path):
    from typer.testing import CliRunner

    from teleoplab.cli import app

    out = tmp_path / "power"
    args = ["study", "power", "mimicry", "--out", str(out), "--quick", "--subjects", "2",
            "--studies", "2", "--workers", "0"]  # fmt: skip
    first = CliRunner().invoke(app, args)
    assert first.exit_code == 0, first.output
    table = pd.read_csv(out / "power.csv")
    assert len(table) == 4 and (table["studies"] == 2).all()
    again = CliRunner().invoke(app, args)  # everything stored: resumed, nothing simulated
    assert "resuming: 2 of 2 studies" in again.output
    pd.testing.assert_frame_equal(pd.read_csv(out / "power.csv"), table)
