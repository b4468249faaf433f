"""Cartesian scaling, the traditional mapping (2.4.1): ``x_r = s x_h + γ``.

``s`` is the robot's arm length over the human's, and ``γ`` the vector from the mean of the
scaled human positions to the mean of the robot positions. Nothing else is learned.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.mapping._base import MotionMapping, mean_xy
from teleoplab.mapping.params import CartesianScalingParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray, check_positive


class CartesianScaling(MotionMapping[CartesianScalingParams]):
    """Uniform scaling by robot/human arm length plus the offset between means (2.4.1).

    Parameters
    ----------
    human_arm_length_m, robot_arm_length_m:
        Arm lengths in [m] (shoulder to hand, arm straight; 3.3.1). May instead be given to
        :meth:`fit` as ``arm_lengths_m=(human, robot)``.
    """

    name = "cartesian"
    fit_keywords = frozenset({"arm_lengths_m"})
    params_type: ClassVar[type[MappingParams]] = CartesianScalingParams
    fixed_params = frozenset({"scale", "human_arm_length_m", "robot_arm_length_m"})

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

    def _fit_params(
        self,
        human: FloatArray,
        robot: FloatArray,
        *,
        arm_lengths_m: tuple[float, float] | None = None,
        **_: object,
    ) -> CartesianScalingParams:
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
        offset = mean_xy(robot) - scale * mean_xy(human)
        return CartesianScalingParams(scale, float(offset[0]), float(offset[1]), h_len, r_len)

    def _transform_array(self, p: CartesianScalingParams, xy: FloatArray) -> FloatArray:
        out: FloatArray = xy * p.scale + np.array([p.offset_x_m, p.offset_y_m])
        return out

    def _point(self, p: CartesianScalingParams, x: float, y: float) -> tuple[float, float]:
        return p.scale * x + p.offset_x_m, p.scale * y + p.offset_y_m

    def _jacobian_array(self, p: CartesianScalingParams, xy: FloatArray) -> FloatArray:
        return np.broadcast_to(np.eye(2) * p.scale, (len(xy), 2, 2)).copy()


def _optional_length(value: float | None, name: str) -> float | None:
    return None if value is None else check_positive(value, name)


__all__ = ["CartesianScaling"]
