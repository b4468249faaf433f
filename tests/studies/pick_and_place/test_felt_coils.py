"""What the voice coils deliver to the fingertips, as the person feels it (issue 16): a ramp
of pressure is pressure, not vibration; a 250 Hz vibration is felt at its RMS."""

from __future__ import annotations

import numpy as np
import pytest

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
    sine = 0.05 * np.sqrt(2) * np.sin(2 * np.pi * 250.0 * t)  # 0.05 N RMS
    (p_index, _), (v_index, _) = _felt(1.0 + 20.0 * t + sine, np.zeros(30))
    assert p_index == pytest.approx(1.0 + 20.0 * t.mean(), abs=0.01)
    assert v_index == pytest.approx(0.05, rel=0.1)
