"""Affine mapping (2.4.4–2.4.5): ``x_r = T x_h + γ`` with a free ``T``, linear least squares;
2x2 in the plane (:class:`Affine`), 3x3 in 3-D (:class:`Affine3D`, 6.2)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleoplab.errors import FitError
from teleoplab.mapping._base import MotionMapping, MotionMapping3D, _linear_map
from teleoplab.mapping.params import Affine3DParams, AffineParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray


def fit_affine(human: FloatArray, robot: FloatArray) -> FloatArray:
    """``[Tᵀ; γᵀ]`` ``(d + 1, d)`` of the least-squares affine map, by ``numpy.linalg.lstsq``;
    :class:`FitError` when the human motion does not span the space (a line in the plane, a
    plane in 3-D), where strain across it is undetermined."""
    d = human.shape[1]
    design = np.column_stack([human, np.ones(len(human))])
    coef, _res, rank, _sv = np.linalg.lstsq(design, robot, rcond=None)
    if rank < d + 1:
        flat = "on a line" if d == 2 else "in a plane (or on a line)"
        fill = "covers an area" if d == 2 else "fills a volume"
        raise FitError(
            f"affine fit: the human motion lies {flat}, so shear and strain across it are "
            f"undetermined; record motion that {fill} (or fit a similarity)"
        )
    return np.asarray(coef, dtype=np.float64)


class Affine(MotionMapping[AffineParams]):
    """Strain, shear, rotation, reflection and offset (2.4.4), by ``numpy.linalg.lstsq``."""

    name = "affine"
    params_type: ClassVar[type[MappingParams]] = AffineParams

    def min_samples(self) -> int:
        return 3

    def _fit_params(self, human: FloatArray, robot: FloatArray, **_: object) -> AffineParams:
        (a, c), (b, d), (gx, gy) = fit_affine(human, robot)
        return AffineParams(float(a), float(b), float(c), float(d), float(gx), float(gy))

    @staticmethod
    def matrix(p: AffineParams) -> FloatArray:
        return np.array([[p.a, p.b], [p.c, p.d]])

    def _transform_array(self, p: AffineParams, xy: FloatArray) -> FloatArray:
        return _linear_map(self.matrix(p), (p.offset_x_m, p.offset_y_m), xy)

    def _point(self, p: AffineParams, x: float, y: float) -> tuple[float, float]:
        return p.a * x + p.b * y + p.offset_x_m, p.c * x + p.d * y + p.offset_y_m

    def _jacobian_array(self, p: AffineParams, xy: FloatArray) -> FloatArray:
        return np.broadcast_to(self.matrix(p), (len(xy), 2, 2)).copy()


class Affine3D(MotionMapping3D[Affine3DParams]):
    """:class:`Affine` in 3-D (6.2): a free 3x3 ``T`` and offset, twelve numbers."""

    name = "affine"
    params_type: ClassVar[type[MappingParams]] = Affine3DParams

    def min_samples(self) -> int:
        return 4

    def _fit_params(self, human: FloatArray, robot: FloatArray, **_: object) -> Affine3DParams:
        coef = fit_affine(human, robot)
        t, g = [float(v) for v in coef[:3].T.ravel()], [float(v) for v in coef[3]]
        return Affine3DParams(
            t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[8], g[0], g[1], g[2]
        )

    @staticmethod
    def matrix(p: Affine3DParams) -> FloatArray:
        return np.array(p.matrix_rows())

    def _transform_array(self, p: Affine3DParams, xyz: FloatArray) -> FloatArray:
        return _linear_map(self.matrix(p), (p.offset_x_m, p.offset_y_m, p.offset_z_m), xyz)

    def _point(self, p: Affine3DParams, x: float, y: float, z: float) -> tuple[float, float, float]:
        return (
            p.t_xx * x + p.t_xy * y + p.t_xz * z + p.offset_x_m,
            p.t_yx * x + p.t_yy * y + p.t_yz * z + p.offset_y_m,
            p.t_zx * x + p.t_zy * y + p.t_zz * z + p.offset_z_m,
        )

    def _jacobian_array(self, p: Affine3DParams, xyz: FloatArray) -> FloatArray:
        return np.broadcast_to(self.matrix(p), (len(xyz), 3, 3)).copy()


__all__ = ["Affine", "Affine3D", "fit_affine"]
