"""Additive ANOVA over subjects and conditions, and the Tukey-Kramer test that follows it.

3.4.1 runs, per metric, a two-way ANOVA on per-subject means with the factors subject and
mapping (one value per cell, so no interaction term: F(2, 22) for 12 subjects, which is how
the dissertation's F and p values pair up), then Tukey-Kramer comparisons at α = 0.05.
3.4.2 adds a third factor (set) for the NASA-TLX. statsmodels fits the linear model and its
ANOVA table.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from scipy.stats import studentized_range
from statsmodels.stats.anova import anova_lm
from statsmodels.tools.sm_exceptions import SingularMatrixWarning

from teleoplab.errors import InputError

ALPHA = 0.05


@dataclass(frozen=True)
class Effect:
    """One factor's line of an ANOVA table."""

    factor: str
    f: float
    p: float
    df: float
    df_resid: float

    @property
    def significant(self) -> bool:
        return bool(self.p < ALPHA)


@dataclass(frozen=True)
class PairTest:
    """Tukey-Kramer comparison of two levels: mean difference ``b − a`` and adjusted p."""

    a: str
    b: str
    mean_diff: float
    p: float

    @property
    def significant(self) -> bool:
        return bool(self.p < ALPHA)


@dataclass(frozen=True)
class AnovaResult:
    """Effects of every factor, the residual mean square and, if asked, Tukey-Kramer pairs."""

    dv: str
    effects: dict[str, Effect]
    mse: float
    df_resid: float
    pairs: list[PairTest] = field(default_factory=list)


def additive_anova(data: pd.DataFrame, dv: str, factors: Sequence[str]) -> AnovaResult:
    """Type II ANOVA of ``dv ~ C(f1) + C(f2) + ...`` (main effects only)."""
    frame = data[[dv, *factors]].dropna()
    if frame[dv].nunique() < 2:
        raise InputError(f"{dv}: needs at least two distinct values for an ANOVA")
    for f in factors:
        if frame[f].nunique() < 2:
            raise InputError(f"{dv}: factor {f!r} has only one level; nothing to compare")
    renamed = frame.rename(columns={dv: "y", **{f: f"f{i}" for i, f in enumerate(factors)}})
    formula = "y ~ " + " + ".join(f"C(f{i})" for i in range(len(factors)))
    with warnings.catch_warnings():  # a confounded design is refused just below, by name
        warnings.simplefilter("ignore", SingularMatrixWarning)
        model = smf.ols(formula, data=renamed).fit()
    exog = model.model.exog
    if np.linalg.matrix_rank(exog) < exog.shape[1]:
        raise InputError(
            f"{dv}: the factors {', '.join(factors)} are confounded (e.g. every subject met the "
            "mappings in the same order), so their effects cannot be separated"
        )
    df_resid = float(model.df_resid)
    if df_resid <= 0:  # checked before anova_lm, which fails obscurely without residuals
        raise InputError(f"{dv}: no residual degrees of freedom; too few observations")
    table = anova_lm(model, typ=2)
    effects = {
        f: Effect(
            f,
            float(table.loc[f"C(f{i})", "F"]),
            float(table.loc[f"C(f{i})", "PR(>F)"]),
            float(table.loc[f"C(f{i})", "df"]),
            df_resid,
        )
        for i, f in enumerate(factors)
    }
    return AnovaResult(dv, effects, float(model.mse_resid), df_resid)


def tukey_kramer(
    data: pd.DataFrame,
    dv: str,
    factor: str,
    *,
    mse: float,
    df_resid: float,
    levels: Sequence[str] | None = None,
) -> list[PairTest]:
    """All pairwise Tukey-Kramer comparisons of ``factor``'s levels.

    Written out because statsmodels' ``pairwise_tukeyhsd`` and pingouin's ``pairwise_tukey``
    are one-way: they would take the error term from the spread *between subjects*, whereas
    the dissertation's post-hoc test (like MATLAB's ``multcompare`` after ``anovan``) uses the
    two-way model's residual mean square ``mse`` with ``df_resid`` degrees of freedom. The
    studentized range distribution is scipy's.
    """
    frame = data[[dv, factor]].dropna()
    groups = frame.groupby(factor)[dv]
    means, counts = groups.mean(), groups.count()
    names = list(levels) if levels is not None else list(means.index)
    names = [n for n in names if n in means.index]
    k = len(names)
    pairs = []
    for a, b in itertools.combinations(names, 2):
        se = np.sqrt(mse / 2.0 * (1.0 / counts[a] + 1.0 / counts[b]))
        diff = float(means[b] - means[a])
        q = abs(diff) / se if se > 0 else np.inf
        pairs.append(PairTest(str(a), str(b), diff, float(studentized_range.sf(q, k, df_resid))))
    return pairs


def anova_with_posthoc(
    data: pd.DataFrame,
    dv: str,
    factors: Sequence[str],
    posthoc: str,
    levels: Sequence[str] | None = None,
) -> AnovaResult:
    """:func:`additive_anova`, then :func:`tukey_kramer` on ``posthoc`` if it is significant."""
    result = additive_anova(data, dv, factors)
    if not result.effects[posthoc].significant:
        return result
    pairs = tukey_kramer(data, dv, posthoc, mse=result.mse, df_resid=result.df_resid, levels=levels)
    return AnovaResult(result.dv, result.effects, result.mse, result.df_resid, pairs)
