"""Geometry of a 3-D mapping over the human workspace (3.5 lifted to 3-D, 6.2).

The 3-D human workspace is the half-ball of radius arm length ``L`` in front of the shoulder
(:func:`~teleoplab.mapping.workspace.half_ball_grid`; its z = 0 section is 3.4's semicircle).
:func:`analyze3d` reports, from the mapping's Jacobian ``J`` on a grid of it:

- ``volume_scale``: mapped volume over the workspace's volume, ``∫|det J| dV / V`` (eq. 3.5.1
  with volumes; the image's volume when the mapping does not fold), as the mean of ``|det J|``
  over the grid's equal cells;
- a **fold-over check**: the sign of ``det J`` over the workspace. A sign change means the
  mapping turns space inside out somewhere, so two hand positions reach one robot position
  (3.5's requirement that a mapping be one-to-one). One sign everywhere is necessary, not
  sufficient: the planar check (:mod:`~teleoplab.mapping.bijectivity`) also tests that the
  mapped boundary does not cross itself, which has no cheap 3-D counterpart;
- the **rotation** of the mapping: the rotation factor of ``J`` (its polar decomposition
  ``J = R P``, from the SVD), as an angle about some axis, its mean and largest over the
  workspace (for a similarity, its one rotation; for a planar mapping, 3.5's local rotation).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from teleoplab.mapping.bijectivity import FoldCheck
from teleoplab.mapping.protocol import SpatialMapping
from teleoplab.mapping.workspace import half_ball_grid
from teleoplab.validation import FloatArray, check_positive

#: grid cells per arm length along each axis: a 0.65 m arm gets 4 cm cells, ~8,600 of them in
#: the half-ball (the planar check uses 60 per radius, ~5,600 cells on the semicircle)
CELLS_PER_RADIUS = 16


@dataclass(frozen=True)
class GeometryReport3D:
    arm_length_m: float
    volume_scale: float
    bijective: bool
    jacobian_det_min: float
    jacobian_det_max: float
    rotation_mean_deg: float
    rotation_max_deg: float

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


def workspace_jacobians(
    mapping: SpatialMapping, radius_m: float, step_m: float | None = None
) -> tuple[FloatArray, float]:
    """``J`` ``(n, 3, 3)`` on the half-ball grid of ``radius_m``, and a cell's volume [m³]."""
    radius = check_positive(radius_m, "arm length [m]")
    grid, cell = half_ball_grid(radius, step_m or radius / CELLS_PER_RADIUS)
    return mapping.jacobian(grid), cell


def check_folds_3d(
    mapping: SpatialMapping, radius_m: float, *, step_m: float | None = None
) -> FoldCheck:
    """The sign of ``det J`` over the half-ball workspace of ``radius_m`` (see the module)."""
    J, _cell = workspace_jacobians(mapping, radius_m, step_m)
    return fold_check_of(np.linalg.det(J))


def fold_check_of(det: FloatArray) -> FoldCheck:
    det_min, det_max = float(det.min()), float(det.max())
    return FoldCheck(det_min > 0 or det_max < 0, det_min, det_max, 0)


def rotation_angles_rad(J: FloatArray) -> FloatArray:
    """Angle of the rotation factor of each ``J`` (``(n, 3, 3)``): ``R = U Vᵀ`` from the SVD,
    with the weakest axis flipped where ``det J < 0`` (the proper rotation nearest ``J``)."""
    U, _S, Vt = np.linalg.svd(J)
    flip = np.linalg.det(U) * np.linalg.det(Vt) < 0
    U[flip, :, -1] *= -1.0
    R = U @ Vt
    cos = (np.trace(R, axis1=1, axis2=2) - 1.0) / 2.0
    angle: FloatArray = np.arccos(np.clip(cos, -1.0, 1.0))
    return angle


def analyze3d(
    mapping: SpatialMapping, arm_length_m: float, *, step_m: float | None = None
) -> GeometryReport3D:
    """Volume scale, fold check and rotation of ``mapping`` over the half-ball of a human arm
    length [m]."""
    L = check_positive(arm_length_m, "arm length [m]")
    J, _cell = workspace_jacobians(mapping, L, step_m)
    det = np.linalg.det(J)
    folds = fold_check_of(det)
    angles = np.degrees(rotation_angles_rad(J))
    return GeometryReport3D(
        arm_length_m=L,
        volume_scale=float(np.abs(det).mean()),
        bijective=folds.bijective,
        jacobian_det_min=folds.det_min,
        jacobian_det_max=folds.det_max,
        rotation_mean_deg=float(angles.mean()),
        rotation_max_deg=float(angles.max()),
    )


__all__ = [
    "GeometryReport3D",
    "analyze3d",
    "check_folds_3d",
    "fold_check_of",
    "rotation_angles_rad",
    "workspace_jacobians",
]
