"""Jacobian-transpose Cartesian pose control of the PR2 right arm (§5.2.3), in the 1 kHz loop.

§5.2.3: "A Jacobian transpose controller was used to control the position and orientation of
the robotic gripper". The law is that of the PR2's own ``JTCartesianController``
(``PR2/pr2_controllers``, ``robot_mechanism_controllers/src/jt_cartesian_controller.cpp``,
commit ``2f47f65b81a29fe282157978d8cf5add1a4c8795``), per tick:

- the commanded pose is low-passed, ``x_f += c (x_d − x_f)`` and the orientation slerped by
  the same ``c`` (``pose_command_filter``);
- pose error ``e = (p − p_f, ½ Σ_i r_f,i × r_i)`` (``r_i`` the columns of the gripper's
  rotation), the wrench ``F = −K_p e − K_d J q̇`` and ``τ_pose = Jᵀ F``;
- posture: ``N = I − J⁺ J`` with the damped pseudo-inverse ``J⁺ = Jᵀ (J Jᵀ + λ I)⁻¹``, and
  ``τ_posture = f ∘ N k_posture (q_posture − q)`` (continuous joints' errors wrapped;
  ``f`` the per-joint ``joint_feedforward``, an inertia scale), ``q_posture`` the joint
  angles at start;
- ``τ = τ_pose + τ_posture`` scaled down as a whole, direction kept, until no joint exceeds
  its saturation: here the description's effort limits (:data:`EFFORT_LIMITS_NM`);
- then, as on the robot (the controller manager's ``enforceSafety`` after every controller),
  each joint's effort clipped to the mechanism's safety bounds at its angle and velocity
  (:func:`teleoplab.sim.pr2_safety.enforce_safety`): near a soft limit, or moving fast, a
  joint pushes less than the controller asked.

Gains are the PR2 teleoperation configuration of that controller (``JTTeleopController``
for ``r_cart``, root ``torso_lift_link``, tip ``r_gripper_tool_frame``): translation p = 400
N/m, d = 14 N s/m; rotation p = 40 N m/rad, d = 1.2 N m s/rad; ``k_posture`` 15,
``jacobian_inverse_damping`` 0.01, ``pose_command_filter`` 0.01, ``joint_feedforward``
(3.33, 1.16, 0.1, 0.25, 0.133, 0.0727, 0.0727). There is no gravity term: the arm is
counterbalanced (:mod:`.pr2_arm_mjcf`). The kinematics and Jacobian are MuJoCo's
(``mj_jacSite``) on the state the step is about to integrate (``mj_step1``); the rest of the
tick is one compiled kernel (:mod:`.jt_kernel`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.sim.jt_kernel import jt_step
from teleoplab.sim.pr2_description import EFFORT_LIMITS_NM, JOINT_NAMES, JOINTS
from teleoplab.sim.pr2_safety import ARM_SAFETY, enforce_safety

#: ``joint_feedforward`` of the PR2's JT teleoperation controller, shoulder pan to wrist roll.
JOINT_FEEDFORWARD = (3.33, 1.16, 0.1, 0.25, 0.133, 0.0727, 0.0727)


class JTCartesianController:
    """The JT pose law on a MuJoCo model's arm (its joints ``JOINT_NAMES``, the site ``site``).

    kp_trans_n_m [N/m], kd_trans_ns_m [N s/m], kp_rot_nm_rad [N m/rad], kd_rot_nms_rad
    [N m s/rad], k_posture [1/s²], jacobian_inverse_damping [-], pose_command_filter: the
    fraction of the way to the command the filtered target moves per tick [-],
    saturation_nm: per-joint torque bound [N m]; mechanism_safety: apply the PR2 mechanism's
    safety bounds after the law (the robot always does; off only to study the law alone)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        *,
        site: str = "tool",
        kp_trans_n_m: float = 400.0,
        kd_trans_ns_m: float = 14.0,
        kp_rot_nm_rad: float = 40.0,
        kd_rot_nms_rad: float = 1.2,
        k_posture: float = 15.0,
        jacobian_inverse_damping: float = 0.01,
        pose_command_filter: float = 0.01,
        joint_feedforward: Sequence[float] = JOINT_FEEDFORWARD,
        saturation_nm: Sequence[float] = EFFORT_LIMITS_NM,
        mechanism_safety: bool = True,
    ) -> None:
        gains = (kp_trans_n_m, kd_trans_ns_m, kp_rot_nm_rad, kd_rot_nms_rad, k_posture)
        if not all(math.isfinite(g) and g >= 0 for g in gains) or kd_trans_ns_m <= 0:
            raise ConfigError(f"JT gains must be finite and >= 0 (kd_trans > 0), got {gains}")
        if not 0.0 < pose_command_filter <= 1.0:
            raise ConfigError(f"pose_command_filter must be in (0, 1], got {pose_command_filter}")
        if len(joint_feedforward) != 7 or len(saturation_nm) != 7:
            raise ConfigError("joint_feedforward and saturation_nm need one value per joint (7)")
        if min(saturation_nm) <= 0:
            raise ConfigError(f"saturation_nm must be > 0, got {tuple(saturation_nm)}")
        self.model, self.data = model, data
        self.site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
        jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES]
        if min(*jids, self.site) < 0:
            raise ConfigError(f"the model has no PR2 arm (joints {JOINT_NAMES}, site {site!r})")
        self.qadr = int(model.jnt_qposadr[jids[0]])
        self.dadr = int(model.jnt_dofadr[jids[0]])
        if list(model.jnt_dofadr[jids]) != list(range(self.dadr, self.dadr + 7)):
            raise ConfigError("the arm's joints must be consecutive in the model")
        aids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in JOINT_NAMES]
        if aids != list(range(aids[0], aids[0] + 7)):
            raise ConfigError("the arm's motors must be consecutive in the model")
        self.gains = np.array(
            [
                kp_trans_n_m,
                kd_trans_ns_m,
                kp_rot_nm_rad,
                kd_rot_nms_rad,
                k_posture,
                jacobian_inverse_damping,
                pose_command_filter,
            ]
        )
        self.ff = np.asarray(joint_feedforward, dtype=float)
        self.saturation = np.asarray(saturation_nm, dtype=float)
        self._continuous = np.array([j.limits_rad is None for j in JOINTS])
        self._jac = np.zeros((6, model.nv))
        self._jacp, self._jacr = self._jac[:3], self._jac[3:]
        # MjData's arrays stay where mj_makeData put them: views taken once
        self._qpos, self._qvel, self._ctrl = data.qpos, data.qvel, data.ctrl
        self._xpos, self._xmat = data.site_xpos[self.site], data.site_xmat[self.site]
        self._act0 = aids[0]
        self._quat = np.zeros(4)
        self._qerr = np.zeros(4)
        self._qneg = np.zeros(4)
        self.tau = np.zeros(7)
        self.peak = 0.0  # the last step's largest |tau_i| / saturation_i before scaling
        self._safety = ARM_SAFETY if mechanism_safety else None
        self.safety_clipped = 0  # joints the mechanism's bounds clipped in the last step
        self.start()
        self._warm_up()

    def _warm_up(self) -> None:
        """Load the compiled kernel now (numba's first call reads its cache: tens of ms, past
        a real-time loop's watchdog), then undo what the call did."""
        mujoco.mj_fwdPosition(self.model, self.data)
        self.step()
        self._ctrl[self._act0 : self._act0 + 7] = 0.0
        self.tau[:] = 0.0
        self.peak = 0.0
        self.safety_clipped = 0
        self.start()

    # -- commands --------------------------------------------------------------------------
    def start(self) -> None:
        """Hold the present pose and posture (the PR2 controller's ``starting()``)."""
        mujoco.mj_kinematics(self.model, self.data)
        self.pos_des = self.data.site_xpos[self.site].copy()
        self.quat_des = np.zeros(4)
        mujoco.mju_mat2Quat(self.quat_des, self.data.site_xmat[self.site])
        self.pos_f = self.pos_des.copy()
        self.quat_f = self.quat_des.copy()
        self.q_posture = self.data.qpos[self.qadr : self.qadr + 7].copy()

    def command(
        self, pos_m: Sequence[float] | np.ndarray, quat_wxyz: Sequence[float] | None = None
    ) -> None:
        """The target pose: tool-frame position [m] and, if given, orientation (unit
        quaternion, scalar first) in the model's world frame; None keeps the orientation."""
        self.pos_des[:] = pos_m
        if quat_wxyz is not None:
            self.quat_des[:] = quat_wxyz
            mujoco.mju_normalize4(self.quat_des)

    # -- the law -----------------------------------------------------------------------------
    def step(self) -> np.ndarray:
        """Torques for the state in ``data`` (kinematics current), written to ``data.ctrl``;
        returns them [N m] (after saturation and the mechanism's safety bounds)."""
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site)
        tau = self.tau
        self.peak = jt_step(
            self._jac,
            self._qpos,
            self._qvel,
            self.qadr,
            self.dadr,
            self._xpos,
            self._xmat,
            self.pos_des,
            self.quat_des,
            self.pos_f,
            self.quat_f,
            self.q_posture,
            self._continuous,
            self.gains,
            self.ff,
            self.saturation,
            tau,
        )
        if self._safety is not None:
            self.safety_clipped = enforce_safety(
                self._qpos, self._qvel, self.qadr, self.dadr, self._safety, tau
            )
        self._ctrl[self._act0 : self._act0 + 7] = tau
        return tau

    @property
    def saturated(self) -> bool:
        """The last step's torques were scaled down to the saturation."""
        return self.peak > 1.0

    # -- what it can say about the arm ---------------------------------------------------------
    def pose_error(self, *, filtered: bool = False) -> tuple[float, float]:
        """Distance [m] and angle [rad] from the gripper to the command (or, ``filtered``,
        to the filtered target the law is tracking)."""
        d = self.data
        pos_des, quat_des = (self.pos_f, self.quat_f) if filtered else (self.pos_des, self.quat_des)
        pos = float(np.linalg.norm(d.site_xpos[self.site] - pos_des))
        mujoco.mju_mat2Quat(self._quat, d.site_xmat[self.site])
        mujoco.mju_negQuat(self._qneg, quat_des)
        mujoco.mju_mulQuat(self._qerr, self._quat, self._qneg)
        angle = 2.0 * math.atan2(float(np.linalg.norm(self._qerr[1:])), abs(self._qerr[0]))
        return pos, angle

    def tool_speed_m_s(self) -> float:
        """The tool frame's speed as the scene's hand speed is measured, the sum of the axis
        speeds [m/s] (:mod:`teleoplab.sim.sensors`' arm-motion noise), from the last step's
        Jacobian."""
        jac = self._jac[:3, self.dadr : self.dadr + 7]
        return float(np.abs(jac @ self._qvel[self.dadr : self.dadr + 7]).sum())

    def joints_at_limits(self, margin_rad: float = 0.02) -> list[str]:
        """The limited joints within ``margin_rad`` of a limit."""
        q = self.data.qpos[self.qadr : self.qadr + 7]
        out = []
        for joint, angle in zip(JOINTS, q, strict=True):
            lim = joint.limits_rad
            if lim is not None and (angle < lim[0] + margin_rad or angle > lim[1] - margin_rad):
                out.append(joint.name)
        return out

    def min_singular_value(self) -> float:
        """The smallest singular value of the 6 x 7 Jacobian (0 at a singularity)."""
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site)
        jac = self._jac[:, self.dadr : self.dadr + 7]
        return float(np.linalg.svd(jac, compute_uv=False)[-1])


