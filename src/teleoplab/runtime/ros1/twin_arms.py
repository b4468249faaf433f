"""The twin's arms: each a ``sim`` robot backend behind the PR2 controller that commands it.

:class:`~teleoplab.runtime.ros1.twin.PR2Twin` serves any arm of :data:`TWIN_ARMS` (``teleoplab
ros twin --robot NAME``); an arm here owns its command topics and what it adds to
``joint_states``, and is stepped once a tick. A new arm (the 7-DOF arm) is one more class.

* ``planar`` — the planar arm of chapters 2-3 (:class:`~teleoplab.runtime.backends.sim.
  SimRobotArm`) under ``r_arm_controller``: the newest ``JointTrajectory`` point is its target;
  its seven joints go out in ``joint_states`` (:func:`teleoplab.arm.to_pr2_joints`).
* ``cartesian`` — chapter 5's hand on its Cartesian slides (:class:`~teleoplab.runtime.
  backends.sim_cartesian.SimCartesianArm`, one scene with the gripper) under the JT Cartesian
  controller's topics: ``r_cart/command_pose`` (its position is the target),
  ``r_cart/command_posture`` (kept and counted: slides have no null space to hold a posture
  in), ``r_cart/state`` and ``r_cart/state/x_desi`` back every tick in the ``table`` frame
  (:class:`JTState`); the servo box is the ROS parameter ``r_cart/workspace_m`` (which
  ``robot.ros1_cartesian`` reads).
* ``pr2-arm`` — the PR2's seven-joint right arm under its JT Cartesian controller (:class:`~
  teleoplab.runtime.backends.sim_pr2_arm.SimPR2Arm`, §5.2.3), on the same topics as the PR2's
  ``JTCartesianController`` loaded as ``r_cart`` with root ``torso_lift_link`` and tip
  ``r_gripper_tool_frame`` (:class:`PR2ArmTwinArm`); its seven joints, named as in
  ``pr2_description`` (:data:`teleoplab.sim.pr2_description.JOINT_NAMES`), go out in
  ``joint_states`` with the controller's torques as their efforts.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm import to_pr2_joints
from teleoplab.runtime.backends.sim import SimRobotArm
from teleoplab.runtime.backends.sim_cartesian import SimCartesianArm
from teleoplab.runtime.backends.sim_pr2_arm import TABLE_BOX_M, SimPR2Arm
from teleoplab.runtime.cartesian import FRAME
from teleoplab.runtime.devices import CartesianCommand, JointCommand
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.twin_link import TwinLink
from teleoplab.sim.pr2_description import JOINT_NAMES

#: A pose: position [m] and orientation (w, x, y, z), in the controller's root frame.
Pose = tuple[Any, Any]
_IDENTITY = (1.0, 0.0, 0.0, 0.0)


def _set_pose(msg: Any, pose: Pose) -> None:
    p, o = msg.position, msg.orientation
    p.x, p.y, p.z = (float(v) for v in pose[0])
    o.w, o.x, o.y, o.z = (float(v) for v in pose[1])


class JTState:
    """The JT Cartesian controller's state topics, as ``jt_cartesian_controller.cpp`` publishes
    them (PR2/pr2_controllers 8e8dfa0c): ``r_cart/state``
    (``robot_mechanism_controllers/JTCartesianControllerState``: the tool frame's pose ``x``,
    the setpoint ``x_desi``, its filtered ``x_desi_filtered``, the torques ``tau``) and the
    setpoint alone on ``r_cart/state/x_desi`` (``geometry_msgs/PoseStamped``), every pose in
    the root frame. The twin fills these fields; the rest (errors, twists, wrench, Jacobian,
    null-space projector, the torque split into pose and posture terms) stay empty."""

    def __init__(self, frame: str) -> None:
        self.frame = frame
        self._pubs: tuple[Any, Any] | None = None

    def connect(
        self, link: TwinLink, box: list[list[float]], on_pose: Any, on_posture: Any
    ) -> None:
        """The controller's topics on ``link``: the box as the parameter ``r_cart/workspace_m``,
        the two state publishers, the pose and posture subscriptions."""
        m = link.msgs
        link.set_param(topics.CART_WORKSPACE_PARAM, box)
        self.msg, self.desi = m.JTCartesianControllerState(), m.PoseStamped()
        for header in self._headers():
            header.frame_id = self.frame
        self._pubs = (
            link.publisher(topics.CART_STATE, m.JTCartesianControllerState),
            link.publisher(topics.CART_STATE_X_DESI, m.PoseStamped),
        )
        link.subscribe(topics.CART_COMMAND_POSE, m.PoseStamped, on_pose)
        link.subscribe(topics.CART_COMMAND_POSTURE, m.Float64MultiArray, on_posture)

    def _headers(self) -> tuple[Any, ...]:
        m = self.msg
        return m.header, m.x.header, m.x_desi.header, m.x_desi_filtered.header, self.desi.header

    def publish(
        self, stamp: Any, x: Pose, x_desi: Pose, x_desi_filtered: Pose, tau: list[float]
    ) -> None:
        assert self._pubs is not None, "connect first"
        msg = self.msg
        for header in self._headers():
            header.stamp = stamp
        _set_pose(msg.x.pose, x)
        _set_pose(msg.x_desi.pose, x_desi)
        _set_pose(msg.x_desi_filtered.pose, x_desi_filtered)
        _set_pose(self.desi.pose, x_desi)
        msg.tau = tau
        self._pubs[0].publish(msg)
        self._pubs[1].publish(self.desi)


class PlanarTwinArm:
    """The planar arm under ``r_arm_controller`` (JointTrajectory in)."""

    joint_names: ClassVar[tuple[str, ...]] = topics.R_ARM_JOINTS
    dims: ClassVar[int] = 2  # its scene: the planar arm's

    def __init__(self, context: BackendContext) -> None:
        self.device = SimRobotArm(context)  # built first: the gripper's station finds it
        self.commands = 0
        self.efforts: list[float] = [0.0] * len(self.joint_names)  # joint_states' efforts [N m]
        self._target: tuple[float, float] | None = None

    def _on_command(self, msg: Any) -> None:
        if not msg.points:
            return
        names, q = list(msg.joint_names), list(msg.points[-1].positions)
        try:
            pan = q[names.index(topics.R_ARM_JOINTS[0])]
            flex = q[names.index(topics.R_ARM_JOINTS[3])]
        except (ValueError, IndexError):
            return  # not the planar arm's joints: ignored, as the PR2 refuses it
        self._target = (float(pan) + math.pi / 2, -float(flex))
        self.commands += 1

    def connect(self, link: TwinLink) -> None:
        link.subscribe(topics.ARM_COMMAND, link.msgs.JointTrajectory, self._on_command)

    def step(self, t: float) -> list[float]:
        """Command the newest target, advance, read: the joints' positions for joint_states."""
        if self._target is not None:
            self.device.command(JointCommand(*self._target), t)
        self.device.advance(t)
        arm = self.device.read(t)
        joints = to_pr2_joints(np.array([arm.q0_rad, arm.q1_rad]))
        return [float(joints.get(n, 0.0)) for n in self.joint_names]

    def publish(self, stamp: Any) -> None:
        pass  # joint_states is all the arm controller reports

    def close(self) -> None:
        self.device.close()  # the link leaves the topics


