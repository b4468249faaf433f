"""The arm controller of the efferent chain: hand command -> joint targets (3.2.1).

The virtual PR2 arm is a planar two-link arm; a hand position is turned into joint angles by
the analytic inverse kinematics with the elbow-out solution, and the robot's own 1 kHz joint
PD tracks them. The supervisor keeps commands inside the workspace (:meth:`clamp`), so IK
cannot fail on its output; a point outside the workspace holds the last joint command.

Per tick the controller calls :meth:`teleoplab.arm.PlanarArm.ik_point`, the scalar ``math``
path of the same closed form: the vectorised, validating numpy ``ik`` costs ~40 µs per call, a
tenth of the tick, for one point. ``tests/runtime/test_arm_control.py`` checks both agree.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from teleoplab.errors import InputError
from teleoplab.runtime.devices import JointCommand

if TYPE_CHECKING:
    from teleoplab.arm import PlanarArm

_CLEAR_MARGIN = 1e-9  # m and rad: inside the workspace by more than any rounding difference


class ArmController:
    """Elbow-out IK of ``arm`` (a :class:`teleoplab.arm.PlanarArm`)."""

    dims = 2

    def __init__(self, arm: PlanarArm) -> None:
        self.arm = arm
        self._last: JointCommand | None = None
        self._clamp_cache: tuple[tuple[float, float], tuple[float, float]] | None = None

    def clamp(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Project a hand target onto the arm's reachable workspace (for the supervisor)."""
        cache = self._clamp_cache
        if cache is not None and cache[0] == (x_m, y_m):
            return cache[1]
        from teleoplab.arm import clamp_to_workspace

        if self._clearly_reachable(x_m, y_m) or self.arm.reachable((x_m, y_m)):
            out = (x_m, y_m)
        else:
            xy = clamp_to_workspace(self.arm, (x_m, y_m)).reshape(-1)
            out = (float(xy[0]), float(xy[1]))
        self._clamp_cache = ((x_m, y_m), out)
        return out

    def _clearly_reachable(self, x_m: float, y_m: float) -> bool:
        """The scalar IK says reachable with a margin (1 nm, 1 nrad) far above the rounding
        differences between the ``math`` and numpy paths, so ``arm.reachable`` agrees; near
        the workspace edge the caller asks the numpy path (~50 µs, 120 times a second)."""
        q = self.arm.ik_point(x_m, y_m)
        if q is None:
            return False
        arm, margin = self.arm, _CLEAR_MARGIN
        lo, hi = arm.shoulder_limits_rad
        r = math.hypot(x_m, y_m)
        return (
            arm.min_radius_m + margin <= r <= arm.max_radius_m - margin
            and lo + margin <= q[0] <= hi - margin
        )

    def ik(self, x_m: float, y_m: float) -> JointCommand | None:
        """Elbow-out joint angles, or None outside the workspace (the arm's own tolerance)."""
        q = self.arm.ik_point(x_m, y_m)
        return None if q is None else JointCommand(q[0], q[1])

    def to_dict(self) -> None:
        """Nothing for the log's ``arm`` metadata: the planar PR2 arm is fixed."""
        return None

    def step(self, x_m: float, y_m: float) -> JointCommand:
        cmd = self.ik(x_m, y_m)
        if cmd is None:
            if self._last is None:
                raise InputError(f"hand command ({x_m:.4f}, {y_m:.4f}) m is unreachable")
            return self._last
        self._last = cmd
        return cmd


def fk(arm: PlanarArm, q0_rad: float, q1_rad: float) -> tuple[float, float]:
    """Hand position of a planar arm, scalar (see the module docstring for why)."""
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    q12 = q0_rad + q1_rad
    return (l1 * math.cos(q0_rad) + l2 * math.cos(q12), l1 * math.sin(q0_rad) + l2 * math.sin(q12))


__all__ = ["ArmController", "fk"]
