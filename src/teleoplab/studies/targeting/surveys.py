"""The targeting study's surveys, answered from what the simulated person went through.

§3.3.3: after each mapping the subject rated the six NASA-TLX domains (Hart & Staveland 1988)
from 0 to 100, unweighted; §3.3.5: at the end, "Which motion mapping did you prefer?", answered
by the mapping's position in the order. A simulated person answers from their own experience of
the block (:class:`~teleoplab.studies.targeting.trial.BlockSummary`): how many corrections they had
to decide on, how far their hand travelled, how long the reaches took, how far off they saw the
robot stop, how often a reach went badly. Which mapping it was is never used.

How experience turns into a number is not published; the rule here is assumed and simple: each
domain's rating is ``100 · logistic(bias + sensitivity · log(cue / typical) + noise)``, with
the person's own ``bias`` per domain (people use rating scales differently), a ``sensitivity``
and a response noise; the ``typical`` cue values sit near the middle of the scale.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # only for annotations: the analysis imports TLX_SCALES without the simulator
    from teleoplab.studies.targeting.trial import BlockSummary

TLX_SCALES = (
    "mental_demand",
    "physical_demand",
    "temporal_demand",
    "performance",
    "effort",
    "frustration",
)
"""The six NASA-TLX domains, rated 0 to 100 and not weighted (3.3.3), in Fig. 3.11's order."""

#: Cue values that rate near the middle of the scale (assumed, typical of the simulated task).
TYPICAL = {
    "corrections_per_trial": 1.5,
    "hand_path_per_trial_m": 0.15,
    "trial_duration_s": 1.8,
    "seen_error_m": 0.006,
    "bad_trial_share": 0.2,
}


@dataclass(frozen=True)
class SurveyTraits:
    """How one person uses rating scales: per-domain bias (logit), sensitivity, noise SD."""

    bias: tuple[float, ...]
    sensitivity: float
    noise_sd: float


def draw_survey_traits(rng: np.random.Generator) -> SurveyTraits:
    return SurveyTraits(
        bias=tuple(float(b) for b in rng.normal(0.0, 0.6, len(TLX_SCALES))),
        sensitivity=float(rng.uniform(0.7, 1.3)),
        noise_sd=0.3,
    )


def experience_cues(block: BlockSummary) -> dict[str, float]:
    """What the person went through under one mapping, as the survey's cues."""
    n = max(1, len(block.trials))
    corrections = [t.corrections for t in block.trials]
    seen_errors = [
        t.seen_final_error_m for t in block.trials if math.isfinite(t.seen_final_error_m)
    ]
    bad = sum(1 for c in corrections if c >= 3) + block.timeouts
    return {
        "corrections_per_trial": float(np.mean(corrections)) if corrections else 0.0,
        "hand_path_per_trial_m": block.hand_path_m / n,
        "trial_duration_s": block.duration_s / n,
        "seen_error_m": float(np.median(seen_errors)) if seen_errors else TYPICAL["seen_error_m"],
        "bad_trial_share": bad / n,
    }


# which cues drive which domain (equal weights)
_DRIVERS = {
    "mental_demand": ("corrections_per_trial",),
    "physical_demand": ("hand_path_per_trial_m",),
    "temporal_demand": ("trial_duration_s",),
    "performance": ("seen_error_m",),
    "effort": ("corrections_per_trial", "hand_path_per_trial_m"),
    "frustration": ("bad_trial_share", "corrections_per_trial"),
}


def nasa_tlx(
    block: BlockSummary, traits: SurveyTraits, rng: np.random.Generator
) -> dict[str, float]:
    """The six TLX ratings (0-100; lower is less demanding, 0 = perfect performance)."""
    cues = experience_cues(block)
    ratings = {}
    for i, scale in enumerate(TLX_SCALES):
        z = np.mean([math.log(max(cues[c], 1e-3) / TYPICAL[c]) for c in _DRIVERS[scale]])
        logit = traits.bias[i] + traits.sensitivity * z + rng.normal(0.0, traits.noise_sd)
        ratings[scale] = round(100.0 / (1.0 + math.exp(-logit)), 1)
    return ratings


def preferred_position(
    tlx_by_position: Sequence[Mapping[str, str | float]], rng: np.random.Generator
) -> int:
    """Index (0-based) of the mapping the person liked best: their own lowest mean workload,
    ties broken at random. Each row holds the six :data:`TLX_SCALES` (and may hold more)."""
    loads = np.array([np.mean([float(r[s]) for s in TLX_SCALES]) for r in tlx_by_position])
    best = np.flatnonzero(loads <= loads.min() + 1e-9)
    return int(rng.choice(best))
