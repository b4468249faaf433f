"""Fitting the thin-plate warp: centres from segments, smoothing by cross-validation.

Centres. A thin-plate spline has one centre per data point, and 57,600 samples (eight minutes
at 120 Hz) would make a dense 57,600² system. The matched streams are cut into the same
half-second segments as the variable similarity (2.4.4; never across two recordings); each
segment's mean human and robot positions are one pair, and the pairs are averaged again on a
square lattice of ``centre_spacing_m`` (a 2 cm cell holds every pass of the hand through it).
Averaging within a segment removes the tracking noise and the within-segment lag; the lattice
keeps the system to a few hundred centres however long the recording is.

Smoothing. ``smoothing`` of :class:`scipy.interpolate.RBFInterpolator` trades closeness to the
centres against bending energy (Wahba 1990, *Spline Models for Observational Data*, ch. 2). It
is chosen from a log grid by K-fold cross-validation over *segments* (whole segments are held
out, so neighbouring samples of one pass do not leak into their own test).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import RBFInterpolator

from teleoplab.errors import FitError
from teleoplab.mapping.vs_segments import segment_starts
from teleoplab.validation import FloatArray

KERNEL = "thin_plate_spline"
#: candidate smoothing values (RBFInterpolator's units: kernel units, m² for the TPS)
SMOOTHING_GRID = tuple(float(v) for v in np.logspace(-4, 0, 5))
CV_FOLDS = 5
#: fewest segments: two held out per fold
MIN_SEGMENTS = 2 * CV_FOLDS


@dataclass(frozen=True)
class Centres:
    """Segment means (one row per segment), and their lattice averages (the centres)."""

    segment_human_m: FloatArray
    segment_robot_m: FloatArray
    segment_fold: np.ndarray  # the cross-validation fold of each segment


def segment_means(
    human: FloatArray, robot: FloatArray, samples_per_segment: int, recording_ids: np.ndarray | None
) -> Centres:
    """Mean human and robot position of every whole segment; folds assigned round-robin."""
    starts = np.asarray(segment_starts(len(human), samples_per_segment, recording_ids), np.intp)
    if len(starts) < MIN_SEGMENTS:
        raise FitError(
            f"the warp needs {MIN_SEGMENTS} or more {samples_per_segment}-sample segments for "
            f"its cross-validation, got {len(starts)}; record longer"
        )
    index = starts[:, None] + np.arange(samples_per_segment)
    folds = np.arange(len(starts)) % CV_FOLDS
    return Centres(human[index].mean(axis=1), robot[index].mean(axis=1), folds)


def lattice_average(
    human: FloatArray, robot: FloatArray, spacing_m: float
) -> tuple[FloatArray, FloatArray]:
    """Average the pairs that fall in the same ``spacing_m`` square (deterministic order)."""
    cells = np.floor(human / spacing_m).astype(np.int64)
    _, label = np.unique(cells, axis=0, return_inverse=True)
    label = label.ravel()
    count = np.bincount(label).astype(float)
    mean = [np.bincount(label, weights=v) / count for v in (*human.T, *robot.T)]
    return np.column_stack(mean[:2]), np.column_stack(mean[2:])


def spline(centres_m: FloatArray, targets_m: FloatArray, smoothing: float) -> RBFInterpolator:
    """The smoothing thin-plate spline (Duchon 1977; Bookstein 1989) through the centres."""
    return RBFInterpolator(centres_m, targets_m, smoothing=smoothing, kernel=KERNEL, degree=1)


def effective_dof(centres_m: FloatArray, smoothing: float) -> float:
    """Trace of the smoother matrix (Hastie & Tibshirani 1990, *Generalized Additive Models*,
    3.5): how many numbers the smoothing spline effectively fits per coordinate (3 for an
    affine map at λ → ∞, one per centre at λ = 0). Column k of the smoother is the spline of
    the k-th unit vector evaluated at the centres."""
    n = len(centres_m)
    smoother = spline(centres_m, np.eye(n), smoothing)(centres_m)
    return float(np.trace(smoother))


def cross_validate(
    segments: Centres, spacing_m: float, grid: Sequence[float] = SMOOTHING_GRID
) -> tuple[float, dict[float, float]]:
    """The smoothing of ``grid`` with the least mean squared held-out error [m²] (over whole
    segments, K-fold), and every candidate's error."""
    total = dict.fromkeys(grid, 0.0)
    n = 0
    for k in range(CV_FOLDS):
        test = segments.segment_fold == k
        c, t = lattice_average(
            segments.segment_human_m[~test], segments.segment_robot_m[~test], spacing_m
        )
        if len(c) < 4:
            continue
        held_h, held_r = segments.segment_human_m[test], segments.segment_robot_m[test]
        n += len(held_h)
        for lam in grid:
            total[lam] += float(((spline(c, t, lam)(held_h) - held_r) ** 2).sum())
    errors = {lam: v / max(n, 1) for lam, v in total.items()}
    best = min(errors, key=lambda lam: (errors[lam], -lam))  # ties: the smoother one
    return best, errors


__all__ = [
    "CV_FOLDS",
    "KERNEL",
    "SMOOTHING_GRID",
    "Centres",
    "cross_validate",
    "effective_dof",
    "lattice_average",
    "segment_means",
    "spline",
]  # fmt: skip
