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

import numpy as np

from teleoplab.errors import InputError
from teleoplab.runtime.devices import JointCommand

if TYPE_CHECKING:
    from teleoplab.arm import PlanarArm

_CLEAR_MARGIN = 1e-9  # m and rad: inside the workspace by more than any rounding difference
_REACH_TOL_M = 1e-9  # teleoplab.arm's: this far outside the annulus still counts as reachable


class ArmController:
    """Elbow-out IK of ``arm`` (a :class:`teleoplab.arm.PlanarArm`)."""

    dims = 2

    def __init__(self, arm: PlanarArm) -> None:
        self.arm = arm
        self._last: JointCommand | None = None
        self._clamp_cache: tuple[tuple[float, float], tuple[float, float]] | None = None
        # the last point's IK: the supervisor's clamp asks it of a target, and the command
        # that reached that target is (to the bit, as a rule) the same point
        self._ik_cache: tuple[tuple[float, float], tuple[float, float] | None] | None = None

    def clamp(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Project a hand target onto the arm's reachable workspace (for the supervisor)."""
        cache = self._clamp_cache
        if cache is not None and cache[0] == (x_m, y_m):
            return cache[1]
        if self._clearly_reachable(x_m, y_m):
            out = (x_m, y_m)
        elif not (math.isfinite(x_m) and math.isfinite(y_m)):
            raise InputError(f"hand target ({x_m}, {y_m}) m is not finite")
        elif reachable_point(self.arm, x_m, y_m):
            out = (x_m, y_m)
        else:
            out = _project(self.arm, x_m, y_m)
        self._clamp_cache = ((x_m, y_m), out)
        return out

    def _clearly_reachable(self, x_m: float, y_m: float) -> bool:
        """The scalar IK says reachable with a margin (1 nm, 1 nrad) far above the rounding
        differences between the ``math`` and numpy paths, so ``arm.reachable`` agrees; near
        the workspace edge the caller asks the numpy path (:func:`reachable_point`)."""
        q = self._ik_point(x_m, y_m)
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
        q = self._ik_point(x_m, y_m)
        return None if q is None else JointCommand(q[0], q[1])

    def _ik_point(self, x_m: float, y_m: float) -> tuple[float, float] | None:
        cache = self._ik_cache
        if cache is not None and cache[0] == (x_m, y_m):
            return cache[1]
        q = self.arm.ik_point(x_m, y_m)
        self._ik_cache = ((x_m, y_m), q)
        return q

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


# -- teleoplab.arm's numpy paths for one point ------------------------------------------------
# PlanarArm.reachable and clamp_to_workspace on one point, as Python floats through the same
# numpy ufuncs (np.arccos, np.arctan2, np.hypot, ... differ from math's in the last bit, and a
# ufunc gives an element the same bits alone or in an array): the same numbers without the
# validation and the arrays, which cost ~50 µs a call (``tests/runtime/test_arm_control.py``).


def reachable_point(arm: PlanarArm, x_m: float, y_m: float) -> bool:
    """``arm.reachable((x_m, y_m))`` (elbow-out), bit for bit."""
    q1 = _elbow_out_q1(arm, x_m, y_m, x_m * x_m + y_m * y_m)
    r = float(np.hypot(x_m, y_m))
    lo, hi = arm.shoulder_limits_rad
    r_min, r_max = float(arm.min_radius_m), float(arm.max_radius_m)
    return r_min - _REACH_TOL_M <= r <= r_max + _REACH_TOL_M and lo - 1e-12 <= q1 <= hi + 1e-12


def clamp_point(arm: PlanarArm, x_m: float, y_m: float) -> tuple[float, float]:
    """``teleoplab.arm.clamp_to_workspace(arm, (x_m, y_m))``, bit for bit."""
    return (x_m, y_m) if reachable_point(arm, x_m, y_m) else _project(arm, x_m, y_m)


def _project(arm: PlanarArm, x_m: float, y_m: float) -> tuple[float, float]:
    """An unreachable point moved onto the workspace, radially then angularly."""
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    r = min(max(float(np.hypot(x_m, y_m)), arm.min_radius_m), arm.max_radius_m)
    cos_q2 = min(max((r * r - l1**2 - l2**2) / (2 * l1 * l2), -1.0), 1.0)
    q2 = min(max(float(np.arccos(cos_q2)), arm.elbow_limits_rad[0]), arm.elbow_limits_rad[1])
    q1 = float(np.arctan2(y_m, x_m)) - float(
        np.arctan2(l2 * float(np.sin(q2)), l1 + l2 * float(np.cos(q2)))
    )
    lo, hi = arm.shoulder_limits_rad
    q1 = min(max(_wrap(q1, lo, hi), lo), hi)
    q12 = q1 + q2
    return (
        l1 * float(np.cos(q1)) + l2 * float(np.cos(q12)),
        l1 * float(np.sin(q1)) + l2 * float(np.sin(q12)),
    )


def _elbow_out_q1(arm: PlanarArm, x_m: float, y_m: float, r2: float) -> float:
    """The shoulder angle of ``teleoplab.arm``'s unchecked elbow-out IK, wrapped."""
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    cos_q2 = min(max((r2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0), 1.0)
    bend = min(max(float(np.arccos(cos_q2)), arm.elbow_limits_rad[0]), arm.elbow_limits_rad[1])
    q1 = float(np.arctan2(y_m, x_m)) - float(
        np.arctan2(l2 * float(np.sin(bend)), l1 + l2 * float(np.cos(bend)))
    )
    return _wrap(q1, *arm.shoulder_limits_rad)


def _wrap(angle_rad: float, lo: float, hi: float) -> float:
    """``teleoplab.arm.wrap_into_limits`` of one angle."""
    mid = 0.5 * (lo + hi)
    return mid + float(np.remainder(angle_rad - mid + np.pi, 2 * np.pi)) - np.pi


def fk(arm: PlanarArm, q0_rad: float, q1_rad: float) -> tuple[float, float]:
    """Hand position of a planar arm, scalar (see the module docstring for why)."""
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    q12 = q0_rad + q1_rad
    return (l1 * math.cos(q0_rad) + l2 * math.cos(q12), l1 * math.sin(q0_rad) + l2 * math.sin(q12))


__all__ = ["ArmController", "clamp_point", "fk", "reachable_point"]
