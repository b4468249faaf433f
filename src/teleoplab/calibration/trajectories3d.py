"""3-D calibration motions for a mimicry session (6.2: mappings in 3-D).

Chapter 2's motions (:data:`~teleoplab.calibration.trajectories.CHAPTER2_MOTIONS`, 2.2) are
planar: the robot's hand traces them in the horizontal plane of the shoulder (z = 0). A 3-D
mapping needs hand positions that fill a volume, so each numbered motion is **lifted** onto a
plane of its own (:class:`Plane`): the same shape, speed and number of loops (so each lasts
about 90 s and the session as long as 2.2's), placed

- at three heights, 0.12 m below, at and 0.12 m above the shoulder, so the volume spans a
  quarter of a metre vertically (the z slopes of the variable similarity's planes are fitted
  over that lever arm, a third of an arm length, like the x and y extents of 2.2's set); and
- two of them on planes **tilted** by ±30° about the lateral (x) axis, so that within one
  half-second segment the hand also moves up or down: a segment that stays in a horizontal
  plane gives its similarity's rotation only through Umeyama's rank-2 case, a tilted one
  through motion along all three axes (2.4.4's segments, lifted).

Why this set and not a 3-D curve per motion: the dissertation's shapes, speeds and timing
(2.2) are kept exactly, so a 3-D session is chapter 2's session placed in space, and a
lifted motion at height 0 with no tilt is its planar motion (``lift(motion)`` checks that).
The practice motion stays flat at shoulder height, as in 2.2. The heights keep every point
within the PR2 arm's reach of its shoulder (a test checks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.calibration.trajectories import CHAPTER2_MOTIONS, Motion
from teleoplab.errors import ConfigError
from teleoplab.validation import FloatArray

#: the heights of the lifted motions [m] relative to the shoulder (z up)
LEVELS_M = (-0.12, 0.0, 0.12)
#: the tilt of the tilted planes [rad] about the lateral axis (30°)
TILT_RAD = math.radians(30.0)


@dataclass(frozen=True)
class Plane:
    """Where a planar motion is placed: its centre at ``height_m`` (z, shoulder frame, up),
    the plane turned by ``tilt_rad`` about the lateral axis through the motion's centre (> 0:
    the far side higher)."""

    height_m: float = 0.0
    tilt_rad: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.height_m) and abs(self.height_m) <= 1.0):
            raise ConfigError(f"plane height {self.height_m!r} m must be within ±1 m")
        if not (math.isfinite(self.tilt_rad) and abs(self.tilt_rad) < math.pi / 2):
            raise ConfigError(f"plane tilt {self.tilt_rad!r} rad must be under 90°")


@dataclass(frozen=True)
class LiftedMotion:
    """A planar :class:`~teleoplab.calibration.trajectories.Motion` traced on a
    :class:`Plane`: the shape is turned rigidly onto the plane (lengths, speeds and timing
    unchanged)."""

    name: str
    motion: Motion
    plane: Plane

    @property
    def duration_s(self) -> float:
        return self.motion.duration_s

    def position(self, t_s: ArrayLike) -> FloatArray:
        """Hand position ``(n, 3)`` [m] (shoulder frame, z up) at times ``t_s`` [s]."""
        return self.lift(self.motion.position(t_s))

    def lift(self, xy_m: FloatArray) -> FloatArray:
        """Planar points of the motion ``(n, 2)`` placed on the plane -> ``(n, 3)``."""
        y0 = float(self.motion.shape.centre_m[1])
        along = xy_m[:, 1] - y0
        c, s = math.cos(self.plane.tilt_rad), math.sin(self.plane.tilt_rad)
        return np.column_stack([xy_m[:, 0], y0 + c * along, self.plane.height_m + s * along])

    def loop_polyline(self, n: int = 500) -> FloatArray:
        """The traced curve ``(n, 3)`` [m], for plots and reachability checks."""
        return self.lift(self.motion.loop_polyline(n))


_PLACES = {
    "ch2/1": Plane(LEVELS_M[2]),
    "ch2/2": Plane(LEVELS_M[0]),
    "ch2/3": Plane(LEVELS_M[1]),
    "ch2/4": Plane(LEVELS_M[1], TILT_RAD),
    "ch2/5": Plane(LEVELS_M[2]),
    "ch2/6": Plane(LEVELS_M[1], -TILT_RAD),
    "ch2/7": Plane(LEVELS_M[0]),
}

MIMICRY_3D_MOTIONS: dict[str, LiftedMotion] = {
    "3d/practice": LiftedMotion("3d/practice", CHAPTER2_MOTIONS["ch2/practice"], Plane()),
    **{
        f"3d/{name.split('/')[1]}": LiftedMotion(
            f"3d/{name.split('/')[1]}", CHAPTER2_MOTIONS[name], plane
        )
        for name, plane in _PLACES.items()
    },
}
"""The 3-D mimicry set: ``3d/practice`` (flat, as 2.2's) and ``3d/1`` ... ``3d/7``, chapter 2's
motions on the planes above."""


def get_motion_3d(name: str) -> LiftedMotion:
    """The lifted motion called ``name`` (``3d/practice``, ``3d/1`` ... ``3d/7``)."""
    try:
        return MIMICRY_3D_MOTIONS[name]
    except KeyError:
        raise ConfigError(
            f"unknown 3-D motion {name!r}; known: {', '.join(MIMICRY_3D_MOTIONS)}"
        ) from None


__all__ = [
    "LEVELS_M",
    "MIMICRY_3D_MOTIONS",
    "TILT_RAD",
    "LiftedMotion",
    "Plane",
    "get_motion_3d",
]
