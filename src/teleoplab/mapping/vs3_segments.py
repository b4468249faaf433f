"""The segment-plane fit of the 3-D variable similarity (2.4.4 lifted to 3-D, 6.2).

As in the plane (:mod:`teleoplab.mapping.vs_segments`): cut the matched streams into
half-second segments that never straddle two recordings, fit a proper similarity to each
(Umeyama, :func:`~teleoplab.mapping.procrustes.fit_similarities`, all segments in one batched
SVD), and fit each of s, the rotation vector's three components and γ's three as an affine
function over the segments' first human points.

The planes are fitted over :class:`Features` of the hand position: its coordinates along the
directions the human motion spans, centred on its mean. For motion that fills a volume these
are x, y, z (rotated, which changes nothing in the fitted planes); for a planar recording only
the two in-plane directions, so the slopes across the plane, which the data cannot determine,
are zero (the minimum-norm solution) and a planar recording fitted in 3-D is the planar fit.
Rotation vectors are taken on their principal branch (angles up to π): mapping rotations are
tens of degrees at most (Table 3.1: |θ| < 0.5 rad over the workspace).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.errors import FitError
from teleoplab.mapping.procrustes import fit_similarities
from teleoplab.mapping.vs_segments import MIN_SEGMENT_SPREAD_M, segment_starts
from teleoplab.validation import FloatArray

#: a direction along which the human hand moves less than this (standard deviation) [m] is
#: not spanned: 1 mm, the motion-capture noise of 3.2.2, below which no slope can be fitted
MIN_SPAN_STD_M = 1e-3
#: the seven fields (s, r_x, r_y, r_z, γ_x, γ_y, γ_z), each a plane over the features
N_FIELDS = 7


@dataclass(frozen=True)
class Features:
    """``φ(x) = (Bᵀ(x - x̄), 1)``: the hand position along the spanned directions ``B``
    (3 × k, k = 3 for a volume, 2 for a plane), centred on ``x̄``, and a constant."""

    mean_m: FloatArray
    basis: FloatArray

    @classmethod
    def of(cls, human: FloatArray) -> Features:
        mean = np.array([human[:, k].mean() for k in range(3)])
        _u, sv, vt = np.linalg.svd(human - mean, full_matrices=False)
        keep = sv / np.sqrt(len(human)) > MIN_SPAN_STD_M
        if keep.sum() < 2:
            raise FitError(
                "variable similarity in 3-D: the human motion lies on a line; record motion "
                "that covers a plane or, for every slope, a volume"
            )
        return cls(mean, vt[keep].T)

    @property
    def n(self) -> int:
        """Features per sample (spanned directions + the constant)."""
        return int(self.basis.shape[1]) + 1

    def phi(self, xyz: FloatArray) -> FloatArray:
        """``(k + 1, n)`` features of ``(n, 3)`` points (contiguous rows)."""
        out = np.ones((self.n, len(xyz)))
        out[:-1] = self.basis.T @ (xyz - self.mean_m).T
        return out

    def to_xyz(self, coef: FloatArray) -> FloatArray:
        """Planes over the features ``(m, k + 1)`` as planes over (x, y, z, 1) ``(m, 4)``."""
        slopes = coef[:, :-1] @ self.basis.T
        const = coef[:, -1] - slopes @ self.mean_m
        return np.column_stack([slopes, const])


def fit_segments3(
    human: FloatArray,
    robot: FloatArray,
    samples_per_segment: int,
    features: Features,
    recording_ids: FloatArray | None = None,
) -> FloatArray:
    """The segment-plane fit -> the seven planes over the features, ``(7 (k + 1),)``."""
    m = samples_per_segment
    starts = np.asarray(segment_starts(len(human), m, recording_ids), dtype=np.intp)
    if len(starts) == 0:
        raise FitError(
            f"variable similarity: no whole {m}-sample segment in the data; record longer"
        )
    index = starts[:, None] + np.arange(m)
    scale, rotation, offset, spread = fit_similarities(human[index], robot[index])
    moving = spread > m * MIN_SEGMENT_SPREAD_M**2
    if moving.sum() < features.n:
        raise FitError(
            f"variable similarity: only {int(moving.sum())} moving half-second segment(s); "
            f"at least {features.n} are needed to fit the planes; record longer or move more"
        )
    rotvec = Rotation.from_matrix(rotation[moving]).as_rotvec()
    targets = np.column_stack([scale[moving], rotvec, offset[moving]])
    design = features.phi(human[starts[moving]]).T
    coef, _res, rank, _sv = np.linalg.lstsq(design, targets, rcond=None)
    if rank < features.n:
        raise FitError(
            "variable similarity: the segments start on a line (or, for a volume, in a plane), "
            "so the planes are undetermined; record motion that covers more of the workspace"
        )
    return np.asarray(coef.T.ravel(), dtype=np.float64)


__all__ = ["MIN_SPAN_STD_M", "N_FIELDS", "Features", "fit_segments3"]
