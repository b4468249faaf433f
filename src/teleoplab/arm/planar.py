"""A planar two-link arm: forward and inverse kinematics and the Jacobian (3.2.1).

Dissertation 3.2.1: with the wrist fixed "the hand acts as a rigid extension of the robot's
forearm" and the arm lies in the horizontal plane through the shoulders, so the PR2 arm "is
reduced to a two link manipulator with revolute joints at the robot's shoulder and elbow",
whose inverse kinematics is solved analytically, "always choosing the elbow-out solution".

Frame and angles (the shoulder frame of ``docs/DEVELOPING.md``): origin at the shoulder joint's
axis, x to the right (lateral), y forward, z up, metres. ``q = (q1, q2)`` in radians:

- ``q1`` (shoulder): angle of the upper arm from +x, counter-clockwise seen from above
  (``q1 = pi/2`` points the upper arm straight forward);
- ``q2`` (elbow): angle of the forearm relative to the upper arm, counter-clockwise positive
  (``q2 = 0`` is the straight arm).

**Elbow-out** means ``q2 >= 0``: seen from above, the elbow lies to the *right* of (outside)
the line from the shoulder to the hand, away from the body's midline, as a person's right
elbow does when they reach forward. The mirror solution (``q2 <= 0``) is "elbow-in".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import ConfigError, InputError
from teleoplab.validation import FloatArray, check_points

Elbow = Literal["out", "in"]

# Points this far outside the reach annulus still count as reachable (FK round-off at q2 = 0).
_REACH_TOL_M = 1e-9


@dataclass(frozen=True)
class PlanarArm:
    """A planar 2-link arm with joint limits, in the shoulder frame.

    Attributes:
        upper_arm_m: shoulder axis to elbow axis [m].
        forearm_m: elbow axis to the hand point [m] (the hand is a rigid extension).
        shoulder_limits_rad: ``(low, high)`` of ``q1`` [rad], angle from +x (lateral).
        elbow_limits_rad: ``(low, high)`` of the elbow-out bend ``q2`` [rad], with
            ``0 <= low < high <= pi``; the elbow-in configuration bends by ``-q2`` within the
            same magnitudes.
        name: a label for reports and saved files.
    """

    upper_arm_m: float
    forearm_m: float
    shoulder_limits_rad: tuple[float, float]
    elbow_limits_rad: tuple[float, float]
    name: str = "planar-2link"

    def __post_init__(self) -> None:
        for label, length in (("upper_arm_m", self.upper_arm_m), ("forearm_m", self.forearm_m)):
            if not np.isfinite(length) or length <= 0:
                raise ConfigError(f"{label} must be a positive length in metres, got {length!r}")
        lo, hi = self.shoulder_limits_rad
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi and hi - lo < 2 * np.pi):
            raise ConfigError(
                f"shoulder_limits_rad must be (low, high) with low < high and a span under "
                f"2*pi, got {self.shoulder_limits_rad!r}"
            )
        elo, ehi = self.elbow_limits_rad
        if not (0.0 <= elo < ehi <= np.pi):
            raise ConfigError(
                f"elbow_limits_rad must satisfy 0 <= low < high <= pi (magnitudes of the bend), "
                f"got {self.elbow_limits_rad!r}"
            )

    # ----------------------------------------------------------------- sizes
    @property
    def reach_m(self) -> float:
        """Shoulder-to-hand distance with the arm straight: the robot's arm length (2.4.1)."""
        return self.upper_arm_m + self.forearm_m

    # cached (in the instance's __dict__, which a frozen dataclass allows): ik_point reads
    # both every 1 kHz tick, and each is a numpy expression (~1 µs)
    @cached_property
    def min_radius_m(self) -> float:
        """Closest the hand gets to the shoulder, at the largest elbow bend."""
        return _radius(self, self.elbow_limits_rad[1])

    @cached_property
    def max_radius_m(self) -> float:
        """Farthest the hand gets from the shoulder, at the smallest elbow bend."""
        return _radius(self, self.elbow_limits_rad[0])

    # ------------------------------------------------------------ kinematics
    def fk(self, q: ArrayLike) -> FloatArray:
        """Hand position [m] for joint angles ``q`` [rad]: ``(2,)`` or ``(n, 2)`` alike."""
        qq, single = _as_pairs(q, "q")
        q1, q12 = qq[:, 0], qq[:, 0] + qq[:, 1]
        xy = np.column_stack(
            (
                self.upper_arm_m * np.cos(q1) + self.forearm_m * np.cos(q12),
                self.upper_arm_m * np.sin(q1) + self.forearm_m * np.sin(q12),
            )
        )
        return xy[0] if single else xy

    def elbow_xy(self, q: ArrayLike) -> FloatArray:
        """Elbow position [m] for joint angles ``q`` [rad] (for drawing the arm)."""
        qq, single = _as_pairs(q, "q")
        xy: FloatArray = self.upper_arm_m * np.column_stack((np.cos(qq[:, 0]), np.sin(qq[:, 0])))
        return xy[0] if single else xy

    def jacobian(self, q: ArrayLike) -> FloatArray:
        """``d(hand xy)/dq`` [m/rad]: ``(2,)`` -> ``(2, 2)``, ``(n, 2)`` -> ``(n, 2, 2)``."""
        qq, single = _as_pairs(q, "q")
        q1, q12 = qq[:, 0], qq[:, 0] + qq[:, 1]
        l1, l2 = self.upper_arm_m, self.forearm_m
        J = np.empty((len(qq), 2, 2))
        J[:, 0, 0] = -l1 * np.sin(q1) - l2 * np.sin(q12)
        J[:, 0, 1] = -l2 * np.sin(q12)
        J[:, 1, 0] = l1 * np.cos(q1) + l2 * np.cos(q12)
        J[:, 1, 1] = l2 * np.cos(q12)
        return J[0] if single else J

    def ik(self, xy: ArrayLike, elbow: Elbow = "out") -> FloatArray:
        """Joint angles [rad] that put the hand at ``xy`` [m] (analytic, 3.2.1).

        Raises :class:`~teleoplab.errors.InputError` naming the first unreachable point; use
        :func:`teleoplab.arm.clamp_to_workspace` first when a command may leave the workspace.
        """
        pts, single = _as_points(xy)
        q = _ik_unchecked(self, pts, elbow)
        ok = self._within_limits(pts, q)
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            r = float(np.hypot(*pts[i]))
            raise InputError(
                f"{int((~ok).sum())} of {len(pts)} point(s) outside the {self.name} workspace "
                f"(elbow-{elbow}); first at index {i}: ({pts[i, 0]:.4f}, {pts[i, 1]:.4f}) m, "
                f"{r:.4f} m from the shoulder (reach {self.min_radius_m:.3f}-"
                f"{self.max_radius_m:.3f} m, shoulder {self.shoulder_limits_rad} rad); "
                "clamp the command with clamp_to_workspace() or pick a reachable target"
            )
        return q[0] if single else q

    def reachable(self, xy: ArrayLike, elbow: Elbow = "out") -> np.ndarray:
        """Boolean mask: can the hand reach each point within the joint limits?"""
        pts, single = _as_points(xy)
        ok = self._within_limits(pts, _ik_unchecked(self, pts, elbow))
        return ok[0] if single else ok

    # ------------------------------------------------- scalar paths for 1 kHz loops
    def fk_point(self, q1_rad: float, q2_rad: float) -> tuple[float, float]:
        """:meth:`fk` for one configuration with :mod:`math` (no arrays, no validation)."""
        q12 = q1_rad + q2_rad
        return (
            self.upper_arm_m * math.cos(q1_rad) + self.forearm_m * math.cos(q12),
            self.upper_arm_m * math.sin(q1_rad) + self.forearm_m * math.sin(q12),
        )

    def ik_point(self, x_m: float, y_m: float) -> tuple[float, float] | None:
        """Elbow-out :meth:`ik` of one point with :mod:`math`; ``None`` when unreachable.

        The numpy path validates and allocates (tens of µs per call); a real-time loop calling
        IK once per tick uses this one. Same closed form and tolerances as :meth:`ik`.
        """
        l1, l2 = self.upper_arm_m, self.forearm_m
        r2 = x_m * x_m + y_m * y_m
        r = math.sqrt(r2)
        if not (self.min_radius_m - _REACH_TOL_M <= r <= self.max_radius_m + _REACH_TOL_M):
            return None
        cos_q2 = min(max((r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0), 1.0)
        q2 = min(max(math.acos(cos_q2), self.elbow_limits_rad[0]), self.elbow_limits_rad[1])
        q1 = math.atan2(y_m, x_m) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
        lo, hi = self.shoulder_limits_rad
        mid = 0.5 * (lo + hi)
        q1 = mid + (q1 - mid + math.pi) % (2 * math.pi) - math.pi
        if not (lo - 1e-12 <= q1 <= hi + 1e-12):
            return None
        return q1, q2

    def _within_limits(self, pts: FloatArray, q: FloatArray) -> np.ndarray:
        r = np.hypot(pts[:, 0], pts[:, 1])
        in_annulus = (r >= self.min_radius_m - _REACH_TOL_M) & (
            r <= self.max_radius_m + _REACH_TOL_M
        )
        lo, hi = self.shoulder_limits_rad
        return in_annulus & (q[:, 0] >= lo - 1e-12) & (q[:, 0] <= hi + 1e-12)


def _radius(arm: PlanarArm, bend_rad: float) -> float:
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    return float(np.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * np.cos(bend_rad)))


