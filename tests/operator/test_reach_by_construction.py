"""What a mapping that inverts a person's own mimicry does to their reaches (issue 16).

A person with only systematic errors mimics by servoing the felt hand onto the intended point,
so the robot follows their real hand through C(F(h)) (C their comfortable mapping, F the
position sense, :func:`~teleoplab.operator.distortion.felt_hand_m`): what an individual fit of
their calibration learns. Their reach is vector-coded (Vindras et al. 1998): planned from the
felt (and seen) start, executed from the true one. Through C(F(.)) the seen start *is* the felt
one, so the start's error vanishes and the only error left in the first movement is F's lateral
compression of it: the initial direction error is exactly the angle between F's linear part
applied to the planned movement and the planned movement. (Before issue 16 the reach was also
turned by the directional bias, which counted the felt-start error a second time.)
"""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.operator import comfort_mapping, draw_population
from teleoplab.operator.distortion import felt_hand_m
from teleoplab.operator.mechanisms import ablate
from teleoplab.operator.population import ROBOT_WORKSPACE_CENTRE_M
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator

QUIET = ("drift", "motor-noise", "tremor", "target-memory", "adaptation", "visual-corrections")


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    cos = a @ b / np.hypot(*a) / np.hypot(*b)
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


@pytest.mark.parametrize("seed", range(3))
def test_through_the_inverse_of_their_mimicry_only_the_position_senses_compression_is_left(
    seed: int,
) -> None:
    person = with_reach_traits(draw_population(1, seed=seed)[0], np.random.default_rng(seed))
    person = ablate(person, QUIET)
    m, c = person.mimic, comfort_mapping(person, PR2_RIGHT_ARM.reach_m)
    g = m.bias_gain
    compress = np.diag([1.0 - g, 1.0])  # F's linear part: lateral distances felt 1 - g

    def own(h: np.ndarray) -> np.ndarray:
        return c.to_robot(felt_hand_m(m, h, [0.0, 0.0]))

    centre = np.asarray(ROBOT_WORKSPACE_CENTRE_M)
    for start in (centre + np.array([-0.25, 0.0]), centre, centre + np.array([0.25, -0.1])):
        for phi in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
            op = ReachingOperator(
                person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=np.random.default_rng(0)
            )
            hand = op.comfortable_hand(start, 0.0)
            op.place_hand(hand)
            seen = own(hand)
            target = seen + 0.10 * np.array([np.cos(phi), np.sin(phi)])
            op.start_trial(0.0, 0.25, target, seen)
            op.hand_at(np.array([1.0]))  # plans the primary movement
            plan, delta = op._trial.primary_plan, op._subs[-1].delta_xy_m  # type: ignore[union-attr]
            np.testing.assert_allclose(delta, plan, atol=1e-12)  # executed as planned
            moved = own(hand + 1e-6 * delta / np.hypot(*delta)) - seen
            error = _angle_deg(moved, target - seen)
            assert error == pytest.approx(_angle_deg(compress @ plan, plan), abs=1e-3)
            assert error <= np.degrees(np.arctan(g / (2 * np.sqrt(1 - g)))) + 1e-3  # <= 7.6 deg
