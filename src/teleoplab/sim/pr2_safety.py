"""The PR2 mechanism's safety limits: the bound on a joint's commanded effort, every cycle.

``pr2_mechanism_model/src/joint.cpp`` ``JointState::getLimits`` (repository
``PR2/pr2_mechanism``, commit ``3b10e3eca322509fb5f0e024be657c8c7624e5c0``), applied to every
joint after the controllers' update by ``RobotState::enforceSafety`` in
``pr2_controller_manager/src/controller_manager.cpp`` (same commit) and so in Gazebo too:
``pr2_gazebo_plugins/src/gazebo_ros_controller_manager.cpp`` (``PR2/pr2_simulator``, commit
``ad58416f484300e41bbab27c8bfc2a11b9a96e1d``) runs that manager each physics step, its joints
calibrated from the start (``gazebo/start_robot_calibrated``, default true), so the position
bounds act. With the URDF's effort limit ``E``, velocity limit ``V`` and the joint's
``<safety_controller>`` (:class:`~teleoplab.sim.pr2_description.SafetyController`):

- velocity bounds ``v_hi = clip(-k_position (q - soft_upper), -V, V)``,
  ``v_lo = clip(-k_position (q - soft_lower), -V, V)``;
- effort bounds ``e_hi = clip(-k_velocity (v - v_hi), -E, E)``,
  ``e_lo = clip(-k_velocity (v - v_lo), -E, E)``; the commanded effort is clipped to them.

So a joint at rest inside its soft limits may push with ``k_velocity V`` at most (20.9 N m for
the shoulder pan, 9.9 N m for the elbow flex, against their 30 N m effort limit), and the
push towards a soft limit falls to zero at it. A continuous joint (forearm and wrist roll) has
no position bounds: its velocity bounds are ``±V`` (``getLimits`` skips the soft limits of
joints that are not revolute or prismatic), its effort bounds as above.

The planar arm applies the bounds of its two joints (:data:`SHOULDER_SAFETY`,
:data:`ELBOW_SAFETY`); the 7-DOF arm those of all seven (:data:`ARM_SAFETY`,
:func:`enforce_safety`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from teleoplab.errors import InputError
from teleoplab.sim import pr2_description as d


@dataclass(frozen=True)
class JointSafety:
    """One joint's safety limits in the planar arm's angle (:mod:`teleoplab.arm.pr2`).

    k_position [1/s]; k_velocity [N m s/rad]; soft_lower_rad, soft_upper_rad [rad];
    velocity_rad_s [rad/s] and effort_nm [N m]: the URDF limits."""

    k_position: float
    k_velocity: float
    soft_lower_rad: float
    soft_upper_rad: float
    velocity_rad_s: float
    effort_nm: float

    def as_args(self) -> tuple[float, float, float, float, float, float]:
        """The arguments of :func:`effort_bounds` after ``q`` and ``v``, in its order."""
        return (
            self.k_position,
            self.k_velocity,
            self.soft_lower_rad,
            self.soft_upper_rad,
            self.velocity_rad_s,
            self.effort_nm,
        )


def effort_bounds(
    q_rad: float,
    v_rad_s: float,
    k_position: float,
    k_velocity: float,
    soft_lower_rad: float,
    soft_upper_rad: float,
    velocity_rad_s: float,
    effort_nm: float,
) -> tuple[float, float]:
    """``(effort_low, effort_high)`` [N m] of ``getLimits`` at angle ``q`` and velocity ``v``.

    Plain float arithmetic, so the compiled copy (:data:`effort_bounds_compiled`) gives the
    same bits."""
    v_hi = max(-velocity_rad_s, min(velocity_rad_s, -k_position * (q_rad - soft_upper_rad)))
    v_lo = min(velocity_rad_s, max(-velocity_rad_s, -k_position * (q_rad - soft_lower_rad)))
    e_hi = max(-effort_nm, min(effort_nm, -k_velocity * (v_rad_s - v_hi)))
    e_lo = min(effort_nm, max(-effort_nm, -k_velocity * (v_rad_s - v_lo)))
    return e_lo, e_hi


#: :func:`effort_bounds` compiled (numba), for the compiled arm's step.
effort_bounds_compiled = njit(cache=True)(effort_bounds)


def planar_safety(joint: d.Joint, sign: float, offset_rad: float) -> JointSafety:
    """``joint``'s limits in a planar angle ``q = sign θ + offset`` of its angle ``θ``.

    getLimits is odd in ``(q, v, effort)`` with the soft limits swapped, so a mirrored joint
    (``sign = -1``) has the same bounds with its soft limits mirrored and swapped."""
    s = joint.safety
    if s.soft_lower_rad is None or s.soft_upper_rad is None:
        raise InputError(f"{joint.name} is continuous: it has no soft limits")
    soft = sorted((sign * s.soft_lower_rad + offset_rad, sign * s.soft_upper_rad + offset_rad))
    return JointSafety(
        s.k_position, s.k_velocity, soft[0], soft[1], joint.velocity_rad_s, joint.effort_nm
    )


#: The planar shoulder (``q1 = pan + pi/2``) and elbow (``q2 = -flex``) of
#: :mod:`teleoplab.arm.pr2`.
SHOULDER_SAFETY = planar_safety(d.JOINTS[0], 1.0, math.pi / 2)
ELBOW_SAFETY = planar_safety(d.JOINTS[3], -1.0, 0.0)


def _arm_safety_row(joint: d.Joint) -> tuple[float, ...]:
    s = joint.safety
    bounded = s.soft_lower_rad is not None and s.soft_upper_rad is not None
    return (
        s.k_position,
        s.k_velocity,
        s.soft_lower_rad if s.soft_lower_rad is not None else 0.0,
        s.soft_upper_rad if s.soft_upper_rad is not None else 0.0,
        joint.velocity_rad_s,
        joint.effort_nm,
        1.0 if bounded else 0.0,
    )


#: The 7-DOF arm's bounds, shoulder pan to wrist roll, in the joints' own angles: one row per
#: joint of (k_position, k_velocity, soft_lower, soft_upper, V, E, has soft limits).
ARM_SAFETY = np.array([_arm_safety_row(j) for j in d.JOINTS])


@njit(cache=True)
def enforce_safety(
    qpos: np.ndarray, qvel: np.ndarray, qadr: int, dadr: int, safety: np.ndarray, tau: np.ndarray
) -> int:
    """Clip each of the arm's efforts ``tau`` [N m] (in place) to ``getLimits``' bounds at the
    joint's angle ``qpos[qadr + j]`` and velocity ``qvel[dadr + j]`` (``safety``: rows of
    :data:`ARM_SAFETY`), as ``enforceSafety`` does after the controllers; returns how many
    efforts were clipped."""
    clipped = 0
    for j in range(tau.shape[0]):
        k_p, k_v, lo, hi, v_max, e_max, bounded = safety[j]
        v_hi, v_lo = v_max, -v_max
        if bounded > 0.0:
            q = qpos[qadr + j]
            v_hi = max(-v_max, min(v_max, -k_p * (q - hi)))
            v_lo = min(v_max, max(-v_max, -k_p * (q - lo)))
        v = qvel[dadr + j]
        e_hi = max(-e_max, min(e_max, -k_v * (v - v_hi)))
        e_lo = min(e_max, max(-e_max, -k_v * (v - v_lo)))
        t = min(max(tau[j], e_lo), e_hi)
        if t != tau[j]:
            clipped += 1
            tau[j] = t
    return clipped


__all__ = [
    "ARM_SAFETY",
    "ELBOW_SAFETY",
    "SHOULDER_SAFETY",
    "JointSafety",
    "effort_bounds",
    "effort_bounds_compiled",
    "enforce_safety",
    "planar_safety",
]
