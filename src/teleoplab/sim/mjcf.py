"""The pick-and-place scene as MJCF text (§5.2-5.3, Figs. 5.1-5.3), built from the object specs.

Bodies: a table with a white target (on the table) and a blue target platform (on a one-axis
load cell: a stiff z spring, plus stiff x/y mounts so its two ADXL321s feel lateral shocks);
the robot hand on a 3-DOF Cartesian base whose position actuators are the Cartesian controller
of §5.2.3 (for a Cartesian base the Jacobian-transpose law is a PD in Cartesian space), or
on the PR2's seven-joint right arm (``robot="pr2-arm"``, :mod:`.pr2_arm_mjcf`); the
PR2-like parallel-jaw gripper (two slide fingers coupled by an equality, driven through a
fixed "aperture" tendon; the finger joints' large damping is the gearbox that limits the
aperture rate to 0.04 m/s at stall force, §4.2.1); 22 touch cells per finger (15 on the pad,
§4.2.1); a wrist accelerometer; the object; and the wearable device's 1-DOF joint (§4.2.2),
a separate non-colliding body so one ``mj_step`` integrates robot, scene and device together.
"""

from __future__ import annotations

import itertools

from teleoplab.errors import ConfigError
from teleoplab.sim.objects import CupWallSpec, ObjectSpec
from teleoplab.sim.pr2_arm_mjcf import arm_actuators_xml, arm_xml

WHITE_XY_M = (0.0, 0.15)
BLUE_XY_M = (0.0, -0.15)
TARGET_RADIUS_M = 0.06
PLATFORM_TOP_M = 0.02
TABLE_HALF_M = (0.45, 0.45)
HAND_HOME_M = (-0.22, 0.15, 0.12)

STALL_FORCE_N = 30.0  # per finger; the renderer's 29.1 N clip point is the stall (§4.3.2)
MAX_APERTURE_M = 0.086  # PR2 gripper fully open
FINGER_DAMPING_NS_PER_M = STALL_FORCE_N / 0.02  # 0.02 m/s per finger = 0.04 m/s aperture
#: reflected inertia of the gripper motor through its high reduction (per finger); heavy enough
#: that the PR2 default PD (kd = 1000 N s/m, applied once per 1 ms tick) stays well damped
FINGER_ARMATURE_KG = 2.0
FINGER_HALF_M = (0.0375, 0.005, 0.012)  # x (length), y (thickness), z (height)
FINGER_CENTRE_X_M = -0.0175
PAD_HALF_X_M = 0.02  # the sensorised fingertip; the link behind it is recessed 3 mm
PAD_CELL_X_M = (-0.016, -0.008, 0.0, 0.008, 0.016)
PAD_CELL_Z_M = (-0.008, 0.0, 0.008)
CARTESIAN_KP_N_PER_M = 800.0
CARTESIAN_KD_NS_PER_M = 62.0
HAND_MASS_KG = 1.5
PLATFORM_MASS_KG = 0.3
LOADCELL_K_N_PER_M = 5.0e4
DEVICE_ARMATURE_KGM2 = 5.0e-4  # link + 275:1 reflected rotor inertia (RE13 rotor ≈ 5e-9 kg m²)
DEVICE_TORQUE_NM = 0.363  # continuous motor torque at the output (§4.2.2)


def _edges(centres: tuple[float, ...], outer_m: float) -> list[tuple[float, float]]:
    """Cell (centre, half-size) tiling ``[-outer, outer]`` so no contact point falls between."""
    cuts = [-outer_m, *((a + b) / 2 for a, b in itertools.pairwise(centres)), outer_m]
    return [((lo + hi) / 2, (hi - lo) / 2) for lo, hi in itertools.pairwise(cuts)]


