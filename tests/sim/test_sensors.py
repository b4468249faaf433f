"""Sensor models: the pressure arrays' tare removes a constant offset; the BMA150 packets,
saturation and steps; an accelerometer transient follows a simulated impact within ms."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.haptics import HapticModes, PadForceProcessor
from teleoplab.sim import mjcf
from teleoplab.sim.sensors import PlatformSensors, PressureArrays, WristAccelerometer
from teleoplab.studies.pick_and_place.world import PickPlaceWorld


def _pad_force_after_tare(offset_n: float, load_n: float) -> tuple[float, float]:
    arrays = PressureArrays(
        seed=3,
        offset_sd_n=0.0,
        drift_trend_sd_n_per_s=0.0,
        drift_walk_n_per_sqrt_s=0.0,
        cell_gain_sd=0.0,
        hysteresis_n=0.0,
        hysteresis_share=0.0,
    )
    arrays.offset_n[:] = offset_n
    proc = PadForceProcessor()
    cells = np.zeros(44)
    force = 0.0
    for k in range(1500):  # 1.5 s at 1 kHz; the load arrives after 0.5 s
        t = k / 1000
        cells[7:22] = load_n / 15 if t > 0.5 else 0.0
        frame = arrays.sample(t, cells)
        if frame is not None:
            force = proc.update(frame[0], t, t)
    return force, PressureArrays.pad_sums(arrays.frame)[0]


@pytest.mark.parametrize("offset_n", [0.0, 0.3, 1.7])
def test_tare_removes_a_constant_offset(offset_n: float) -> None:
    tared, raw = _pad_force_after_tare(offset_n, load_n=6.0)
    assert raw == pytest.approx(6.0 + 15 * offset_n, abs=0.3)  # the raw pad sum carries it
    assert tared == pytest.approx(6.0, abs=0.3)  # the tared reading does not


def test_pressure_arrays_update_at_24_4_hz_with_right_reading_low() -> None:
    arrays = PressureArrays(seed=1)
    cells = np.full(44, 0.4)
    stamps = [k / 1000 for k in range(2000) if arrays.sample(k / 1000, cells) is not None]
    assert np.diff(stamps).mean() == pytest.approx(1 / 24.4, abs=0.001)
    left, right = PressureArrays.pad_sums(arrays.frame)
    assert right < left  # the two arrays read differently for the same force (§4.2.1)


def test_hysteresis_reads_lower_loading_than_unloading() -> None:
    arrays = PressureArrays(
        seed=2,
        offset_sd_n=0.0,
        drift_trend_sd_n_per_s=0.0,
        drift_walk_n_per_sqrt_s=0.0,
        cell_gain_sd=0.0,
        hysteresis_n=0.05,
    )
    up = [2.0 * k / 40 for k in range(41)]
    readings = []
    for i, f in enumerate(up + up[::-1]):
        frame = arrays.sample(i / 24.4, np.full(44, f))
        readings.append(frame[0, 10])
    loading, unloading = readings[20], readings[len(up) + 20]
    assert unloading > loading


def test_bma150_packets_saturate_and_quantise() -> None:
    acc = WristAccelerometer(seed=0)
    packet = acc.packet(np.array([0.0, 0.0, 200.0]), 0.0, 0.0)
    assert packet.shape == (3, 3)
    assert np.all(packet[:, 2] <= WristAccelerometer.range_m_s2)
    steps = packet / WristAccelerometer.lsb_m_s2
    assert np.allclose(steps, np.round(steps))


def test_transient_appears_within_a_few_ms_of_an_impact() -> None:
    """A held block set down hard on the table: the wrist accelerometer rings right away."""
    world = PickPlaceWorld("block", seed=4)
    world.start_block(HapticModes(False, False, False), "white", settle_s=0.05)
    sc = world.scene
    sc.data.qpos[sc.qadr_object + 2] = 0.03  # the block in the hand, 3 cm above the table
    sc.data.qpos[sc.qadr_fingers] = sc.object.half_width_m  # jaws at its faces
    sc.data.qpos[sc.qadr_device] = 0.02 / 0.056
    world.renderer.robot.reset(2 * sc.object.half_width_m)  # the PD's set point at the faces
    hand = np.array([*mjcf.WHITE_XY_M, 0.03 + 0.03])
    sc.data.qpos[sc.qadr_hand] = hand
    for _ in range(400):  # close on it and hold
        world.tick(hand, 0.02)
    rest = []
    impact_t = None
    samples = []
    for k in range(400):  # move down fast: the block hits the table
        target = hand - np.array([0, 0, min(0.25 * k / 1000, 0.05)])
        on_table = sc.data.sensordata[sc.sensors.object_base] > 0
        if on_table and impact_t is None:
            impact_t = float(sc.data.time)
        world.tick(target, 0.02)
        world.flush()  # the packet of this tick
        samples.append((float(sc.data.time), world.wrist.last_packet[:, 2].copy()))
        if impact_t is None:
            rest.append(world.wrist.last_packet[:, 2])
    assert impact_t is not None
    baseline = np.concatenate(rest[-100:])
    threshold = np.abs(baseline - baseline.mean()).max() + 1.0
    mean = baseline.mean()
    late = [t for t, z in samples if t >= impact_t and np.abs(z - mean).max() > threshold]
    assert late, "no transient after the impact"
    assert late[0] - impact_t < 0.005


def test_platform_block_reads_as_the_samples_one_by_one() -> None:
    raw = np.random.default_rng(4).normal(0.0, 60.0, (25, 7))  # ADXL A, B (m/s², some clip)
    raw[:, 6] = np.linspace(-1.0, 9.0, 25)  # load cell (N)
    one, block = PlatformSensors(seed=5), PlatformSensors(seed=5)
    one.tare(0.4)
    block.tare(0.4)
    rows = [one.read(r[6], r[0:3], r[3:6]) for r in raw]
    got = block.read_block(raw[:, 6], raw[:, 0:3], raw[:, 3:6])
    np.testing.assert_array_equal(got, np.array(rows))
    assert (np.abs(got[:, 1:]) == PlatformSensors.range_m_s2).any()  # the clip was exercised
