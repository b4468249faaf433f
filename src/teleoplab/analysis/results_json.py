"""Plain, JSON-safe dictionaries for a study's results.json (NaN becomes null, numpy scalars become
Python numbers; an ANOVA becomes its effects, error term and post-hoc pairs)."""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any

from teleoplab.analysis.subject_anova import AnovaResult


def clean(value: Any) -> Any:
    """Recursively replace NaN/inf by None and numpy scalars by Python numbers."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def anova_json(result: AnovaResult | str | None) -> Any:
    if result is None or isinstance(result, str):
        return result
    return {
        "effects": {
            k: {**asdict(e), "significant": e.significant} for k, e in result.effects.items()
        },
        "mse": result.mse,
        "df_resid": result.df_resid,
        "tukey_kramer": [{**asdict(p), "significant": p.significant} for p in result.pairs],
    }
