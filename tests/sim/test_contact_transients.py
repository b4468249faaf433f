"""The shared gripper rules of ``teleoplab.sim``: the drive lag and the contact-transient rule
(which onsets start a wrist transient, and how strong)."""

from __future__ import annotations

import numpy as np

from teleoplab.sim import (
    GRIPPER_DRIVE_TAU_S,
    NOT_TOUCHING,
    drive_lag_step,
    mjcf,
    start_contact_transients,
)
from teleoplab.sim.scene import PickPlaceScene
from teleoplab.sim.sensors import WristAccelerometer


def test_drive_lag_reaches_63_percent_after_one_time_constant() -> None:
    dt, applied = 0.001, 0.0
    for _ in range(round(GRIPPER_DRIVE_TAU_S / dt)):
        applied = drive_lag_step(applied, 10.0, dt)
    assert abs(applied - 10.0 * (1 - np.exp(-1))) < 0.15  # Euler at dt/tau = 1/15
    for _ in range(200):
        applied = drive_lag_step(applied, 10.0, dt)
    assert abs(applied - 10.0) < 1e-3


def _run(scene: PickPlaceScene, wrist: WristAccelerometer, steps: int, effort_n: float):
    """Step with a constant jaw effort; every transient started as (step, amplitude, rate)."""
    was, started = NOT_TOUCHING, []
    for k in range(steps):
        scene.data.ctrl[scene.act_gripper] = effort_n
        rate = float(scene.data.sensordata[scene.sensors.aperture_rate])
        was, amplitudes = start_contact_transients(scene, wrist, was)
        started += [(k, a, rate) for a in amplitudes]
        scene.step(1)
    return started


def test_jaws_closing_on_the_block_start_one_transient_per_pad_onset() -> None:
    scene = PickPlaceScene("block")
    pose = scene.object_pos_m() + np.array([0.0, 0.0, 0.03])
    scene.data.qpos[scene.qadr_hand] = pose
    scene.data.ctrl[scene.act_hand] = pose
    scene.step(100)  # settled, jaws open around the block
    wrist = WristAccelerometer(seed=0)
    started = _run(scene, wrist, 1500, -mjcf.STALL_FORCE_N)  # 0.04 m/s: ~0.9 s
    assert 1 <= len(started) <= 2  # the two pads touch at once or one after the other
    gain, coupling = wrist.transient.gain_m_s2_per_m_s, scene.object.transient_coupling
    for _, amplitude, rate in started:
        assert amplitude > 0.5  # a closing jaw hits with centimetres per second
        assert np.isclose(amplitude, gain * abs(rate) / 2 * coupling)
    assert started[-1][0] < 1200  # and nothing more while the grip is held


def test_an_object_landing_outside_the_hand_rings_nothing() -> None:
    scene = PickPlaceScene("block")
    q = scene.qadr_object
    scene.data.qpos[q + 2] += 0.01  # 1 cm above the table, the hand far away (home)
    started = _run(scene, WristAccelerometer(seed=0), 200, mjcf.STALL_FORCE_N * 0.3)
    assert started == []
    assert scene.data.sensordata[scene.sensors.object_base] > 0  # it did land
