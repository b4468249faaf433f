"""Least-squares similarity between two point sets: Schönemann's closed form (2.4.2), in the
plane and in 3-D.

Schönemann & Carroll (1970) solve ``min ||R - (s H Tᵀ + 1 γᵀ)||²`` over an orthogonal ``T``
through the SVD of the centred cross-covariance; Umeyama (1991) added the sign correction that
keeps ``T`` a proper rotation, in any dimension. numpy's SVD does the numerics; only these few
lines of algebra are written here because no scipy routine returns scale, rotation *and* offset
together: ``scipy.spatial.procrustes`` standardises both sets, ``orthogonal_procrustes`` has
no scale, and ``scipy.spatial.transform.Rotation.align_vectors`` (Kabsch) returns the rotation
only, for vectors it does not centre (the 3-D tests compare the rotation with it).
:func:`fit_similarities` is the same solution for many small point sets at once (the 3-D
variable similarity's segments, 2.4.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from teleoplab.errors import FitError
from teleoplab.validation import FloatArray


@dataclass(frozen=True)
class SimilarityFit:
    scale: float
    rotation: FloatArray  # d x d orthogonal, det +1 (or -1 with a reflection)
    offset_m: FloatArray  # (d,)

    @property
    def reflection(self) -> bool:
        return bool(np.linalg.det(self.rotation) < 0)

    @property
    def theta_rad(self) -> float:
        """Rotation angle of ``T`` (for a reflection, of ``T·diag(1, -1)``)."""
        R = self.rotation @ np.diag([1.0, -1.0]) if self.reflection else self.rotation
        return math.atan2(R[1, 0], R[0, 0])


def _mean_xy(xy: FloatArray) -> FloatArray:
    # column by column (see mapping._base.mean_xy)
    return np.array([xy[:, k].mean() for k in range(xy.shape[1])])


def _flip_last(d: int) -> FloatArray:
    """``diag(1, ..., 1, -1)``: Umeyama's correction, and the reflection of a mapping."""
    D = np.eye(d)
    D[-1, -1] = -1.0
    return D


def fit_similarity(
    human: FloatArray, robot: FloatArray, *, allow_reflection: bool
) -> SimilarityFit:
    """Best similarity ``robot ≈ s T human + γ`` in the least-squares sense, for ``(n, d)``
    points (d = 2 or 3). Points on a plane in 3-D still give one rotation (Umeyama: the
    solution is unique when the cross-covariance has rank d - 1 or more)."""
    mean_h, mean_r = _mean_xy(human), _mean_xy(robot)
    Hc, Rc = human - mean_h, robot - mean_r
    var_h = float((Hc**2).sum())
    if var_h <= 0.0:
        raise FitError("similarity fit: the human points do not move")
    U, S, Vt = np.linalg.svd(Rc.T @ Hc)
    # Umeyama's correction: flip the weakest axis when the best orthogonal T is a reflection.
    proper = np.linalg.det(U @ Vt) >= 0
    d = human.shape[1]
    D = np.eye(d) if allow_reflection or proper else _flip_last(d)
    rotation = U @ D @ Vt
    scale = float((S * np.diag(D)).sum() / var_h)
    offset = mean_r - scale * rotation @ mean_h
    return SimilarityFit(scale, rotation, offset)


def fit_similarities(human: FloatArray, robot: FloatArray) -> tuple[FloatArray, ...]:
    """Proper similarities of many point sets at once: ``(m, k, d)`` human and robot points
    (m sets of k points) -> scale ``(m,)``, rotation ``(m, d, d)``, offset ``(m, d)``, and the
    human spread ``Σ|h̃|²`` ``(m,)`` [m²] (zero for a set that does not move).

    :func:`fit_similarity` with ``allow_reflection=False``, one batched SVD for all sets.
    """
    mean_h, mean_r = human.mean(axis=1), robot.mean(axis=1)
    Hc, Rc = human - mean_h[:, None, :], robot - mean_r[:, None, :]
    var_h = np.einsum("mkd,mkd->m", Hc, Hc)
    U, S, Vt = np.linalg.svd(np.einsum("mki,mkj->mij", Rc, Hc))
    sign = np.sign(np.linalg.det(U) * np.linalg.det(Vt))
    sign[sign == 0] = 1.0
    U[:, :, -1] *= sign[:, None]  # U D with D = diag(1, ..., 1, sign)
    S[:, -1] *= sign
    rotation = U @ Vt
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = S.sum(axis=1) / var_h
    offset = mean_r - scale[:, None] * np.einsum("mij,mj->mi", rotation, mean_h)
    return scale, rotation, offset, var_h


__all__ = ["SimilarityFit", "fit_similarities", "fit_similarity"]
