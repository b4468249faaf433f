"""Variable similarity in 3-D (6.2: the dissertation's next step beyond the plane of 2.4.4).

``x_r = s(x_h) R(r(x_h)) x_h + γ(x_h)``: the planar model of eq. 2.4.6 with the rotation angle
θ replaced by a rotation vector ``r`` (axis times angle), and each of s, r's three components
and γ's three an affine function of the hand position (x, y, z): 28 numbers
(:class:`~teleoplab.mapping.params.VariableSimilarity3DParams`). Fitted as in the plane
(2.4.4): per half-second segment a similarity (Umeyama), planes over the segments
(:mod:`~teleoplab.mapping.vs3_segments`), then all numbers jointly by nonlinear least squares
(:mod:`~teleoplab.mapping.vs3_refine`). On a planar recording (z = 0) the fit is the planar
fit: r = (0, 0, θ), no z slopes.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import FitError
from teleoplab.mapping import vs3_field
from teleoplab.mapping._base import MotionMapping3D
from teleoplab.mapping._threads import single_blas_thread
from teleoplab.mapping.geometry3d import check_folds_3d
from teleoplab.mapping.params import VariableSimilarity3DParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.mapping.variable_similarity import VariableSimilaritySettings
from teleoplab.mapping.vs3_refine import refine3
from teleoplab.mapping.vs3_segments import N_FIELDS, Features, fit_segments3
from teleoplab.validation import FloatArray


class VariableSimilarity3D(VariableSimilaritySettings, MotionMapping3D[VariableSimilarity3DParams]):
    """Position-dependent scale, rotation and offset in 3-D, 28 parameters (2.4.4, 6.2).

    The settings are :class:`~teleoplab.mapping.VariableSimilarity`'s; folding is checked on
    the half-ball of radius ``workspace_radius_m`` in front of the shoulder
    (:func:`~teleoplab.mapping.geometry3d.check_folds_3d`: the sign of the Jacobian
    determinant), by default the farthest human sample from the shoulder.
    """

    params_type: ClassVar[type[MappingParams]] = VariableSimilarity3DParams

    def _fit_params(
        self,
        human: FloatArray,
        robot: FloatArray,
        *,
        recording_ids: ArrayLike | None = None,
        **_: object,
    ) -> VariableSimilarity3DParams:
        ids = self.recording_labels(recording_ids, len(human))
        with single_blas_thread():
            features = Features.of(human)
            start = fit_segments3(human, robot, self.samples_per_segment, features, ids)
            segments = features.to_xyz(start.reshape(N_FIELDS, features.n)).ravel()
            refinement = (
                refine3(human, robot, start, features, max_step=self.thinning_step)
                if self.method == "refined"
                else None
            )
            p, refinement = self.accepted(segments, refinement)
            params = VariableSimilarity3DParams.from_vector(p)
            self._refuse_fold(params, human)
        self.segment_params_ = VariableSimilarity3DParams.from_vector(segments)
        if refinement is not None:
            self.refinement_ = refinement
        else:
            self.__dict__.pop("refinement_", None)
        return params

    def _refuse_fold(self, params: VariableSimilarity3DParams, human: FloatArray) -> None:
        radius = self.workspace_radius_m or float(np.max(np.linalg.norm(human, axis=1)))
        if self.allow_fold:
            return
        check = check_folds_3d(VariableSimilarity3D.from_params(params), radius)
        if not check.bijective:
            raise FitError(
                f"the fitted 3-D variable similarity folds the {radius:.2f} m workspace "
                f"({check.reason()}), so the robot could go where the operator cannot undo; "
                "record more varied motion, or pass allow_fold=True (--allow-fold) to accept it"
            )

    def _transform_array(self, p: VariableSimilarity3DParams, xyz: FloatArray) -> FloatArray:
        return vs3_field.field(self._vector(p), xyz)

    def _vector(self, p: VariableSimilarity3DParams) -> FloatArray:
        cached = self.__dict__.get("_vector_of")
        if cached is None or cached[0] is not p:
            cached = (p, np.asarray(p.as_vector()))
            self.__dict__["_vector_of"] = cached
        vector: FloatArray = cached[1]
        return vector

    def _point(
        self, p: VariableSimilarity3DParams, x: float, y: float, z: float
    ) -> tuple[float, float, float]:
        s = p.s_x_per_m * x + p.s_y_per_m * y + p.s_z_per_m * z + p.s_c
        rx = p.rx_x_rad_per_m * x + p.rx_y_rad_per_m * y + p.rx_z_rad_per_m * z + p.rx_c_rad
        ry = p.ry_x_rad_per_m * x + p.ry_y_rad_per_m * y + p.ry_z_rad_per_m * z + p.ry_c_rad
        rz = p.rz_x_rad_per_m * x + p.rz_y_rad_per_m * y + p.rz_z_rad_per_m * z + p.rz_c_rad
        # Rodrigues: R x = x cos θ + (r × x) sin θ/θ + r (r·x)(1 - cos θ)/θ²
        theta = math.sqrt(rx * rx + ry * ry + rz * rz)
        if theta > 1e-8:
            a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / (theta * theta)
        else:  # the series: exact to double precision below 1e-8 rad
            a, b = 1.0, 0.5
        c = math.cos(theta)
        k = b * (rx * x + ry * y + rz * z)
        wx = c * x + a * (ry * z - rz * y) + k * rx
        wy = c * y + a * (rz * x - rx * z) + k * ry
        wz = c * z + a * (rx * y - ry * x) + k * rz
        return (
            s * wx + p.gx_x * x + p.gx_y * y + p.gx_z * z + p.gx_c_m,
            s * wy + p.gy_x * x + p.gy_y * y + p.gy_z * z + p.gy_c_m,
            s * wz + p.gz_x * x + p.gz_y * y + p.gz_z * z + p.gz_c_m,
        )

    def _jacobian_array(self, p: VariableSimilarity3DParams, xyz: FloatArray) -> FloatArray:
        return vs3_field.jacobian_xyz(self._vector(p), xyz)


__all__ = ["VariableSimilarity3D"]
