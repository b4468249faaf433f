"""Affine mapping (2.4.4–2.4.5): ``x_r = T x_h + γ`` with a free 2x2 ``T``, linear least squares."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleoplab.errors import FitError
from teleoplab.mapping._base import MotionMapping, _linear_map
from teleoplab.mapping.params import AffineParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray


class Affine(MotionMapping[AffineParams]):
    """Strain, shear, rotation, reflection and offset (2.4.4), by ``numpy.linalg.lstsq``."""

    name = "affine"
    params_type: ClassVar[type[MappingParams]] = AffineParams

    def min_samples(self) -> int:
        return 3

    def _fit_params(self, human: FloatArray, robot: FloatArray, **_: object) -> AffineParams:
        design = np.column_stack([human, np.ones(len(human))])
        coef, _res, rank, _sv = np.linalg.lstsq(design, robot, rcond=None)
        if rank < 3:
            raise FitError(
                "affine fit: the human motion lies on a line, so shear and strain across it are "
                "undetermined; record motion that covers an area (or fit a similarity)"
            )
        (a, c), (b, d), (gx, gy) = coef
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


__all__ = ["Affine"]