class CartesianTwinArm:
    """The Cartesian slides under the JT Cartesian controller's topics."""

    joint_names: ClassVar[tuple[str, ...]] = ()  # slides are no PR2 joints
    dims: ClassVar[int] = 3  # its scene: the table's

    def __init__(self, context: BackendContext) -> None:
        self.device = SimCartesianArm(context)
        self.commands = 0
        self.efforts: list[float] = []
        self.postures = 0
        self.posture_rad: tuple[float, ...] = ()
        self._target: tuple[float, float, float] | None = None
        self._state = JTState(FRAME)
        self._x: Pose = ((0.0, 0.0, 0.0), _IDENTITY)

    def _on_pose(self, msg: Any) -> None:
        p = msg.pose.position
        target = (float(p.x), float(p.y), float(p.z))
        if all(math.isfinite(v) for v in target):
            self._target = target
            self.commands += 1

    def _on_posture(self, msg: Any) -> None:
        self.posture_rad = tuple(float(v) for v in msg.data)
        self.postures += 1

    def connect(self, link: TwinLink) -> None:
        box = [[float(v) for v in a] for a in self.device.workspace]
        self._state.connect(link, box, self._on_pose, self._on_posture)
        link.set_param(topics.CART_ROOT_IN_TABLE_PARAM, [0.0, 0.0, 0.0])  # the root: table

    def step(self, t: float) -> list[float]:
        if self._target is not None:
            self.device.command(CartesianCommand(*self._target), t)
        self.device.advance(t)
        hand = self.device.read(t)
        self._x = ((hand.x_m, hand.y_m, hand.z_m), _IDENTITY)
        return []

    def publish(self, stamp: Any) -> None:
        """Every tick; the slides' setpoint is the newest target (none yet: where they are)."""
        desi = self._x if self._target is None else (self._target, _IDENTITY)
        self._state.publish(stamp, self._x, desi, desi, [])

    def close(self) -> None:
        self.device.close()  # the link leaves the topics


