"""The PR2 right arm as MJCF: the seven joints of :mod:`.pr2_description`, simple geoms, and the
pick-and-place scene's PR2 gripper (:mod:`.mjcf`) at ``r_gripper_tool_frame``.

One body per joint, nested as the description's chain; a link welded on by a fixed joint
(upper arm, forearm, palm) is a child body without a joint, with its own ``<inertial>``. Each
joint has its limits (none for the two continuous rolls), damping and effort limit (the
torque motor's ``ctrlrange``, so MuJoCo applies no more than the description allows). The
link geoms are capsules along the links that touch nothing (``contype=0``): only the
gripper's geoms collide, as in the Cartesian scene. The arm bodies are gravity compensated
(``gravcomp``): the PR2's arms carry their own weight on passive spring counterbalances
(Wyrobek et al., "Towards a personal robotics development platform", ICRA 2008), which is why
the PR2's JT Cartesian controller has no gravity term.

Where the PR2 stood (§5.2.1, Fig. 5.2: at the table, facing it; base, torso, left arm and head
still): its base centre ``BASE_XY_M`` behind the table's near edge (the base under the
table's overhang), facing +x, with the torso lifted ``TORSO_LIFT_M``. The dissertation gives
no numbers for these; they are a scene setting chosen so that both targets are inside the
arm's reach with the gripper level, not fitted to any result.
"""

from __future__ import annotations

from teleoplab.sim.pr2_description import (
    JOINTS,
    TOOL_FRAME_M,
    TORSO_LIFT_X_M,
    TORSO_LIFT_Z0_M,
    Inertial,
    Joint,
)

#: The PR2 base centre in the table frame [m] (x forward from the robot, y left), and the
#: table top's height above the floor [m] (the scene's floor is 0.75 m below the table top).
BASE_XY_M = (-0.70, 0.0)
TABLE_TOP_ABOVE_FLOOR_M = 0.75
TORSO_LIFT_M = 0.20

#: Link geoms: (from the joint frame, to, radius) [m], along each link as the description
#: lays it out (upper arm 0.4 m, forearm 0.321 m, the palm to the tool frame).
_LINK_GEOMS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float], float]] = {
    "r_shoulder_pan_link": ((0.0, 0.0, -0.25), (0.0, 0.0, 0.05), 0.09),
    "r_shoulder_lift_link": ((0.0, 0.0, 0.0), (0.06, 0.0, 0.0), 0.07),
    "r_upper_arm_link": ((0.06, 0.0, 0.0), (0.35, 0.0, 0.0), 0.055),
    "r_elbow_flex_link": ((0.0, -0.04, 0.0), (0.0, 0.04, 0.0), 0.05),
    "r_forearm_link": ((0.04, 0.0, 0.0), (0.28, 0.0, 0.0), 0.045),
    "r_wrist_flex_link": ((0.0, -0.03, 0.0), (0.0, 0.03, 0.0), 0.03),
}


def torso_lift_pos_m() -> tuple[float, float, float]:
    """``torso_lift_link`` in the table frame [m]."""
    bx, by = BASE_XY_M
    z = -TABLE_TOP_ABOVE_FLOOR_M + TORSO_LIFT_Z0_M + TORSO_LIFT_M
    return (bx + TORSO_LIFT_X_M, by, z)


def _inertial(link: Inertial) -> str:
    c = " ".join(f"{v:.10g}" for v in link.com_m)
    i = " ".join(f"{v:.12g}" for v in link.inertia_kgm2)
    return f'<inertial pos="{c}" mass="{link.mass_kg:.10g}" fullinertia="{i}"/>'


def _geom(link: Inertial) -> str:
    spec = _LINK_GEOMS.get(link.name)
    if spec is None:
        return ""
    a, b, r = spec
    ft = " ".join(f"{v:.6g}" for v in (*a, *b))
    return (
        f'<geom name="{link.name}" type="capsule" fromto="{ft}" size="{r}" '
        'contype="0" conaffinity="0" mass="0" rgba=".55 .6 .65 1"/>'
    )


def _joint(joint: Joint) -> str:
    ax = " ".join(f"{v:g}" for v in joint.axis)
    rng = (
        f'limited="true" range="{joint.limits_rad[0]:.10g} {joint.limits_rad[1]:.10g}"'
        if joint.limits_rad is not None
        else 'limited="false"'
    )
    return (
        f'<joint name="{joint.name}" type="hinge" axis="{ax}" {rng} '
        f'damping="{joint.damping_nms:g}" '
        f'actuatorfrcrange="{-joint.effort_nm:g} {joint.effort_nm:g}"/>'
    )


def arm_xml(hand_body: str) -> str:
    """The arm's body tree, rooted at ``torso_lift_link``, with ``hand_body`` (the gripper's
    ``<body>``, its frame at the tool frame: x along the fingers, y across the jaw) at
    ``r_gripper_tool_frame``; a site ``tool`` marks the tool frame."""
    tx, ty, tz = torso_lift_pos_m()
    inner = (
        f'<site name="tool" pos="{TOOL_FRAME_M[0]} {TOOL_FRAME_M[1]} {TOOL_FRAME_M[2]}" '
        f'size="0.005"/>\n<body name="tool_mount" pos="{TOOL_FRAME_M[0]} {TOOL_FRAME_M[1]} '
        f'{TOOL_FRAME_M[2]}">{hand_body}</body>'
    )
    for joint in reversed(JOINTS):
        first, *welded = joint.links
        welded_xml = "".join(
            f'<body name="{link.name}">{_inertial(link)}{_geom(link)}</body>' for link in welded
        )
        inner = (
            f'<body name="{first.name}" pos="{" ".join(f"{v:.10g}" for v in joint.origin_m)}" '
            f'gravcomp="1">\n{_joint(joint)}{_inertial(first)}{_geom(first)}{welded_xml}\n'
            f"{inner}\n</body>"
        )
    torso = (
        '<geom name="torso" type="box" pos="0 0 -0.3" size="0.12 0.15 0.35" '
        'contype="0" conaffinity="0" rgba=".35 .35 .4 1"/>'
    )
    pos = f"{tx:.6g} {ty:.6g} {tz:.6g}"
    return f'<body name="torso_lift_link" pos="{pos}">{torso}\n{inner}\n</body>'


def arm_actuators_xml() -> str:
    """One torque motor per joint, limited to the description's effort limit [N m]."""
    return "".join(
        f'<motor name="{j.name}" joint="{j.name}" ctrlrange="{-j.effort_nm:g} {j.effort_nm:g}"/>'
        for j in JOINTS
    )


__all__ = ["BASE_XY_M", "TORSO_LIFT_M", "arm_actuators_xml", "arm_xml", "torso_lift_pos_m"]
