"""Smoothed positions, speeds and path lengths of a sampled planar hand trajectory.

Speeds are differentiated with a Savitzky–Golay filter (``scipy.signal.savgol_filter``): a
local quartic fitted over a 0.1 s window (13 samples at the 120 Hz of the motion capture,
3.2.2).
The dissertation does not name its differentiator; this window keeps the hand's speed at rest
under the 0.002 m/s segmentation threshold of 3.4.1 for sub-millimetre tracker noise while
leaving a 0.3–1 s reach practically undistorted. Every metric reads the *smoothed* positions,
so path lengths do not pile up tracker noise.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import convolve1d
from scipy.signal import savgol_coeffs

from teleoplab.errors import InputError
from teleoplab.validation import FloatArray, check_finite, check_points, check_same_length

DEFAULT_WINDOW_S = 0.1
"""Savitzky-Golay window (s): 13 samples at 120 Hz."""
POLYORDER = 4
MAX_GAP_FACTOR = 1.5
"""A sample interval longer than this many median intervals is a gap in the stream."""


@dataclass(frozen=True)
class Kinematics:
    """A trajectory after smoothing: positions (m) and velocity (m/s) at times ``t_s``."""

    t_s: FloatArray
    xy_m: FloatArray
    velocity_m_s: FloatArray

    @property
    def speed_m_s(self) -> FloatArray:
        return np.hypot(self.velocity_m_s[:, 0], self.velocity_m_s[:, 1])


def check_sampling(t_s: FloatArray, name: str = "t") -> float:
    """Return the median sample interval (s); refuse time that is not increasing or has gaps."""
    t_s = check_finite(np.asarray(t_s, dtype=np.float64), name)
    if t_s.ndim != 1 or len(t_s) < 2:
        raise InputError(f"{name}: expected a 1-D time column with at least 2 samples")
    dt = np.diff(t_s)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise InputError(f"{name}: time does not increase at sample {i + 1} ({t_s[i + 1]!r} s)")
    dt_s = float(np.median(dt))
    gaps = np.flatnonzero(dt > MAX_GAP_FACTOR * dt_s)
    if gaps.size:
        i = int(gaps[0])
        raise InputError(
            f"{name}: {gaps.size} gap(s) in the stream, first {dt[i]:.4f} s long after "
            f"t = {t_s[i]:.4f} s (sampling every {dt_s:.4f} s); fill or cut the gap first"
        )
    return dt_s


def window_samples(dt_s: float, window_s: float = DEFAULT_WINDOW_S) -> int:
    """The odd number of samples spanning ``window_s`` (at least ``POLYORDER + 3``)."""
    n = round(window_s / dt_s)
    n += 1 - n % 2
    return max(n, POLYORDER + 3)  # the smallest odd window that still smooths a quartic


def kinematics_of(
    t_s: FloatArray, trajectories: dict[str, FloatArray], *, window_s: float = DEFAULT_WINDOW_S
) -> dict[str, Kinematics]:
    """Smooth and differentiate several trajectories on one clock (Savitzky–Golay, see the
    module docstring), filtered in one pass."""
    arrays = {k: check_points(v, k, min_samples=2) for k, v in trajectories.items()}
    check_same_length(t=t_s, **arrays)
    dt_s = check_sampling(t_s)
    n = window_samples(dt_s, window_s)
    if len(t_s) < n:
        raise InputError(
            f"{len(t_s)} samples are fewer than the {n}-sample smoothing window "
            f"({window_s} s); the trial is too short to score"
        )
    stacked = np.hstack(list(arrays.values()))

    position, velocity = savgol(stacked, n, 0, dt_s), savgol(stacked, n, 1, dt_s)
    t = np.asarray(t_s, dtype=np.float64)
    return {
        k: Kinematics(t, position[:, 2 * i : 2 * i + 2], velocity[:, 2 * i : 2 * i + 2])
        for i, k in enumerate(arrays)
    }


def path_length_m(xy_m: FloatArray) -> FloatArray:
    """Cumulative distance travelled along ``xy_m`` (m), starting at 0."""
    steps = np.hypot(*np.diff(xy_m, axis=0).T)
    return np.concatenate([[0.0], np.cumsum(steps)])


def end_derivatives(
    t_s: FloatArray, signal: FloatArray, *, window_s: float = DEFAULT_WINDOW_S
) -> tuple[tuple[float, float], tuple[float, float]]:
    """First and second derivatives of ``signal`` at its first and last samples.

    The Savitzky–Golay fit uses only the samples given (``mode="interp"`` fits the first and
    last windows and evaluates them at the ends), so a kink just outside the movement, such as
    the jump in jerk where a minimum-jerk reach leaves rest, does not leak into the values.
    """
    dt_s = float(np.median(np.diff(t_s)))
    n = min(window_samples(dt_s, window_s), len(signal) - 1 + len(signal) % 2)
    if n <= POLYORDER:
        raise InputError(f"a movement of {len(signal)} samples is too short to differentiate")

    def at_ends(deriv: int) -> tuple[float, float]:
        first = _edge_coeffs(n, deriv, round(dt_s, 12), 0)
        last = _edge_coeffs(n, deriv, round(dt_s, 12), n - 1)
        return float(first @ signal[:n]), float(last @ signal[-n:])

    return at_ends(1), at_ends(2)


def savgol(values: FloatArray, n: int, deriv: int, dt_s: float) -> FloatArray:
    """``savgol_filter(values, n, POLYORDER, deriv, delta=dt_s, axis=0, mode="interp")``.

    The same numbers (a test checks it), several times faster on the short trials scored by the
    thousand: the filter's weights, inside and at the edges, are computed once per window and
    rate instead of refitting the edge polynomials on every call.
    """
    interior, first, last = _weights(n, deriv, round(dt_s, 12))
    out = convolve1d(values, interior, axis=0, mode="constant")
    h = n // 2
    out[:h] = first @ values[:n]
    out[-h:] = last @ values[-n:]
    return out


@functools.lru_cache(maxsize=64)
def _weights(n: int, deriv: int, dt_s: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    h = n // 2
    interior = savgol_coeffs(n, POLYORDER, deriv=deriv, delta=dt_s)
    first = np.array([_edge_coeffs(n, deriv, dt_s, i) for i in range(h)])
    last = np.array([_edge_coeffs(n, deriv, dt_s, n - h + i) for i in range(h)])
    return interior, first, last


@functools.lru_cache(maxsize=256)
def _edge_coeffs(n: int, deriv: int, dt_s: float, pos: int) -> FloatArray:
    """The Savitzky–Golay weights giving a derivative at sample ``pos`` of an ``n``-window
    (the same fit ``mode="interp"`` makes at the edges), cached: they depend only on these."""
    return np.asarray(savgol_coeffs(n, POLYORDER, deriv=deriv, delta=dt_s, pos=pos, use="dot"))
