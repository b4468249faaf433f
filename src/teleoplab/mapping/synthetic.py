"""Synthetic matched recordings with a known mapping, for checking fits (tests, bench, demo).

The hand traces smooth Lissajous-like loops over the front of the shoulder, roughly like the
periodic calibration trajectories of Fig. 3.3; the robot is a known mapping of it plus white
noise. This is *not* the simulated operator (which models how people err); it only gives
fits a ground truth to recover. A 3-D mapping (``dims`` 3) gets loops in 3-D, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teleoplab.mapping.protocol import Mapping, SpatialMapping
from teleoplab.validation import FloatArray


@dataclass(frozen=True)
class SyntheticRecording:
    t_s: FloatArray
    human_xy_m: FloatArray
    robot_xy_m: FloatArray
    recording_ids: NDArray[np.int_]  # one label per sample


def hand_loops(
    duration_s: float,
    rate_hz: float,
    rng: np.random.Generator,
    *,
    centre_m: tuple[float, ...] = (0.0, 0.35),
    half_width_m: tuple[float, ...] = (0.25, 0.15),
) -> tuple[FloatArray, FloatArray]:
    """Time [s] and a hand path [m]: two sines per axis at random, slow frequencies (as many
    axes as ``centre_m`` has)."""
    t = np.arange(round(duration_s * rate_hz)) / rate_hz
    d = len(centre_m)
    f = rng.uniform(0.15, 0.6, size=(d, 2))  # Hz: periodic, a few seconds per loop
    phase = rng.uniform(0, 2 * np.pi, size=(d, 2))
    xy = np.empty((len(t), d))
    for axis in range(d):
        wave = np.sin(2 * np.pi * f[axis, 0] * t + phase[axis, 0])
        wave += 0.5 * np.sin(2 * np.pi * f[axis, 1] * t + phase[axis, 1])
        xy[:, axis] = centre_m[axis] + half_width_m[axis] * wave / 1.5
    return t, xy


#: the 3-D loops' centre and half widths [m]: the planar ones, and ±0.12 m about the shoulder
CENTRE_3D_M, HALF_WIDTH_3D_M = (0.0, 0.35, 0.0), (0.25, 0.15, 0.12)


def synthetic_recordings(
    mapping: Mapping | SpatialMapping,
    *,
    n_recordings: int = 8,
    duration_s: float = 60.0,
    rate_hz: float = 120.0,
    noise_m: float = 0.005,
    seed: int = 0,
) -> SyntheticRecording:
    """``n_recordings`` concatenated recordings of ``duration_s`` each, robot = mapping + noise
    (in the mapping's ``dims``)."""
    rng = np.random.default_rng(seed)
    shape = {"centre_m": CENTRE_3D_M, "half_width_m": HALF_WIDTH_3D_M} if mapping.dims == 3 else {}
    parts = [hand_loops(duration_s, rate_hz, rng, **shape) for _ in range(n_recordings)]
    human = np.vstack([xy for _, xy in parts])
    t = np.concatenate([tt + i * duration_s for i, (tt, _) in enumerate(parts)])
    ids = np.repeat(np.arange(n_recordings), [len(tt) for tt, _ in parts])
    robot = mapping.transform(human) + rng.normal(0.0, noise_m, size=human.shape)
    return SyntheticRecording(t, human, robot, ids)


__all__ = ["SyntheticRecording", "hand_loops", "synthetic_recordings"]
