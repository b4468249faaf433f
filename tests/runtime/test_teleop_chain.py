"""The teleoperation chain: mapping → clamp → IK → PD arm, with the faults it must absorb."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import FitError
from teleoplab.mapping import CartesianScaling, CartesianScalingParams, VariableSimilarity
from teleoplab.mapping.params import VariableSimilarityParams
from teleoplab.runtime.teleop_chain import TeleopChain, check_mapping_one_to_one
from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of

RATE_HZ = 120.0
HUMAN_ARM_M = 0.62


def _cartesian(offset_xy_m: tuple[float, float] = (0.0, 0.1)) -> CartesianScaling:
    scale = PR2_RIGHT_ARM.reach_m / HUMAN_ARM_M
    params = CartesianScalingParams(
        scale=scale,
        offset_x_m=offset_xy_m[0],
        offset_y_m=offset_xy_m[1],
        human_arm_length_m=HUMAN_ARM_M,
        robot_arm_length_m=PR2_RIGHT_ARM.reach_m,
    )
    return CartesianScaling.from_params(params)  # type: ignore[return-value]


@pytest.fixture()
def chain() -> TeleopChain:
    return TeleopChain(_cartesian(), PR2_RIGHT_ARM, SimulatedPlanarArm(geometry_of(PR2_RIGHT_ARM)))


def _circle_hand_path(n: int) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, n)
    return np.column_stack((0.2 + 0.06 * np.cos(a), 0.3 + 0.06 * np.sin(a)))


def test_chain_reproduces_a_commanded_path(chain: TeleopChain) -> None:
    hand = _circle_hand_path(int(4 * RATE_HZ))  # a 6 cm circle of the hand in 4 s
    t = np.arange(len(hand)) / RATE_HZ
    chain.reset(chain.mapping.transform(hand[0]))
    block = chain.run(t, hand)
    wanted = chain.mapping.transform(hand)
    np.testing.assert_allclose(block.command_xy_m, wanted, atol=1e-12)
    # the robot reads back one hold later; compare with the command it was given
    lag = np.hypot(*(block.robot_xy_m - block.command_xy_m).T)
    assert np.median(lag) < 0.004 and lag.max() < 0.01
    np.testing.assert_allclose(block.robot_t_s, t + 1 / RATE_HZ)
    assert chain.counts.clamped == 0 and chain.counts.gap_samples == 0


def test_unreachable_commands_are_clamped_counted_and_reachable(chain: TeleopChain) -> None:
    hand = np.column_stack((np.linspace(0.2, 0.9, 120), np.full(120, 0.3)))  # far to the right
    t = np.arange(120) / RATE_HZ
    chain.reset(chain.mapping.transform(hand[0]))
    block = chain.run(t, hand)
    outside = ~PR2_RIGHT_ARM.reachable(block.desired_xy_m)
    assert outside.sum() > 10
    np.testing.assert_array_equal(block.clamped, outside)
    assert chain.counts.clamped == outside.sum()
    assert PR2_RIGHT_ARM.reachable(block.command_xy_m).all()


def test_gaps_hold_the_last_command_and_are_reported(chain: TeleopChain) -> None:
    hand = _circle_hand_path(240)
    hand[50:62] = np.nan  # a 0.1 s dropout of the tracker
    hand[200] = np.nan
    t = np.arange(240) / RATE_HZ
    chain.reset(chain.mapping.transform(hand[0]))
    block = chain.run(t, hand)
    np.testing.assert_array_equal(
        block.command_xy_m[50:62], np.tile(block.command_xy_m[49], (12, 1))
    )
    assert np.all(np.isfinite(block.robot_xy_m))
    assert chain.counts.gap_samples == 13 and chain.counts.gap_episodes == 2


def test_a_folding_mapping_is_refused_unless_allowed() -> None:
    # the scale plane crosses zero inside the workspace: the map folds over there
    folding = VariableSimilarity.from_params(
        VariableSimilarityParams(
            a_s_per_m=-5.0,
            b_s_per_m=0.0,
            c_s=1.5,
            a_theta_rad_per_m=0.0,
            b_theta_rad_per_m=0.0,
            c_theta_rad=0.0,
            a_gx=0.0,
            b_gx=0.0,
            c_gx_m=0.0,
            a_gy=0.0,
            b_gy=0.0,
            c_gy_m=0.2,
        )
    )
    with pytest.raises(FitError, match="folds"):
        check_mapping_one_to_one(folding, HUMAN_ARM_M, allow_fold=False)
    check_mapping_one_to_one(folding, HUMAN_ARM_M, allow_fold=True)
    check_mapping_one_to_one(_cartesian(), HUMAN_ARM_M, allow_fold=False)