def _finger(side: str, sign: int) -> str:
    """One finger: a fingertip pad, a recessed link behind it, and 22 pressure cells."""
    hx, hy, hz = FINGER_HALF_M
    cy = sign * hy  # inner face at y = 0 of the finger body (moves with the joint)
    side_y = hy - 0.002  # side cells stay clear of the pad face's edge (no double counting)
    cells = [(f"{side}_back", 0.0, 2 * cy, 0.0, 0.012, 0.003, 0.008)]
    tip = PAD_HALF_X_M
    for k, z in enumerate((-0.006, 0.006)):
        cells.append((f"{side}_tip{k}", tip, cy, z, 0.003, side_y, 0.006))
    for k, x in enumerate((-0.01, 0.01)):
        cells.append((f"{side}_top{k}", x, cy, hz, 0.01, side_y, 0.003))
        cells.append((f"{side}_bot{k}", x, cy, -hz, 0.01, side_y, 0.003))
    for iz, (z, sz) in enumerate(_edges(PAD_CELL_Z_M, hz + 0.001)):
        for ix, (x, sx) in enumerate(_edges(PAD_CELL_X_M, PAD_HALF_X_M + 0.001)):
            cells.append((f"{side}_pad{iz}{ix}", x, 0.0, z, sx, 0.0015, sz))
    sites = "\n".join(
        f'<site name="{n}" type="box" pos="{x} {y} {z}" size="{sx} {sy} {sz}" rgba="0 1 0 .2"/>'
        for n, x, y, z, sx, sy, sz in cells
    )
    link_len = (2 * hx - 2 * PAD_HALF_X_M) / 2
    link_x = FINGER_CENTRE_X_M - hx + link_len
    return f"""
      <body name="finger_{side}" gravcomp="1">
        <joint name="finger_{side}" type="slide" axis="0 {sign} 0" range="0 {MAX_APERTURE_M / 2}"
               damping="{FINGER_DAMPING_NS_PER_M}" armature="{FINGER_ARMATURE_KG}"/>
        <geom name="finger_{side}" type="box" pos="0 {cy} 0"
              size="{PAD_HALF_X_M} {hy} {hz}" mass="0.03" rgba=".3 .3 .35 1" condim="4"
              friction="1 0.005 0.0001"/>
        <geom name="link_{side}" type="box" pos="{link_x} {cy + sign * 0.003} 0"
              size="{link_len} {hy} {hz}" mass="0.02" rgba=".3 .3 .35 1"/>
        {sites}
      </body>"""


def cell_names() -> list[str]:
    """The 22 cell names of one finger in the PR2 ordering (0 back, 1-6 sides, 7-21 the 3 x 5
    pad, row-major in z then x), as in ``_finger`` and :mod:`teleoplab.haptics.pressure`."""
    pad = [f"pad{iz}{ix}" for iz in range(3) for ix in range(5)]
    return ["back", "tip0", "tip1", "top0", "bot0", "top1", "bot1", *pad]


def _cup_walls(spec: ObjectSpec, wall: CupWallSpec, z_mid: float) -> str:
    parts = []
    for side, sign in (("left", 1), ("right", -1)):
        parts.append(f"""
        <body name="wall_{side}" pos="0 {sign * (spec.half_width_m - 0.002)} {z_mid}">
          <joint name="wall_{side}" type="slide" axis="0 {-sign} 0"
                 range="0 {wall.max_deflection_m}" stiffness="{wall.k_post_n_per_m}"
                 damping="{wall.damping_ns_per_m}"/>
          <geom name="wall_{side}" type="box" size="{spec.half_depth_m * 0.7} 0.002 {z_mid - 0.007}"
                mass="{wall.pad_mass_kg}" rgba=".9 .2 .2 1" friction="{spec.friction} 0.005 0.0001"
                condim="4"/>
        </body>""")
    return "".join(parts)


def _cup_body(spec: ObjectSpec, wall: CupWallSpec) -> str:
    """Rigid parts of the cup: base, rim and the two walls along x (the jaws squeeze y)."""
    r, h = spec.half_width_m, spec.height_m
    rest = spec.mass_kg - 2 * wall.pad_mass_kg
    style = f'rgba=".9 .2 .2 .9" condim="4" friction="{spec.friction} 0.005 0.0001"'
    return (
        f'<geom name="object" type="cylinder" size="{r} 0.0025" pos="0 0 0.0025"'
        f' mass="{rest * 0.55}" {style}/>'
        f'<geom name="cup_rim" type="cylinder" size="{r} 0.0025" pos="0 0 {h - 0.0025}"'
        f' mass="{rest * 0.25}" {style}/>'
        f'<geom name="cup_front" type="box" size="0.002 0.012 {h / 2 - 0.008}"'
        f' pos="{spec.half_depth_m - 0.002} 0 {h / 2}" mass="{rest * 0.1}" {style}/>'
        f'<geom name="cup_back" type="box" size="0.002 0.012 {h / 2 - 0.008}"'
        f' pos="{-spec.half_depth_m + 0.002} 0 {h / 2}" mass="{rest * 0.1}" {style}/>'
    )


