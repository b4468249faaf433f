"""Similarity mapping (2.4.2–2.4.3): ``x_r = s T x_h + γ``, fitted by Schönemann's method,
in the plane (:class:`Similarity`) and in 3-D (:class:`Similarity3D`, 6.2: Umeyama's form of
the same least-squares solution, :mod:`teleoplab.mapping.procrustes`)."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.mapping._base import MotionMapping, MotionMapping3D, _linear_map
from teleoplab.mapping.params import Similarity3DParams, SimilarityParams
from teleoplab.mapping.procrustes import fit_similarity
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray


class _Reflection:
    """The setting the planar and the 3-D similarity share."""

    name: ClassVar[str] = "similarity"
    fixed_params: ClassVar[frozenset[str]] = frozenset({"reflection"})  # a setting, not fitted

    def __init__(self, allow_reflection: bool = False) -> None:
        self.allow_reflection = bool(allow_reflection)

    def get_settings(self) -> dict[str, object]:
        return {"allow_reflection": self.allow_reflection}

    def min_samples(self) -> int:
        return 2


class Similarity(_Reflection, MotionMapping[SimilarityParams]):
    """Uniform scale, rotation and offset (2.4.2), least squares after Schönemann [88].

    Parameters
    ----------
    allow_reflection:
        ``False`` (default) keeps ``T`` a proper rotation; ``True`` lets the fit mirror the
        motion when that fits better (a mapping an operator would rarely want).
    """

    params_type: ClassVar[type[MappingParams]] = SimilarityParams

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


#: y flipped before rotating: a planar reflection (``diag(1, -1)``) lifted to 3-D
_FLIP_Y = np.diag([1.0, -1.0, 1.0])


class Similarity3D(_Reflection, MotionMapping3D[Similarity3DParams]):
    """:class:`Similarity` in 3-D (6.2): scale, a rotation about any axis (kept as its rotation
    vector) and offset, by the same least-squares solution (Umeyama 1991).

    Parameters
    ----------
    allow_reflection:
        As for :class:`Similarity`; a reflection is stored as the rotation of
        ``T diag(1, -1, 1)``.
    """

    params_type: ClassVar[type[MappingParams]] = Similarity3DParams

    def _fit_params(self, human: FloatArray, robot: FloatArray, **_: object) -> Similarity3DParams:
        fit = fit_similarity(human, robot, allow_reflection=self.allow_reflection)
        T = fit.rotation @ _FLIP_Y if fit.reflection else fit.rotation
        rx, ry, rz = Rotation.from_matrix(T).as_rotvec()
        (gx, gy, gz) = fit.offset_m
        return Similarity3DParams(
            fit.scale, float(rx), float(ry), float(rz), float(gx), float(gy), float(gz),
            reflection=fit.reflection,
        )  # fmt: skip

    @staticmethod
    def matrix(p: Similarity3DParams) -> FloatArray:
        """``s T`` as a 3x3 array (``T`` includes the reflection ``diag(1, -1, 1)`` if any)."""
        T = Rotation.from_rotvec([p.rot_x_rad, p.rot_y_rad, p.rot_z_rad]).as_matrix()
        if p.reflection:
            T = T @ _FLIP_Y
        sT: FloatArray = p.scale * T
        return sT

    def _transform_array(self, p: Similarity3DParams, xyz: FloatArray) -> FloatArray:
        return _linear_map(self.matrix(p), (p.offset_x_m, p.offset_y_m, p.offset_z_m), xyz)

    def _point(
        self, p: Similarity3DParams, x: float, y: float, z: float
    ) -> tuple[float, float, float]:
        return _matrix_point(self._cached_matrix(p), (p.offset_x_m, p.offset_y_m, p.offset_z_m),
                             x, y, z)  # fmt: skip

    def _cached_matrix(self, p: Similarity3DParams) -> tuple[tuple[float, ...], ...]:
        """``s T`` as nested floats, made once per parameter record (the 1 kHz path)."""
        cached = self.__dict__.get("_matrix_of")
        if cached is None or cached[0] is not p:
            cached = (p, tuple(tuple(float(v) for v in row) for row in self.matrix(p)))
            self.__dict__["_matrix_of"] = cached
        rows: tuple[tuple[float, ...], ...] = cached[1]
        return rows

    def _jacobian_array(self, p: Similarity3DParams, xyz: FloatArray) -> FloatArray:
        return np.broadcast_to(self.matrix(p), (len(xyz), 3, 3)).copy()


def _matrix_point(
    M: tuple[tuple[float, ...], ...], g: tuple[float, float, float], x: float, y: float, z: float
) -> tuple[float, float, float]:
    """``M (x, y, z) + g`` for a 3x3 ``M`` of floats, written out (no array)."""
    (a, b, c), (d, e, f), (h, i, j) = M
    return (
        a * x + b * y + c * z + g[0],
        d * x + e * y + f * z + g[1],
        h * x + i * y + j * z + g[2],
    )


__all__ = ["Similarity", "Similarity3D"]
