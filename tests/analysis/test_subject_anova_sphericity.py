"""Sphericity beside every repeated-measures ANOVA: Mauchly's test, the Greenhouse-Geisser p
and partial eta squared, checked against pingouin's independent ``rm_anova``."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pingouin as pg
import pytest

from teleoplab.analysis.results_json import anova_json
from teleoplab.analysis.subject_anova import additive_anova


def _design(seed: int, spread: tuple[float, ...]) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(12):
        base = rng.normal()
        for k, sd in enumerate(spread):  # unequal spreads: sphericity can fail
            rows.append({"subject": f"s{s:02d}", "mapping": f"m{k}",
                         "y": base + 0.4 * k + rng.normal(0.0, sd)})  # fmt: skip
    return pd.DataFrame(rows)


@pytest.mark.parametrize(("seed", "spread"), [(0, (0.5, 0.5, 1.5)), (1, (0.3, 0.3, 0.3, 0.3))])
def test_sphericity_and_gg_p_equal_pingouins_repeated_measures_anova(seed, spread) -> None:
    data = _design(seed, spread)
    effect = additive_anova(data, "y", ["mapping", "subject"]).effects["mapping"]
    ref = pg.rm_anova(data, dv="y", within="mapping", subject="subject", correction=True)
    row = ref.iloc[0]
    assert effect.f == pytest.approx(row["F"], rel=1e-10)
    assert effect.sphericity is not None
    assert effect.sphericity.mauchly_w == pytest.approx(row["W_spher"], rel=1e-10)
    assert effect.sphericity.mauchly_p == pytest.approx(row["p_spher"], rel=1e-10)
    assert effect.sphericity.epsilon_gg == pytest.approx(row["eps"], rel=1e-10)
    assert effect.sphericity.p_gg == pytest.approx(row["p_GG_corr"], rel=1e-10)
    assert effect.sphericity.p_gg >= effect.p  # the correction never makes a test bolder
    # partial eta squared of the one-way repeated-measures design: SS_effect / (SS + SS_error)
    ref_np2 = pg.rm_anova(data, dv="y", within="mapping", subject="subject", effsize="np2")
    assert effect.partial_eta_sq == pytest.approx(ref_np2["np2"].iloc[0], rel=1e-10)


def test_the_subject_factor_has_no_sphericity_and_results_json_carries_it() -> None:
    result = additive_anova(_design(0, (0.5, 0.5, 1.5)), "y", ["mapping", "subject"])
    assert result.effects["subject"].sphericity is None
    doc = anova_json(result)["effects"]["mapping"]
    assert set(doc["sphericity"]) == {"mauchly_w", "mauchly_p", "epsilon_gg", "p_gg"}
    assert 0 < doc["partial_eta_sq"] < 1


def test_too_few_subjects_for_mauchly_give_null_not_an_error() -> None:
    data = _design(0, (0.5, 0.5, 1.5))
    two = data[data["subject"].isin(["s00", "s01"])]  # 2 subjects, 3 levels: W undefined
    effect = additive_anova(two, "y", ["mapping", "subject"]).effects["mapping"]
    assert effect.sphericity is not None and np.isnan(effect.sphericity.mauchly_w)
    assert anova_json(additive_anova(two, "y", ["mapping", "subject"]))["effects"]["mapping"]
