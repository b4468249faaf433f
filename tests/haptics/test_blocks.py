"""The block path gives the per-tick numbers: the renderer's ``control`` + ``render_coils``
against ``step`` (every field of the output, in all eight conditions, with both grip
controllers, over randomized sequences cut into blocks of random length), and the vibrotactile
pipeline's ``process_packets`` against ``process``."""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest

from teleoplab.errors import InputError
from teleoplab.haptics import (
    PAPER_DEVICE,
    GainScheduledGripController,
    HapticModes,
    HapticRenderer,
)
from teleoplab.haptics.interface import HapticOutput, RobotSensors
from teleoplab.haptics.renderer import ControlTick
from teleoplab.haptics.vibrotactile import VibrotactilePipeline

N_TICKS = 1500


def scenario(seed: int, n_ticks: int = N_TICKS) -> list[tuple[RobotSensors, int]]:
    """Randomized ticks: grasps (pad forces through the contact threshold up to where the
    coils heat), pressure gaps (stale), rejected frames, vibration with bursts, saturated and
    NaN accelerometer samples, a moving and a still gripper, non-finite robot readings,
    encoder jumps, and the index finger swapping sides."""
    rng = np.random.default_rng(seed)
    peak = rng.uniform(30.0, 45.0)  # the platforms press at their 5.4 N maximum
    gap = int(rng.integers(300, n_ticks - 400))  # a pressure stream silent for 150-250 ms
    gap_end = gap + int(rng.integers(150, 250))
    swaps = set(rng.integers(0, n_ticks, 3).tolist())
    robot_faults = set(rng.integers(0, n_ticks, 4).tolist())
    jumps = set(rng.integers(100, n_ticks, 2).tolist())
    ticks, index_is_left, offset = [], bool(rng.integers(2)), 0
    frame_l = frame_r = np.zeros(22)
    stamp, rate = 0.0, 0.0
    for k in range(n_ticks):
        t = k / 1000
        if k % 41 == 0 and not gap <= k < gap_end:  # a new pressure frame at 24.4 Hz
            # closing after the 0.25 s tare, holding, opening
            grasp = min(1.0, 3.0 * np.sin(np.pi * max(k - 300, 0) / (n_ticks - 300)))
            load = max(0.0, peak * grasp) + rng.normal(0, 0.2)
            frame_l = np.r_[np.zeros(7), np.full(15, load / 15)]
            frame_r = frame_l * rng.uniform(0.7, 1.0)
            if rng.random() < 0.05:
                frame_l = frame_l.copy()
                frame_l[10] = np.nan  # rejected: the last good reading is kept
            stamp = t
        ts = t + np.arange(3) / 3000  # the packet's three samples
        accel = rng.normal(0.0, 2.0, (3, 3)) + 10.0 * np.sin(2 * np.pi * 300 * ts)[:, None]
        if 50 <= k % 250 < 75 and k > 500:  # bursts, once the noise is learned: events
            accel += 30.0 * np.sin(2 * np.pi * 450 * ts)[:, None]
        if rng.random() < 0.006 and k > 600:  # (a saturation freezes the noise learning)
            accel[rng.integers(3), rng.integers(3)] = 90.0  # beyond the BMA150's rail
        if rng.random() < 0.003:
            accel[rng.integers(3), rng.integers(3)] = np.nan
        if k % 100 == 0 and k >= 700:  # still while the first template is learned
            rate = float(rng.choice([0.0, 0.0, 0.03, -0.02]))
        index_is_left ^= k in swaps
        aperture = np.nan if k in robot_faults else 0.05 - 0.1 * rate * t
        offset = 400 - offset if k in jumps else offset  # the encoder jumps, and back
        counts = int(900 + 300 * np.sin(k / 150) + rng.integers(-2, 3)) + offset
        sensors = RobotSensors(
            t, frame_l, frame_r, stamp, accel, aperture, rate, index_is_left=index_is_left
        )
        ticks.append((sensors, counts))
    return ticks


#: The block path filters a whole block with one lifted matrix (the per-tick path three
#: samples at a time): the same linear filter, rounded differently, so the vibration and what
#: it drives may differ in the last bits. Every other field must match exactly.
VIBRATION_TOLERANCE = {"rtol": 1e-9, "atol": 1e-9}
VIBRATION_FIELDS = {
    "coil_index_n",
    "coil_thumb_n",
    "vibration_index_rendered_n",
    "vibration_thumb_rendered_n",
    "thermal_load_index",
    "thermal_load_thumb",
    "coil_index_samples_n",
    "coil_thumb_samples_n",
    "vibration_m_s2",
}


def _same(a: object, b: object) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b, equal_nan=True)  # type: ignore[arg-type]
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))  # type: ignore[arg-type]


def assert_same_output(got: HapticOutput, want: HapticOutput, *, vibration_on: bool) -> None:
    """Every field equal; the vibration-driven ones to :data:`VIBRATION_TOLERANCE` (exactly
    where the vibration is not added to the coils)."""
    for f in fields(HapticOutput):
        a, b = getattr(got, f.name), getattr(want, f.name)
        close = f.name in VIBRATION_FIELDS and (vibration_on or "vibration" in f.name)
        if close:
            assert np.allclose(a, b, equal_nan=True, **VIBRATION_TOLERANCE), (f.name, a, b)
        else:
            assert _same(a, b), (f.name, a, b)


