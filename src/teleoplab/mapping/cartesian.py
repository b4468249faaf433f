"""Cartesian scaling, the traditional mapping (2.4.1): ``x_r = s x_h + γ``.

``s`` is the robot's arm length over the human's, and ``γ`` the vector from the mean of the
scaled human positions to the mean of the robot positions. Nothing else is learned. The same
fit in the plane (:class:`CartesianScaling`) and in 3-D (:class:`CartesianScaling3D`, 6.2).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.mapping._base import MotionMapping, MotionMapping3D, mean_rows, mean_xy
from teleoplab.mapping.params import CartesianScaling3DParams, CartesianScalingParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray, check_positive


class _ArmLengths:
    """The settings and the fit shared by the planar and the 3-D Cartesian scaling."""

    name: ClassVar[str] = "cartesian"
    fit_keywords: ClassVar[frozenset[str]] = frozenset({"arm_lengths_m"})
    fixed_params: ClassVar[frozenset[str]] = frozenset(
        {"scale", "human_arm_length_m", "robot_arm_length_m"}
    )

    def __init__(
        self, human_arm_length_m: float | None = None, robot_arm_length_m: float | None = None
    ) -> None:
        self.human_arm_length_m = _optional_length(human_arm_length_m, "human_arm_length_m")
        self.robot_arm_length_m = _optional_length(robot_arm_length_m, "robot_arm_length_m")

    def get_settings(self) -> dict[str, object]:
        return {
            "human_arm_length_m": self.human_arm_length_m,
            "robot_arm_length_m": self.robot_arm_length_m,
        }

    def min_samples(self) -> int:
        return 1

    def _scale_offset(
        self, human: FloatArray, robot: FloatArray, arm_lengths_m: tuple[float, float] | None
    ) -> tuple[float, FloatArray, float, float]:
        """(s, γ, human arm length, robot arm length) of 2.4.1."""
        h_len, r_len = arm_lengths_m or (self.human_arm_length_m, self.robot_arm_length_m)
        if h_len is None or r_len is None:
            raise ConfigError(
                "Cartesian scaling needs the human's and the robot's arm lengths; pass "
                "CartesianScaling(human_arm_length_m=..., robot_arm_length_m=...) or "
                "--arm-lengths H,R"
            )
        h_len = check_positive(h_len, "human arm length [m]")
        r_len = check_positive(r_len, "robot arm length [m]")
        scale = r_len / h_len
        mean = mean_xy if human.shape[1] == 2 else mean_rows
        return scale, mean(robot) - scale * mean(human), h_len, r_len


class CartesianScaling(_ArmLengths, MotionMapping[CartesianScalingParams]):
    """Uniform scaling by robot/human arm length plus the offset between means (2.4.1).

    Parameters
    ----------
    human_arm_length_m, robot_arm_length_m:
        Arm lengths in [m] (shoulder to hand, arm straight; 3.3.1). May instead be given to
        :meth:`fit` as ``arm_lengths_m=(human, robot)``.
    """

    params_type: ClassVar[type[MappingParams]] = CartesianScalingParams

    def _fit_params(
        self,
        human: FloatArray,
        robot: FloatArray,
        *,
        arm_lengths_m: tuple[float, float] | None = None,
        **_: object,
    ) -> CartesianScalingParams:
        scale, offset, h_len, r_len = self._scale_offset(human, robot, arm_lengths_m)
        return CartesianScalingParams(scale, float(offset[0]), float(offset[1]), h_len, r_len)

    def _transform_array(self, p: CartesianScalingParams, xy: FloatArray) -> FloatArray:
        out: FloatArray = xy * p.scale + np.array([p.offset_x_m, p.offset_y_m])
        return out

    def _point(self, p: CartesianScalingParams, x: float, y: float) -> tuple[float, float]:
        return p.scale * x + p.offset_x_m, p.scale * y + p.offset_y_m

    def _jacobian_array(self, p: CartesianScalingParams, xy: FloatArray) -> FloatArray:
        return np.broadcast_to(np.eye(2) * p.scale, (len(xy), 2, 2)).copy()


class CartesianScaling3D(_ArmLengths, MotionMapping3D[CartesianScaling3DParams]):
    """:class:`CartesianScaling` in 3-D (6.2): the same ``s`` on x, y and z (z up)."""

    params_type: ClassVar[type[MappingParams]] = CartesianScaling3DParams

    def _fit_params(
        self,
        human: FloatArray,
        robot: FloatArray,
        *,
        arm_lengths_m: tuple[float, float] | None = None,
        **_: object,
    ) -> CartesianScaling3DParams:
        scale, (gx, gy, gz), h_len, r_len = self._scale_offset(human, robot, arm_lengths_m)
        return CartesianScaling3DParams(scale, float(gx), float(gy), float(gz), h_len, r_len)

    def _transform_array(self, p: CartesianScaling3DParams, xyz: FloatArray) -> FloatArray:
        out: FloatArray = xyz * p.scale + np.array([p.offset_x_m, p.offset_y_m, p.offset_z_m])
        return out

    def _point(
        self, p: CartesianScaling3DParams, x: float, y: float, z: float
    ) -> tuple[float, float, float]:
        s = p.scale
        return s * x + p.offset_x_m, s * y + p.offset_y_m, s * z + p.offset_z_m

    def _jacobian_array(self, p: CartesianScaling3DParams, xyz: FloatArray) -> FloatArray:
        return np.broadcast_to(np.eye(3) * p.scale, (len(xyz), 3, 3)).copy()


def _optional_length(value: float | None, name: str) -> float | None:
    return None if value is None else check_positive(value, name)


__all__ = ["CartesianScaling", "CartesianScaling3D"]
