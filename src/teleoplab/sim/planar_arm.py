"""The simulated PR2 arm: MuJoCo physics of the planar arm under joint PD control (§3.2.1).

Commands arrive at the hand tracker's rate (120 Hz, §3.2.2) and are held while MuJoCo advances
its 1 kHz PD loop in C (``mj_step``); the controller therefore sees each command for 8 or 9
physics steps, as the ROS real-time loop saw the latest Vicon sample. Before each step the
PR2 mechanism's safety limits (:mod:`teleoplab.sim.pr2_safety`, computed from that step's
angles and velocities, as the PR2's controller manager does each cycle) become the joints'
``actuatorfrcrange``, so MuJoCo clips the PD's effort to them exactly as it clipped it to the
URDF's fixed effort limit.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import InputError, SimulationError
from teleoplab.sim.pr2_planar_mjcf import PlanarArmGeometry, hand_xy_of, planar_pr2_mjcf
from teleoplab.sim.pr2_safety import ELBOW_SAFETY, SHOULDER_SAFETY, effort_bounds

FloatArray = NDArray[np.float64]

_CTRL = struct.Struct("4d")  # the actuators' ctrl: shoulder, elbow set-points; their rates
_RANGE = struct.Struct("4d")  # the joints' actuatorfrcrange: shoulder low, high; elbow low, high
_SAFETY = (SHOULDER_SAFETY.as_args(), ELBOW_SAFETY.as_args())


def geometry_of(arm: object) -> PlanarArmGeometry:
    """The MJCF geometry of a :class:`teleoplab.arm.PlanarArm` (same angles, same limits)."""
    return PlanarArmGeometry(
        upper_arm_m=arm.upper_arm_m,  # type: ignore[attr-defined]
        forearm_m=arm.forearm_m,  # type: ignore[attr-defined]
        shoulder_range_rad=tuple(arm.shoulder_limits_rad),  # type: ignore[attr-defined]
        elbow_range_rad=tuple(arm.elbow_limits_rad),  # type: ignore[attr-defined]
    )


class SimulatedPlanarArm:
    """MuJoCo model and state of the planar PR2 arm; robot shoulder frame, metres, radians.

    geometry: link lengths, joint limits and the angle convention of :mod:`teleoplab.arm`;
    timestep_s: physics and PD period [s] (1 ms: the 1 kHz loop of §3.2.1).
    """

    def __init__(self, geometry: PlanarArmGeometry, *, timestep_s: float = 0.001) -> None:
        if not 0.0 < timestep_s <= 0.01:
            raise InputError(f"timestep_s must be in (0, 0.01] s, got {timestep_s}")
        self.geometry = geometry
        self.model = mujoco.MjModel.from_xml_string(
            planar_pr2_mjcf(geometry, timestep_s=timestep_s)
        )
        self.data = mujoco.MjData(self.model)
        self.timestep_s = float(self.model.opt.timestep)
        self._hand = self.model.site("hand").id
        self._target = int(self.model.body("target").mocapid[0])
        self._step = 0  # physics steps since reset: the integer clock that avoids drift
        self._q_cmd = np.zeros(2)  # the last joint command, for the command's rate
        # ctrl written through its buffer: a numpy slice assignment from a tuple costs 4x more
        self._ctrl = memoryview(self.data.ctrl).cast("B")
        self._range = memoryview(self.model.jnt_actfrcrange).cast("B")
        self._qpos, self._qvel = memoryview(self.data.qpos), memoryview(self.data.qvel)

    @property
    def t_s(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._step * self.timestep_s

    def reset(self, q_rad: FloatArray, t_s: float = 0.0, v_rad_s: FloatArray | None = None) -> None:
        """Put the arm at joint angles ``q_rad`` (shoulder, elbow), at rest or moving at
        ``v_rad_s``; clock at ``t_s``."""
        q = np.asarray(q_rad, dtype=np.float64).reshape(2)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q
        if v_rad_s is not None:
            self.data.qvel[:] = np.asarray(v_rad_s, dtype=np.float64).reshape(2)
        self.data.ctrl[:2] = q
        self.data.ctrl[2:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._step = round(t_s / self.timestep_s)
        self._q_cmd = q.copy()

    def joint_angles_rad(self) -> FloatArray:
        return self.data.qpos[:2].copy()

    def hand_xy_m(self) -> FloatArray:
        """The hand (gripper tool point) in the robot shoulder frame [m]."""
        return self.data.site_xpos[self._hand, :2].copy()

    def show_target(self, xy_m: FloatArray | None) -> None:
        """Move the green target disc to ``xy_m``, or hide it below the floor with ``None``."""
        z = -0.04 if xy_m is not None else -50.0
        x, y = (0.0, 0.0) if xy_m is None else (float(xy_m[0]), float(xy_m[1]))
        self.data.mocap_pos[self._target] = (x, y, z)

    def follow(self, q_cmd_rad: FloatArray, until_t_s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Hold each command ``q_cmd_rad[k]`` until ``until_t_s[k]`` (PD runs in C meanwhile).

        Returns the joint angles and hand positions reached at each ``until_t_s[k]``.
        """
        q_cmd = np.asarray(q_cmd_rad, dtype=np.float64)
        ends = np.rint(np.asarray(until_t_s, dtype=np.float64) / self.timestep_s).astype(np.int64)
        if q_cmd.shape != (ends.size, 2):
            raise InputError(f"expected commands of shape ({ends.size}, 2), got {q_cmd.shape}")
        q_out = np.empty((ends.size, 2))
        rates = _command_rates(q_cmd, self._q_cmd, ends, self._step, self.timestep_s)
        ctrl = np.hstack([q_cmd, rates])  # position set-points, then the rates' feed-forward
        data = self.data
        for k in range(ends.size):
            nstep = int(ends[k] - self._step)
            data.ctrl[:] = ctrl[k]
            if nstep > 0:
                self._advance(nstep)
                self._step += nstep
            q_out[k] = data.qpos
        if ends.size:
            self._q_cmd = q_cmd[-1].copy()
        if not np.all(np.isfinite(q_out)):
            raise SimulationError("the arm's physics diverged (non-finite joint angles)")
        return q_out, self.fk(q_out)

    def follow_one(self, q0_rad: float, q1_rad: float, until_t_s: float) -> FloatArray:
        """:meth:`follow` for one command (a 1 kHz loop's tick), in Python floats.

        The same arithmetic as the block path (so the same bits) without its per-call array
        building, which costs more than the physics step at one sample. Returns the joint
        angles reached at ``until_t_s``.
        """
        end = round(until_t_s / self.timestep_s)  # half to even, as np.rint
        hold_s = max(end - self._step, 1) * self.timestep_s
        prev0, prev1 = float(self._q_cmd[0]), float(self._q_cmd[1])
        data = self.data
        _CTRL.pack_into(
            self._ctrl, 0, q0_rad, q1_rad, (q0_rad - prev0) / hold_s, (q1_rad - prev1) / hold_s
        )
        nstep = end - self._step
        if nstep > 0:
            self._advance(nstep)
            self._step += nstep
        q = data.qpos.copy()
        self._q_cmd[0], self._q_cmd[1] = q0_rad, q1_rad  # (a private copy: in place)
        if not (math.isfinite(q[0]) and math.isfinite(q[1])):
            raise SimulationError("the arm's physics diverged (non-finite joint angles)")
        return q

    def hold_ticks(
        self, q0_rad: float, q1_rad: float, until_t_s: Sequence[float]
    ) -> list[list[float]]:
        """:meth:`follow_one` with one command at each of ``until_t_s`` (rising), in one call.

        The same arithmetic as successive :meth:`follow_one` calls, so the same bits: the
        command's rate feed-forward acts over the first hold only (the set-point then stays
        put, its rate is zero). Returns the joint angles ``[q0, q1]`` reached at each time; the
        virtual clock coasts the robot with it between event horizons.
        """
        dt_s, qpos = self.timestep_s, self.data.qpos
        step, first = self._step, round(until_t_s[0] / dt_s)
        hold_s = max(first - step, 1) * dt_s
        prev0, prev1 = float(self._q_cmd[0]), float(self._q_cmd[1])
        ctrl = self._ctrl
        _CTRL.pack_into(
            ctrl, 0, q0_rad, q1_rad, (q0_rad - prev0) / hold_s, (q1_rad - prev1) / hold_s
        )
        if first > step:
            self._advance(first - step)
            step = first
        out = [qpos.tolist()]
        if len(until_t_s) > 1:  # every later hold's rates are zero, as the second's
            _CTRL.pack_into(ctrl, 0, q0_rad, q1_rad, 0.0, 0.0)
        for t in until_t_s[1:]:
            end = round(t / dt_s)
            if end > step:
                self._advance(end - step)
                step = end
            out.append(qpos.tolist())
        q = out[-1]  # MuJoCo resets a diverging state, so a non-finite angle stays to the end
        if not (math.isfinite(q[0]) and math.isfinite(q[1])):
            raise SimulationError("the arm's physics diverged (non-finite joint angles)")
        self._step = step
        self._q_cmd[0], self._q_cmd[1] = q0_rad, q1_rad
        return out

    def apply_safety(self) -> None:
        """Set the joints' effort ranges to the PR2 safety limits of the present state."""
        q, v, (s0, s1) = self._qpos, self._qvel, _SAFETY
        _RANGE.pack_into(
            self._range, 0, *effort_bounds(q[0], v[0], *s0), *effort_bounds(q[1], v[1], *s1)
        )

    def _advance(self, nstep: int) -> None:
        """``nstep`` physics steps, each under the safety limits of the state it starts from."""
        model, data, apply = self.model, self.data, self.apply_safety
        for _ in range(nstep):
            apply()
            mujoco.mj_step(model, data)

    def fk(self, q_rad: FloatArray) -> FloatArray:
        """Hand positions ``(n, 2)`` [m] of joint angles ``(n, 2)``: the MJCF's own geometry
        (the ``hand`` site), in closed form so a block needs no per-sample site reads."""
        return hand_xy_of(self.geometry, q_rad)


def _command_rates(
    q_cmd: FloatArray, q_prev: FloatArray, ends: NDArray[np.int64], step: int, dt_s: float
) -> FloatArray:
    """The command's rate over each hold: backward differences of the joint set-points [rad/s].

    A new set-point arriving after a hold of ``n`` steps moved by ``Δq`` has rate ``Δq/(n dt)``;
    the ROS PID's error derivative sees the same change, as an impulse, within that step.
    """
    starts = np.concatenate(([step], ends[:-1]))
    holds = np.maximum(ends - starts, 1) * dt_s
    prev = np.vstack([q_prev[None, :], q_cmd[:-1]])
    return (q_cmd - prev) / holds[:, None]
