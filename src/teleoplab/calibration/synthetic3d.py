"""Synthetic 3-D mimicry recordings with a known distortion, for checking 3-D fits and their
validation (6.2).

The robot's hand traces the lifted motions of :mod:`teleoplab.calibration.trajectories3d`;
the person's hand is a known 3-D mapping of it (``person``: how this person misplaces the
robot's hand in space), plus a slow drift (2.5: proprioception drifts, which the 2.5 error
removes by aligning centres) and white tracking noise. This is *not* the simulated operator
of :mod:`teleoplab.operator` (which is planar and models how people err); like
:mod:`teleoplab.mapping.synthetic` it only gives 3-D fits a ground truth, as
:class:`~teleoplab.calibration.preprocess.Preprocessed` recordings, so the validation tests
of 2.5 (:mod:`teleoplab.calibration.validation`) run on them unchanged.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from teleoplab.calibration.gaps import GapReport
from teleoplab.calibration.preprocess import Preprocessed, PreprocessReport, Trim
from teleoplab.calibration.recording import RecordingMetadata
from teleoplab.calibration.trajectories3d import MIMICRY_3D_MOTIONS, LiftedMotion
from teleoplab.mapping.protocol import SpatialMapping


def synthetic_session_3d(
    person: SpatialMapping,
    *,
    subjects: int = 2,
    loops: int = 2,
    rate_hz: float = 60.0,
    noise_m: float = 0.003,
    drift_m: float = 0.01,
    human_arm_length_m: float = 0.65,
    seed: int = 0,
) -> list[Preprocessed]:
    """One recording per numbered 3-D motion and subject (``loops`` loops each, at
    ``rate_hz``); subject k's distortion is ``person`` with its output scaled by
    ``1 + 0.03 k`` about the shoulder, so the subjects differ (test 4 of 2.5)."""
    rng = np.random.default_rng(seed)
    motions = [m for name, m in MIMICRY_3D_MOTIONS.items() if name != "3d/practice"]
    out = []
    for k in range(subjects):
        for trial, lifted in enumerate(motions, start=1):
            t, robot = _trace(lifted, loops, rate_hz)
            drift = _drift(t, drift_m, rng)
            noise = rng.normal(0.0, noise_m, robot.shape)
            human = (1.0 + 0.03 * k) * person.transform(robot) + drift + noise
            meta = RecordingMetadata(
                subject=f"s{k + 1:02d}", protocol="mimicry-ch2", motion=lifted.name,
                trial=trial, human_arm_length_m=human_arm_length_m,
                extra={"dims": 3, "synthetic": "teleoplab.calibration.synthetic3d"},
            )  # fmt: skip
            out.append(Preprocessed(meta, t, human, robot, _report(rate_hz, len(t))))
    return out


def _trace(lifted: LiftedMotion, loops: int, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    short = replace(lifted, motion=replace(lifted.motion, n_loops=loops))
    t = np.arange(0.0, short.duration_s, 1.0 / rate_hz)
    return t, short.position(t)


def _drift(t: np.ndarray, amplitude_m: float, rng: np.random.Generator) -> np.ndarray:
    """A slow wander per axis (periods of 20-60 s), ``amplitude_m`` at most."""
    period = rng.uniform(20.0, 60.0, size=3)
    phase = rng.uniform(0.0, 2 * np.pi, size=3)
    return amplitude_m * np.sin(2 * np.pi * t[:, None] / period + phase)


def _report(rate_hz: float, n: int) -> PreprocessReport:
    return PreprocessReport(
        hand_rate_hz=rate_hz, robot_rate_hz=rate_hz, lag_s=0.0, lag_cost_m=0.0,
        timestamps=(), gaps=GapReport(0, 0, 0, 0), trim=Trim(0.0, 0.0), kept_s=n / rate_hz,
        n_samples=n,
    )  # fmt: skip


__all__ = ["synthetic_session_3d"]
