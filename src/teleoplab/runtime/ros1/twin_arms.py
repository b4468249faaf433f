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
  in), ``r_cart/state/x`` back every tick in the ``table`` frame; the servo box is the ROS
  parameter ``r_cart/workspace_m`` (which ``robot.ros1_cartesian`` reads).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm import to_pr2_joints
from teleoplab.runtime.backends.sim import SimRobotArm
from teleoplab.runtime.backends.sim_cartesian import SimCartesianArm
from teleoplab.runtime.cartesian import FRAME
from teleoplab.runtime.devices import CartesianCommand, JointCommand
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.node import publisher, subscriber

QUEUE = 8  # messages a slow subscriber may fall behind before it loses the oldest


class PlanarTwinArm:
    """The planar arm under ``r_arm_controller`` (JointTrajectory in)."""

    joint_names: ClassVar[tuple[str, ...]] = topics.R_ARM_JOINTS

    def __init__(self, context: BackendContext) -> None:
        self.device = SimRobotArm(context)  # built first: the gripper's station finds it
        self.commands = 0
        self._target: tuple[float, float] | None = None
        self._handles: list[Any] = []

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

    def connect(self) -> None:
        from trajectory_msgs.msg import JointTrajectory

        self._handles = [subscriber(topics.ARM_COMMAND, JointTrajectory, self._on_command)]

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
        for handle in self._handles:
            handle.unregister()
        self.device.close()


class CartesianTwinArm:
    """The Cartesian slides under the JT Cartesian controller's topics."""

    joint_names: ClassVar[tuple[str, ...]] = ()  # slides are no PR2 joints

    def __init__(self, context: BackendContext) -> None:
        self.device = SimCartesianArm(context)
        self.commands = 0
        self.postures = 0
        self.posture_rad: tuple[float, ...] = ()
        self._target: tuple[float, float, float] | None = None
        self._handles: list[Any] = []
        self._state: Any = None

    def _on_pose(self, msg: Any) -> None:
        p = msg.pose.position
        target = (float(p.x), float(p.y), float(p.z))
        if all(math.isfinite(v) for v in target):
            self._target = target
            self.commands += 1

    def _on_posture(self, msg: Any) -> None:
        self.posture_rad = tuple(float(v) for v in msg.data)
        self.postures += 1

    def connect(self) -> None:
        import rospy
        from geometry_msgs.msg import PoseStamped
        from std_msgs.msg import Float64MultiArray

        rospy.set_param(topics.CART_WORKSPACE_PARAM, [list(a) for a in self.device.workspace])
        self._state = publisher(topics.CART_STATE_X, PoseStamped, QUEUE)
        self._handles = [
            self._state,
            subscriber(topics.CART_COMMAND_POSE, PoseStamped, self._on_pose),
            subscriber(topics.CART_COMMAND_POSTURE, Float64MultiArray, self._on_posture),
        ]
        self._msg = PoseStamped()
        self._msg.header.frame_id = FRAME
        self._msg.pose.orientation.w = 1.0

    def step(self, t: float) -> list[float]:
        if self._target is not None:
            self.device.command(CartesianCommand(*self._target), t)
        self.device.advance(t)
        hand = self.device.read(t)
        p = self._msg.pose.position
        p.x, p.y, p.z = hand.x_m, hand.y_m, hand.z_m
        return []

    def publish(self, stamp: Any) -> None:
        self._msg.header.stamp = stamp
        self._state.publish(self._msg)

    def close(self) -> None:
        for handle in self._handles:
            handle.unregister()
        self.device.close()


TWIN_ARMS: dict[str, type[PlanarTwinArm] | type[CartesianTwinArm]] = {
    "planar": PlanarTwinArm,
    "cartesian": CartesianTwinArm,
}

__all__ = ["TWIN_ARMS", "CartesianTwinArm", "PlanarTwinArm"]
