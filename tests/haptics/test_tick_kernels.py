"""The compiled per-tick kernels give the numpy/Python reference's numbers to the bit: the
vibrotactile packet (against ``VibrotactilePipeline._process_numpy``), both coils (against
``HapticRenderer._render_finger``), the renderer's whole tick, and the wrist accelerometer's
packet (against ``WristAccelerometer._packet_numpy``) and its pre-computed noise built a slice
at a time (against the one-go recipe)."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import numpy as np
import pytest
from test_blocks import _scenario

from teleoplab.haptics import GainScheduledGripController, HapticModes, HapticRenderer
from teleoplab.haptics.interface import HapticOutput
from teleoplab.haptics.vibrotactile import VibrotactilePipeline
from teleoplab.sim.accel_noise import NoiseSecond
from teleoplab.sim.sensors import WristAccelerometer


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


def test_vibration_packet_equals_numpy_path() -> None:
    fast, ref = VibrotactilePipeline(), VibrotactilePipeline()
    events = 0
    for accel, moving in _packets(3000):
        got = fast.process(accel, moving=moving)
        want = ref._process_numpy(accel, moving, True)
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


def _python_coils(self: HapticRenderer, index: Any, thumb: Any, *args: Any) -> Any:
    """The reference of ``_render_tick``: ``_render_finger`` per finger."""
    f_index, f_thumb, c_index, c_thumb, vibration, moving, _ = args
    v = vibration.tolist()
    g_index, g_thumb = self.vibration_gains
    return (
        self._render_finger(index, f_index, c_index, v, moving, g_index),
        self._render_finger(thumb, f_thumb, c_thumb, v, moving, g_thumb),
    )


def _reference_renderer(**kwargs: Any) -> HapticRenderer:
    ref = HapticRenderer(**kwargs)
    pipe = ref.vibrotactile
    pipe.process = lambda a, moving=False, adapt=True: pipe._process_numpy(a, moving, adapt)  # type: ignore[method-assign]
    ref._render_tick = _python_coils.__get__(ref)  # type: ignore[method-assign]
    return ref


@pytest.mark.parametrize(
    ("modes", "grip"),
    [(HapticModes(True, True, True), "switching"), (HapticModes(False, True, False), "scheduled")],
)
def test_renderer_step_equals_python_reference(modes: HapticModes, grip: str) -> None:
    def settings() -> dict[str, Any]:
        g = GainScheduledGripController() if grip == "scheduled" else None
        return {"modes": modes, "grip": g}

    fast, ref = HapticRenderer(**settings()), _reference_renderer(**settings())
    heated, touched = 0.0, 0
    for sensors, counts in _scenario(seed=5):
        got, want = fast.step(sensors, counts), ref.step(sensors, counts)
        for f in fields(HapticOutput):
            a, b = getattr(got, f.name), getattr(want, f.name)
            assert np.array_equal(a, b, equal_nan=True), (f.name, a, b)
        heated = max(heated, got.thermal_load_index)
        touched += got.contact_index
    assert heated > 0 and touched > 0  # the scenario drove the contact map and the limiter


def test_wrist_packet_equals_numpy_recipe() -> None:
    fast, ref = WristAccelerometer(seed=3), WristAccelerometer(seed=3)
    rng = np.random.default_rng(0)
    for k in range(2600):  # across two refills of the pre-computed noise
        if k % 37 == 0:  # overlapping transients
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            for w in (fast, ref):
                w.impact(0.2, direction)
        rigid = rng.normal(0.0, 30.0, 3)  # the rail is reached now and then
        rate, speed = rng.choice([0.0, 0.03]), rng.choice([0.0, 0.5])
        assert np.array_equal(
            fast.packet(rigid, rate, speed), ref._packet_numpy(rigid, rate, speed)
        )
    assert len(fast._active) == len(ref._active)


def test_noise_second_built_in_slices_equals_the_one_go_recipe() -> None:
    fan, tones = (2 * np.pi / 3, 1.5), 2 * np.pi * np.array([265.0, 530.0]) / 3000
    sliced = NoiseSecond(np.random.default_rng(4), 0.05, fan, tones, 3000)
    for _ in range(47):  # half the jobs in slices, then the rest at once
        assert sliced.work()
    base, arm, tone = sliced.finish()
    rng, idx = np.random.default_rng(4), 3000 + np.arange(3000)  # the recipe in one go
    want_base = 0.05 * rng.standard_normal((1000, 3, 3))
    want_base[:, :, 0] += (fan[1] * np.sin(fan[0] * idx)).reshape(1000, 3)
    want_arm = rng.standard_normal((1000, 3, 3))
    want_tone = np.sin(tones[:, None] * idx).sum(axis=0).reshape(1000, 3, 1) * [0.0, 1.0, 0.5]
    assert np.array_equal(base, want_base)
    assert np.array_equal(arm, want_arm)
    assert np.array_equal(tone, want_tone)


def test_a_tick_never_compiles() -> None:
    """Every call reaches the kernels with the argument types the warm-up compiled (or
    loaded) them for: a second signature would be a JIT compile inside some tick."""
    from teleoplab.haptics import tick_kernels
    from teleoplab.sim import sensor_kernels

    renderer, wrist = HapticRenderer(modes=HapticModes(1, 1, 1)), WristAccelerometer()  # type: ignore[arg-type]
    for sensors, counts in _scenario(seed=2)[:300]:
        renderer.step(sensors, counts)
        wrist.packet(sensors.accel_m_s2[0], 0.03, 1)
    kernels = (tick_kernels.vibration_packet, tick_kernels.coil_tick, sensor_kernels.wrist_packet)
    assert [len(k.signatures) for k in kernels] == [1, 1, 1]
