"""The simulated person's surveys follow their experience, never the mapping's name."""

from __future__ import annotations

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.operator import comfort_mapping, draw_population
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator, TrialExperience
from teleoplab.studies.targeting.surveys import (
    TLX_SCALES,
    SurveyTraits,
    nasa_tlx,
    preferred_position,
)
from teleoplab.studies.targeting.trial import BlockSummary

NEUTRAL = SurveyTraits(bias=(0.0,) * 6, sensitivity=1.0, noise_sd=0.0)


def _block(name: str, corrections: int, path_m: float) -> BlockSummary:
    trials = [TrialExperience(corrections=corrections, seen_final_error_m=0.005)] * 40
    return BlockSummary(name, trials=trials, duration_s=70.0, hand_path_m=path_m)


def test_more_corrections_and_travel_rate_as_more_demanding() -> None:
    rng = np.random.default_rng(0)
    easy = nasa_tlx(_block("a", 0, 4.0), NEUTRAL, rng)
    hard = nasa_tlx(_block("a", 4, 8.0), NEUTRAL, rng)
    for scale in ("mental_demand", "physical_demand", "effort", "frustration"):
        assert hard[scale] > easy[scale]
    assert all(0.0 <= v <= 100.0 for v in (*easy.values(), *hard.values()))


def test_the_same_experience_rates_the_same_whatever_the_mapping_is_called() -> None:
    a = nasa_tlx(_block("cartesian", 2, 6.0), NEUTRAL, np.random.default_rng(1))
    b = nasa_tlx(_block("individual_vs", 2, 6.0), NEUTRAL, np.random.default_rng(1))
    assert a == b and set(a) == set(TLX_SCALES)


def test_preference_is_the_lowest_own_workload() -> None:
    rows = [dict.fromkeys(TLX_SCALES, v) for v in (60.0, 30.0, 45.0)]
    assert preferred_position(rows, np.random.default_rng(0)) == 1


def test_the_adapted_person_mimics_with_the_adapted_mapping() -> None:
    person = with_reach_traits(draw_population(1, seed=2)[0], np.random.default_rng(0))
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m,
                          rng=np.random.default_rng(1))  # fmt: skip
    op.adaptation.log_gain, op.adaptation.rotation_rad = 0.2, 0.1
    op.adaptation.offset_xy_m = np.array([0.03, -0.02])
    again = comfort_mapping(op.adapted_person(), PR2_RIGHT_ARM.reach_m)
    np.testing.assert_allclose(again.matrix, op.comfort.matrix, atol=1e-12)
    np.testing.assert_allclose(again.offset_xy_m, op.comfort.offset_xy_m, atol=1e-12)
