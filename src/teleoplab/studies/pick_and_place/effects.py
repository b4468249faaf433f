"""The effects the pick-and-place study tests (5.4), as rows for a power analysis.

Table 5.1's repeated-measures ANOVAs (:func:`.statistics.rm_anova_table`): per metric and
object group the main effect of each haptic factor (grip, contact, vibration) on the
per-subject means after the 1.5 SD outlier rule, with the Greenhouse-Geisser p and partial eta
squared; the same for the presence questionnaire (modelled answers); with the gain-scheduling
block, the paired t-tests of 6.2 (effect size d_z = T / sqrt(n)).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.studies.power.effects import effect_row, effects_frame

if TYPE_CHECKING:
    from teleoplab.studies.pick_and_place.statistics import PickAndPlaceResults


def _table_rows(family: str, table: pd.DataFrame, label: str) -> list[dict[str, object]]:
    rows = []
    for line in table.itertuples(index=False):
        p = float(line.p)
        why = "" if math.isfinite(p) else "not computed: too few complete subjects or no spread"
        name = f"{getattr(line, label)} [{line.group}]: {line.factor}"
        size = float(line.partial_eta_sq)
        rows.append(effect_row(family, name, p, p_corrected=float(line.p_gg),
                               effect_size=size, not_computed=why))  # fmt: skip
    return rows


def tested_effects(results: PickAndPlaceResults) -> pd.DataFrame:
    """One row per effect the study tested."""
    rows = _table_rows("metric", results.anova, "metric")
    if len(results.survey_anova):
        rows += _table_rows("survey (modelled answers)", results.survey_anova, "metric")
    for line in results.scheduling.itertuples(index=False):
        n, t = int(line.subjects), float(line.T)
        rows.append(effect_row("gain scheduling", f"{line.measure} [{line.group}]: scheduling",
                               float(line.p), effect_size=t / math.sqrt(n) if n else math.nan,
                               effect_size_name="Cohen's d_z"))  # fmt: skip
    return effects_frame(rows)


def subject_table(results: PickAndPlaceResults) -> pd.DataFrame:
    """The per-subject means per condition of every Table 5.1 metric, after the outlier rule."""
    from teleoplab.studies.pick_and_place.metrics import FACTORS, METRICS
    from teleoplab.studies.pick_and_place.statistics import factorial, remove_outliers

    clean = remove_outliers(factorial(results.trials))
    return clean.groupby(["group", "subject", *FACTORS], as_index=False)[list(METRICS)].mean()


__all__ = ["subject_table", "tested_effects"]
