"""What the voice coils deliver to the fingertips, as the person feels it (issue 16): a ramp
of pressure is pressure, not vibration; a vibration at or below the threshold's minimum
(250 Hz) is felt at its RMS, one an octave above at a quarter (12 dB/octave, Verrillo)."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.studies.pick_and_place.felt import threshold_weights
from teleoplab.studies.pick_and_place.trial import FeltCoils

FS_HZ = 3000.0  # the coils' sample rate, three samples per 1 ms tick


def _felt(index: np.ndarray, thumb: np.ndarray):  # type: ignore[no-untyped-def]
    coils = FeltCoils()
    coils.add(index.reshape(-1, 3), thumb.reshape(-1, 3))
    return coils.take()


def test_a_pressure_ramp_is_felt_as_pressure_not_as_vibration() -> None:
    t = np.arange(30) / FS_HZ  # one 10 ms decision period
    ramp = 0.2 + 60.0 * t  # the coil pressing on at 60 N/s (0.6 N in 10 ms)
    (p_index, _), (v_index, v_thumb) = _felt(ramp, np.zeros(30))
    assert p_index == pytest.approx(ramp.mean())
    assert v_index < 1e-12 and v_thumb == 0.0


def test_a_vibration_is_felt_at_its_rms_on_top_of_the_pressure() -> None:
    t = np.arange(30) / FS_HZ
    sine = 0.05 * np.sqrt(2) * np.sin(2 * np.pi * 200.0 * t)  # 0.05 N RMS, two whole cycles
    (p_index, _), (v_index, _) = _felt(1.0 + 20.0 * t + sine, np.zeros(30))
    assert p_index == pytest.approx(1.0 + 20.0 * t.mean(), abs=0.01)
    assert v_index == pytest.approx(0.05, rel=0.1)


def test_a_vibration_an_octave_above_the_minimum_is_felt_at_a_quarter() -> None:
    t = np.arange(30) / FS_HZ
    sine = 0.05 * np.sqrt(2) * np.sin(2 * np.pi * 500.0 * t)  # 0.05 N RMS, five whole cycles
    (_, _), (v_index, _) = _felt(sine, np.zeros(30))
    # 12 dB = a factor 3.98; removing the window's trend leaks a little into the low bins
    assert v_index == pytest.approx(0.05 / 4, rel=0.15)


def test_the_weights_follow_the_threshold_curve() -> None:
    w = threshold_weights(30)  # bins every 100 Hz
    assert np.all(w[:3] == 1.0)  # 0-200 Hz: at or below the minimum
    assert np.all(np.diff(w) <= 0.0)
    assert w[10] == pytest.approx((250.0 / 1000.0) ** 2, rel=0.01)