def _object(spec: ObjectSpec, wall: CupWallSpec | None) -> str:
    h = spec.height_m / 2
    if wall is None:
        body = (
            f'<geom name="object" type="box" size="{spec.half_depth_m} {spec.half_width_m} {h}"'
            f' pos="0 0 {h}" mass="{spec.mass_kg}" rgba=".95 .75 .1 1" condim="4"'
            f' friction="{spec.friction} 0.005 0.0001"/>'
        )
        extra = ""
    else:
        body, extra = _cup_body(spec, wall), _cup_walls(spec, wall, h)
    return f"""
    <body name="object" pos="{WHITE_XY_M[0]} {WHITE_XY_M[1]} 0">
      <freejoint name="object"/>
      {body}
      <site name="object_base" type="box" pos="0 0 0" size="{spec.half_depth_m + 0.01}
            {spec.half_width_m + 0.01} 0.004" rgba="0 0 1 .2"/>
      <site name="object_centre" pos="0 0 {h}"/>
      {extra}
    </body>"""


def _wall_actuators(wall: CupWallSpec | None) -> str:
    if wall is None:
        return ""
    return "".join(
        f'<position name="wall_{s}" joint="wall_{s}" kp="{wall.k_wall_n_per_m}"'
        f' forcerange="{-wall.buckle_n} {wall.buckle_n}" ctrlrange="0 {wall.max_deflection_m}"/>'
        for s in ("left", "right")
    )


#: What carries the gripper: its 3-DOF Cartesian base, or the PR2's 7-DOF right arm.
ROBOTS = ("slides", "pr2-arm")
#: The gripper's own mass on the arm: the palm's inertial is the wrist roll body's
#: (``r_gripper_palm_link``, :mod:`teleoplab.sim.pr2_description`), so the hand's palm geom
#: only shapes contacts.
ARM_PALM_GEOM_MASS_KG = 0.001


def _hand_parts(palm_mass_kg: float) -> str:
    """The gripper in its own frame (x along the fingers, y across the jaw, origin between the
    fingertip pads): palm, wrist, the wrist accelerometer's site and the two fingers."""
    return f"""
      <geom name="palm" type="box" pos="-0.075 0 0.004" size="0.02 0.05 0.02" mass="{palm_mass_kg}"
            rgba=".25 .25 .3 1"/>
      <geom name="wrist" type="cylinder" pos="-0.14 0 0.012" size="0.03 0.045" euler="0 1.5708 0"
            mass="0.01" rgba=".25 .25 .3 1"/>
      <site name="wrist_imu" pos="-0.09 0 0"/>
      {_finger("left", 1)}
      {_finger("right", -1)}"""


def _robot(robot: str) -> str:
    """The gripper on its carrier."""
    if robot == "pr2-arm":
        return arm_xml(
            f'<body name="hand" gravcomp="1">{_hand_parts(ARM_PALM_GEOM_MASS_KG)}</body>'
        )
    return f"""<body name="hand" pos="0 0 0" gravcomp="1">
      <joint name="hand_x" type="slide" axis="1 0 0" range="-0.45 0.3"
             damping="{CARTESIAN_KD_NS_PER_M}"/>
      <joint name="hand_y" type="slide" axis="0 1 0" range="-0.4 0.4"
             damping="{CARTESIAN_KD_NS_PER_M}"/>
      <joint name="hand_z" type="slide" axis="0 0 1" range="-0.1 0.4"
             damping="{CARTESIAN_KD_NS_PER_M}"/>
      {_hand_parts(HAND_MASS_KG)}
    </body>"""


def _robot_actuators(robot: str) -> str:
    if robot == "pr2-arm":
        return arm_actuators_xml()
    return f"""
    <position name="hand_x" joint="hand_x" kp="{CARTESIAN_KP_N_PER_M}" ctrlrange="-0.45 0.3"/>
    <position name="hand_y" joint="hand_y" kp="{CARTESIAN_KP_N_PER_M}" ctrlrange="-0.4 0.4"/>
    <position name="hand_z" joint="hand_z" kp="{CARTESIAN_KP_N_PER_M}" ctrlrange="-0.1 0.4"/>"""


