"""``cartesian`` robot: the pick-and-place scene's robot hand on its 3-DOF Cartesian base (§5.2).

The chapter 5 robot hand (the PR2 gripper) rides on three slide joints whose position servos
are the Cartesian controller: the runtime commands a hand position in the table frame (x
forward, y left, z up, m) and the servos' stiffness, the hand's mass and whatever it touches
decide where it goes (MuJoCo; :mod:`teleoplab.sim.mjcf`). It shares the session's grasp
station (:mod:`.grasp_station`) with the ``sim`` gripper and device, so one ``mj_step`` per
millisecond moves hand, jaws, object and the operator's device together.

:class:`CartesianController` is the efferent chain's arm controller for it (the command is the
safety-filtered target itself, clamped to the servos' range), and :class:`TableMapping` the
motion mapping of a person who already works in the table frame (the simulated grasping
operator of :mod:`teleoplab.operator.grasping`): the identity, checked. Both live in
:mod:`teleoplab.runtime.cartesian` (no physics: a replay rebuilds them from the log) and
are re-exported here.
"""

from __future__ import annotations

from teleoplab.runtime.backend_spec import BackendSpec
from teleoplab.runtime.backends.grasp_station import OBJECT_OPTION, GraspStation
from teleoplab.runtime.cartesian import Box, CartesianController, TableMapping, clip_to_box
from teleoplab.runtime.devices import CartesianCommand, CartesianState, RobotArm
from teleoplab.runtime.registry import BackendContext


class SimCartesianArm(RobotArm[CartesianCommand, CartesianState]):
    """The scene's hand under its Cartesian position servos; targets are clipped to their
    control range. Reads the measured hand position (``valid`` False once the physics guard
    trips)."""

    SPEC = BackendSpec(
        "the pick-and-place scene's robot hand on its 3-axis Cartesian servos (chapter 5, "
        "MuJoCo, one scene with the sim gripper and device); table frame, takes a 3-D tracker",
        options=(OBJECT_OPTION,),
        deterministic=True,
    )
    dims = 3

    def __init__(self, context: BackendContext, *, object_name: str = "block") -> None:
        super().__init__()
        self.station = GraspStation.shared(context, object_name=object_name)
        sc = self.station.scene
        self._ctrl = sc.data.ctrl
        self._act = list(sc.act_hand)
        self._vel = [int(v) for v in sc.vadr_hand]
        self.workspace: Box = CartesianController(sc.model.actuator_ctrlrange[self._act]).workspace
        self.station.hand_speed = self.hand_speed_m_s  # the accelerometer's arm-motion noise

    def controller(self) -> CartesianController:
        return CartesianController(self.workspace)

    def hand_speed_m_s(self) -> float:
        """The same measure as the pick-and-place world's: the sum of the axis speeds."""
        qv = self.station.scene.data.qvel
        return sum(abs(float(qv[i])) for i in self._vel)

    def advance(self, now_s: float) -> None:
        self.station.advance(now_s)

    def read(self, now_s: float) -> CartesianState:
        self._require_connected()
        x, y, z = (float(v) for v in self.station.scene.hand_pos_m())
        return CartesianState(now_s, x, y, z, self.station.physics_problem is None)

    def command(self, cmd: CartesianCommand, now_s: float) -> CartesianCommand:
        self._require_connected()
        sent = CartesianCommand(*clip_to_box(self.workspace, cmd.x_m, cmd.y_m, cmd.z_m))
        ctrl, a = self._ctrl, self._act
        ctrl[a[0]], ctrl[a[1]], ctrl[a[2]] = sent.x_m, sent.y_m, sent.z_m
        return sent

    def _close(self) -> None:
        pass  # the servos hold the last target: the hand stays where it is


__all__ = ["CartesianController", "SimCartesianArm", "TableMapping"]
