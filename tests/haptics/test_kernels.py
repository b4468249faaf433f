"""The compiled kernels against what they stand for: the vibrotactile packet kernel against
the pipeline's general, stage-by-stage path (to the bit), both coils against their arithmetic
written out in plain Python (to the bit), and no call in a tick ever compiles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_blocks import scenario

from teleoplab.haptics import HapticModes, HapticRenderer
from teleoplab.haptics.coils import HEAT, LIMITING, DeviceCoils
from teleoplab.haptics.contact import ContactPressureMap
from teleoplab.haptics.thermal import CoilThermalLimiter
from teleoplab.haptics.vibrotactile import VibrationGains, VibrotactilePipeline


def _packets(n: int, seed: int = 1) -> list[tuple[np.ndarray, bool]]:
    """Packets with a 300 Hz tone, noise, bursts (events, once the noise is learned), a
    saturated sample now and then and one NaN; the gripper moving and still in turns."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        t = k / 1000 + np.arange(3) / 3000
        accel = rng.normal(0.0, 3.0, (3, 3)) + 10.0 * np.sin(2 * np.pi * 300 * t)[:, None]
        if k > 1500 and k % 300 < 30:
            accel += 15.0 * np.sin(2 * np.pi * 450 * t)[:, None]
        if k % 397 == 5:
            accel[1, 2] = 90.0
        if k == 777:
            accel[0, 0] = np.nan
        out.append((accel, (k // 200) % 2 == 1))
    return out


def test_vibration_packet_equals_the_general_path() -> None:
    fast, ref = VibrotactilePipeline(), VibrotactilePipeline()
    events = 0
    for accel, moving in _packets(3000):
        got = fast.process(accel, moving=moving)
        want = ref._process_general(accel, moving, True)
        assert np.array_equal(got.signal_m_s2, want.signal_m_s2)
        assert np.array_equal(got.ego_m_s2, want.ego_m_s2)
        assert (got.event, got.bad_samples, got.saturated_samples) == (
            want.event,
            want.bad_samples,
            want.saturated_samples,
        )
        events += got.event
    for name in ("gains_", "power_", "noise_power_"):
        assert np.array_equal(getattr(fast.subtractor, name), getattr(ref.subtractor, name))
    assert events > 0  # the comparison covered the gated noise update's both branches


def _reference_coils(
    coils: DeviceCoils,
    ticks: np.ndarray,
    vibration: np.ndarray,
    heat: list[float],
    modes: tuple[bool, bool],
    dt_s: float,
) -> np.ndarray:
    """Both coils in plain Python, sample by sample: contact map, vibration gain, clip at the
    coil's peak, I²t limit (``heat`` per coil, updated in place)."""
    contact, rating, peak = coils.contact, coils.limiter, 6.7
    fc2 = rating.continuous_force_n**2
    sent = np.empty((2, len(ticks), vibration.shape[1]))
    for k, (f_index, f_thumb, stale, moving) in enumerate(ticks.tolist()):
        for c, force in enumerate((f_index, f_thumb)):
            touching = contact.in_contact(force) and not stale
            cmd = contact.force_n(force) if touching else -contact.retract_force_n
            pressed = touching and modes[0]
            base = cmd if pressed else -contact.retract_force_n
            gain = coils.gains[c].gain(pressed, bool(moving))
            for j, v in enumerate(vibration[k].tolist()):
                demand = base + gain * v if modes[1] else base + 0.0
                demand = min(max(demand, -peak), peak)
                headroom = fc2 + (rating.budget_n2s - heat[c]) / dt_s
                allowed = rating.peak_force_n
                if headroom < allowed * allowed:
                    allowed = math.sqrt(max(headroom, fc2))
                force_n = min(max(demand, -allowed), allowed)
                heat[c] = min(max(heat[c] + (force_n**2 - fc2) * dt_s, 0.0), rating.budget_n2s)
                sent[c, k, j] = force_n
    return sent


@pytest.mark.parametrize("modes", [(True, True), (True, False), (False, True), (False, False)])
def test_coils_equal_their_arithmetic_in_python(modes: tuple[bool, bool]) -> None:
    dt_s = 1e-3 / 3
    gains = (VibrationGains(), VibrationGains(0.3, 0.2, 0.6, 0.4))
    coils = DeviceCoils(
        ContactPressureMap(),
        gains,
        CoilThermalLimiter(6.7, 2.7, 0.2),  # a small budget: the limit binds within the run
        coil_peak_n=6.7,
        sample_dt_s=dt_s,
    )
    coils.set_modes(*modes)
    rng = np.random.default_rng(7)
    heat, limited, clipped = [0.0, 0.0], False, False
    for _ in range(300):
        m = int(rng.integers(1, 12))
        ticks = np.column_stack(
            [
                rng.uniform(0.0, 40.0, (m, 2)),  # pad forces through the 2 N threshold
                rng.random(m) < 0.1,  # stale
                rng.random(m) < 0.5,  # moving
            ]
        )
        vibration = rng.normal(0.0, 30.0, (m, 3))
        want = _reference_coils(coils, ticks, vibration, heat, modes, dt_s)
        got = coils.render(ticks, vibration)
        assert np.array_equal(got, want)
        assert coils.state[:, HEAT].tolist() == heat
        limited |= bool(coils.state[:, LIMITING].any())
        clipped |= bool((np.abs(got) == 6.7).any())
    # both bounds were reached where the modes can reach them (retracted platforms: -1 N)
    assert (limited, clipped) == (any(modes), modes[1])


def test_no_tick_ever_compiles() -> None:
    """Every call reaches the kernels with the argument types the warm-up compiled (or
    loaded) them for: a second signature would be a JIT compile inside some tick."""
    from teleoplab.haptics import coils, subband, vibrotactile_packet
    from teleoplab.sim import sensor_kernels
    from teleoplab.sim.sensors import WristAccelerometer

    by_tick = HapticRenderer(modes=HapticModes(1, 1, 1))  # type: ignore[arg-type]
    by_block, wrist, queued = HapticRenderer(), WristAccelerometer(), WristAccelerometer()
    ticks = scenario(seed=2)[:600]  # with NaN and rail samples: the general path too
    for k, (sensors, counts) in enumerate(ticks):
        by_tick.step(sensors, counts)
        by_block.control(sensors, counts)
        if k % 100 == 0:
            wrist.impact(0.1, np.eye(3)[0])
            queued.impact(0.1, np.eye(3)[0])
        wrist.packet(sensors.accel_m_s2[0], 0.03, 1)
        queued.queue(sensors.accel_m_s2[0], 0.03, 1)
        if k % 10 == 9:
            by_block.render_coils(np.array([s.accel_m_s2 for s, _ in ticks[k - 9 : k + 1]]))
            queued.flush()
    kernels = [
        vibrotactile_packet.vibration_packet,
        coils.render_ticks,
        subband.subband_packet,
        subband.subband_packets,
        sensor_kernels.wrist_packet,
        sensor_kernels.wrist_packets,
    ]
    assert [len(k.signatures) for k in kernels] == [1] * len(kernels)