#: ``JTCartesianController::update`` publishes its state every 10th cycle (``loop_count_ % 10``,
#: ``robot_mechanism_controllers/src/jt_cartesian_controller.cpp``, ``PR2/pr2_controllers``
#: commit 8e8dfa0c): 100 Hz at the PR2's 1 kHz.
JT_STATE_EVERY_TICKS = 10
#: The controller's root link (the PR2 teleoperation configuration's ``root_name``): the frame
#: of its state and of the pose commands it takes.
JT_ROOT = "torso_lift_link"
#: A ``command_posture`` entry of this value leaves its joint free (the PR2 controller zeroes
#: that joint's posture error: ``fabs(q_posture_[j] - 9999) < 1e-5``).
POSTURE_FREE_RAD = 9999.0
_K_POSTURE = 4  # the posture gain's place in JTCartesianController.gains


def _quat_xyzw_to_wxyz(q: Any) -> tuple[float, float, float, float]:
    return (float(q.w), float(q.x), float(q.y), float(q.z))


class PR2ArmTwinArm:
    """The PR2 right arm (seven joints) under the JT Cartesian controller's topics.

    As the PR2's controller (``jt_cartesian_controller.cpp``): ``r_cart/command_pose`` is the
    tool frame's pose target in the root frame ``torso_lift_link`` (a ``frame_id`` that is
    neither it nor empty is refused and counted: the twin has no tf to transform it);
    ``r_cart/command_posture`` with seven angles sets the posture term's target (an entry of
    9999 leaves that joint free), an empty one turns the posture term off, another length is
    refused; ``r_cart/state`` and ``r_cart/state/x_desi`` (:class:`JTState`: the tool
    frame's pose, the setpoint and its filtered value, in the root frame; the torques) go out
    every 10th tick. Unlike the PR2, whose controller starts without a posture term, the twin
    holds the starting posture until told otherwise (as ``robot.pr2-arm``). The servo box (the ROS
    parameter ``r_cart/workspace_m``) is ``robot.pr2-arm``'s, in the root frame."""

    joint_names: ClassVar[tuple[str, ...]] = JOINT_NAMES
    dims: ClassVar[int] = 3

    def __init__(self, context: BackendContext) -> None:
        self.device = SimPR2Arm(context, frame="table")
        self.jt = self.device.jt
        self.commands = 0
        self.postures = 0
        self.refused = 0
        self.efforts: list[float] = [0.0] * len(self.joint_names)
        self._k_posture = float(self.jt.gains[_K_POSTURE])
        self._target: tuple[tuple[float, float, float], tuple[float, ...]] | None = None
        self._posture: tuple[float, ...] | None = None
        self._free = np.zeros(len(self.joint_names), dtype=bool)
        self._state = JTState(JT_ROOT)
        self._ticks = 0
        sc = self.device.station.scene
        body = sc.model.body(JT_ROOT).id
        self._root_pos = sc.data.xpos[body].copy()  # the torso stands still
        self._root = Rotation.from_quat(sc.data.xquat[body], scalar_first=True)
        self._site = self.jt.site

    def _on_pose(self, msg: Any) -> None:
        p, q = msg.pose.position, _quat_xyzw_to_wxyz(msg.pose.orientation)
        pos = (float(p.x), float(p.y), float(p.z))
        if msg.header.frame_id.lstrip("/") not in ("", JT_ROOT) or not all(
            math.isfinite(v) for v in (*pos, *q)
        ):
            self.refused += 1
            return
        self._target = (pos, q)
        self.commands += 1

    def _on_posture(self, msg: Any) -> None:
        q = tuple(float(v) for v in msg.data)
        if (q and len(q) != len(self.joint_names)) or not all(math.isfinite(v) for v in q):
            self.refused += 1
            return
        self._posture = q
        self.postures += 1

    def connect(self, link: TwinLink) -> None:
        root = self._root_pos  # the root's axes are the table's (the PR2 faces +x)
        box = [
            [float(lo - o), float(hi - o)] for (lo, hi), o in zip(TABLE_BOX_M, root, strict=True)
        ]
        self._state.connect(link, box, self._on_pose, self._on_posture)
        link.set_param(topics.CART_ROOT_IN_TABLE_PARAM, [float(v) for v in root])

    def _apply(self, t: float) -> None:
        """The newest pose target and posture, from the root frame to the table frame."""
        jt = self.jt
        if self._posture is not None:
            posture, self._posture = self._posture, None
            if posture:
                self._free = np.array([abs(v - POSTURE_FREE_RAD) < 1e-5 for v in posture])
                jt.q_posture[:] = np.where(self._free, jt.q_posture, posture)
                jt.gains[_K_POSTURE] = self._k_posture
            else:
                jt.gains[_K_POSTURE] = 0.0  # "Posture turned off"
        if self._free.any():  # a free joint's posture error is zero
            q = self.device.station.scene.data.qpos[jt.qadr : jt.qadr + 7]
            jt.q_posture[self._free] = q[self._free]
        if self._target is not None:
            (pos, quat), self._target = self._target, None
            world = self._root_pos + self._root.apply(pos)
            rot = self._root * Rotation.from_quat(quat, scalar_first=True)
            w, x, y, z = (float(v) for v in rot.as_quat(canonical=True, scalar_first=True))
            cmd = CartesianCommand(float(world[0]), float(world[1]), float(world[2]), (w, x, y, z))
            self.device.command(cmd, t)

    def step(self, t: float) -> list[float]:
        self._apply(t)
        self.device.advance(t)
        d = self.device.station.scene.data
        self.efforts = [float(v) for v in self.jt.tau]
        return [float(v) for v in d.qpos[self.jt.qadr : self.jt.qadr + 7]]

    def _in_root(self, pos_m: np.ndarray, rot: Rotation) -> Pose:
        """A table-frame pose in the root frame, orientation (w, x, y, z)."""
        inv = self._root.inv()
        root = inv * rot
        return inv.apply(pos_m - self._root_pos), root.as_quat(canonical=True, scalar_first=True)

    def state_x(self) -> Pose:
        """The tool frame's position [m] and orientation (w, x, y, z) in the root frame."""
        d = self.device.station.scene.data
        rot = Rotation.from_matrix(d.site_xmat[self._site].reshape(3, 3))
        return self._in_root(d.site_xpos[self._site], rot)

    def publish(self, stamp: Any) -> None:
        self._ticks += 1
        if (self._ticks - 1) % JT_STATE_EVERY_TICKS:
            return
        # the tool frame, the setpoint and its filtered value into the root frame as one stack
        # (:meth:`_in_root`'s arithmetic, element by element): scipy's rotations cost
        # ~0.1 ms a call on this machine, three calls each, and a tick has 1 ms
        jt, d = self.jt, self.device.station.scene.data
        rots = Rotation.concatenate(
            [
                Rotation.from_matrix(d.site_xmat[self._site].reshape(3, 3)),
                Rotation.from_quat(np.stack([jt.quat_des, jt.quat_f]), scalar_first=True),
            ]
        )
        inv = self._root.inv()
        pos = inv.apply(np.stack([d.site_xpos[self._site], jt.pos_des, jt.pos_f]) - self._root_pos)
        quat = (inv * rots).as_quat(canonical=True, scalar_first=True)
        x, desi, filtered = ((pos[i], quat[i]) for i in range(3))
        self._state.publish(stamp, x, desi, filtered, list(self.efforts))

    def close(self) -> None:
        self.device.close()  # the link leaves the topics


TwinArm = PlanarTwinArm | CartesianTwinArm | PR2ArmTwinArm
TWIN_ARMS: dict[str, type[TwinArm]] = {
    "planar": PlanarTwinArm,
    "cartesian": CartesianTwinArm,
    "pr2-arm": PR2ArmTwinArm,
}

__all__ = ["TWIN_ARMS", "CartesianTwinArm", "PR2ArmTwinArm", "PlanarTwinArm", "TwinArm"]
