"""The MJCF model of the planar PR2 right arm of §3.2.1 (shoulder and elbow, wrist fixed).

The arm lies in the horizontal plane through the robot's shoulder: two hinges about the
vertical, gravity along −z (so it does no work in the plane), link lengths and joint limits from
the kinematic model (:mod:`teleoplab.arm`), masses and inertias from the PR2 URDF
(:mod:`teleoplab.sim.pr2_inertia`). Each joint's PD law (§3.2.1) acts on the error and its
rate, ``τ = kp (q_d − q) + kd (q̇_d − q̇)``, as the ROS joint controller's PID does (its
derivative term differentiates the error, command included): a position actuator gives
``kp (q_d − q) − kd q̇`` and a motor with gear ``kd`` adds ``kd q̇_d`` from the command's rate.
Both run inside MuJoCo's C loop at the model's 1 kHz step; the joint's ``actuatorfrcrange``
bounds their sum by the URDF effort limit. An overhead camera looks straight down on a black scene
(§3.2.1: "a solid black virtual environment"), with a green disc for the target (§3.3.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teleoplab.sim import pr2_inertia as pr2


@dataclass(frozen=True)
class PlanarArmGeometry:
    """What the MJCF needs from the kinematic model (robot shoulder frame, metres, radians).

    ``q1_offset_rad`` is the world angle of link 1 when the shoulder angle is zero, so the MJCF's
    joint angles equal those of :mod:`teleoplab.arm`.
    """

    upper_arm_m: float
    forearm_m: float
    shoulder_range_rad: tuple[float, float]
    elbow_range_rad: tuple[float, float]
    q1_offset_rad: float = 0.0


@dataclass(frozen=True)
class LumpedInertial:
    """The links one joint carries as one rigid body, as the MJCF states it (8 digits).

    mass_kg [kg]; along_m, lateral_m: centre of mass in the joint's link frame [m];
    izz_kgm2: inertia about the vertical through that centre [kg m²].
    """

    mass_kg: float
    along_m: float
    lateral_m: float
    izz_kgm2: float


def lumped_inertial(links: tuple[pr2.LinkInertial, ...]) -> LumpedInertial:
    """Mass and centre of mass add up; the vertical inertia about the combined centre follows
    the parallel-axis theorem. Lumping keeps the model at two bodies, which MuJoCo steps
    fastest. Each number is rounded to the 8 digits the MJCF writes, so MuJoCo's model and the
    compiled one (:mod:`teleoplab.sim.planar_arm_compiled`) hold the same values."""
    mass = sum(link.mass_kg for link in links)
    cx = sum(link.mass_kg * link.along_m for link in links) / mass
    cy = sum(link.mass_kg * link.lateral_m for link in links) / mass
    izz = sum(
        link.izz_kgm2 + link.mass_kg * ((link.along_m - cx) ** 2 + (link.lateral_m - cy) ** 2)
        for link in links
    )
    return LumpedInertial(*(float(f"{v:.8g}") for v in (mass, cx, cy, izz)))


def hand_xy_of(geometry: PlanarArmGeometry, q_rad: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hand positions ``(n, 2)`` [m] of joint angles ``(n, 2)``: the MJCF's ``hand`` site in
    closed form (so a block of physics steps needs no per-sample site reads)."""
    g = geometry
    q1 = q_rad[:, 0] + g.q1_offset_rad
    q12 = q1 + q_rad[:, 1]
    return np.column_stack(
        (
            g.upper_arm_m * np.cos(q1) + g.forearm_m * np.cos(q12),
            g.upper_arm_m * np.sin(q1) + g.forearm_m * np.sin(q12),
        )
    )


def as_written(value: float) -> float:
    """A length or angle as the MJCF writes it (10 significant digits): what MuJoCo reads."""
    return float(f"{value:.10g}")