def scene_xml(
    spec: ObjectSpec,
    wall: CupWallSpec | None,
    timestep_s: float = 0.001,
    robot: str = "slides",
) -> str:
    """The whole scene; ``wall`` is given for the cup and ``None`` for the rigid block;
    ``robot`` (one of :data:`ROBOTS`) carries the gripper: the three Cartesian slides, or the
    PR2 right arm (:mod:`teleoplab.sim.pr2_arm_mjcf`)."""
    if robot not in ROBOTS:
        raise ConfigError(f"unknown robot {robot!r}; choose one of {', '.join(ROBOTS)}")
    tx, ty = TABLE_HALF_M
    bx, by = BLUE_XY_M
    pad_sensors = "".join(
        f'<touch name="{side}_{c}" site="{side}_{c}"/>'
        for side in ("left", "right")
        for c in cell_names()
    )
    return f"""<mujoco model="teleoplab_pick_and_place">
  <compiler angle="radian"/>
  <option timestep="{timestep_s}" integrator="implicitfast" cone="elliptic" impratio="2"/>
  <default><geom solref="0.004 1" solimp="0.95 0.99 0.001"/></default>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 .1" pos="0 0 -0.75" rgba=".5 .5 .5 1"/>
    <geom name="table" type="box" size="{tx} {ty} 0.02" pos="0 0 -0.02" rgba=".6 .45 .3 1"
          friction="0.5 0.005 0.0001"/>
    <geom name="white_target" type="cylinder" size="{TARGET_RADIUS_M} 0.0005"
          pos="{WHITE_XY_M[0]} {WHITE_XY_M[1]} 0.0005" rgba="1 1 1 1" contype="0" conaffinity="0"/>
    <body name="platform" pos="{bx} {by} 0">
      <joint name="platform_x" type="slide" axis="1 0 0" stiffness="2e4" damping="30"/>
      <joint name="platform_y" type="slide" axis="0 1 0" stiffness="2e4" damping="30"/>
      <joint name="loadcell" type="slide" axis="0 0 1" damping="40"/>
      <geom name="platform" type="cylinder" size="{TARGET_RADIUS_M} {PLATFORM_TOP_M / 2}"
            pos="0 0 {PLATFORM_TOP_M / 2}" mass="{PLATFORM_MASS_KG}" rgba=".1 .3 .9 1"
            friction="0.5 0.005 0.0001"/>
      <site name="adxl_a" pos="0.045 0 {PLATFORM_TOP_M / 2}"/>
      <site name="adxl_b" pos="-0.045 0 {PLATFORM_TOP_M / 2}"/>
    </body>
    {_object(spec, wall)}
    {_robot(robot)}
    <body name="device" pos="0 0 -2" gravcomp="1">
      <joint name="device" type="hinge" axis="0 1 0" range="0 1.75"
             armature="{DEVICE_ARMATURE_KGM2}" damping="0.002"/>
      <geom name="device" type="box" size="0.03 0.01 0.005" pos="0.03 0 0" mass="0.02"
            contype="0" conaffinity="0" rgba=".8 .6 .5 1"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="world" body2="platform"/>
  </contact>
  <equality>
    <joint joint1="finger_left" joint2="finger_right" polycoef="0 1 0 0 0"
           solref="0.004 1"/>
  </equality>
  <tendon>
    <fixed name="aperture"><joint joint="finger_left" coef="1"/>
      <joint joint="finger_right" coef="1"/></fixed>
  </tendon>
  <actuator>
    {_robot_actuators(robot)}
    <motor name="gripper" tendon="aperture" ctrlrange="{-STALL_FORCE_N} {STALL_FORCE_N}"/>
    <position name="loadcell" joint="loadcell" kp="{LOADCELL_K_N_PER_M}" ctrlrange="-0.01 0.01"/>
    <position name="finger_impedance" joint="device" kp="1.0" kv="0.01" ctrlrange="0 1.75"/>
    <motor name="device_motor" joint="device" ctrlrange="{-DEVICE_TORQUE_NM} {DEVICE_TORQUE_NM}"/>
    {_wall_actuators(wall)}
  </actuator>
  <sensor>
    {pad_sensors}
    <accelerometer name="wrist_imu" site="wrist_imu"/>
    <accelerometer name="adxl_a" site="adxl_a"/>
    <accelerometer name="adxl_b" site="adxl_b"/>
    <actuatorfrc name="loadcell" actuator="loadcell"/>
    <touch name="object_base" site="object_base"/>
    <tendonpos name="aperture" tendon="aperture"/>
    <tendonvel name="aperture_rate" tendon="aperture"/>
  </sensor>
</mujoco>"""
