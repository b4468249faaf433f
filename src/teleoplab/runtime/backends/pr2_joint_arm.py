"""The planar arm of chapters 2-3 as the PR2's right arm at joint level, whatever carries it.

One device, two transports (``robot.ros1``: rospy; ``robot.ros2``: DDS). Each command is a
``trajectory_msgs/JointTrajectory`` of one point for the seven joints of ``r_arm_controller``
(the planar angles on shoulder pan and elbow flex, the upper arm rolled to the elbow-out
plane, the rest straight: :func:`teleoplab.arm.to_pr2_joints`), reached ``time_from_start_s``
later; ``sensor_msgs/JointState`` comes back, ``r_shoulder_pan_joint`` and
``r_elbow_flex_joint`` found by name (:func:`teleoplab.arm.pr2.from_pr2_joints`). A reading
older than ``stale_after_s``, or of a message without those joints, is invalid.

:class:`PR2JointArm` is that device; a transport subclass says how messages come
(:meth:`PR2JointArm._newest`) and go (:meth:`PR2JointArm._write`).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM, PlanarArm, to_pr2_joints
from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import from_pr2_joints
from teleoplab.errors import DeviceError
from teleoplab.runtime.arm_control import ArmController, fk
from teleoplab.runtime.backend_spec import Option
from teleoplab.runtime.devices import ArmState, JointCommand, RobotArm
from teleoplab.runtime.registry import BackendContext

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock
    from teleoplab.runtime.ros1.node import RosTime

PAN, FLEX = topics.R_ARM_JOINTS[0], topics.R_ARM_JOINTS[3]

# the joint-level arm's topics and timing, over ROS 1 and over ROS 2
JOINT_LEVEL_OPTIONS = (
    Option("command_topic", str, topics.ARM_COMMAND, "trajectory_msgs/JointTrajectory"),
    Option("joint_states_topic", str, topics.JOINT_STATES, "sensor_msgs/JointState"),
    Option(
        "time_from_start_s",
        float,
        0.01,
        "each command's point is reached this long after it is sent",
        "s",
        gt=0.0,
    ),
    Option("arm", PlanarArm, None, "the arm's geometry (default: the PR2 right arm)"),
)


def has_arm_joints(msg: Any) -> bool:
    """Whether a JointState names the planar arm's two joints and carries their positions."""
    names = list(msg.name)
    return PAN in names and FLEX in names and len(msg.position) >= len(names)


class PR2JointArm(RobotArm[JointCommand, ArmState]):
    """The PR2's right arm in the planar configuration of 3.2.1, through ``r_arm_controller``."""

    dims = 2
    TIME: type[RosTime]  # header stamps <-> session time, per transport

    def __init__(
        self,
        context: BackendContext,
        *,
        command_topic: str = topics.ARM_COMMAND,
        joint_states_topic: str = topics.JOINT_STATES,
        time_from_start_s: float = 0.01,
        arm: PlanarArm | None = None,
        stale_after_s: float = 0.1,
        connect_timeout_s: float = 5.0,
    ) -> None:
        super().__init__()
        self.arm = arm or PR2_RIGHT_ARM
        self.topics = (command_topic, joint_states_topic)
        self.time_from_start_s = float(time_from_start_s)
        self.stale_after_s, self.timeout_s = float(stale_after_s), float(connect_timeout_s)
        self._lo = (self.arm.shoulder_limits_rad[0], self.arm.elbow_limits_rad[0])
        self._hi = (self.arm.shoulder_limits_rad[1], self.arm.elbow_limits_rad[1])
        self._time = self.TIME()
        self._last = ArmState(0.0, 0.0, 0.0, 0.0, 0.0, False)
        self._seen: Any = None  # the JointState last read
        self.malformed = 0  # JointStates without the arm's joints
        self._fault = ""

    # -- the transport ---------------------------------------------------------------------
    @abstractmethod
    def _newest(self) -> Any:
        """The newest JointState received (the same object if none came since)."""

    @abstractmethod
    def _write(self, positions_rad: list[float], now_s: float) -> None:
        """Publish one JointTrajectory: the seven joints to ``positions_rad``."""

    @abstractmethod
    def _leave(self) -> None:
        """Drop the transport's publishers and subscriptions."""

    def _link_fault(self) -> str:
        """Why the link is down though messages are fresh ("" if it is up)."""
        return ""

    def _check_first(self, msg: Any) -> None:
        """Refuse, at connect, a joint_states that does not carry the arm."""
        if not has_arm_joints(msg):
            raise DeviceError(
                f"{self.topics[1]} has no {PAN} or {FLEX} (it names {list(msg.name)[:8]})"
            )

    # -- the device ------------------------------------------------------------------------
    def controller(self) -> ArmController:
        return ArmController(self.arm)

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> ArmState:
        self._require_connected()
        msg = self._newest()
        if msg is not self._seen:
            self._seen = msg
            self._last = self._state(msg, now_s)
        last = self._last
        link = self._link_fault()
        if now_s - last.t_s > self.stale_after_s:
            self._fault = f"no {self.topics[1]} for {self.stale_after_s} s (the robot stopped)"
        elif link:
            self._fault = link
        else:
            self._fault = "" if last.valid else f"malformed {self.topics[1]}"
            return last
        return ArmState(last.t_s, last.q0_rad, last.q1_rad, last.x_m, last.y_m, False)

    def _state(self, msg: Any, now_s: float) -> ArmState:
        t = max(min(self._time.session_s(msg.header.stamp), now_s), self._last.t_s)
        if not has_arm_joints(msg):
            self.malformed += 1
            last = self._last
            return ArmState(t, last.q0_rad, last.q1_rad, last.x_m, last.y_m, False)
        names = list(msg.name)
        q = from_pr2_joints(msg.position[names.index(PAN)], msg.position[names.index(FLEX)])
        x, y = fk(self.arm, float(q[0]), float(q[1]))
        return ArmState(t, float(q[0]), float(q[1]), x, y, math.isfinite(x) and math.isfinite(y))

    @property
    def fault(self) -> str:
        return self._fault

    def command(self, cmd: JointCommand, now_s: float) -> JointCommand:
        self._require_connected()
        lo, hi = self._lo, self._hi
        sent = JointCommand(min(max(cmd.q0_rad, lo[0]), hi[0]), min(max(cmd.q1_rad, lo[1]), hi[1]))
        self._publish(sent, now_s)
        return sent

    def _publish(self, sent: JointCommand, now_s: float) -> None:
        joints = to_pr2_joints(np.array([sent.q0_rad, sent.q1_rad]))
        self._write([float(joints.get(n, 0.0)) for n in topics.R_ARM_JOINTS], now_s)

    def _close(self) -> None:
        """Hold the arm where it was last measured, then leave the topics."""
        last = self._last
        try:
            if last.valid:
                self._publish(JointCommand(last.q0_rad, last.q1_rad), last.t_s)
        finally:
            self._leave()


__all__ = ["JOINT_LEVEL_OPTIONS", "PR2JointArm", "has_arm_joints"]