def _inertial_xml(links: tuple[pr2.LinkInertial, ...]) -> str:
    """One ``<inertial>`` for the links one joint carries (:func:`lumped_inertial`).

    Off-vertical inertias (a few 1e-4 kg m²) do not act in the plane; they are set equal.
    """
    b = lumped_inertial(links)
    return (
        f'<inertial pos="{b.along_m:.8g} {b.lateral_m:.8g} 0" mass="{b.mass_kg:.8g}" '
        f'diaginertia="{b.izz_kgm2:.8g} {b.izz_kgm2:.8g} {b.izz_kgm2:.8g}"/>'
    )


def planar_pr2_mjcf(geometry: PlanarArmGeometry, *, timestep_s: float = 0.001) -> str:
    """The MJCF text of the planar PR2 arm with PD position actuators and an overhead camera.

    timestep_s: physics and controller period [s]; §3.2.1 runs the joint PD at 1000 Hz.
    """
    g = geometry
    l1, l2 = g.upper_arm_m, g.forearm_m
    reach = l1 + l2
    cam_h = 2.2 * reach  # overhead, whole workspace in view
    s_lo, s_hi = g.shoulder_range_rad
    e_lo, e_hi = g.elbow_range_rad
    return f"""
<mujoco model="pr2_planar_right_arm">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{timestep_s:.6g}" gravity="0 0 -9.81" integrator="implicitfast">
    <flag contact="disable"/>
  </option>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/>
    <rgba haze="0 0 0 1"/>
    <global offwidth="640" offheight="640"/>
  </visual>
  <default>
    <geom contype="0" conaffinity="0" mass="0"/>
  </default>
  <worldbody>
    <camera name="overhead" pos="0 {0.45 * reach:.4g} {cam_h:.4g}" xyaxes="1 0 0 0 1 0"
            fovy="45"/>
    <geom name="torso" type="box" pos="-0.19 -0.12 -0.05" size="0.17 0.1 0.03"
          rgba="0.35 0.35 0.4 1"/>
    <body name="target" mocap="true" pos="0 {0.6 * reach:.4g} -0.04">
      <geom name="target_disc" type="cylinder" size="0.02 0.002" rgba="0.1 0.9 0.1 1"/>
    </body>
    <body name="upper_arm" euler="0 0 {g.q1_offset_rad:.10g}">
      <joint name="shoulder" type="hinge" axis="0 0 1" limited="true"
             range="{s_lo:.10g} {s_hi:.10g}" damping="{pr2.SHOULDER_DAMPING_NMS}"
             actuatorfrcrange="{-pr2.SHOULDER_EFFORT_NM} {pr2.SHOULDER_EFFORT_NM}"/>
      <geom type="capsule" fromto="0 0 0 {l1:.6g} 0 0" size="0.045" rgba="0.3 0.6 0.3 1"/>
      {_inertial_xml(pr2.UPPER_ARM_LINKS)}
      <body name="forearm" pos="{l1:.10g} 0 0">
        <joint name="elbow" type="hinge" axis="0 0 1" limited="true"
               range="{e_lo:.10g} {e_hi:.10g}" damping="{pr2.ELBOW_DAMPING_NMS}"
               actuatorfrcrange="{-pr2.ELBOW_EFFORT_NM} {pr2.ELBOW_EFFORT_NM}"/>
        <geom type="capsule" fromto="0 0 0 {l2 - 0.06:.6g} 0 0" size="0.035"
              rgba="0.6 0.6 0.6 1"/>
        <geom type="box" pos="{l2 - 0.04:.6g} 0 0" size="0.04 0.03 0.02"
              rgba="0.8 0.2 0.2 1"/>
        {_inertial_xml(pr2.FOREARM_LINKS)}
        <site name="hand" pos="{l2:.10g} 0 0" size="0.01" rgba="1 1 0 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="shoulder_pd" joint="shoulder" kp="{pr2.SHOULDER_KP}"
              kv="{pr2.SHOULDER_KD}"/>
    <position name="elbow_pd" joint="elbow" kp="{pr2.ELBOW_KP}" kv="{pr2.ELBOW_KD}"/>
    <motor name="shoulder_d_ff" joint="shoulder" gear="{pr2.SHOULDER_KD}"/>
    <motor name="elbow_d_ff" joint="elbow" gear="{pr2.ELBOW_KD}"/>
  </actuator>
</mujoco>
"""
