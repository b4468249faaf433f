"""Additive ANOVA over subjects and conditions, and the Tukey-Kramer test that follows it.

3.4.1 runs, per metric, a two-way ANOVA on per-subject means with the factors subject and
mapping (one value per cell, so no interaction term: F(2, 22) for 12 subjects, which is how
the dissertation's F and p values pair up), then Tukey-Kramer comparisons at α = 0.05.
3.4.2 adds a third factor (set) for the NASA-TLX. statsmodels fits the linear model and its
ANOVA table.

With a ``subject`` factor the design is repeated measures, so each other factor also gets
Mauchly's test of sphericity and the Greenhouse-Geisser corrected p (Greenhouse & Geisser
1959: both degrees of freedom times epsilon; pingouin's ``sphericity`` and ``epsilon`` on the
subject-by-level means), and every effect its partial eta squared (``SS / (SS + SS_error)``,
from F and the degrees of freedom).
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
class Sphericity:
    """Mauchly's test of a within-subject factor and the Greenhouse-Geisser correction."""

    mauchly_w: float
    mauchly_p: float
    epsilon_gg: float
    p_gg: float  # the effect's p with both degrees of freedom times epsilon_gg

    @property
    def violated(self) -> bool:
        return bool(self.mauchly_p < ALPHA)


@dataclass(frozen=True)
class Effect:
    """One factor's line of an ANOVA table (with its sphericity, for a within factor)."""

    factor: str
    f: float
    p: float
    df: float
    df_resid: float
    partial_eta_sq: float = float("nan")
    sphericity: Sphericity | None = None

    @property
    def significant(self) -> bool:
        return bool(self.p < ALPHA)

    def correction_text(self) -> str:
        """``GG p = 0.071 (ε = 0.62, Mauchly p = 0.01), ηp² = 0.22``: what goes beside p."""
        eta = f"ηp² = {self.partial_eta_sq:.2f}"
        s = self.sphericity
        if s is None or not np.isfinite(s.p_gg):
            return eta
        mauchly = f", Mauchly p = {s.mauchly_p:.2g}" if np.isfinite(s.mauchly_p) else ""
        return f"GG p = {s.p_gg:.2g} (ε = {s.epsilon_gg:.2f}{mauchly}), {eta}"


@dataclass(frozen=True)
class PairTest:
    """Tukey-Kramer comparison of two levels: mean difference ``b − a``, adjusted p, and the
    difference in units of the model's residual SD (``mean_diff / sqrt(MSE)``, a Cohen's d
    whose standardiser is the error term the test itself uses)."""

    a: str
    b: str
    mean_diff: float
    p: float
    d: float = float("nan")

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
    effects = {}
    for i, f in enumerate(factors):
        row = table.loc[f"C(f{i})"]
        fval, df = float(row["F"]), float(row["df"])
        within = f != SUBJECT and SUBJECT in factors
        spher = sphericity(frame, dv, f, fval, df, df_resid) if within else None
        eta = fval * df / (fval * df + df_resid) if np.isfinite(fval) else float("nan")
        effects[f] = Effect(f, fval, float(row["PR(>F)"]), df, df_resid, eta, spher)
    return AnovaResult(dv, effects, float(model.mse_resid), df_resid)


SUBJECT = "subject"  # the factor that makes a design repeated measures


def sphericity(
    data: pd.DataFrame, dv: str, within: str, f: float, df: float, df_resid: float
) -> Sphericity | None:
    """Mauchly's W and p for ``within`` and the Greenhouse-Geisser corrected p of its F test,
    on the subject-by-level means of the subjects measured at every level (None when fewer
    than two subjects are complete)."""
    import pingouin as pg
    from scipy.stats import f as f_dist

    means = data.groupby([SUBJECT, within], observed=True)[dv].mean().unstack(within)
    means = means.dropna()
    if len(means) < 2:
        return None
    long = means.stack().rename(dv).reset_index()
    nan = float("nan")
    w, p_mauchly, eps = nan, nan, nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate designs give NaN, reported as null
        try:
            if len(means) >= means.shape[1]:  # Mauchly's test needs more subjects than k - 1
                _, w, _, _, p_mauchly = pg.sphericity(long, dv=dv, within=within, subject=SUBJECT)
            eps = float(pg.epsilon(long, dv=dv, within=within, subject=SUBJECT, correction="gg"))
        except (ZeroDivisionError, ValueError, FloatingPointError, np.linalg.LinAlgError):
            pass  # too few subjects for the test: reported as null
    p_gg = float(f_dist.sf(f, eps * df, eps * df_resid)) if np.isfinite(eps) else float("nan")
    return Sphericity(float(w), float(p_mauchly), eps, p_gg)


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
        p = float(studentized_range.sf(q, k, df_resid))
        d = diff / np.sqrt(mse) if mse > 0 else float("nan")
        pairs.append(PairTest(str(a), str(b), diff, p, float(d)))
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
