"""One felt-hand estimate for every behaviour, and a comfortable mapping sized by measurements."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.operator import comfort_mapping, draw_population, mimic
from teleoplab.operator.distortion import felt_hand_m
from teleoplab.operator.population import (
    COMFORT_CENTRE_XY_M,
    COMFORT_LOG_EXTENT_SD,
    ROBOT_WORKSPACE_CENTRE_M,
)
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator


def _biased_person(g: float = 0.2):
    person = draw_population(1, seed=21)[0]
    m = replace(
        person.mimic.without_distortion(),
        bias_gain=g,
        habitual_axis_x_m=0.02,
        correction_time_s=2.0,
    )
    return with_reach_traits(person.with_mimic(m), np.random.default_rng(1))


def test_felt_hand_under_feels_the_distance_from_the_habitual_axis():
    m = _biased_person(0.2).mimic
    felt = felt_hand_m(m, [[0.22, 0.4], [-0.18, 0.4], [0.02, 0.3]], [0.0, 0.0])
    np.testing.assert_allclose(felt[:, 0], [0.02 + 0.16, 0.02 - 0.16, 0.02])
    np.testing.assert_allclose(felt[:, 1], [0.4, 0.4, 0.3])
    shifted = felt_hand_m(m, [0.22, 0.4], [0.01, -0.02])  # drift: the felt hand wanders off
    np.testing.assert_allclose(shifted, [0.17, 0.42])


def test_mimicking_and_reaching_put_the_hand_where_it_is_felt_at_the_intended_point():
    """Held still in front of a still robot, the mimicking hand settles where the reaching
    operator places it for the same robot position: both null the same felt estimate."""
    person = _biased_person(0.2)
    robot = np.array([0.25, 0.62])  # right of the habitual axis, well within reach
    t = np.arange(0.0, 30.0, 0.01)
    track = mimic(
        person,
        t,
        np.tile(robot, (len(t), 1)),
        robot_arm_length_m=PR2_RIGHT_ARM.reach_m,
        rng=np.random.default_rng(0),
    )
    intended = comfort_mapping(person, PR2_RIGHT_ARM.reach_m).to_human(robot)
    settled = track.hand_xy_m[-1]
    np.testing.assert_allclose(felt_hand_m(person.mimic, settled, [0, 0]), intended, atol=1e-6)
    assert settled[0] - 0.02 > (intended[0] - 0.02) * 1.2  # really further out than meant
    op = ReachingOperator(
        person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=np.random.default_rng(2)
    )
    np.testing.assert_allclose(op.comfortable_hand(robot, 0.0), settled, atol=1e-6)
    np.testing.assert_allclose(op.felt_hand(settled, 0.0), intended, atol=1e-6)


def test_comfortable_centre_is_where_table_3_1_puts_the_hand():
    from scipy.optimize import least_squares

    from teleoplab.mapping import population_mapping

    table = population_mapping()
    centre = np.asarray(ROBOT_WORKSPACE_CENTRE_M)
    hand = least_squares(lambda h: table.transform(h) - centre, [0.0, 0.3]).x
    np.testing.assert_allclose(hand, COMFORT_CENTRE_XY_M, atol=1e-3)


def test_comfortable_scales_follow_the_arms_with_the_extent_errors_of_reaching():
    """Inputs only (issue 16): the comfortable extent is Cartesian scaling's with a personal
    gain error of +-10 % (Gordon et al. 1994), no mean rotation; a drawn person's comfortable
    mapping sends their working centre to the robot's."""
    people = draw_population(3000, seed=7)
    maps = [comfort_mapping(p, PR2_RIGHT_ARM.reach_m) for p in people]
    extent = np.log([p.mimic.comfort_extent for p in people])
    assert extent.mean() == pytest.approx(0.0, abs=0.01)
    assert 0.08 < extent.std() < COMFORT_LOG_EXTENT_SD  # narrowed by the 2-SD truncation
    ratio = np.array([PR2_RIGHT_ARM.reach_m / p.body.arm_length_m for p in people])
    np.testing.assert_allclose([c.scale for c in maps], ratio / np.exp(extent), rtol=1e-12)
    rotation = np.degrees([c.rotation_rad for c in maps])
    assert abs(rotation.mean()) < 0.3 and rotation.std() == pytest.approx(3.0, abs=0.2)
    centres = np.array([c.to_human(ROBOT_WORKSPACE_CENTRE_M) for c in maps])
    np.testing.assert_allclose(centres.mean(axis=0), COMFORT_CENTRE_XY_M, atol=0.003)
    assert np.all(np.hypot(*centres.T) < np.array([p.body.arm_length_m for p in people]))
