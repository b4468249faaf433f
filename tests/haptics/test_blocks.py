"""The block paths give the per-tick numbers exactly: the renderer's ``control`` +
``render_coils`` against ``step``, the vibrotactile pipeline's ``process_packets`` against
``process``, and the wrist accelerometer's ``queue`` + ``flush`` against ``packet``."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from teleoplab.haptics import GainScheduledGripController, HapticModes, HapticRenderer
from teleoplab.haptics.interface import HapticOutput, RobotSensors
from teleoplab.haptics.vibrotactile import VibrotactilePipeline
from teleoplab.sim.sensors import WristAccelerometer

N_TICKS = 1500


def _scenario(seed: int) -> list[tuple[RobotSensors, int]]:
    """Ticks with a grasp (pad forces through the contact threshold up to where the coils
    heat), vibration with bursts, a moving and a still gripper, a few saturated and NaN
    accelerometer samples, and the index finger swapping sides once."""
    rng = np.random.default_rng(seed)
    ticks = []
    frame_l = frame_r = np.zeros(22)
    stamp = 0.0
    for k in range(N_TICKS):
        t = k / 1000
        if k % 41 == 0:  # a new pressure frame at 24.4 Hz
            load = max(0.0, 40.0 * np.sin(np.pi * k / N_TICKS)) + rng.normal(0, 0.2)
            frame_l = np.r_[np.zeros(7), np.full(15, load / 15)]
            frame_r = frame_l * 0.85
            stamp = t
        accel = rng.normal(0.0, 2.0, (3, 3)) + (30.0 * np.sin(2 * np.pi * 300 * t))
        if k % 397 == 5:
            accel[1, 2] = 90.0  # beyond the BMA150's rail
        if k == 777:
            accel[0, 0] = np.nan
        rate = 0.03 if (k // 200) % 2 else 0.0
        ticks.append(
            (
                RobotSensors(
                    t,
                    frame_l,
                    frame_r,
                    stamp,
                    accel,
                    0.05 - rate * t / 10,
                    rate,
                    index_is_left=k < 1100,
                ),
                int(900 + 300 * np.sin(k / 150) + rng.integers(-2, 3)),
            )
        )
    return ticks


#: The block path filters a whole block with one lifted matrix (the per-tick path three
#: samples at a time): the same linear filter, rounded differently, so the vibration and what
#: it drives may differ in the last bits. Everything else must match exactly.
VIBRATION_TOLERANCE = {"rtol": 1e-9, "atol": 1e-9}


def _assert_same_output(got: HapticOutput, want: HapticOutput) -> None:
    for f in fields(HapticOutput):
        a, b = getattr(got, f.name), getattr(want, f.name)
        if isinstance(a, float | np.ndarray):
            assert np.allclose(a, b, equal_nan=True, **VIBRATION_TOLERANCE), (f.name, a, b)
        else:
            assert a == b, (f.name, a, b)


@pytest.mark.parametrize(
    ("modes", "grip"),
    [(HapticModes(True, True, True), "switching"), (HapticModes(False, True, False), "scheduled")],
)
def test_control_then_render_coils_equals_step(modes: HapticModes, grip: str) -> None:
    def renderer() -> HapticRenderer:
        g = GainScheduledGripController() if grip == "scheduled" else None
        return HapticRenderer(modes=modes, grip=g)

    by_tick, by_block = renderer(), renderer()
    rng = np.random.default_rng(1)
    outs, samples, queued = [], [], []
    for sensors, counts in _scenario(seed=0):
        outs.append(by_tick.step(sensors, counts))
        tick = by_block.control(sensors, counts)
        assert (tick.motor_torque_nm, tick.robot_effort_n) == (
            outs[-1].motor_torque_nm,
            outs[-1].robot_effort_n,
        )
        queued.append(sensors.accel_m_s2)
        if rng.random() < 0.12 or len(outs) == N_TICKS:  # blocks of random length
            samples.append(by_block.render_coils(np.array(queued)))
            queued = []
            last = by_block.last_output
            assert last is not None
            _assert_same_output(last, outs[-1])
    index = np.concatenate([s[0] for s in samples])
    thumb = np.concatenate([s[1] for s in samples])
    np.testing.assert_allclose(index, [o.coil_index_samples_n for o in outs], **VIBRATION_TOLERANCE)
    np.testing.assert_allclose(thumb, [o.coil_thumb_samples_n for o in outs], **VIBRATION_TOLERANCE)
    assert np.abs(index).max() > 2.7  # the scenario did heat the coils (the limiter's slow path)


def test_vibrotactile_packets_equal_process() -> None:
    rng = np.random.default_rng(3)
    packets = rng.normal(0.0, 5.0, (900, 3, 3)) + 20 * np.sin(np.arange(900) / 3)[:, None, None]
    packets[400:420] *= 6.0  # an impact burst (events)
    moving = [bool((k // 150) % 2) for k in range(900)]
    a, b = VibrotactilePipeline(), VibrotactilePipeline()
    one = np.array(
        [a.process(p, moving=m).signal_m_s2 for p, m in zip(packets, moving, strict=True)]
    )
    many, k = [], 0
    while k < 900:
        n = int(rng.integers(1, 25))
        many.append(b.process_packets(packets[k : k + n], moving[k : k + n]).signal_m_s2)
        k += n
    np.testing.assert_allclose(np.concatenate(many), one, **VIBRATION_TOLERANCE)
    np.testing.assert_allclose(b.subtractor.noise_power_, a.subtractor.noise_power_, rtol=1e-9)


def test_wrist_queue_and_flush_equal_packet() -> None:
    rng = np.random.default_rng(5)
    n = 2600  # crosses the pre-computed noise's refills at 1000 and 2000 packets
    rigid = rng.normal(0, 30, (n, 3))
    rate = rng.choice([0.0, 1e-4, 0.03, -0.02], n)
    speed = rng.choice([0.0, 5e-4, 0.2], n)
    impacts = {
        int(k): (rng.uniform(0, 0.3), np.eye(3)[rng.integers(3)]) for k in rng.integers(0, n, 60)
    }
    a, b = WristAccelerometer(seed=2), WristAccelerometer(seed=2)
    one = []
    for k in range(n):
        if k in impacts:
            a.impact(*impacts[k], 0.7)
        one.append(a.packet(rigid[k], rate[k], speed[k]))
    many, k = [], 0
    while k < n:
        m = int(rng.integers(1, 40))
        for j in range(k, min(k + m, n)):
            if j in impacts:
                b.impact(*impacts[j], 0.7)
            b.queue(rigid[j], rate[j], speed[j])
        many.append(b.flush())
        k += m
    assert np.array_equal(np.array(one), np.concatenate(many))
