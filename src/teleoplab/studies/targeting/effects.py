"""The effects the targeting study tests (3.4-3.5), as rows for a power analysis.

The same tests :mod:`.statistics` runs, read off its results: per metric the mapping effect
of the two-way ANOVA on per-subject means after the 1.5 SD outlier rule (3.4.1), and again on
the trials inside the common workspace (3.5.3); per NASA-TLX scale the mapping and set effects
(3.4.2); the washout's two effects (3.4.3); the three one-sample t-tests of the individual
fits' geometry against the population fit's (3.5), whose effect size is Cohen's d.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.studies.power.effects import anova_rows, effect_row, effects_frame
from teleoplab.studies.targeting.survey_stats import TLX_FACTORS

if TYPE_CHECKING:
    from teleoplab.studies.targeting.logs import TargetingAnalysis

METRIC_FACTORS = ("subject", "mapping")
WASHOUT_FACTORS = ("transformed_by", "tested_before", "subject")


def tested_effects(analysis: TargetingAnalysis) -> pd.DataFrame:
    """One row per effect the study tested (``power.effects.EFFECT_COLUMNS``)."""
    r = analysis.statistics
    rows = []
    for metric, test in r.metric_tests.items():
        rows += anova_rows("metric", metric, test, METRIC_FACTORS)
    if r.common_workspace is not None:
        for metric, test in r.common_workspace[1].items():
            rows += anova_rows("common workspace", metric, test, METRIC_FACTORS)
    for scale, test in r.tlx_tests.items():
        rows += anova_rows("tlx", f"TLX {scale}", test, TLX_FACTORS)
    if r.washout_test is not None:
        rows += anova_rows("washout", "washout distance", r.washout_test, WASHOUT_FACTORS)
    for quantity, g in r.geometry.items():
        d = (g.individual_mean - g.population_mean) / g.individual_sd if g.individual_sd else None
        rows.append(effect_row("geometry", f"geometry {quantity}", g.p,
                               effect_size=float("nan") if d is None else d,
                               effect_size_name="Cohen's d"))  # fmt: skip
    return effects_frame(rows)


def subject_table(analysis: TargetingAnalysis) -> pd.DataFrame:
    """The per-subject means per mapping the ANOVAs ran on (after the outlier rule)."""
    return analysis.statistics.subject_means.reset_index(drop=True)


__all__ = ["subject_table", "tested_effects"]
