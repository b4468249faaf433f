"""How much of a robot's workspace a mapped human workspace covers, and how much it uses (3.5).

3.5: the individually fitted mappings covered "nearly the entire portion of the robot's
workspace in which targets could have been presented (mean 90.4 %)" using "only a subset of
[the subject's] own workspace (mean 65.6 %)". Both shares are estimated on square grids.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from matplotlib.path import Path as PolygonPath
from numpy.typing import ArrayLike

from teleoplab.errors import InputError
from teleoplab.mapping.protocol import Mapping
from teleoplab.mapping.workspace import semicircle_boundary, semicircle_grid
from teleoplab.validation import FloatArray


class ReachingArm(Protocol):
    """An arm whose hand reach is known (e.g. :data:`~teleoplab.arm.PR2_RIGHT_ARM`)."""

    @property
    def name(self) -> str: ...

    @property
    def max_radius_m(self) -> float: ...

    def reachable(self, xy: ArrayLike) -> ArrayLike:
        """Whether the hand can reach each point (robot shoulder frame, m)."""
        ...


@dataclass(frozen=True)
class RobotWorkspace:
    """Where the robot's hand can go, in the robot shoulder frame [m].

    ``reachable(xy) -> bool array`` decides; ``reach_m`` bounds it (a disc around the robot's
    shoulder); ``boundary_xy_m`` (optional, closed polygon) is only drawn.
    """

    reachable: Callable[[FloatArray], ArrayLike]
    reach_m: float
    boundary_xy_m: FloatArray | None = None
    name: str = "robot"

    @classmethod
    def from_arm(cls, arm: ReachingArm, boundary_xy_m: FloatArray | None = None) -> RobotWorkspace:
        """From an arm that knows its reach (e.g. ``PR2_RIGHT_ARM``)."""
        return cls(arm.reachable, float(arm.max_radius_m), boundary_xy_m, arm.name)


def coverage(
    mapping: Mapping, arm_length_m: float, robot: RobotWorkspace, *, grid_step_m: float
) -> tuple[float, float]:
    """(share of the robot's reachable area covered, share of the human workspace used)."""
    mapped_outline = PolygonPath(mapping.transform(semicircle_boundary(arm_length_m)))
    reach = robot.reach_m
    axis = np.arange(-reach + grid_step_m / 2, reach, grid_step_m)
    X, Y = np.meshgrid(axis, axis)
    robot_grid = np.column_stack([X.ravel(), Y.ravel()])
    robot_pts = robot_grid[np.asarray(robot.reachable(robot_grid), dtype=bool)]
    if len(robot_pts) == 0:
        raise InputError(f"the {robot.name} workspace is empty on a {grid_step_m} m grid")
    covered = float(np.mean(mapped_outline.contains_points(robot_pts)))
    human_pts, _ = semicircle_grid(arm_length_m, grid_step_m)
    used = float(np.mean(np.asarray(robot.reachable(mapping.transform(human_pts)), dtype=bool)))
    return covered, used


__all__ = ["RobotWorkspace", "coverage"]
