"""Similarity mapping (2.4.2–2.4.3): ``x_r = s T x_h + γ``, fitted by Schönemann's method."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from teleoplab.mapping._base import MotionMapping, _linear_map
from teleoplab.mapping.params import SimilarityParams
from teleoplab.mapping.procrustes import fit_similarity
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray


class Similarity(MotionMapping[SimilarityParams]):
    """Uniform scale, rotation and offset (2.4.2), least squares after Schönemann [88].

    Parameters
    ----------
    allow_reflection:
        ``False`` (default) keeps ``T`` a proper rotation; ``True`` lets the fit mirror the
        motion when that fits better (a mapping an operator would rarely want).
    """

    name = "similarity"
    params_type: ClassVar[type[MappingParams]] = SimilarityParams
    fixed_params = frozenset({"reflection"})  # a setting, not a fitted number

    def __init__(self, allow_reflection: bool = False) -> None:
        self.allow_reflection = bool(allow_reflection)

    def get_settings(self) -> dict[str, object]:
        return {"allow_reflection": self.allow_reflection}

    def min_samples(self) -> int:
        return 2

    def _fit_params(self, human: FloatArray, robot: FloatArray, **_: object) -> SimilarityParams:
        fit = fit_similarity(human, robot, allow_reflection=self.allow_reflection)
        return SimilarityParams(
            fit.scale,
            fit.theta_rad,
            float(fit.offset_m[0]),
            float(fit.offset_m[1]),
            reflection=fit.reflection,
        )

    @staticmethod
    def matrix(p: SimilarityParams) -> FloatArray:
        """``s T`` as a 2x2 array (``T`` includes the reflection ``diag(1, -1)`` if any)."""
        c, s = math.cos(p.theta_rad), math.sin(p.theta_rad)
        T = np.array([[c, -s], [s, c]])
        if p.reflection:
            T = T @ np.diag([1.0, -1.0])
        sT: FloatArray = p.scale * T
        return sT

    def _transform_array(self, p: SimilarityParams, xy: FloatArray) -> FloatArray:
        return _linear_map(self.matrix(p), (p.offset_x_m, p.offset_y_m), xy)

    def _point(self, p: SimilarityParams, x: float, y: float) -> tuple[float, float]:
        if p.reflection:
            y = -y
        c, s = p.scale * math.cos(p.theta_rad), p.scale * math.sin(p.theta_rad)
        return c * x - s * y + p.offset_x_m, s * x + c * y + p.offset_y_m

    def _jacobian_array(self, p: SimilarityParams, xy: FloatArray) -> FloatArray:
        return np.broadcast_to(self.matrix(p), (len(xy), 2, 2)).copy()


__all__ = ["Similarity"]
