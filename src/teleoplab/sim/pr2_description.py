"""The PR2 right arm as its published robot description gives it: seven joints, their links.

Every number is from Willow Garage's ``pr2_description`` (repository ``PR2/pr2_common``,
commit ``c36a5c9c8d5e97d2d53a7c75fa57a3257a7c63cc``, release 1.13.1), expanded for the right
side (``reflect = -1``):

- ``urdf/shoulder_v0/shoulder.urdf.xacro``: shoulder pan, shoulder lift and upper-arm roll
  joints and the shoulder pan and lift links;
- ``urdf/upper_arm_v0/upper_arm.urdf.xacro``: the upper-arm link (its right-side inertial),
  elbow flex and forearm roll joints, the elbow flex link;
- ``urdf/forearm_v0/forearm.urdf.xacro``: the forearm link, wrist flex and wrist roll joints,
  the wrist flex link;
- ``urdf/gripper_v0/gripper.urdf.xacro``: the palm link and ``r_gripper_tool_frame``, 0.18 m
  ahead of the wrist roll axis;
- each joint's ``<safety_controller>`` tag in the same three arm files (soft limits as the
  xacro writes them: ``limit + margin``);
- ``robots/pr2.urdf.xacro``: the right shoulder 0.188 m to the right of ``torso_lift_link``,
  ``torso_lift_link`` at (-0.05, 0, 0.739675) m from ``base_link`` plus the torso's lift,
  ``base_link`` 0.051 m above ``base_footprint`` (``urdf/base_v0/base.urdf.xacro``).

Each joint's origin is its frame in its parent link's frame (every ``rpy`` of the chain is
zero, so the frames stay parallel at q = 0: x forward, y left, z up). The "dummy" 0.1 kg roll
links (the description's comments: "dummy mass, to be removed"; the wrist roll masses "are on
gripper_palm") are left out, as in :mod:`teleoplab.sim.pr2_inertia`. No physics here: the
MJCF is built from these in :mod:`teleoplab.sim.pr2_arm_mjcf`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Inertial:
    """A link's ``<inertial>``: mass [kg], centre of mass in the link frame [m] and the
    inertia about it, ``(ixx, iyy, izz, ixy, ixz, iyz)`` [kg m²] (MuJoCo's fullinertia order)."""

    name: str
    mass_kg: float
    com_m: Vec3
    inertia_kgm2: tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class SafetyController:
    """A joint's ``<safety_controller>``: the PR2 mechanism's bound on its commanded effort
    (:mod:`teleoplab.sim.pr2_safety`). k_position [1/s]: the velocity bound's pull per radian
    inside a soft limit; k_velocity [N m s/rad]: the effort bound's per rad/s of velocity below
    that bound; soft_lower_rad, soft_upper_rad [rad], None on a continuous joint."""

    k_position: float
    k_velocity: float
    soft_lower_rad: float | None = None
    soft_upper_rad: float | None = None


@dataclass(frozen=True)
class Joint:
    """One revolute (``limits_rad`` given) or continuous (None) joint of the arm.

    origin_m: the joint frame in the parent link frame [m]; axis: unit vector in the joint
    frame; effort_nm: the description's effort limit [N m] (the JT controller's saturation);
    damping_nms [N m s/rad]; velocity_rad_s: its velocity limit, already scaled by the
    description's ``VELOCITY_LIMIT_SCALE`` (0.6); links: the links this joint moves up to the
    next joint (fixed joints weld them on); safety: its ``<safety_controller>``."""

    name: str
    origin_m: Vec3
    axis: Vec3
    limits_rad: tuple[float, float] | None
    effort_nm: float
    damping_nms: float
    velocity_rad_s: float
    links: tuple[Inertial, ...]
    safety: SafetyController


_SCALE = 0.6  # common.xacro: VELOCITY_LIMIT_SCALE
_REFLECT = -1.0  # the right side

SHOULDER_PAN_LINK = Inertial(
    "r_shoulder_pan_link",
    25.799322,
    (-0.001201, 0.024513, -0.098231),
    (0.866179142480, 0.87421714893, 0.27353821674, -0.06086507933, -0.12118061183, -0.05886609911),
)
SHOULDER_LIFT_LINK = Inertial(
    "r_shoulder_lift_link",
    2.74988,
    (0.02195, -0.02664, -0.03127),
    (0.02105584615, 0.02127223737, 0.01975753814, 0.00496704022, -0.00194808955, 0.00110425490),
)
UPPER_ARM_LINK = Inertial(  # the right-side values (uar_*)
    "r_upper_arm_link",
    6.01769,
    (0.21398, -0.01621, -0.00020),
    (0.01537748957, 0.07473670440, 0.07608763307, 0.00375711247, -0.00070852914, -0.00017936450),
)
ELBOW_FLEX_LINK = Inertial(
    "r_elbow_flex_link",
    1.90327,
    (0.01014, 0.00032, -0.01211),
    (0.00346541989, 0.00441606455, 0.00359156824, 0.00004066825, 0.00043171614, -0.00003968914),
)
FOREARM_LINK = Inertial(
    "r_forearm_link",
    2.57968,
    (0.18791, -0.00017, -0.00912),
    (0.00364857222, 0.01507736897, 0.01659310749, 0.00005215877, 0.00071534842, -0.00001310770),
)
WRIST_FLEX_LINK = Inertial(
    "r_wrist_flex_link",
    0.61402,
    (-0.00157, 0.0, -0.00075),
    (0.00065165722, 0.00019824443, 0.00064450498, 0.00000028864, 0.00000303477, -0.00000022645),
)
GRIPPER_PALM_LINK = Inertial(
    "r_gripper_palm_link",
    0.58007,
    (0.06623, 0.00053, -0.00119),
    (0.00035223921, 0.00067741312, 0.00086563316, -0.00001580476, -0.00000091750, -0.00000059554),
)

#: The seven joints, shoulder to wrist; the first one's parent is ``torso_lift_link``.
JOINTS: tuple[Joint, ...] = (
    Joint(
        "r_shoulder_pan_joint",
        (0.0, -0.188, 0.0),
        (0.0, 0.0, 1.0),
        (_REFLECT * math.pi / 4 - 1.5, _REFLECT * math.pi / 4 + 1.5),
        30.0,
        10.0,
        _SCALE * 3.48,
        (SHOULDER_PAN_LINK,),
        SafetyController(
            100.0, 10.0, _REFLECT * math.pi / 4 - 1.5 + 0.15, _REFLECT * math.pi / 4 + 1.5 - 0.15
        ),
    ),
    Joint(
        "r_shoulder_lift_joint",
        (0.1, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (-0.5236, 1.3963),
        30.0,
        10.0,
        _SCALE * 3.47,
        (SHOULDER_LIFT_LINK,),
        SafetyController(100.0, 10.0, -0.5236 + 0.17, 1.3963 - 0.10),
    ),
    Joint(
        "r_upper_arm_roll_joint",
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        (_REFLECT * 1.55 - 2.35, _REFLECT * 1.55 + 2.35),
        30.0,
        0.1,
        _SCALE * 5.45,
        (UPPER_ARM_LINK,),
        SafetyController(100.0, 2.0, _REFLECT * 1.55 - 2.35 + 0.15, _REFLECT * 1.55 + 2.35 - 0.15),
    ),
    Joint(
        "r_elbow_flex_joint",
        (0.4, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (-2.3213, 0.0),
        30.0,
        1.0,
        _SCALE * 5.5,
        (ELBOW_FLEX_LINK,),
        SafetyController(100.0, 3.0, -2.3213 + 0.2, 0.0 - 0.15),
    ),
    Joint(
        "r_forearm_roll_joint",
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        None,
        30.0,
        0.1,
        _SCALE * 6.0,
        (FOREARM_LINK,),
        SafetyController(0.0, 1.0),
    ),
    Joint(
        "r_wrist_flex_joint",
        (0.321, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (-2.18, 0.0),
        10.0,
        0.1,
        _SCALE * 5.13,
        (WRIST_FLEX_LINK,),
        SafetyController(20.0, 4.0, -2.18 + 0.18, 0.0 - 0.10),
    ),
    Joint(
        "r_wrist_roll_joint",
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        None,
        10.0,
        0.1,
        _SCALE * 6.0,
        (GRIPPER_PALM_LINK,),
        SafetyController(0.0, 2.0),
    ),
)

JOINT_NAMES: tuple[str, ...] = tuple(j.name for j in JOINTS)
#: ``r_gripper_tool_frame`` in the wrist roll (= palm) link frame [m].
TOOL_FRAME_M: Vec3 = (0.18, 0.0, 0.0)
#: ``torso_lift_link`` above ``base_footprint`` at zero lift [m] (0.051 + 0.739675), and its
#: x offset from the base's centre [m].
TORSO_LIFT_Z0_M = 0.051 + 0.739675
TORSO_LIFT_X_M = -0.05
TORSO_LIFT_RANGE_M = (0.0, 0.33)
EFFORT_LIMITS_NM: tuple[float, ...] = tuple(j.effort_nm for j in JOINTS)

__all__ = [
    "EFFORT_LIMITS_NM",
    "JOINTS",
    "JOINT_NAMES",
    "TOOL_FRAME_M",
    "TORSO_LIFT_RANGE_M",
    "TORSO_LIFT_X_M",
    "TORSO_LIFT_Z0_M",
    "Inertial",
    "Joint",
    "SafetyController",
]
