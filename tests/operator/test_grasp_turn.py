"""The grasping person turns the hand square to the object while reaching (issue 17): the
turn is the smallest one to a heading the jaws fit, ends with the reach, follows the
minimum-jerk profile, and leaves the position-only model's hand path untouched."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from teleoplab.errors import ConfigError
from teleoplab.operator.grasp_perception import Stimuli
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.operator.grasping import PickAndPlaceOperator, aligned_yaw_rad
from teleoplab.operator.min_jerk import min_jerk_profile

QUARTER = 0.5 * math.pi  # the square block's period


@given(st.floats(-10, 10), st.floats(-10, 10), st.sampled_from([QUARTER, math.pi]))
def test_the_aligned_heading_is_the_objects_modulo_its_period_and_the_nearest(hand, obj, period):
    target = aligned_yaw_rad(hand, obj, period)
    k = (target - obj) / period
    assert k == pytest.approx(round(k), abs=1e-6)  # the jaws square to the object
    assert abs(target - hand) <= 0.5 * period + 1e-9  # never the long way round


def _reach(object_yaw_rad: float, period: float = QUARTER) -> tuple[np.ndarray, ...]:
    """The first 1.2 s of a trial, 10 ms decisions, the block seen still at its yaw."""
    op = PickAndPlaceOperator(
        GraspTraits(), np.random.default_rng(1), object_width_m=0.05,
        start_surface_m=np.zeros(3), goal_surface_m=np.array([0.0, -0.26, 0.0]),
        hand_m=np.array([-0.25, 0.05, 0.2]), object_period_rad=period,
    )  # fmt: skip
    t, hands, yaws, reach = [], [], [], None
    for k in range(120):
        stimuli = Stimuli(
            t_s=0.01 * k, hand_m=op.hand.copy(), object_m=np.array([0.0, 0.0, 0.0]),
            object_tilt_rad=0.0, gaps_m=(1.0, 1.0), object_lift_m=0.0, wall_deflection_m=0.0,
            own_aperture_m=op.aperture, felt_force_n=0.0, pressure_n=(0.0, 0.0),
            vibration_n=(0.0, 0.0), object_yaw_rad=object_yaw_rad,
        )  # fmt: skip
        command = op.step(stimuli)
        if reach is None and op._yaw_seg is not None:
            reach = op._seg  # the reach the turn was planned with
        t.append(stimuli.t_s)
        hands.append(command.hand_m)
        yaws.append(command.yaw_rad)
    return np.array(t), np.array(hands), np.array(yaws), op, reach


def test_the_hand_turns_with_the_reach_along_a_minimum_jerk_profile():
    t, _, yaws, op, seg = _reach(0.3 + QUARTER)  # the block a quarter turn on: same faces
    turn = op._yaw_seg
    assert turn.end[0] == pytest.approx(0.3)  # the smaller turn
    assert seg is not None and turn.t0_s == seg.t0_s and turn.duration_s == seg.duration_s
    during = (t > turn.t0_s) & (t < turn.t0_s + turn.duration_s)
    expected = 0.3 * min_jerk_profile((t[during] - turn.t0_s) / turn.duration_s)
    np.testing.assert_allclose(yaws[during], expected, atol=1e-12)
    assert yaws[t < turn.t0_s].max() == 0.0  # still, until the reach is planned


def test_turning_leaves_the_hand_path_as_it_was():
    """No random number is drawn for the turn: the same seed gives the same hand path."""
    _, hands_turned, yaws, _, _ = _reach(0.3)
    _, hands_square, square, _, _ = _reach(0.0)
    assert np.array_equal(hands_turned, hands_square)
    assert np.abs(yaws).max() > 0.1 and np.abs(square).max() == 0.0


def test_a_bad_object_period_is_refused():
    with pytest.raises(ConfigError, match="object_period_rad"):
        PickAndPlaceOperator(
            GraspTraits(), np.random.default_rng(0), object_width_m=0.05,
            start_surface_m=np.zeros(3), goal_surface_m=np.zeros(3), hand_m=np.zeros(3),
            object_period_rad=0.0,
        )  # fmt: skip