def _ik_unchecked(arm: PlanarArm, pts: FloatArray, elbow: Elbow) -> FloatArray:
    """Closed-form IK with the elbow bend clipped into the limits (law of cosines)."""
    if elbow not in ("out", "in"):
        raise ConfigError(f"elbow must be 'out' or 'in', got {elbow!r}")
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    r2 = pts[:, 0] ** 2 + pts[:, 1] ** 2
    cos_q2 = np.clip((r2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    bend = np.clip(np.arccos(cos_q2), *arm.elbow_limits_rad)
    q2 = bend if elbow == "out" else -bend
    q1 = np.arctan2(pts[:, 1], pts[:, 0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.column_stack((wrap_into_limits(q1, arm.shoulder_limits_rad), q2))


def wrap_into_limits(angle_rad: np.ndarray, limits_rad: tuple[float, float]) -> np.ndarray:
    """Shift angles by multiples of 2*pi to the representative nearest the limits' range.

    Angles inside the range come back unchanged modulo 2*pi; angles outside come back on the
    side of the range they are angularly closer to (so the limit check and clamps see them).
    """
    lo, hi = limits_rad
    mid = 0.5 * (lo + hi)
    wrapped: np.ndarray = mid + (np.asarray(angle_rad) - mid + np.pi) % (2 * np.pi) - np.pi
    return wrapped


def _as_pairs(q: ArrayLike, name: str) -> tuple[FloatArray, bool]:
    arr = np.asarray(q, dtype=np.float64)
    single = arr.shape == (2,)
    return check_points(arr, name, allow_single=True), single


def _as_points(xy: ArrayLike) -> tuple[FloatArray, bool]:
    return _as_pairs(xy, "xy_m")


__all__ = ["Elbow", "PlanarArm", "wrap_into_limits"]
