"""From the stored studies to power: the share of studies that found each effect.

For every effect and subject count, the power is the share of the cell's simulated studies in
which the study's own test gave ``p < alpha`` (a test the study could not compute found
nothing, and counts so); ``power_corrected`` is the same share with the corrected p where the
study computes one (Greenhouse-Geisser), else its p. The 95 % interval is Wilson's score
interval (statsmodels ``proportion_confint``; Wilson 1927), which stays inside [0, 1] and keeps
its coverage for shares near 0 or 1 and for few studies, where the normal approximation fails.
The effect size is the median over the cell's studies of the study's own effect size.

An effect the simulated people do not produce is found only by chance, in about ``alpha`` of
studies at any subject count: :func:`chance_level_effects` names the effects whose interval at
the largest subject count still reaches down to ``alpha``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from statsmodels.stats.proportion import proportion_confint

CI_LEVEL = 0.95
CI_METHOD = "wilson"
TARGET_POWER = 0.8
"""The conventional power a study is planned for (Cohen 1988, 2.4)."""

POWER_COLUMNS = ("family", "effect", "subjects", "studies", "significant", "power", "ci_low",
                 "ci_high", "power_corrected", "median_effect_size", "effect_size_name",
                 "not_computed", "refused_studies")  # fmt: skip


def power_table(
    effects: pd.DataFrame, alpha: float, failures: pd.DataFrame | None = None
) -> pd.DataFrame:
    """One row per effect and subject count (:data:`POWER_COLUMNS`), from the stored effects
    (one row per effect and study, with ``subjects`` and ``seed``). ``failures`` (subjects,
    seed, failed): the studies the study's own code refused; they are not in ``studies`` (the
    power is among the analyzed studies) and are counted in ``refused_studies``."""
    studies = effects.groupby("subjects")["seed"].nunique()
    refused = failures.groupby("subjects").size() if failures is not None else pd.Series()
    p_corr = effects["p_corrected"].where(np.isfinite(effects["p_corrected"]), effects["p"])
    marked = effects.assign(hit=effects["p"] < alpha, hit_corrected=p_corr < alpha,
                            missing=effects["not_computed"].fillna("") != "")  # fmt: skip
    order = list(dict.fromkeys(zip(effects["family"], effects["effect"], strict=True)))
    rows = []
    for (family, effect, n), cell in marked.groupby(["family", "effect", "subjects"], sort=False):
        total = int(studies[n])  # a study without this effect's row did not find it
        hits = int(cell["hit"].sum())
        low, high = proportion_confint(hits, total, alpha=1 - CI_LEVEL, method=CI_METHOD)
        rows.append({
            "family": family, "effect": effect, "subjects": int(n), "studies": total,
            "significant": hits, "power": hits / total, "ci_low": _share(low),
            "ci_high": _share(high), "power_corrected": int(cell["hit_corrected"].sum()) / total,
            "median_effect_size": float(cell["effect_size"].median()),
            "effect_size_name": str(cell["effect_size_name"].iloc[0]),
            "not_computed": int(cell["missing"].sum()),
            "refused_studies": int(refused.get(n, 0)),
        })  # fmt: skip
    rows.sort(key=lambda r: (order.index((r["family"], r["effect"])), r["subjects"]))
    return pd.DataFrame(rows, columns=list(POWER_COLUMNS))


def _share(value: float) -> float:
    """A bound of the interval inside [0, 1] (Wilson's bounds of 0 or n successes are 0 and
    1, give or take a rounding error)."""
    return min(1.0, max(0.0, round(float(value), 12)))


def chance_level_effects(table: pd.DataFrame, alpha: float) -> pd.DataFrame:
    """The rows, at the largest subject count, of effects found no more often than chance:
    their interval's lower end is at or below ``alpha``."""
    if table.empty:
        return table
    top = table[table["subjects"] == table["subjects"].max()]
    return top[top["ci_low"] <= alpha].reset_index(drop=True)


def subjects_for_power(table: pd.DataFrame, target: float = TARGET_POWER) -> pd.Series:
    """Per effect, the smallest simulated subject count whose power reaches ``target`` (NaN:
    none of the simulated counts does)."""
    reached = table[table["power"] >= target].groupby(["family", "effect"])["subjects"].min()
    keys = table[["family", "effect"]].drop_duplicates().itertuples(index=False, name=None)
    return reached.reindex(pd.MultiIndex.from_tuples(list(keys), names=["family", "effect"]))


__all__ = [
    "CI_LEVEL",
    "CI_METHOD",
    "POWER_COLUMNS",
    "TARGET_POWER",
    "chance_level_effects",
    "power_table",
    "subjects_for_power",
]
