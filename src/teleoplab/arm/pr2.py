"""The PR2 right arm reduced to the planar two-link arm of 3.2.1.

Dimensions and limits come from Willow Garage's published robot description
(``pr2_description``: ``urdf/shoulder_v0``, ``urdf/upper_arm_v0``, ``urdf/forearm_v0``,
``urdf/gripper_v0`` xacros, as loaded by ROS and Gazebo, the simulator the dissertation used,
2.2 and 3.2.1), also tabulated in the PR2 User Manual (Willow Garage, 2012):

=============================================  =========  ===================================
joint origin in its parent link                 value      role in the planar arm
=============================================  =========  ===================================
``r_shoulder_lift_joint`` from pan axis         0.100 m    part of the upper arm
``r_elbow_flex_joint`` from upper-arm roll      0.400 m    part of the upper arm
``r_wrist_flex_joint`` from forearm roll        0.321 m    part of the forearm
``r_gripper_tool_frame_joint`` from wrist roll  0.180 m    wrist fixed: rigid hand extension
``r_shoulder_pan_joint`` limits                 [-2.2854, 0.7146] rad (0 = straight ahead)
``r_elbow_flex_joint`` limits                   [-2.3213, 0.0] rad (0 = straight)
``r_upper_arm_roll_joint`` limits               [-3.9, 0.8] rad
=============================================  =========  ===================================

In the horizontal plane (shoulder lift 0, upper-arm roll -pi/2, wrist straight) the pan axis
is the planar shoulder and the elbow-flex axis is vertical, so the 0.100 m pan-to-lift offset
lies along the upper arm: ``upper_arm_m = 0.100 + 0.400 = 0.500``. The **hand point** is
``r_gripper_tool_frame``, the point between the fingertip pads that PR2 software commands
and grasps with: ``forearm_m = 0.321 + 0.180 = 0.501``. The reach is 1.001 m.

Angles: pan 0 points forward (+y here), positive to the left, so ``q1 = pan + pi/2`` gives
``q1`` in [-0.7146, 2.2854] rad. With the upper arm rolled by -pi/2 a negative elbow flex bends
the forearm counter-clockwise seen from above, i.e. the elbow-out bend ``q2 = -flex`` in
[0, 2.3213] rad. The elbow-in mirror would need a roll of +pi/2 or -3pi/2, both outside the
right arm's roll limits, so elbow-out is the only in-plane configuration the right PR2 arm has:
the physical reason the dissertation's controller "always" chose it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.arm.planar import PlanarArm

PR2_SHOULDER_PAN_TO_LIFT_M = 0.100
PR2_UPPER_ARM_M = 0.400
PR2_FOREARM_M = 0.321
PR2_WRIST_TO_TOOL_FRAME_M = 0.180
PR2_SHOULDER_PAN_LIMITS_RAD = (-2.2853981634, 0.714601836603)
PR2_ELBOW_FLEX_LIMITS_RAD = (-2.3213, 0.0)
PR2_UPPER_ARM_ROLL_ELBOW_OUT_RAD = -np.pi / 2

PR2_RIGHT_ARM = PlanarArm(
    upper_arm_m=PR2_SHOULDER_PAN_TO_LIFT_M + PR2_UPPER_ARM_M,
    forearm_m=PR2_FOREARM_M + PR2_WRIST_TO_TOOL_FRAME_M,
    shoulder_limits_rad=(
        PR2_SHOULDER_PAN_LIMITS_RAD[0] + np.pi / 2,
        PR2_SHOULDER_PAN_LIMITS_RAD[1] + np.pi / 2,
    ),
    elbow_limits_rad=(-PR2_ELBOW_FLEX_LIMITS_RAD[1], -PR2_ELBOW_FLEX_LIMITS_RAD[0]),
    name="PR2 right arm (planar)",
)


def to_pr2_joints(q_rad: np.ndarray) -> dict[str, np.ndarray]:
    """PR2 joint angles [rad] for planar elbow-out angles ``q`` of shape ``(n, 2)`` or ``(2,)``.

    Returns the four joints that move or are held (shoulder lift and wrist stay at 0).
    """
    q = np.asarray(q_rad, dtype=np.float64)
    return {
        "r_shoulder_pan_joint": q[..., 0] - np.pi / 2,
        "r_shoulder_lift_joint": np.zeros_like(q[..., 0]),
        "r_upper_arm_roll_joint": np.full_like(q[..., 0], PR2_UPPER_ARM_ROLL_ELBOW_OUT_RAD),
        "r_elbow_flex_joint": -q[..., 1],
    }


def from_pr2_joints(pan_rad: ArrayLike, flex_rad: ArrayLike) -> np.ndarray:
    """Planar elbow-out angles ``q`` [rad], shape ``(..., 2)``, from the PR2's shoulder pan and
    elbow flex (the inverse of :func:`to_pr2_joints`: ``q1 = pan + pi/2``, ``q2 = -flex``)."""
    pan, flex = np.asarray(pan_rad, dtype=np.float64), np.asarray(flex_rad, dtype=np.float64)
    return np.stack((pan + np.pi / 2, -flex), axis=-1)


__all__ = [
    "PR2_ELBOW_FLEX_LIMITS_RAD",
    "PR2_FOREARM_M",
    "PR2_RIGHT_ARM",
    "PR2_SHOULDER_PAN_LIMITS_RAD",
    "PR2_SHOULDER_PAN_TO_LIFT_M",
    "PR2_UPPER_ARM_M",
    "PR2_WRIST_TO_TOOL_FRAME_M",
    "from_pr2_joints",
    "to_pr2_joints",
]
