"""Geometry of a mapping over a human workspace (3.4, 3.5).

For a mapping and a human arm length ``L`` the human workspace is the semicircle of radius
``L`` in front of the shoulder (3.4). :func:`analyze` reports

- ``area_scale``: area of the mapped workspace over the workspace's area (eq. 3.5.1);
- ``inversion_point_m``: where the mapped lateral (X) axis is locally unrotated, i.e. where
  the tangent ``∂f/∂x`` of the mapped axis is parallel to the x axis (3.5). Left of it the
  mapping corrects counter-clockwise errors, right of it clockwise ones. Reported *positive to
  the left* of the shoulder, as in 3.5 ("0.0512 m to the left"); ``None`` when the axis never
  turns through zero rotation (2 of 12 subjects in 3.5) or is nowhere rotated at all;
- ``overall_rotation_deg``: orientation of the line joining the mapped ends of the lateral
  axis, counter-clockwise seen from above (3.5);
- ``bijective``: no fold-over anywhere on the workspace (:mod:`.bijectivity`);
- with a robot workspace: ``robot_workspace_covered``, the share of the robot's reachable
  area that the mapped human workspace covers (90.4 % mean in 3.5), and
  ``human_workspace_used``, the share of the human workspace that maps into the robot's
  reachable area (65.6 % mean in 3.5).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from teleoplab.mapping.bijectivity import check_bijective
from teleoplab.mapping.coverage import RobotWorkspace, coverage
from teleoplab.mapping.protocol import Mapping
from teleoplab.mapping.workspace import lateral_axis, semicircle_boundary
from teleoplab.validation import FloatArray, check_positive

#: a rotation smaller than this [rad] counts as none (identity-like mappings)
_NO_ROTATION_RAD = 1e-12


@dataclass(frozen=True)
class GeometryReport:
    arm_length_m: float
    area_scale: float
    inversion_point_m: float | None
    inversion_points_m: tuple[float, ...]
    overall_rotation_deg: float
    bijective: bool
    jacobian_det_min: float
    jacobian_det_max: float
    robot_workspace_covered: float | None = None
    human_workspace_used: float | None = None

    def to_dict(self) -> dict[str, object]:
        out = asdict(self)
        out["inversion_points_m"] = list(self.inversion_points_m)
        return out


def analyze(
    mapping: Mapping,
    arm_length_m: float,
    *,
    robot: RobotWorkspace | None = None,
    grid_step_m: float = 0.005,
) -> GeometryReport:
    """The geometric figures of 3.5 for ``mapping`` over a human arm length [m]."""
    L = check_positive(arm_length_m, "arm length [m]")
    folds = check_bijective(mapping, L)
    covered = used = None
    if robot is not None:
        covered, used = coverage(mapping, L, robot, grid_step_m=grid_step_m)
    points = inversion_points_m(mapping, L)
    return GeometryReport(
        arm_length_m=L,
        area_scale=area_scale(mapping, L),
        inversion_point_m=min(points, key=abs) if points else None,
        inversion_points_m=points,
        overall_rotation_deg=overall_rotation_deg(mapping, L),
        bijective=folds.bijective,
        jacobian_det_min=folds.det_min,
        jacobian_det_max=folds.det_max,
        robot_workspace_covered=covered,
        human_workspace_used=used,
    )


def area_scale(mapping: Mapping, arm_length_m: float) -> float:
    """eq. 3.5.1, ``S = A'_h / A_h``: mapped semicircle's area (shoelace) over ``π L² / 2``."""
    mapped = mapping.transform(semicircle_boundary(arm_length_m, n_arc=721, n_base=241))
    return polygon_area_m2(mapped) / (math.pi * arm_length_m**2 / 2)


def polygon_area_m2(closed: FloatArray) -> float:
    """Unsigned area of a closed polygon (shoelace formula)."""
    x, y = closed[:, 0], closed[:, 1]
    return abs(float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))) / 2


def tangent_rotation_rad(mapping: Mapping, x_m: FloatArray) -> FloatArray:
    """Angle of the mapped lateral axis's tangent ``∂f/∂x`` at ``(x, 0)``, from the x axis."""
    pts = np.column_stack([x_m, np.zeros_like(x_m)])
    J = mapping.jacobian(pts)
    return np.arctan2(J[:, 1, 0], J[:, 0, 0])


def inversion_points_m(mapping: Mapping, arm_length_m: float) -> tuple[float, ...]:
    """Every lateral position where the mapped X axis is unrotated, positive to the LEFT."""
    xs = lateral_axis(arm_length_m, 801)[:, 0]
    angle = tangent_rotation_rad(mapping, xs)
    if np.all(np.abs(angle) < _NO_ROTATION_RAD):
        return ()

    def f(x: float) -> float:
        return float(tangent_rotation_rad(mapping, np.array([x]))[0])

    # a zero crossing, not the jump from +π to -π of a mapping that turns the axis around
    crossing = (np.sign(angle[:-1]) * np.sign(angle[1:]) < 0) & (np.abs(angle[:-1]) < np.pi / 2)
    roots = [brentq(f, xs[i], xs[i + 1], xtol=1e-9) for i in np.flatnonzero(crossing)]
    roots += [float(x) for x in xs[angle == 0.0]]
    return tuple(sorted(-float(x) for x in roots))


def overall_rotation_deg(mapping: Mapping, arm_length_m: float) -> float:
    """Orientation of the line through the mapped ends of the lateral axis, CCW positive."""
    (x0, y0), (x1, y1) = mapping.transform(np.array([[-arm_length_m, 0.0], [arm_length_m, 0.0]]))
    return math.degrees(math.atan2(y1 - y0, x1 - x0))


__all__ = [
    "GeometryReport",
    "RobotWorkspace",
    "analyze",
    "area_scale",
    "coverage",
    "inversion_points_m",
    "overall_rotation_deg",
    "polygon_area_m2",
    "tangent_rotation_rad",
]
