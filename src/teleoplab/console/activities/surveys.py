"""The targeting study's surveys as the person sees them: NASA-TLX (3.3.3) and preference (3.3.5).

The six questions and their endpoints are Table 2.1's (Hart & Staveland 1988), rated 0 to 100
and not weighted (3.3.3). Performance runs from "Perfect" (0) to "Failure" (100): Table 2.1
lists its endpoints as Failure-Perfect, but Fig. 3.11 reads "a rating of 0 corresponds [to]
'perfect' for question 4 [...] 100 corresponds to [...] 'failure'", so on every scale a lower
rating means less difficulty, as :mod:`teleoplab.studies.targeting.survey_stats` assumes.
"""

from __future__ import annotations

import math
from typing import Any

from teleoplab.errors import InputError
from teleoplab.studies.targeting.surveys import TLX_SCALES

_QUESTIONS = {
    "mental_demand": ("Mental demand", "How mentally demanding was the task?"),
    "physical_demand": ("Physical demand", "How physically demanding was the task?"),
    "temporal_demand": ("Temporal demand", "How hurried or rushed was the pace of the task?"),
    "performance": (
        "Performance",
        "How successful were you in accomplishing what you were asked to do?",
    ),
    "effort": (
        "Effort",
        "How hard did you have to work to achieve your level of performance?",
    ),
    "frustration": (
        "Frustration",
        "How insecure, discouraged, irritated, stressed, and annoyed were you?",
    ),
}
_ENDS = {"performance": ("Perfect", "Failure")}


def tlx_scales() -> list[dict[str, str]]:
    """The six scales for the ``tlx`` screen, in Fig. 3.11's order."""
    out = []
    for name in TLX_SCALES:
        title, question = _QUESTIONS[name]
        low, high = _ENDS.get(name, ("Very low", "Very high"))
        out.append(
            {"name": name, "title": title, "description": question, "low": low, "high": high}
        )
    return out


def check_tlx(data: dict[str, Any]) -> dict[str, float]:
    """``{ratings: {scale: 0..100}}`` with all six scales -> the ratings as floats."""
    ratings = data.get("ratings")
    if not isinstance(ratings, dict):
        raise InputError("a TLX answer is {ratings: {scale: value}}")
    missing = [s for s in TLX_SCALES if s not in ratings]
    unknown = sorted(set(ratings) - set(TLX_SCALES))
    if missing or unknown:
        raise InputError(f"TLX ratings: missing {missing}, unknown {unknown}")
    out = {}
    for scale in TLX_SCALES:
        value = ratings[scale]
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise InputError(f"TLX rating {scale} must be a number, got {value!r}")
        if not 0 <= value <= 100:
            raise InputError(f"TLX rating {scale} must be in 0..100, got {value}")
        out[scale] = float(value)
    return out


def check_choice(data: dict[str, Any], choices: list[str]) -> str:
    choice = data.get("choice")
    if choice not in choices:
        raise InputError(f"choose one of {choices}, got {choice!r}")
    return str(choice)


__all__ = ["check_choice", "check_tlx", "tlx_scales"]
