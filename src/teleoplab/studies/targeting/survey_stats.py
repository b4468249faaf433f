"""The targeting study's surveys: NASA-TLX ratings (3.3.3, 3.4.2) and final preference (3.4.4)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.analysis.subject_anova import AnovaResult, additive_anova
from teleoplab.errors import InputError
from teleoplab.studies.targeting.surveys import TLX_SCALES

if TYPE_CHECKING:
    from teleoplab.io.sessionlog import Session

TLX_FACTORS = ("mapping", "set", "subject")
"""3.4.2: a three-way ANOVA per question with the factors mapping, set number and subject."""


#: Marks a survey answer a simulated person gave from a formula (:mod:`.surveys`), so every
#: table and figure made from it can say the answers are modelled, not measured (issue 16).
MODELLED = {"answered_by": "model"}


def survey_tables(session: Session) -> tuple[pd.DataFrame | None, str | None]:
    """The ``survey_tlx`` rows (subject, mapping, set, six scales, ``answered_by``: ``model``
    for a simulated person, ``person`` otherwise) and the preferred mapping."""
    rows = [dict(e.data) for e in session.events if e.kind == "survey_tlx"]
    prefs = [e.data.get("preferred") for e in session.events if e.kind == "survey_preference"]
    tlx = None
    if rows:
        table = pd.DataFrame(rows)
        answered = table.get("answered_by", "person")
        tlx = table[["subject", "mapping", "set", *TLX_SCALES]].assign(answered_by=answered)
    return tlx, (str(prefs[-1]) if prefs and prefs[-1] is not None else None)


def tlx_anovas(ratings: pd.DataFrame) -> dict[str, AnovaResult]:
    """One additive three-way ANOVA per TLX scale (3.4.2).

    ``ratings`` has columns ``subject``, ``mapping``, ``set`` and the six :data:`TLX_SCALES`.
    ``set`` is the set number; when the TLX is taken once per mapping it is the position of
    that mapping in the subject's order (1, 2 or 3).
    """
    missing = [c for c in (*TLX_FACTORS, *TLX_SCALES) if c not in ratings.columns]
    if missing:
        raise InputError(f"TLX ratings lack column(s) {', '.join(missing)}")
    out_of_range = ratings[list(TLX_SCALES)].stack()
    out_of_range = out_of_range[(out_of_range < 0) | (out_of_range > 100)]
    if len(out_of_range):
        raise InputError(f"TLX ratings must lie in 0..100; got {out_of_range.iloc[0]!r}")
    return {scale: additive_anova(ratings, scale, TLX_FACTORS) for scale in TLX_SCALES}


def preference_counts(
    preferences: Mapping[str, str | None], mappings: Sequence[str]
) -> dict[str, int]:
    """How many subjects preferred each mapping (Fig. 3.13); ``None`` means not asked."""
    unknown = {p for p in preferences.values() if p is not None and p not in mappings}
    if unknown:
        raise InputError(
            f"preferences name unknown mapping(s) {sorted(unknown)}; known: {list(mappings)}"
        )
    counts = {m: 0 for m in mappings}
    for choice in preferences.values():
        if choice is not None:
            counts[choice] += 1
    counts["not asked"] = sum(1 for p in preferences.values() if p is None)
    return counts
