"""The effects a study tests, as one table: what a power analysis counts.

Every study's own analysis decides what it tests (its ANOVAs, their corrections, its t-tests);
:meth:`~teleoplab.studies.base.Study.tested_effects` turns its results into rows of
:data:`EFFECT_COLUMNS`, one per effect and study: the study's p (the one its own decision uses,
``p < alpha``), the corrected p where the study computes one (Greenhouse-Geisser, Greenhouse &
Geisser 1959), and an effect size with its name. A test the study could not compute (too few
subjects, a constant value) is a row with p NaN and the reason: it found nothing, and a power
analysis counts it so.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import pandas as pd

from teleoplab.analysis.subject_anova import SUBJECT, AnovaResult

EFFECT_COLUMNS = ("family", "effect", "p", "p_corrected", "effect_size", "effect_size_name",
                  "not_computed")  # fmt: skip
"""One tested effect: its family (e.g. ``metric``, ``tlx``), its name (unique in the study),
the study's p, the corrected p (NaN where the study computes none), the effect size, what that
size is (``partial eta squared``, ``Cohen's d``), and why the test was not computed (or "")."""

PARTIAL_ETA = "partial eta squared"
NAN = math.nan


def effect_row(
    family: str,
    effect: str,
    p: float,
    *,
    p_corrected: float = NAN,
    effect_size: float = NAN,
    effect_size_name: str = PARTIAL_ETA,
    not_computed: str = "",
) -> dict[str, object]:
    """One row of :data:`EFFECT_COLUMNS`."""
    return {"family": family, "effect": effect, "p": float(p), "p_corrected": float(p_corrected),
            "effect_size": float(effect_size), "effect_size_name": effect_size_name,
            "not_computed": not_computed}  # fmt: skip


def anova_rows(
    family: str, label: str, result: AnovaResult | str | None, factors: Iterable[str]
) -> list[dict[str, object]]:
    """The rows of one ANOVA: each of ``factors`` (never the subject block, which a
    repeated-measures design controls for rather than tests) with its p, its
    Greenhouse-Geisser p and its partial eta squared; a result that is a string (the reason
    the study could not compute it) gives rows with p NaN."""
    rows = []
    for factor in factors:
        if factor == SUBJECT:
            continue
        name = f"{label}: {factor}"
        e = result.effects.get(factor) if isinstance(result, AnovaResult) else None
        if e is None:
            why = result if isinstance(result, str) else f"no {factor} effect in the ANOVA"
            rows.append(effect_row(family, name, NAN, not_computed=why or "not computed"))
            continue
        p_gg = e.sphericity.p_gg if e.sphericity is not None else NAN
        rows.append(effect_row(family, name, e.p, p_corrected=p_gg,
                               effect_size=e.partial_eta_sq))  # fmt: skip
    return rows


def effects_frame(rows: Iterable[dict[str, object]]) -> pd.DataFrame:
    """The rows as a table with :data:`EFFECT_COLUMNS`, in that order."""
    return pd.DataFrame(list(rows), columns=list(EFFECT_COLUMNS))


__all__ = ["EFFECT_COLUMNS", "PARTIAL_ETA", "anova_rows", "effect_row", "effects_frame"]
