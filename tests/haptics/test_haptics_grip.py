"""Grip-force feedback: gain switching, gain scheduling with its energy tank, the robot PD."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplab.haptics import (
    PAPER_DEVICE,
    GainScheduledGripController,
    GainSwitchingGripController,
    GripState,
    RobotGripperPD,
)

TAU_MAX = PAPER_DEVICE.motor_continuous_torque_nm
CLOSING, STILL, OPENING = -0.02, 0.0, 0.02


def _gain(ctrl: GainSwitchingGripController, force_n: float, velocity: float) -> bool:
    return ctrl.update_gain_state(force_n, velocity)


def test_switching_follows_thresholds_with_hysteresis() -> None:
    c = GainSwitchingGripController()
    assert not _gain(c, 1.9, CLOSING)  # below 2 N while closing: low
    assert _gain(c, 2.1, CLOSING)  # above 2 N while closing: high
    assert _gain(c, 5.0, STILL)  # holding the object: stays high
    assert _gain(c, 7.5, OPENING)  # opening but still above 7 N: stays high
    assert not _gain(c, 6.9, OPENING)  # below 7 N while opening: low
    assert not _gain(c, 5.0, OPENING)  # still opening at 5 N: stays low (no chatter)
    assert _gain(c, 5.0, CLOSING)  # closing again on the object: high
    assert _gain(c, 3.0, STILL)
    assert not _gain(c, 1.5, STILL)  # the force is gone entirely: low


def test_switching_does_not_go_high_while_opening() -> None:
    c = GainSwitchingGripController()
    assert not _gain(c, 10.0, OPENING)
    assert _gain(c, 10.0, STILL)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0, 40), st.sampled_from([CLOSING, STILL, OPENING])),
        min_size=1,
        max_size=60,
    )
)
def test_switching_transitions_only_at_thresholds(seq: list[tuple[float, float]]) -> None:
    c = GainSwitchingGripController()
    high = False
    for force, velocity in seq:
        new = _gain(c, force, velocity)
        if new and not high:
            assert force > 2.0 and velocity <= c.opening_above_m_s
        if high and not new:
            assert force < 2.0 or (force < 7.0 and velocity > c.opening_above_m_s)
        high = new


def test_torque_is_pd_through_kinematics() -> None:
    c = GainSwitchingGripController(kp_low=100.0, kd=10.0)
    s = GripState(device_aperture_m=0.040, robot_aperture_m=0.045)
    cmd = c.step(s, 1e-3)
    assert cmd.force_n == pytest.approx(100.0 * 0.005)
    assert cmd.torque_nm == pytest.approx(PAPER_DEVICE.radius_m * 0.5)


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.0, 0.12),
    st.floats(0.0, 0.12),
    st.floats(-2, 2),
    st.floats(-0.1, 0.1),
    st.floats(0, 100),
    st.booleans(),
)
def test_torque_limit_always_holds(a_d, a_r, v_d, v_r, force, scheduled) -> None:  # type: ignore[no-untyped-def]
    c = GainScheduledGripController() if scheduled else GainSwitchingGripController()
    s = GripState(a_d, v_d, a_r, v_r, force)
    for _ in range(3):
        cmd = c.step(s, 1e-3)
        assert abs(cmd.torque_nm) <= TAU_MAX + 1e-12
        assert abs(cmd.rendered_torque_nm) <= TAU_MAX + 1e-12
    c.enabled = False
    off = c.step(s, 1e-3)
    assert off.torque_nm == 0.0  # "off": both gains zero, nothing sent (5.3)
    assert abs(off.rendered_torque_nm) <= TAU_MAX + 1e-12


def _pumping_cycle(ctrl: GainScheduledGripController, cycles: int = 20) -> list[float]:
    """Squeeze in and out 1 mm while the robot force is low on loading, high on unloading."""
    dt, period = 1e-3, 0.2
    a_r = 0.05
    delivered, total = [], 0.0
    e_prev, f_prev = 0.0, 0.0
    for k in range(int(cycles * period / dt)):
        t = k * dt
        e = 0.5e-3 * (1 - math.cos(2 * math.pi * t / period))
        e_dot = 0.5e-3 * 2 * math.pi / period * math.sin(2 * math.pi * t / period)
        total -= f_prev * (e - e_prev)  # energy given to the operator over the last tick
        delivered.append(total)
        robot_force = 30.0 if e_dot < 0 else 0.0
        cmd = ctrl.step(GripState(a_r - e, -e_dot, a_r, 0.0, robot_force), dt)
        e_prev, f_prev = e, cmd.torque_nm / PAPER_DEVICE.radius_m
    return delivered


def test_energy_tank_keeps_scheduling_passive() -> None:
    tank = GainScheduledGripController(tank_initial_j=0.01)
    delivered = _pumping_cycle(tank)
    assert max(delivered) <= 0.01 + 1e-6  # never more than the initial budget
    naive = _pumping_cycle(GainScheduledGripController(passivity_tank=False))
    assert max(naive) > 0.05  # the same schedule without the tank pumps energy every cycle
    assert naive[-1] > 5 * max(delivered)


def test_scheduling_tracks_robot_force_on_deformable_object() -> None:
    """A deformable object: 20 N at the robot with only 0.3 mm of aperture error (6.2)."""
    s = GripState(device_aperture_m=0.0497, robot_aperture_m=0.05, grip_force_n=20.0)
    sched, switch = GainScheduledGripController(force_scale=0.2), GainSwitchingGripController()
    for _ in range(200):
        f_sched = sched.step(s, 1e-3).force_n
        f_switch = switch.step(s, 1e-3).force_n
    assert f_sched == pytest.approx(0.2 * 20.0, rel=0.02)
    assert f_switch < 0.1 * 0.2 * 20.0  # position-position with switching feels almost nothing


def test_robot_pd_rate_limit_and_effort_clip() -> None:
    pd = RobotGripperPD(max_effort_n=50.0)
    setpoints, efforts = [], []
    for _ in range(500):
        cmd = pd.step(0.08, 0.02, 0.0, 1e-3)
        setpoints.append(cmd.setpoint_m)
        efforts.append(cmd.effort_n)
    steps = np.diff([0.02, *setpoints])
    assert np.max(np.abs(steps)) <= 0.04 * 1e-3 + 1e-15  # 0.04 m/s (4.2.1)
    assert setpoints[-1] == pytest.approx(0.02 + 0.04 * 0.5)
    assert max(np.abs(efforts)) <= 50.0
    assert pd.kp_n_per_m == 10000.0 and pd.kd_n_s_per_m == 1000.0  # PR2 defaults


def test_robot_pd_reference_velocity_ignores_encoder_quantisation() -> None:
    """Following a slow pinch read through the 4400-count encoder, the effort stays smooth."""
    from teleoplab.haptics import DeviceEncoder

    efforts = {}
    for smooth in (False, True):
        pd, enc = RobotGripperPD(), DeviceEncoder()
        out = []
        for k in range(600):
            human = 0.06 - 0.02 * k / 1000  # closing at 0.02 m/s
            a_dev = enc.update(PAPER_DEVICE.counts(human))
            v = enc.velocity_m_s if smooth else None
            robot = human + 0.0005
            out.append(pd.step(a_dev, robot, -0.02, 1e-3, v).effort_n)
        efforts[smooth] = np.std(np.diff(out[200:]))
    assert efforts[True] < 0.6 * efforts[False]  # what remains is the 20 Hz filter's ripple
