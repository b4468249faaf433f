"""How well a mapping predicts the robot from the human: the metric of 2.5."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.mapping._base import mean_rows, mean_xy
from teleoplab.mapping.protocol import Mapping, SpatialMapping
from teleoplab.validation import check_points, check_same_length


def mapping_error_m(
    mapping: Mapping | SpatialMapping, human_xy_m: ArrayLike, robot_xy_m: ArrayLike
) -> float:
    """Median distance [m] from the mapped human motion to the robot motion, centres aligned.

    2.5: proprioception drifts, so the transformed human motion is first translated so that
    its centre (mean) lies on the centre of the robot motion; the error is then the median
    Cartesian distance between matched samples (in the plane, or in 3-D for a 3-D mapping).
    """
    d = mapping.dims
    human = check_points(human_xy_m, "human_xy_m", dims=d)
    robot = check_points(robot_xy_m, "robot_xy_m", dims=d)
    check_same_length(human_xy_m=human, robot_xy_m=robot)
    mapped = mapping.transform(human)
    if d == 2:
        shift = mean_xy(robot) - mean_xy(mapped)
        dx, dy = mapped[:, 0] + (shift[0] - robot[:, 0]), mapped[:, 1] + (shift[1] - robot[:, 1])
        return float(np.median(np.sqrt(dx * dx + dy * dy)))
    gap = mapped + (mean_rows(robot) - mean_rows(mapped)) - robot
    return float(np.median(np.sqrt((gap * gap).sum(axis=1))))


__all__ = ["mapping_error_m"]
