"""The PR2 right arm in MuJoCo: its kinematics against the robot description's transforms
composed independently, its reduction to the planar arm of 3.2.1, and the JT pose law."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.sim import mjcf
from teleoplab.sim.jt_controller import JTCartesianController
from teleoplab.sim.pr2_arm_mjcf import torso_lift_pos_m
from teleoplab.sim.pr2_description import EFFORT_LIMITS_NM, JOINTS
from teleoplab.sim.scene import PickPlaceScene

# pr2_description (PR2/pr2_common c36a5c9), right arm: each joint's origin in its parent link
# and its axis, typed from the xacros; the tool frame 0.18 m ahead of the wrist roll
URDF_CHAIN = [
    ((0.0, -0.188, 0.0), (0, 0, 1)),  # shoulder pan, from torso_lift_link
    ((0.1, 0.0, 0.0), (0, 1, 0)),  # shoulder lift
    ((0.0, 0.0, 0.0), (1, 0, 0)),  # upper arm roll
    ((0.4, 0.0, 0.0), (0, 1, 0)),  # elbow flex
    ((0.0, 0.0, 0.0), (1, 0, 0)),  # forearm roll
    ((0.321, 0.0, 0.0), (0, 1, 0)),  # wrist flex
    ((0.0, 0.0, 0.0), (1, 0, 0)),  # wrist roll
]
TOOL = np.array([0.18, 0.0, 0.0])


def urdf_fk(q: np.ndarray) -> tuple[np.ndarray, Rotation]:
    """The tool frame in the table frame: the URDF's origins and axis rotations composed."""
    pos, rot = np.array(torso_lift_pos_m()), Rotation.identity()
    for (origin, axis), angle in zip(URDF_CHAIN, q, strict=True):
        pos = pos + rot.apply(origin)
        rot = rot * Rotation.from_rotvec(angle * np.asarray(axis, dtype=float))
    return pos + rot.apply(TOOL), rot


@pytest.fixture(scope="module")
def scene() -> PickPlaceScene:
    return PickPlaceScene("block", robot="pr2-arm")


def _random_q(rng: np.random.Generator) -> np.ndarray:
    lo = [j.limits_rad[0] if j.limits_rad else -np.pi for j in JOINTS]
    hi = [j.limits_rad[1] if j.limits_rad else np.pi for j in JOINTS]
    return rng.uniform(lo, hi)


def _set(scene: PickPlaceScene, q: np.ndarray) -> None:
    scene.data.qpos[scene.qadr_arm] = q
    mujoco.mj_kinematics(scene.model, scene.data)


def test_forward_kinematics_match_the_descriptions_transforms(scene: PickPlaceScene) -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = _random_q(rng)
        _set(scene, q)
        pos, rot = urdf_fk(q)
        np.testing.assert_allclose(scene.hand_pos_m(), pos, atol=1e-9)
        xmat = scene.data.site_xmat[scene.site_tool].reshape(3, 3)
        np.testing.assert_allclose(xmat, rot.as_matrix(), atol=1e-9)


def test_the_limits_and_efforts_are_the_descriptions(scene: PickPlaceScene) -> None:
    m = scene.model
    for joint in JOINTS:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint.name)
        assert bool(m.jnt_limited[jid]) is (joint.limits_rad is not None)
        if joint.limits_rad is not None:
            np.testing.assert_allclose(m.jnt_range[jid], joint.limits_rad)
        aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, joint.name)
        np.testing.assert_allclose(m.actuator_ctrlrange[aid], (-joint.effort_nm, joint.effort_nm))
    # the right arm's published limits: pan [-pi/4 - 1.5, -pi/4 + 1.5], roll [-3.9, 0.8]
    np.testing.assert_allclose(JOINTS[0].limits_rad, (-np.pi / 4 - 1.5, -np.pi / 4 + 1.5))
    np.testing.assert_allclose(JOINTS[2].limits_rad, (-3.9, 0.8))


def test_with_the_wrist_fixed_it_is_the_planar_arm_of_chapter_3(scene: PickPlaceScene) -> None:
    """Shoulder lift 0, upper-arm roll -pi/2, forearm and wrist at 0: the tool moves in the
    shoulder's horizontal plane as :data:`PR2_RIGHT_ARM` (q1 = pan + pi/2, q2 = -flex, robot
    shoulder frame x right, y forward), its shoulder on the pan axis."""
    shoulder = np.array(torso_lift_pos_m()) + np.array([0.0, -0.188, 0.0])
    rng = np.random.default_rng(1)
    lo, hi = PR2_RIGHT_ARM.shoulder_limits_rad, PR2_RIGHT_ARM.elbow_limits_rad
    for _ in range(20):
        q1, q2 = rng.uniform(lo[0], lo[1]), rng.uniform(hi[0], hi[1])
        _set(scene, np.array([q1 - np.pi / 2, 0.0, -np.pi / 2, -q2, 0.0, 0.0, 0.0]))
        rel = scene.hand_pos_m() - shoulder
        planar = PR2_RIGHT_ARM.fk(np.array([q1, q2]))
        np.testing.assert_allclose((-rel[1], rel[0]), planar, atol=1e-9)
        assert abs(rel[2]) < 1e-9
    elbow_id = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_BODY, "r_elbow_flex_link")
    elbow = scene.data.xpos[elbow_id]
    assert np.linalg.norm(elbow - shoulder) == pytest.approx(PR2_RIGHT_ARM.upper_arm_m)
    assert np.linalg.norm(scene.hand_pos_m() - elbow) == pytest.approx(PR2_RIGHT_ARM.forearm_m)