def solve_home(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    pos_m: Sequence[float],
    seed_rad: Sequence[float],
    *,
    site: str = "tool",
    iterations: int = 300,
) -> np.ndarray:
    """Joint angles that put ``site`` at ``pos_m`` with the world's orientation (gripper
    level, pointing forward), near ``seed_rad``: damped least squares on MuJoCo's Jacobian,
    the seed's posture in the null space, joints kept inside their limits. Sets ``data``."""
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES]
    qa, da = int(model.jnt_qposadr[jids[0]]), int(model.jnt_dofadr[jids[0]])
    lo = np.array([j.limits_rad[0] if j.limits_rad else -np.inf for j in JOINTS]) + 1e-3
    hi = np.array([j.limits_rad[1] if j.limits_rad else np.inf for j in JOINTS]) - 1e-3
    seed = np.asarray(seed_rad, dtype=float)
    data.qpos[qa : qa + 7] = seed
    jac = np.zeros((6, model.nv))
    target, quat, qerr, neg = np.asarray(pos_m, dtype=float), np.zeros(4), np.zeros(4), np.zeros(4)
    for _ in range(iterations):
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        err = np.empty(6)
        err[:3] = target - data.site_xpos[sid]
        mujoco.mju_mat2Quat(quat, data.site_xmat[sid])
        mujoco.mju_negQuat(neg, quat)
        mujoco.mju_mulQuat(qerr, np.array([1.0, 0.0, 0.0, 0.0]), neg)
        err[3:] = 2.0 * qerr[0] * qerr[1:]
        mujoco.mj_jacSite(model, data, jac[:3], jac[3:], sid)
        j = jac[:, da : da + 7]
        step = j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(6), err)
        null = np.eye(7) - np.linalg.pinv(j) @ j
        q = data.qpos[qa : qa + 7] + step + 0.1 * null @ (seed - data.qpos[qa : qa + 7])
        data.qpos[qa : qa + 7] = np.clip(q, lo, hi)
    mujoco.mj_kinematics(model, data)
    return data.qpos[qa : qa + 7].copy()


__all__ = ["JOINT_FEEDFORWARD", "JTCartesianController", "solve_home"]
