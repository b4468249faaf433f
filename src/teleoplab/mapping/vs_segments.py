"""The dissertation's segment-plane fit of the variable similarity (2.4.4).

Cut the matched streams into half-second segments, fit a similarity to each, and fit each of
s, θ, γx, γy as a plane over the segment's first human point. A per-segment similarity
estimates the field's *local linearization*, which also holds the derivatives of s, θ and γ,
so this fit is biased when the field varies (:mod:`teleoplab.mapping.bias` measures how much);
:mod:`teleoplab.mapping.vs_refine` removes the bias.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from teleoplab.errors import FitError
from teleoplab.validation import FloatArray

MIN_SEGMENT_SPREAD_M = 1e-3


@dataclass(frozen=True)
class SegmentFits:
    """Per-segment similarities: first human point, s, θ [rad], γ [m] (one row per segment)."""

    first_xy_m: FloatArray
    scale: FloatArray
    theta_rad: FloatArray
    offset_m: FloatArray


def segment_starts(
    n: int, samples_per_segment: int, recording_ids: FloatArray | None
) -> FloatArray:
    """Start index of every whole segment; segments never straddle two recordings."""
    if recording_ids is None:
        runs = [(0, n)]
    else:
        change = np.flatnonzero(recording_ids[1:] != recording_ids[:-1]) + 1
        edges = np.concatenate([[0], change, [n]])
        runs = list(itertools.pairwise(edges))
    starts = [np.arange(a, b - samples_per_segment + 1, samples_per_segment) for a, b in runs]
    return np.concatenate(starts).astype(np.intp)


def segment_similarities(
    human: FloatArray, robot: FloatArray, starts: FloatArray, samples_per_segment: int
) -> SegmentFits:
    """One proper similarity per segment, all at once.

    In the plane a proper similarity is multiplication by a complex number ``a = s e^{iθ}``,
    and Schönemann's least-squares solution reduces to ``a = Σ conj(h̃) r̃ / Σ |h̃|²`` over the
    centred points: the same optimum as :func:`~teleoplab.mapping.procrustes.fit_similarity`,
    vectorised over thousands of segments.
    """
    m = samples_per_segment
    sums = _segment_sums(human, robot, starts, m)
    sum_h, sum_r = sums[0] + 1j * sums[1], sums[2] + 1j * sums[3]
    power = sums[4] - (sum_h.real**2 + sum_h.imag**2) / m  # Σ |h̃|² over the segment
    cross = sums[5] + 1j * sums[6] - np.conj(sum_h) * sum_r / m  # Σ conj(h̃) r̃
    moving = power > m * MIN_SEGMENT_SPREAD_M**2
    a = cross[moving] / power[moving]
    centre_h, centre_r = _centre(human), _centre(robot)
    offset = (centre_r + sum_r[moving] / m) - a * (centre_h + sum_h[moving] / m)
    theta = np.angle(a)
    # keep the angles on one branch around their median, so a plane can be fitted through them
    theta = np.median(theta) + np.angle(np.exp(1j * (theta - np.median(theta))))
    return SegmentFits(
        first_xy_m=human[starts[moving]],
        scale=np.abs(a),
        theta_rad=theta,
        offset_m=np.column_stack([offset.real, offset.imag]),
    )


def _centre(xy: FloatArray) -> complex:
    return complex(xy[:, 0].mean(), xy[:, 1].mean())


def _segment_sums(human: FloatArray, robot: FloatArray, starts: FloatArray, m: int) -> FloatArray:
    """Per segment: Σh, Σr (x, y each), Σ|h|², Σ Re/Im conj(h) r, of the data centred on
    its mean (which keeps the centred sums below from cancelling) -> ``(7, n_segments)``.

    One :func:`numpy.add.reduceat` over contiguous rows instead of gathering a
    ``(segments, m)`` copy of the data: the same sums, five times faster on 10^6 samples.
    """
    hz, rz = _centre(human), _centre(robot)
    hx, hy = human[:, 0] - hz.real, human[:, 1] - hz.imag
    rx, ry = robot[:, 0] - rz.real, robot[:, 1] - rz.imag
    cols = np.zeros((7, len(human) + 1))  # a trailing zero column so every end is an index
    cols[0, :-1], cols[1, :-1], cols[2, :-1], cols[3, :-1] = hx, hy, rx, ry
    cols[4, :-1] = hx * hx + hy * hy
    cols[5, :-1] = hx * rx + hy * ry
    cols[6, :-1] = hx * ry - hy * rx
    bounds = np.column_stack([starts, starts + m]).ravel()
    return np.add.reduceat(cols, bounds, axis=1)[:, ::2]


def fit_planes(segs: SegmentFits) -> FloatArray:
    """Plane ``a x + b y + c`` per parameter over the segments' first points -> the 12-vector."""
    if len(segs.scale) < 3:
        raise FitError(
            f"variable similarity: only {len(segs.scale)} moving half-second segment(s); "
            "at least 3 are needed to fit the planes; record longer or move more"
        )
    design = np.column_stack([segs.first_xy_m, np.ones(len(segs.scale))])
    targets = np.column_stack([segs.scale, segs.theta_rad, segs.offset_m])
    coef, _res, rank, _sv = np.linalg.lstsq(design, targets, rcond=None)
    if rank < 3:
        raise FitError(
            "variable similarity: the segments start on one line, so the planes are "
            "undetermined; record motion that covers an area of the workspace"
        )
    return np.asarray(coef.T.ravel(), dtype=np.float64)  # (s, θ, γx, γy) × (a, b, c)


def fit_segments(
    human: FloatArray,
    robot: FloatArray,
    samples_per_segment: int,
    recording_ids: FloatArray | None = None,
) -> FloatArray:
    """The dissertation's segment-plane fit (2.4.4) -> the 12-vector."""
    starts = segment_starts(len(human), samples_per_segment, recording_ids)
    if len(starts) == 0:
        raise FitError(
            f"variable similarity: no whole {samples_per_segment}-sample segment in the data; "
            "record longer"
        )
    return fit_planes(segment_similarities(human, robot, starts, samples_per_segment))


__all__ = [
    "MIN_SEGMENT_SPREAD_M",
    "SegmentFits",
    "fit_planes",
    "fit_segments",
    "segment_similarities",
    "segment_starts",
]
