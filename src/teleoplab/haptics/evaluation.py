"""How well a vibrotactile configuration works: latency, ego-vibration suppression, transients kept.

Spectral subtraction is linear once its gains are fixed, so a configuration is run three times
in lockstep: a *leader* on the full signal (estimating the gains as it would live) and two
*followers* applying the leader's gains to the ego-vibration and to the transients alone. That
splits the output exactly into its ego and transient parts:

- ``suppression_db``: in-band ego-vibration power after the band-pass over after subtraction,
  after the noise-learning period (transient periods included).
- ``transient_kept``: transient energy after subtraction over after the band-pass alone.
- ``latency_ms``: median delay of each transient's Hilbert envelope against the envelope of the
  zero-phase (``sosfiltfilt``) band-passed transient, from the cross-correlation peak
  (parabolic interpolation between samples). It includes the band-pass's own delay.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from teleoplab.haptics.bandpass import StreamingBandpass
from teleoplab.haptics.frame_subtraction import FrameSpectralSubtractor
from teleoplab.haptics.subband import SubbandSpectralSubtractor
from teleoplab.haptics.subtraction import EgoSubtractor
from teleoplab.haptics.synthetic import SyntheticAcceleration

FloatArray = NDArray[np.float64]
PACKET = 3


@dataclass(frozen=True)
class SubtractionFigures:
    label: str
    latency_ms: float
    suppression_db: float
    transient_kept: float
    suppression_overall_db: float


@dataclass(frozen=True)
class SubtractionRun:
    """Band-passed and subtracted components of one run (1-D, sum of axes)."""

    bandpassed_ego: FloatArray
    bandpassed_transients: FloatArray
    zero_phase_transients: FloatArray
    out_ego: FloatArray
    out_transients: FloatArray
    gains: FloatArray  # (n_packets, n_bands_or_bins) leader gains after each packet


def make_subtractor(kind: str, frame: int = 64, **options: float) -> EgoSubtractor | None:
    """``subband``, ``frame`` or ``none`` (returns None)."""
    if kind == "subband":
        return SubbandSpectralSubtractor(**options)  # type: ignore[arg-type]
    if kind == "frame":
        return FrameSpectralSubtractor(frame, **options)
    return None


def run_subtraction(
    data: SyntheticAcceleration,
    kind: str = "subband",
    *,
    frame: int = 64,
    bandpass_order: int = 8,
    **options: float,
) -> SubtractionRun:
    """Stream ``data`` in 1 kHz packets through band-pass + subtraction (leader/followers)."""
    ego, tr = data.ego_m_s2.sum(axis=1), data.transients_m_s2.sum(axis=1)
    bps = [StreamingBandpass(bandpass_order, fs_hz=data.fs_hz) for _ in range(2)]
    b_ego, b_tr = bps[0].process(ego), bps[1].process(tr)
    zp_tr = bps[1].zero_phase(tr)
    made = [make_subtractor(kind, frame, **options) for _ in range(3)]
    subs = [s for s in made if s is not None]
    if len(subs) < 3:
        return SubtractionRun(b_ego, b_tr, zp_tr, b_ego, b_tr, np.ones((0, 0)))
    outs: list[list[FloatArray]] = [[], [], []]
    gains = []
    for i in range(0, len(ego), PACKET):
        moving = bool(data.moving[i])
        parts = (
            b_ego[i : i + PACKET] + b_tr[i : i + PACKET],
            b_ego[i : i + PACKET],
            b_tr[i : i + PACKET],
        )
        outs[0].append(subs[0].process(parts[0], moving=moving))
        for j in (1, 2):
            outs[j].append(subs[j].process(parts[j], moving=moving, leader=subs[0]))
        gains.append(np.array(subs[0].gains_))
    out_ego, out_tr = np.concatenate(outs[1]), np.concatenate(outs[2])
    return SubtractionRun(b_ego, b_tr, zp_tr, out_ego, out_tr, np.array(gains))


def envelope_delay_ms(
    y: FloatArray,
    reference: FloatArray,
    onsets_s: FloatArray,
    fs_hz: float,
    *,
    window_s: float = 0.08,
    max_lag_s: float = 0.1,
) -> float:
    """Median envelope delay of ``y`` against ``reference`` around each onset, in ms."""
    env_y, env_r = np.abs(signal.hilbert(y)), np.abs(signal.hilbert(reference))
    max_lag = round(max_lag_s * fs_hz)
    delays = []
    for t0 in onsets_s:
        i0 = max(round(t0 * fs_hz) - 30, 0)
        i1 = min(i0 + round(window_s * fs_hz), len(y) - max_lag)
        ref = env_r[i0:i1]
        seg = env_y[i0 : i1 + max_lag]
        c = signal.correlate(seg, ref, mode="valid")  # lags 0..max_lag
        j = int(np.argmax(c))
        frac = 0.0
        if 0 < j < len(c) - 1:
            den = c[j - 1] - 2 * c[j] + c[j + 1]
            frac = 0.5 * (c[j - 1] - c[j + 1]) / den if den != 0 else 0.0
        delays.append(j + frac)
    return float(np.median(delays)) / fs_hz * 1e3


def quiet_mask(
    data: SyntheticAcceleration, *, before_s: float = 0.01, after_s: float = 0.1
) -> NDArray[np.bool_]:
    """Samples away from every transient (``before_s`` before to ``after_s`` after an onset)."""
    mask = np.ones(len(data.t_s), dtype=bool)
    for t0 in data.onsets_s:
        i0 = max(round((t0 - before_s) * data.fs_hz), 0)
        mask[i0 : round((t0 + after_s) * data.fs_hz)] = False
    return mask


def evaluate_subtraction(
    data: SyntheticAcceleration,
    kind: str = "subband",
    *,
    frame: int = 64,
    bandpass_order: int = 8,
    learn_s: float = 1.0,
    label: str | None = None,
    **options: float,
) -> SubtractionFigures:
    """Latency, suppression and transient energy kept for one configuration on ``data``.

    ``suppression_db`` is measured between transients (what the operator feels while nothing
    happens); ``suppression_overall_db`` over everything after ``learn_s``, transients included
    (during a transient the gains open, so this one is capped by how often transients occur).
    """
    run = run_subtraction(data, kind, frame=frame, bandpass_order=bandpass_order, **options)
    delay = frame - 1 if kind == "frame" else 0
    n = len(run.bandpassed_ego) - delay
    b_ego, o_ego = run.bandpassed_ego[:n], run.out_ego[delay:]
    after = np.arange(n) >= round(learn_s * data.fs_hz)
    quiet = after & quiet_mask(data)[:n]
    kept = float(np.sum(run.out_transients**2) / np.sum(run.bandpassed_transients**2))
    latency = envelope_delay_ms(
        run.out_transients, run.zero_phase_transients, data.onsets_s, data.fs_hz
    )
    name = label or (kind if kind != "frame" else f"frame {frame}")
    return SubtractionFigures(
        name,
        latency,
        _ratio_db(b_ego[quiet], o_ego[quiet]),
        kept,
        _ratio_db(b_ego[after], o_ego[after]),
    )


def _ratio_db(before: FloatArray, after: FloatArray) -> float:
    return float(10 * np.log10(np.mean(before**2) / max(float(np.mean(after**2)), 1e-30)))


__all__ = [
    "SubtractionFigures",
    "SubtractionRun",
    "envelope_delay_ms",
    "evaluate_subtraction",
    "quiet_mask",
    "run_subtraction",
]