def _assert_control_matches(tick: ControlTick, want: HapticOutput) -> None:
    """The closed-loop half of the tick, field by field against the whole tick's output."""
    for f in fields(ControlTick):
        if f.name == "grip":
            g = tick.grip
            assert (g.rendered_torque_nm, g.kp_n_per_m, g.gain_high) == (
                want.grip_torque_rendered_nm,
                want.kp_n_per_m,
                want.gain_high,
            )
            continue
        a, b = getattr(tick, f.name), getattr(want, f.name)
        assert _same(a, b), (f.name, a, b)


CONDITIONS = [(m, g) for m in HapticModes.all_conditions() for g in ("switching", "scheduled")]


@pytest.mark.parametrize(("modes", "grip"), CONDITIONS, ids=lambda x: getattr(x, "label", x))
def test_control_then_render_coils_equals_step(modes: HapticModes, grip: str) -> None:
    def renderer() -> HapticRenderer:  # a short coil budget: the I²t limit binds in 1.5 s
        g = GainScheduledGripController() if grip == "scheduled" else None
        return HapticRenderer(modes=modes, grip=g, coil_peak_duration_s=0.3)

    case = CONDITIONS.index((modes, grip))
    by_tick, by_block = renderer(), renderer()
    rng = np.random.default_rng(100 + case)
    outs, samples, queued = [], [], []
    ticks = scenario(seed=case)
    for k, (sensors, counts) in enumerate(ticks):
        outs.append(by_tick.step(sensors, counts))
        _assert_control_matches(by_block.control(sensors, counts), outs[-1])
        queued.append(sensors.accel_m_s2)
        if rng.random() < 0.15 or k == N_TICKS - 1:  # blocks of random length, some of one
            samples.append(by_block.render_coils(np.array(queued)))
            queued = []
            last = by_block.last_output
            assert last is not None
            assert_same_output(last, outs[-1], vibration_on=modes.vibration)
    got = {"index": np.concatenate([s[0] for s in samples])}
    got["thumb"] = np.concatenate([s[1] for s in samples])
    for finger in ("index", "thumb"):
        want = np.array([getattr(o, f"coil_{finger}_samples_n") for o in outs])
        if modes.vibration:
            np.testing.assert_allclose(got[finger], want, **VIBRATION_TOLERANCE)
        else:
            assert np.array_equal(got[finger], want)
    # the sequence drove every path that the comparison is meant to cover
    flags = {f: any(getattr(o, f) for o in outs) for f in ("pressure_stale", "encoder_fault")}
    flags |= {f: any(getattr(o, f) for o in outs) for f in ("robot_fault", "contact_index")}
    flags["swapped"] = len({s.index_is_left for s, _ in ticks}) == 2
    flags["event"] = any(o.vibration_event for o in outs)
    flags["saturated"] = any(o.accel_saturated_samples for o in outs)
    assert all(flags.values()), flags
    if modes.contact:  # pressing platforms heat the coils past their budget
        assert any(o.thermal_limiting_index or o.thermal_limiting_thumb for o in outs)


def test_step_refuses_to_run_over_queued_ticks() -> None:
    r = HapticRenderer()
    sensors, counts = scenario(seed=0)[0]
    r.control(sensors, counts)
    with pytest.raises(InputError, match="render_coils"):
        r.step(sensors, counts)
    with pytest.raises(InputError, match="2 accelerometer packets for 1 queued"):
        r.render_coils(np.zeros((2, 3, 3)))
    index, thumb = r.render_coils(sensors.accel_m_s2[None])
    assert index.shape == thumb.shape == (1, 3)
    assert r.step(sensors, PAPER_DEVICE.counts(0.05)).t_s == sensors.t_s


def test_vibrotactile_packets_equal_process() -> None:
    rng = np.random.default_rng(3)
    packets = rng.normal(0.0, 5.0, (900, 3, 3)) + 20 * np.sin(np.arange(900) / 3)[:, None, None]
    packets[520:540] *= 6.0  # an impact burst (events, the still template being learned)
    packets[610, 1, 2] = 95.0  # a saturated sample: the noise estimate freezes for 50 ms
    moving = np.array([k >= 600 and bool((k // 100) % 2) for k in range(900)])
    a, b = VibrotactilePipeline(), VibrotactilePipeline()
    one = [a.process(p, moving=m) for p, m in zip(packets, moving, strict=True)]
    many, k = [], 0
    while k < 900:
        n = int(rng.integers(1, 25))
        many.append(b.process_packets(packets[k : k + n], moving[k : k + n]))
        assert many[-1].event == one[min(k + n, 900) - 1].event
        k += n
    signal = np.concatenate([m.signal_m_s2 for m in many])
    np.testing.assert_allclose(signal, [o.signal_m_s2 for o in one], **VIBRATION_TOLERANCE)
    np.testing.assert_allclose(b.subtractor.noise_power_, a.subtractor.noise_power_, rtol=1e-9)
    assert any(o.event for o in one) and any(o.saturated_samples for o in one)