def _numpy_jt(jt: JTCartesianController, scene: PickPlaceScene) -> np.ndarray:
    """The PR2 controller's law written out in numpy (filter already applied by the kernel)."""
    m, d = scene.model, scene.data
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jacp, jacr, jt.site)
    jac = np.vstack([jacp, jacr])[:, scene.vadr_arm]
    rdes = Rotation.from_quat(jt.quat_f, scalar_first=True).as_matrix()
    r = d.site_xmat[jt.site].reshape(3, 3)
    err = np.r_[d.site_xpos[jt.site] - jt.pos_f, 0.5 * np.cross(rdes.T, r.T).sum(axis=0)]
    kp, kd, kpr, kdr, kpost, lam, _ = jt.gains
    force = -np.r_[kp, kp, kp, kpr, kpr, kpr] * err - np.r_[kd, kd, kd, kdr, kdr, kdr] * (
        jac @ d.qvel[scene.vadr_arm]
    )
    e = jt.q_posture - d.qpos[scene.qadr_arm]
    e[[4, 6]] = np.remainder(e[[4, 6]] + np.pi, 2 * np.pi) - np.pi
    pinv = jac.T @ np.linalg.inv(jac @ jac.T + lam * np.eye(6))
    tau = jac.T @ force + jt.ff * ((np.eye(7) - pinv @ jac) @ (kpost * e))
    return tau / max(1.0, float(np.max(np.abs(tau) / np.asarray(EFFORT_LIMITS_NM))))


def test_the_compiled_law_is_the_controllers_law() -> None:
    scene = PickPlaceScene("block", robot="pr2-arm")
    jt = JTCartesianController(scene.model, scene.data, mechanism_safety=False)
    scene.data.qvel[scene.vadr_arm] = np.linspace(-0.5, 0.5, 7)
    scene.data.qpos[scene.qadr_arm] += np.linspace(0.1, -0.1, 7)
    jt.command(
        (-0.1, 0.05, 0.2),
        Rotation.from_euler("zy", (40, -20), degrees=True).as_quat(scalar_first=True),
    )
    mujoco.mj_fwdPosition(scene.model, scene.data)
    tau = jt.step().copy()
    np.testing.assert_allclose(tau, _numpy_jt(jt, scene), rtol=1e-9, atol=1e-9)


def test_the_arm_clips_the_laws_efforts_to_the_mechanisms_bounds() -> None:
    """After the law, every joint's effort is clipped to getLimits' bounds at its angle and
    velocity (pr2_mechanism_model joint.cpp @3b10e3ec); continuous joints have no position
    bounds. Reference: the bounds computed here, joint by joint, from the description."""
    scene = PickPlaceScene("block", robot="pr2-arm")
    law = JTCartesianController(scene.model, scene.data, mechanism_safety=False)
    arm = JTCartesianController(scene.model, scene.data)
    # fast joints, some towards their soft limits: the bounds bind
    scene.data.qvel[scene.vadr_arm] = (1.5, -1.0, 2.0, -2.5, 3.0, 1.0, -3.0)
    scene.data.qpos[scene.qadr_arm] += np.linspace(0.1, -0.1, 7)
    target = (
        (-0.1, 0.05, 0.2),
        Rotation.from_euler("z", 40, degrees=True).as_quat(scalar_first=True),
    )
    for jt in (law, arm):
        jt.command(*target)
    mujoco.mj_fwdPosition(scene.model, scene.data)
    asked = law.step().copy()
    given = arm.step().copy()
    q = scene.data.qpos[scene.qadr_arm]
    v = scene.data.qvel[scene.vadr_arm]
    for j, joint in enumerate(JOINTS):
        s, vmax, emax = joint.safety, joint.velocity_rad_s, joint.effort_nm
        v_hi, v_lo = vmax, -vmax
        if joint.limits_rad is not None:
            v_hi = float(np.clip(-s.k_position * (q[j] - s.soft_upper_rad), -vmax, vmax))
            v_lo = float(np.clip(-s.k_position * (q[j] - s.soft_lower_rad), -vmax, vmax))
        e_hi = float(np.clip(-s.k_velocity * (v[j] - v_hi), -emax, emax))
        e_lo = float(np.clip(-s.k_velocity * (v[j] - v_lo), -emax, emax))
        assert given[j] == pytest.approx(min(max(asked[j], e_lo), e_hi), abs=1e-12), joint.name
    assert arm.safety_clipped == int(np.sum(given != asked)) > 0


def test_jt_control_reaches_a_pose_within_the_effort_limits() -> None:
    scene = PickPlaceScene("block", robot="pr2-arm")
    jt = JTCartesianController(scene.model, scene.data)
    scene.control = jt.step
    target = np.add(mjcf.HAND_HOME_M, (0.08, -0.1, -0.05))
    jt.command(target, Rotation.from_euler("z", 25, degrees=True).as_quat(scalar_first=True))
    peak = 0.0
    for _ in range(20):  # 2 s
        scene.step(100)
        peak = max(peak, float(np.max(np.abs(jt.tau) / np.asarray(EFFORT_LIMITS_NM))))
    pos_err, angle = jt.pose_error()
    assert pos_err < 0.02 and angle < np.radians(3)
    assert peak <= 1.0 + 1e-12
    assert scene.physics_problem() is None
