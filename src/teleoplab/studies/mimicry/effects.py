"""The effects the mimicry study tests (2.5), as rows for a power analysis.

Per validation test (1: same data, 2: first half to second half, 3: leave one recording out,
4: leave one subject out) the model effect of the two-way ANOVA on per-subject mean errors,
with its Greenhouse-Geisser p and partial eta squared (:mod:`.statistics`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.studies.power.effects import anova_rows, effects_frame

if TYPE_CHECKING:
    from teleoplab.studies.mimicry.statistics import MimicryResults

TESTS = (1, 2, 3, 4)


def tested_effects(results: MimicryResults) -> pd.DataFrame:
    """One row per effect the study tested; a test with too few subjects has p NaN."""
    from teleoplab.studies.mimicry.results_json import TEST_NAMES

    rows = []
    for test in TESTS:
        anova = results.anovas.get(test, "not computed: fewer than two subjects")
        rows += anova_rows("validation test", f"test {test} ({TEST_NAMES[test]})", anova,
                           ("model",))  # fmt: skip
    return effects_frame(rows)


def subject_table(results: MimicryResults) -> pd.DataFrame:
    """The mean error per test, model and subject the ANOVAs ran on."""
    return results.per_subject.reset_index(drop=True)


__all__ = ["subject_table", "tested_effects"]
