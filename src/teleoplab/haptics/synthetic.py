"""Synthetic wrist accelerations to test and tune the vibrotactile pipeline.

- Ego-vibration: what the robot feels from its own motors and fans (4.3.2): stationary motor
  tones with slow amplitude wander, broadband noise, the 1 kHz line the band-pass removes and
  gravity; while the gripper moves, its motor adds tones and noise (4.4: "a discernible
  acceleration signal caused by the opening and closing of the PR2's gripper").
- Contact transients: decaying sinusoids ``A(v)·e^(−B·t)·sin(2π·f·t)`` whose amplitude grows with
  the impact velocity (Okamura, Cutkosky & Dennerlein 2001, IEEE/ASME T-Mech 6(3)), along a
  random direction.

Arrays are ``(n, 3)`` in m/s² at 3 kHz, in the layout of a recorded CSV (``t,ax,ay,az``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teleoplab.haptics.bandpass import ACCEL_RATE_HZ

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SyntheticAcceleration:
    """Ego-vibration and transients kept apart, so a pipeline's effect on each can be measured."""

    t_s: FloatArray
    ego_m_s2: FloatArray
    transients_m_s2: FloatArray
    onsets_s: FloatArray
    moving: NDArray[np.bool_]
    fs_hz: float

    @property
    def total_m_s2(self) -> FloatArray:
        return self.ego_m_s2 + self.transients_m_s2


def ego_vibration(
    t_s: FloatArray,
    rng: np.random.Generator,
    *,
    tones_hz: tuple[float, ...] = (185.0, 330.0, 470.0, 615.0),
    tone_m_s2: float = 0.25,
    broadband_rms_m_s2: float = 0.15,
    line_1khz_m_s2: float = 0.8,
    moving: NDArray[np.bool_] | None = None,
    gripper_tones_hz: tuple[float, ...] = (260.0, 520.0),
) -> FloatArray:
    """Stationary robot ego-vibration, ``(n, 3)`` m/s², plus the gripper motor while moving."""
    n = len(t_s)
    mix = rng.normal(size=(3, 3)) / np.sqrt(3.0)
    one = np.zeros(n)
    for f in tones_hz:
        wander = 1.0 + 0.1 * np.sin(2 * np.pi * rng.uniform(0.1, 0.5) * t_s)
        one += tone_m_s2 * wander * np.sin(2 * np.pi * f * t_s + rng.uniform(0, 2 * np.pi))
    one += line_1khz_m_s2 * np.sin(2 * np.pi * 1000.0 * t_s)
    xyz: FloatArray = np.outer(one, np.ones(3)) * mix.sum(axis=0) + rng.normal(
        scale=broadband_rms_m_s2, size=(n, 3)
    )
    if moving is not None and moving.any():
        grip = sum(0.3 * np.sin(2 * np.pi * f * t_s) for f in gripper_tones_hz)
        grip = grip + rng.normal(scale=0.1, size=n)
        xyz += np.outer(grip * moving, mix[0])
    xyz[:, 2] += 9.81
    return xyz


def contact_transients(
    t_s: FloatArray,
    onsets_s: FloatArray,
    rng: np.random.Generator,
    *,
    freq_hz: tuple[float, float] = (250.0, 400.0),
    decay_1_s: tuple[float, float] = (60.0, 120.0),
    impact_speed_m_s: tuple[float, float] = (0.05, 0.15),
    amplitude_per_speed: float = 40.0,
) -> FloatArray:
    """Decaying-sinusoid contact transients (Okamura et al. 2001), ``(n, 3)`` m/s²."""
    out = np.zeros((len(t_s), 3))
    for t0 in onsets_s:
        f, b = rng.uniform(*freq_hz), rng.uniform(*decay_1_s)
        amplitude = amplitude_per_speed * rng.uniform(*impact_speed_m_s)
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        after = t_s >= t0
        tau = t_s[after] - t0
        wave = amplitude * np.exp(-b * tau) * np.sin(2 * np.pi * f * tau)
        out[after] += np.outer(wave, direction)
    return out


def synthetic_acceleration(
    duration_s: float = 8.0,
    *,
    seed: int = 0,
    first_onset_s: float = 1.5,
    every_s: float = 0.5,
    moving_from_s: float | None = None,
    fs_hz: float = ACCEL_RATE_HZ,
) -> SyntheticAcceleration:
    """Ego-vibration with a contact transient every ``every_s`` after ``first_onset_s``."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(duration_s * fs_hz)) / fs_hz
    moving = (t >= moving_from_s) if moving_from_s is not None else np.zeros(len(t), bool)
    onsets = np.arange(first_onset_s, duration_s - 0.1, every_s)
    ego = ego_vibration(t, rng, moving=moving)
    tr = contact_transients(t, onsets, rng)
    return SyntheticAcceleration(t, ego, tr, onsets, moving, fs_hz)


__all__ = [
    "SyntheticAcceleration",
    "contact_transients",
    "ego_vibration",
    "synthetic_acceleration",
]
