"""The MuJoCo planar PR2 arm: kinematics match teleoplab.arm, the PD loop settles, limits hold."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import InputError
from teleoplab.sim import pr2_inertia
from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of

RATE_HZ = 120.0


@pytest.fixture(scope="module")
def arm() -> SimulatedPlanarArm:
    return SimulatedPlanarArm(geometry_of(PR2_RIGHT_ARM))


def _min_jerk(p0: np.ndarray, p1: np.ndarray, duration_s: float, t: np.ndarray) -> np.ndarray:
    tau = np.clip(t / duration_s, 0.0, 1.0)
    return p0 + np.outer(10 * tau**3 - 15 * tau**4 + 6 * tau**5, p1 - p0)


def test_hand_site_is_the_kinematic_models_hand(arm: SimulatedPlanarArm) -> None:
    rng = np.random.default_rng(0)
    lo, hi = np.array(PR2_RIGHT_ARM.shoulder_limits_rad), np.array(PR2_RIGHT_ARM.elbow_limits_rad)
    for q1, q2 in zip(rng.uniform(*lo, 20), rng.uniform(*hi, 20), strict=True):
        arm.reset(np.array([q1, q2]))
        np.testing.assert_allclose(arm.hand_xy_m(), PR2_RIGHT_ARM.fk([q1, q2]), atol=1e-9)
        np.testing.assert_allclose(arm.fk(np.array([[q1, q2]]))[0], arm.hand_xy_m(), atol=1e-9)


def test_masses_are_the_urdf_links(arm: SimulatedPlanarArm) -> None:
    links = pr2_inertia.UPPER_ARM_LINKS + pr2_inertia.FOREARM_LINKS
    total = sum(link.mass_kg for link in links)
    assert arm.model.body("upper_arm").subtreemass == pytest.approx(total)


def test_pd_arm_reaches_a_commanded_point_and_settles(arm: SimulatedPlanarArm) -> None:
    p0, p1 = np.array([0.25, 0.55]), np.array([0.40, 0.45])
    arm.reset(PR2_RIGHT_ARM.ik(p0))
    t = np.arange(1, int(2.0 * RATE_HZ) + 1) / RATE_HZ
    path = _min_jerk(p0, p1, 0.5, t)
    _, hand = arm.follow(PR2_RIGHT_ARM.ik(path), t)
    tracking = np.hypot(*(hand - path).T)
    # the PR2's safety limits hold the efforts at rest to 20.9 / 9.9 N m (k_velocity times the
    # velocity limit, :mod:`teleoplab.sim.pr2_safety`): a 0.5 s reach of 18 cm lags < 4.5 cm
    assert tracking.max() < 0.045
    near = t >= 1.0
    assert np.hypot(*(hand[near] - p1).T).max() < 2e-3
    # lightly damped (the PR2 gains), the ringing dies out: still by the §3.4.1 threshold
    settled = t >= 1.8
    speed = np.hypot(*np.diff(hand[settled], axis=0).T) * RATE_HZ
    assert speed.max() < 2e-3
    assert np.hypot(*(hand[-1] - p1)) < 1e-4


def test_clock_counts_whole_physics_steps(arm: SimulatedPlanarArm) -> None:
    arm.reset(PR2_RIGHT_ARM.ik([0.3, 0.5]), t_s=2.0)
    t = 2.0 + np.arange(1, 121) / RATE_HZ
    arm.follow(np.tile(PR2_RIGHT_ARM.ik([0.3, 0.5]), (120, 1)), t)
    assert arm.t_s == pytest.approx(3.0)  # 1000 steps of 1 ms: 8 or 9 per 120 Hz sample
    assert arm.data.time == pytest.approx(1.0)


def test_torque_never_exceeds_the_urdf_effort_limit(arm: SimulatedPlanarArm) -> None:
    arm.reset(np.array([0.5, 1.0]), v_rad_s=np.array([-1.5, 0.0]))
    q_far = np.array([[1.5, 0.3]])  # a 1 rad step: the PD asks for far more than 30 N m
    arm.follow(q_far, np.array([0.001]))
    # moving at -1.5 rad/s away from the command, the safety bound -10 (v - 2.088) = 35.9 N m
    # is above the URDF's 30 N m: the effort limit holds
    assert np.abs(arm.data.qfrc_actuator[0]) == pytest.approx(pr2_inertia.SHOULDER_EFFORT_NM)
    arm.follow(np.tile(q_far, (30, 1)), 0.001 + np.arange(1, 31) * 0.001)
    assert np.all(np.abs(arm.data.qfrc_actuator) <= pr2_inertia.SHOULDER_EFFORT_NM + 1e-9)


def test_follow_rejects_mismatched_commands(arm: SimulatedPlanarArm) -> None:
    with pytest.raises(InputError, match="shape"):
        arm.follow(np.zeros((3, 2)), np.array([0.1, 0.2]))


def test_overhead_view_renders_to_png(arm: SimulatedPlanarArm, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from teleoplab.errors import DeviceError
    from teleoplab.sim.camera import render_overhead, save_overhead_png

    arm.reset(PR2_RIGHT_ARM.ik([0.3, 0.5]))
    arm.show_target(np.array([0.45, 0.6]))
    try:
        image = render_overhead(arm, width_px=160, height_px=160)
    except DeviceError as exc:
        pytest.skip(f"no offscreen OpenGL here: {exc}")
    assert image.shape == (160, 160, 3)
    green = (image[..., 1] > 150) & (image[..., 0] < 100)
    assert green.any()  # the target disc is in view
    assert save_overhead_png(arm, tmp_path / "view.png", width_px=64, height_px=64).stat().st_size


def test_a_held_command_over_many_ticks_is_the_per_tick_calls_bit_for_bit() -> None:
    """hold_ticks (the virtual clock's coast) against follow_one tick by tick: the same joint
    angles and the same MuJoCo state, at and beyond the joint limits, over skipped ticks and
    with the target disc shown."""
    geometry = geometry_of(PR2_RIGHT_ARM)
    ticks, blocks = SimulatedPlanarArm(geometry), SimulatedPlanarArm(geometry)
    lo = np.array([PR2_RIGHT_ARM.shoulder_limits_rad[0], PR2_RIGHT_ARM.elbow_limits_rad[0]])
    hi = np.array([PR2_RIGHT_ARM.shoulder_limits_rad[1], PR2_RIGHT_ARM.elbow_limits_rad[1]])
    for arm in (ticks, blocks):
        arm.reset(PR2_RIGHT_ARM.ik([0.15, 0.6]), t_s=0.5)
        arm.show_target(np.array([0.3, 0.4]))
    rng, t = np.random.default_rng(3), 0.5
    for _ in range(150):
        n = int(rng.integers(1, 30))
        steps = np.arange(1, n + 1)
        if rng.random() < 0.2:  # a replay's ticks: some skipped
            steps += rng.integers(0, 2, n).cumsum()
        times = (t + steps * 1e-3).tolist()
        beyond = np.where(rng.random(2) < 0.5, lo - 0.05, hi + 0.05)
        q0, q1 = (rng.uniform(lo, hi) if rng.random() < 0.6 else beyond).tolist()
        per_tick = [ticks.follow_one(q0, q1, s).tolist() for s in times]
        assert blocks.hold_ticks(q0, q1, times) == per_tick
        for name in ("qpos", "qvel", "qacc", "qacc_warmstart", "ctrl", "mocap_pos", "time"):
            np.testing.assert_array_equal(getattr(ticks.data, name), getattr(blocks.data, name))
        t = times[-1]
