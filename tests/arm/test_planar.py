"""Kinematics of the planar arm: round trips, the Jacobian, limits and the workspace."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.path import Path

from teleoplab.arm import (
    PR2_RIGHT_ARM,
    PlanarArm,
    clamp_to_workspace,
    fk,
    ik,
    jacobian,
    reachable,
    to_pr2_joints,
    workspace_area_m2,
    workspace_boundary,
)
from teleoplab.errors import ConfigError, InputError

ARM = PR2_RIGHT_ARM


def _random_joints(rng: np.random.Generator, n: int, arm: PlanarArm = ARM) -> np.ndarray:
    lo, hi = arm.shoulder_limits_rad
    elo, ehi = arm.elbow_limits_rad
    return np.column_stack((rng.uniform(lo, hi, n), rng.uniform(elo + 1e-3, ehi, n)))


def test_pr2_dimensions_are_the_published_ones() -> None:
    assert ARM.upper_arm_m == pytest.approx(0.5)
    assert ARM.forearm_m == pytest.approx(0.501)
    assert ARM.reach_m == pytest.approx(1.001)
    assert ARM.shoulder_limits_rad == pytest.approx((-0.7146018, 2.2853982))
    assert ARM.elbow_limits_rad == pytest.approx((0.0, 2.3213))


def test_ik_of_fk_is_identity_over_joint_space() -> None:
    q = _random_joints(np.random.default_rng(0), 5000)
    np.testing.assert_allclose(ARM.ik(ARM.fk(q)), q, atol=1e-9)


def test_fk_of_ik_is_identity_on_reachable_points() -> None:
    rng = np.random.default_rng(1)
    xy = rng.uniform(-1.1, 1.1, (20000, 2))
    ok = ARM.reachable(xy)
    assert 0.2 < ok.mean() < 0.6  # the grid straddles the workspace
    np.testing.assert_allclose(ARM.fk(ARM.ik(xy[ok])), xy[ok], atol=1e-9)


def test_elbow_out_puts_the_elbow_right_of_the_shoulder_hand_line() -> None:
    q = _random_joints(np.random.default_rng(2), 500)
    hand, elbow = ARM.fk(q), ARM.elbow_xy(q)
    cross_z = hand[:, 0] * elbow[:, 1] - hand[:, 1] * elbow[:, 0]
    assert np.all(cross_z < 0)  # elbow clockwise of (to the right of) the hand direction
    mirrored = ARM.reachable(hand, elbow="in")  # the shoulder limits differ for the mirror
    assert 0.3 < mirrored.mean() < 1.0
    q_in = ARM.ik(hand[mirrored], elbow="in")
    np.testing.assert_allclose(ARM.fk(q_in), hand[mirrored], atol=1e-9)
    assert np.all(q_in[:, 1] <= 0)


def test_jacobian_matches_finite_differences() -> None:
    q = _random_joints(np.random.default_rng(3), 200)
    J, h = ARM.jacobian(q), 1e-6
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        numeric = (ARM.fk(q + dq) - ARM.fk(q - dq)) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], numeric, atol=1e-8)


def test_single_point_shapes_and_module_functions() -> None:
    q = np.array([1.2, 0.8])
    assert fk(q).shape == (2,) and jacobian(q).shape == (2, 2)
    assert ik(fk(q)).shape == (2,)
    assert bool(reachable(fk(q))) is True
    np.testing.assert_allclose(ik(fk(q)), q, atol=1e-12)


def test_unreachable_points_raise_naming_the_point() -> None:
    with pytest.raises(InputError, match=r"index 1: \(0\.0000, 0\.1000\)"):
        ARM.ik([[0.0, 0.7], [0.0, 0.1]])  # second point inside the inner radius
    with pytest.raises(InputError, match="outside"):
        ARM.ik([0.0, -0.8])  # behind the shoulder, beyond the pan limit
    with pytest.raises(InputError, match="outside"):
        ARM.ik([0.0, 1.2])  # beyond the reach
    with pytest.raises(InputError, match="non-finite"):
        ARM.ik([np.nan, 0.5])


def test_bad_arms_are_refused() -> None:
    with pytest.raises(ConfigError):
        PlanarArm(0.0, 0.5, (0.0, 1.0), (0.0, 2.0))
    with pytest.raises(ConfigError):
        PlanarArm(0.5, 0.5, (1.0, 0.0), (0.0, 2.0))
    with pytest.raises(ConfigError):
        PlanarArm(0.5, 0.5, (0.0, 1.0), (-0.5, 2.0))


def test_boundary_polygon_encloses_exactly_the_reachable_points() -> None:
    poly = Path(workspace_boundary(ARM, n_per_edge=400))
    xy = np.random.default_rng(4).uniform(-1.1, 1.1, (20000, 2))
    inside, ok = poly.contains_points(xy), ARM.reachable(xy)
    assert (inside != ok).mean() < 0.005  # only polygon chords near the curved edges differ


def test_area_formula_matches_monte_carlo() -> None:
    xy = np.random.default_rng(5).uniform(-1.1, 1.1, (200000, 2))
    mc = ARM.reachable(xy).mean() * 2.2**2
    assert mc == pytest.approx(workspace_area_m2(ARM), rel=0.02)


def test_clamp_keeps_reachable_points_and_makes_others_reachable() -> None:
    xy = np.random.default_rng(6).uniform(-1.5, 1.5, (5000, 2))
    clamped = clamp_to_workspace(ARM, xy)
    assert ARM.reachable(clamped).all()
    ok = ARM.reachable(xy)
    np.testing.assert_array_equal(clamped[ok], xy[ok])
    far = np.array([0.0, 3.0])
    np.testing.assert_allclose(clamp_to_workspace(ARM, far), [0.0, ARM.max_radius_m], atol=1e-9)


def test_pr2_joint_conversion() -> None:
    joints = to_pr2_joints(np.array([[np.pi / 2, 0.3]]))
    assert joints["r_shoulder_pan_joint"][0] == pytest.approx(0.0)
    assert joints["r_elbow_flex_joint"][0] == pytest.approx(-0.3)
    assert joints["r_upper_arm_roll_joint"][0] == pytest.approx(-np.pi / 2)


def test_pr2_joints_convert_back_to_the_planar_angles() -> None:
    from teleoplab.arm.pr2 import from_pr2_joints

    q = np.random.default_rng(3).uniform([-0.7, 0.0], [2.28, 2.32], (50, 2))
    joints = to_pr2_joints(q)
    back = from_pr2_joints(joints["r_shoulder_pan_joint"], joints["r_elbow_flex_joint"])
    np.testing.assert_allclose(back, q, atol=1e-15)


def test_scalar_paths_agree_with_the_array_paths() -> None:
    rng = np.random.default_rng(7)
    xy = rng.uniform(-1.1, 1.1, (3000, 2))
    ok = ARM.reachable(xy)
    q = ARM.ik(xy[ok])
    for point, expected in zip(xy[ok][:500], q[:500], strict=True):
        np.testing.assert_allclose(ARM.ik_point(*point), expected, atol=1e-12)
        np.testing.assert_allclose(ARM.fk_point(*expected), point, atol=1e-9)
    assert all(ARM.ik_point(*p) is None for p in xy[~ok][:500])
