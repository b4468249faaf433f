"""``pr2-arm`` robot: the PR2 right arm under Jacobian-transpose pose control (§5.2.3).

The seven-joint arm of the PR2's robot description (:mod:`teleoplab.sim.pr2_description`)
carries the pick-and-place scene's gripper (MuJoCo, one scene with the ``sim`` gripper and
device: :mod:`.grasp_station`); the PR2's JT Cartesian controller
(:class:`teleoplab.sim.jt_controller.JTCartesianController`) turns the commanded gripper pose
into joint torques before every 1 ms physics step.

Frame (§5.2.3; option ``frame="start"``, the default): positions are in a frame centred at
the gripper's initial position (``frame="table"``: the table frame itself), X
forward, Y left, Z up (the table frame's axes), so a hand tracker in the same kind of frame
centred at the hand's initial position, through the identity (``TableMapping``), commands
"the position and orientation of the robot's gripper ... to match the subject's". The
orientation is absolute in those axes (identity: gripper level, pointing forward, as it
starts); a command without one (a position-only tracker) keeps the present orientation
target, the initial one until a tracker gives another.

Safety: targets are clipped to the slides' box around the table (the supervisor clamps to
it first, :class:`~teleoplab.runtime.cartesian.CartesianController`); at a joint limit the
joint stops on MuJoCo's limit constraint, near a singularity the JT law only loses authority
(it inverts nothing but the damped ``J Jᵀ``), and torques never exceed the effort limits.
When the gripper stays more than ``STUCK_M`` (or ``STUCK_RAD``) from the controller's
filtered target for ``STUCK_S`` without moving (slower than ``STUCK_SPEED_M_S``: a gripper
still on its way lags, it is not stuck), the arm reports why (``fault``: the joints at their
limits, a near-singular Jacobian, or a target out of reach) and its readings turn invalid, so
the chain's supervisor ramps the command to a stop and logs the reason; the reading is valid
again once the arm moves or is within half those bounds.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.grasp_station import OBJECT_OPTION, GraspStation
from teleoplab.runtime.cartesian import Box, CartesianController, clip_to_box
from teleoplab.runtime.devices import CartesianCommand, CartesianState, RobotArm
from teleoplab.runtime.registry import BackendContext

if TYPE_CHECKING:
    from teleoplab.sim.jt_controller import JTCartesianController

#: The slides' servo box in the table frame [m] (:mod:`teleoplab.sim.mjcf`): the same reach
#: around the table for both robots.
TABLE_BOX_M: Box = ((-0.45, 0.3), (-0.4, 0.4), (-0.1, 0.4))
STUCK_M = 0.05
STUCK_RAD = 0.35
STUCK_S = 0.5
#: ... while it moves slower than this [m/s] (sum of the axis speeds): a gripper still on its
#: way (the compliant arm lags a fast hand by several cm, docs/arm.md) is not stuck; at this
#: speed it would close at most 5 mm of the gap in ``STUCK_S``.
STUCK_SPEED_M_S = 0.01
#: Below this smallest singular value of the 6 x 7 Jacobian the arm is called near-singular.
SINGULAR_BELOW = 0.02
_WATCH_EVERY_STEPS = 10
_ROBOT_DIMS_KEY = "robot_dims"  # what a simulated operator reads to give 3-D hands


class SimPR2Arm(RobotArm[CartesianCommand, CartesianState]):
    """The PR2 right arm in the pick-and-place scene, pose-controlled; reads and takes the
    gripper's tool frame in the frame of §5.2.3 (metres from its initial position)."""

    SPEC = BackendSpec(
        "the PR2 right arm (7 joints of pr2_description) under the PR2's Jacobian-transpose "
        "pose controller (5.2.3), carrying the sim gripper in the pick-and-place scene "
        "(MuJoCo); frame of 5.2.3 centred at the gripper's start, takes a 3-D tracker "
        "and its orientation",
        options=(
            OBJECT_OPTION,
            Option(
                "frame",
                str,
                "start",
                "start: the frame of 5.2.3, centred at the gripper's start; table: the table "
                "frame itself (a person who works in it, the pick-and-place study's)",
                choices=("start", "table"),
            ),
            Option(
                "k_posture",
                float,
                15.0,
                "the JT controller's posture gain toward the starting posture (the PR2 "
                "teleoperation configuration's 15; 0: no posture term, the PR2 controller's "
                "behaviour until a posture is commanded)",
                "1/s^2",
                ge=0.0,
            ),
        ),
        deterministic=True,
    )
    dims = 3

    def __init__(
        self,
        context: BackendContext,
        *,
        object_name: str = "block",
        frame: str = "start",
        k_posture: float = 15.0,
    ) -> None:
        super().__init__()
        from teleoplab.sim.jt_controller import JTCartesianController

        self.station = GraspStation.shared(context, object_name=object_name, robot="pr2-arm")
        sc = self.station.scene
        self.jt: JTCartesianController = JTCartesianController(
            sc.model, sc.data, k_posture=k_posture
        )
        self.origin_m = sc.hand_pos_m() if frame == "start" else np.zeros(3)
        self.workspace: Box = tuple(  # type: ignore[assignment]
            (lo - o, hi - o) for (lo, hi), o in zip(TABLE_BOX_M, self.origin_m, strict=True)
        )
        sc.control = self._control
        self.station.hand_speed = self.hand_speed_m_s
        context.shared[_ROBOT_DIMS_KEY] = 3
        self._steps = 0
        self._stuck_s = 0.0
        self._fault = ""

    def controller(self) -> CartesianController:
        return CartesianController(self.workspace)

    @property
    def fault(self) -> str:
        return self._fault or (self.station.physics_problem or "")

    def hand_speed_m_s(self) -> float:
        """The gripper's speed, the sum of the axis speeds [m/s], as the slides' (the wrist
        accelerometer's arm-motion noise)."""
        return self.jt.tool_speed_m_s()

    def _control(self) -> None:
        self.jt.step()
        self._steps += 1
        if self._steps % _WATCH_EVERY_STEPS == 0:
            self._watch(_WATCH_EVERY_STEPS * self.station.scene.dt_s)

    def _watch(self, dt_s: float) -> None:
        """Track how long the gripper has been far from the filtered target; say why."""
        jt, d = self.jt, self.station.scene.data
        pos_err = float(np.linalg.norm(d.site_xpos[jt.site] - jt.pos_f))
        _, angle = jt.pose_error(filtered=True)
        moving = jt.tool_speed_m_s() > STUCK_SPEED_M_S
        if (pos_err > STUCK_M or angle > STUCK_RAD) and not moving:
            self._stuck_s += dt_s
            if self._stuck_s >= STUCK_S and not self._fault:
                self._fault = self._why(pos_err, angle)
        elif moving or (pos_err < STUCK_M / 2 and angle < STUCK_RAD / 2):
            self._stuck_s = 0.0
            self._fault = ""

    def _why(self, pos_err_m: float, angle_rad: float) -> str:
        jt = self.jt
        gap = f"the gripper is {100 * pos_err_m:.1f} cm and {np.degrees(angle_rad):.0f} deg "
        gap += f"from its target for {STUCK_S:g} s"
        limits = jt.joints_at_limits()
        if limits:
            return f"{gap}: {', '.join(limits)} at {'its' if len(limits) == 1 else 'their'} limit"
        sigma = jt.min_singular_value()
        if sigma < SINGULAR_BELOW:
            return f"{gap}: the arm is near a singularity (smallest singular value {sigma:.3f})"
        return f"{gap}: the target is out of the arm's reach at this orientation"

    def advance(self, now_s: float) -> None:
        self.station.advance(now_s)

    def read(self, now_s: float) -> CartesianState:
        self._require_connected()
        x, y, z = (float(v) for v in self.station.scene.hand_pos_m() - self.origin_m)
        ok = self.station.physics_problem is None and not self._fault
        return CartesianState(now_s, x, y, z, ok)

    def command(self, cmd: CartesianCommand, now_s: float) -> CartesianCommand:
        self._require_connected()
        x, y, z = clip_to_box(self.workspace, cmd.x_m, cmd.y_m, cmd.z_m)
        quat = cmd.quat_wxyz
        if quat is not None and not (np.isfinite(quat).all() and 0.5 < np.linalg.norm(quat) < 2):
            quat = None  # not an orientation: keep the present one
        if quat is not None:
            n = float(np.linalg.norm(quat))
            quat = (quat[0] / n, quat[1] / n, quat[2] / n, quat[3] / n)
        o = self.origin_m
        self.jt.command((x + o[0], y + o[1], z + o[2]), quat)
        return CartesianCommand(x, y, z, quat)

    def _close(self) -> None:
        pass  # the controller holds the last pose target: the arm stays where it is


__all__ = ["SimPR2Arm"]
