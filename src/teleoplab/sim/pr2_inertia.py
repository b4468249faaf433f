"""Masses, centres of mass and inertias of the PR2 right arm, reduced to the shoulder plane.

Values are the ``<inertial>`` blocks of the PR2 URDF (``PR2/pr2_common``,
``pr2_description/urdf/shoulder_v0/shoulder.urdf.xacro``, ``upper_arm_v0/upper_arm.urdf.xacro``,
``forearm_v0/forearm.urdf.xacro``, ``gripper_v0/gripper.urdf.xacro``), with the joint damping
of the same files and the default arm gains of ``pr2_controller_configuration``
(``pr2_arm_controllers.yaml``: shoulder pan p = 2400, d = 18; elbow flex p = 700, d = 4).

In the planar configuration of §3.2.1 the upper-arm roll joint turns the elbow-flex axis
vertical, so for every link after it the inertia about the vertical is the URDF's ``iyy``; for
the shoulder pan and lift links (before the roll) it is ``izz``. Each centre of mass is given as
the distance along the link from the joint that moves it (the URDF's x offsets plus the joint
origins: shoulder lift 0.1 m from the pan axis, elbow 0.4 m beyond it, wrist 0.321 m beyond the
elbow). Lateral offsets (≤ 2.5 cm) are kept; vertical offsets do not act in the plane.
The URDF's "dummy" 0.1 kg roll links are left out, as its comments ask. The numbers are
:mod:`teleoplab.sim.pr2_description`'s, the seven-joint arm's (one copy of the description).
"""

from __future__ import annotations

from dataclasses import dataclass

from teleoplab.sim import pr2_description as d


@dataclass(frozen=True)
class LinkInertial:
    """One URDF link's inertial, in the planar link frame of the joint that moves it.

    along_m: centre of mass along the link from the joint [m]; lateral_m: to the link's left
    [m]; mass_kg [kg]; izz_kgm2: inertia about the vertical through the centre of mass [kg m²].
    """

    name: str
    mass_kg: float
    along_m: float
    lateral_m: float
    izz_kgm2: float


def _planar(link: d.Inertial, along_from_joint_m: float, vertical: int) -> LinkInertial:
    """A link of the description in the plane: its centre of mass ``along_from_joint_m`` plus
    its x offset along the link, its y offset lateral, and its inertia about the axis that is
    vertical in the plane (``vertical``: 1 for ``iyy``, 2 for ``izz``)."""
    x, y, _ = link.com_m
    izz = link.inertia_kgm2[vertical]
    return LinkInertial(link.name, link.mass_kg, along_from_joint_m + x, y, izz)


_IZZ, _IYY = 2, 1

#: Bodies carried by the shoulder pan joint (the robot's upper arm in the plane).
UPPER_ARM_LINKS: tuple[LinkInertial, ...] = (
    _planar(d.SHOULDER_PAN_LINK, 0.0, _IZZ),
    _planar(d.SHOULDER_LIFT_LINK, 0.1, _IZZ),
    _planar(d.UPPER_ARM_LINK, 0.1, _IYY),
)

#: Bodies carried by the elbow flex joint, wrist fixed (forearm, wrist and gripper).
FOREARM_LINKS: tuple[LinkInertial, ...] = (
    _planar(d.ELBOW_FLEX_LINK, 0.0, _IYY),
    _planar(d.FOREARM_LINK, 0.0, _IYY),
    _planar(d.WRIST_FLEX_LINK, 0.321, _IYY),
    _planar(d.GRIPPER_PALM_LINK, 0.321, _IYY),
    # the two finger and two fingertip links (0.17126 + 0.17389 + 2 × 0.04419 kg), lumped
    LinkInertial("r_gripper_fingers", 0.43353, 0.321 + 0.07691 + 0.036, 0.0, 0.00072),
)

_PAN, _ELBOW = d.JOINTS[0], d.JOINTS[3]
#: URDF ``<dynamics damping>`` [N m s/rad] of the shoulder pan and elbow flex joints.
SHOULDER_DAMPING_NMS = _PAN.damping_nms
ELBOW_DAMPING_NMS = _ELBOW.damping_nms

#: URDF effort limits [N m] of the two joints.
SHOULDER_EFFORT_NM = _PAN.effort_nm
ELBOW_EFFORT_NM = _ELBOW.effort_nm

#: PR2 default arm controller gains (pr2_arm_controllers.yaml): p [N m/rad], d [N m s/rad].
SHOULDER_KP = 2400.0
SHOULDER_KD = 18.0
ELBOW_KP = 700.0
ELBOW_KD = 4.0
