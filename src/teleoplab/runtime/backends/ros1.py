"""``ros1`` backends: a PR2 (or its twin, ``teleoplab ros twin``) and a mocap hand over ROS 1.

The same device interfaces as the ``sim`` backends, on the PR2's topics and message types
(:mod:`teleoplab.arm.pr2_topics`; every name an option):

* ``robot.ros1`` — the planar arm of chapters 2-3 at joint level: each command is a
  ``trajectory_msgs/JointTrajectory`` of one point for the seven joints of
  ``r_arm_controller`` (the planar angles on shoulder pan and elbow flex, the upper arm rolled
  to the elbow-out plane, the rest straight: :func:`teleoplab.arm.to_pr2_joints`), reached
  ``time_from_start_s`` later; ``sensor_msgs/JointState`` comes back;
* ``gripper.ros1`` — ``pr2_controllers_msgs/Pr2GripperCommand`` out, ``JointControllerState``
  back, the fingertip arrays (``pr2_msgs/PressureState``, raw counts scaled by
  ``pressure_n_per_count``) and the wrist accelerometer (``pr2_msgs/AccelerometerState``, up
  to four 3 kHz samples a message, re-cut into the three a tick the renderer takes);
* ``tracker.ros1`` — a mocap pose (``geometry_msgs/PoseStamped`` or ``TransformStamped``, as
  vrpn_client_ros and mocap_optitrack publish), stamped with the stream's own header stamps.

Readings carry the time their message was stamped, on the session clock; a reading older
than ``stale_after_s`` is ``valid=False`` (the link, the robot or its driver stopped).
"""

from __future__ import annotations

import math
import threading
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM, PlanarArm, to_pr2_joints
from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import DeviceError
from teleoplab.runtime.arm_control import ArmController, fk
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.pr2_gripper import (
    GRIPPER_OPTIONS,
    AccelSamples,
    PR2Gripper,
)
from teleoplab.runtime.devices import (
    ArmState,
    HandSample,
    HandTracker,
    JointCommand,
    RobotArm,
)
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.node import MasterWatch, RosTime, ensure_node, publisher, subscriber

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock

STALE = Option(
    "stale_after_s", float, 0.1, "a reading this old is invalid (link lost)", "s", gt=0.0
)
WAIT = Option(
    "connect_timeout_s", float, 5.0, "how long connect waits for the first message", "s", gt=0.0
)


class _Latest:
    """The newest message of one topic, taken from rospy's receive thread."""

    def __init__(self) -> None:
        self.msg: Any = None
        self.count = 0
        self._event = threading.Event()

    def __call__(self, msg: Any) -> None:
        self.msg = msg
        self.count += 1
        self._event.set()

    def wait(self, timeout_s: float, what: str) -> Any:
        if not self._event.wait(timeout_s):
            raise DeviceError(
                f"no {what} within {timeout_s} s: is the robot or its twin (teleoplab ros "
                "twin) running, and the topic named as it publishes it?"
            )
        return self.msg


def _wait_subscribed(pub: Any, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while pub.get_num_connections() == 0:
        if time.monotonic() > deadline:
            raise DeviceError(
                f"nobody subscribes to {pub.resolved_name} ({what}) within {timeout_s} s: is "
                "the controller loaded (or the twin running)?"
            )
        time.sleep(0.01)


# the joint-level arm's topics and timing, over ROS 1 and over ROS 2 (backends.ros2)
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
)


class RosArm(RobotArm[JointCommand, ArmState]):
    """The PR2's right arm in the planar configuration of 3.2.1, through ``r_arm_controller``."""

    SPEC = BackendSpec(
        "the PR2's right arm over ROS 1 at joint level (chapters 2-3): JointTrajectory "
        "commands to r_arm_controller, joint_states back (needs rospy)",
        options=(
            *JOINT_LEVEL_OPTIONS,
            Option("arm", PlanarArm, None, "the arm's geometry (default: the PR2 right arm)"),
            STALE,
            WAIT,
        ),
        clock="wall",
        needs=("ros1",),
    )
    dims = 2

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
        self._states = _Latest()
        self._time = RosTime()
        self._index: tuple[int, int] | None = None
        self._last = ArmState(0.0, 0.0, 0.0, 0.0, 0.0, False)
        self._seen: Any = None  # the JointState message last read
        self.malformed = 0  # messages that lacked the arm's joints
        self._fault = ""
        self._master = MasterWatch()
        self._sub: Any = None
        self._pub: Any = None

    def controller(self) -> ArmController:
        return ArmController(self.arm)

    def _open(self) -> None:
        ensure_node()
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory

        self._pub = publisher(self.topics[0], JointTrajectory)
        self._sub = subscriber(self.topics[1], JointState, self._states)
        msg = self._states.wait(self.timeout_s, f"sensor_msgs/JointState on {self.topics[1]}")
        names = list(msg.name)
        try:
            self._index = (names.index(topics.R_ARM_JOINTS[0]), names.index(topics.R_ARM_JOINTS[3]))
        except ValueError:
            raise DeviceError(
                f"{self.topics[1]} has no {topics.R_ARM_JOINTS[0]} or {topics.R_ARM_JOINTS[3]}"
                f" (it names {names[:8]})"
            ) from None
        _wait_subscribed(self._pub, self.timeout_s, "the arm's JointTrajectory commands")
        self._master.start()

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> ArmState:
        self._require_connected()
        msg = self._states.msg
        if msg is self._seen:
            return self._aged(now_s)
        self._seen = msg
        i, j = self._index or (0, 0)
        t = max(min(self._time.session_s(msg.header.stamp), now_s), self._last.t_s)
        if len(msg.position) <= max(i, j):  # malformed: not the joints it named at connect
            self.malformed += 1
            last = self._last
            self._last = ArmState(t, last.q0_rad, last.q1_rad, last.x_m, last.y_m, False)
            return self._last
        q0 = float(msg.position[i]) + math.pi / 2  # q1 = pan + pi/2 (teleoplab.arm.pr2)
        q1 = -float(msg.position[j])  # q2 = -flex
        x, y = fk(self.arm, q0, q1)
        valid = math.isfinite(x) and math.isfinite(y)
        self._last = ArmState(t, q0, q1, x, y, valid)
        return self._aged(now_s)

    def _aged(self, now_s: float) -> ArmState:
        last = self._last
        if now_s - last.t_s > self.stale_after_s:
            self._fault = f"no {self.topics[1]} for {self.stale_after_s} s (the robot stopped)"
        elif not self._master.alive:
            self._fault = f"the ROS master at {self._master.uri} stopped answering"
        else:
            self._fault = "" if last.valid else f"malformed {self.topics[1]}"
            return last
        return ArmState(last.t_s, last.q0_rad, last.q1_rad, last.x_m, last.y_m, False)

    @property
    def fault(self) -> str:
        return self._fault

    def command(self, cmd: JointCommand, now_s: float) -> JointCommand:
        self._require_connected()
        q0 = min(max(cmd.q0_rad, self._lo[0]), self._hi[0])
        q1 = min(max(cmd.q1_rad, self._lo[1]), self._hi[1])
        self._publish(q0, q1, now_s)
        return JointCommand(q0, q1)

    def _publish(self, q0: float, q1: float, now_s: float) -> None:
        import rospy
        from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

        joints = to_pr2_joints(np.array([q0, q1]))
        positions = [float(joints.get(name, 0.0)) for name in topics.R_ARM_JOINTS]
        point = JointTrajectoryPoint(
            positions=positions, time_from_start=rospy.Duration.from_sec(self.time_from_start_s)
        )
        msg = JointTrajectory(joint_names=list(topics.R_ARM_JOINTS), points=[point])
        msg.header.stamp = self._time.stamp(now_s)
        self._pub.publish(msg)

    def _close(self) -> None:
        """Hold the arm where it was last measured, then leave the topics."""
        self._master.stop()
        last = self._last
        try:
            if last.valid and self._pub is not None:
                self._publish(last.q0_rad, last.q1_rad, last.t_s)
        finally:
            for handle in (self._sub, self._pub):
                if handle is not None:
                    handle.unregister()
            self._sub = self._pub = None


class RosGripper(PR2Gripper):
    """The PR2's right gripper over rospy (:class:`~teleoplab.runtime.backends.pr2_gripper.
    PR2Gripper`: the messages' meaning): each topic's newest message from its receive thread."""

    SPEC = BackendSpec(
        "the PR2's right gripper over ROS 1: Pr2GripperCommand out, its controller state, "
        "fingertip PressureState and AccelerometerState back (needs rospy)",
        options=(*GRIPPER_OPTIONS, STALE, WAIT),
        clock="wall",
        needs=("ros1",),
    )
    TIME = RosTime

    def _open(self) -> None:
        ensure_node()
        from teleoplab.runtime.ros1.messages import pr2_messages

        m = pr2_messages()
        command, state, pressure, accel = self.topics
        queued = AccelSamples.MAX_QUEUED
        self._state, self._pressure = _Latest(), _Latest()
        self._pub = publisher(command, m.Pr2GripperCommand)
        self._command = m.Pr2GripperCommand
        self._handles = [
            subscriber(state, m.JointControllerState, self._state),
            subscriber(pressure, m.PressureState, self._pressure),
            subscriber(accel, m.AccelerometerState, self.accel.add, queue_size=queued),
        ]
        self._state.wait(self.timeout_s, f"JointControllerState on {state}")
        self._pressure.wait(self.timeout_s, f"pr2_msgs/PressureState on {pressure}")
        _wait_subscribed(self._pub, self.timeout_s, "the gripper's Pr2GripperCommand")

    def _receive(self) -> None:  # the accelerometer's messages are added as they come
        self._state_msg, self._pressure_msg = self._state.msg, self._pressure.msg

    def _send(self, position_m: float, max_effort_n: float) -> None:
        self._pub.publish(self._command(position_m, max_effort_n))

    def _leave(self) -> None:
        for handle in (*self._handles, self._pub):
            handle.unregister()
        self._handles = []


#: a mocap pose topic's options (the ``ros1`` and ``ros2`` trackers)
POSE_OPTIONS = (
    Option("topic", str, topics.HAND_POSE, "the hand's pose topic"),
    Option(
        "message",
        str,
        "PoseStamped",
        "its type (geometry_msgs)",
        choices=("PoseStamped", "TransformStamped"),
    ),
    Option(
        "dims",
        int,
        2,
        "2: x, y in the human shoulder frame; 3: x, y, z in the table frame",
        choices=(2, 3),
    ),
)


def pose_sample(msg: Any, message: str, dims: int, t_s: float, last_t_s: float) -> HandSample:
    """The hand of a PoseStamped/TransformStamped stamped ``t_s``; invalid if its stamp went
    back before ``last_t_s`` (a bag looped, a clock stepped)."""
    p = msg.pose.position if message == "PoseStamped" else msg.transform.translation
    if t_s < last_t_s:
        return HandSample(last_t_s, float(p.x), float(p.y), False)
    return HandSample(t_s, float(p.x), float(p.y), True, float(p.z) if dims == 3 else 0.0)


class RosHandTracker(HandTracker):
    """The operator's hand from a mocap bridge's pose topic, on the stream's own stamps."""

    SPEC = BackendSpec(
        "a motion-capture hand over ROS 1 (vrpn_client_ros, mocap_optitrack: PoseStamped or "
        "TransformStamped), stamped by the stream; metres (needs rospy)",
        options=(*POSE_OPTIONS, WAIT),
        clock="wall",
        needs=("ros1",),
    )
    QUEUE = 64  # poses that arrive while the receive thread waits (64 ms at 1 kHz)

    def __init__(
        self,
        context: BackendContext,
        *,
        topic: str = topics.HAND_POSE,
        message: str = "PoseStamped",
        dims: int = 2,
        connect_timeout_s: float = 5.0,
    ) -> None:
        super().__init__()
        self.topic, self.message, self._dims = topic, message, int(dims)
        self.timeout_s = float(connect_timeout_s)
        self._latest = _Latest()
        self._time = RosTime()
        self._seen: Any = None
        self._sub: Any = None
        self._last_t = -math.inf
        self._last_seq: int | None = None
        self.missed = 0  # messages lost in transit (gaps in header.seq)

    @property
    def dims(self) -> int:
        return self._dims

    @property
    def received(self) -> int:
        return self._latest.count

    def _on_pose(self, msg: Any) -> None:
        """rospy numbers each publisher's messages in ``header.seq``: a gap is a message lost."""
        seq = int(msg.header.seq)
        if self._last_seq is not None and seq > self._last_seq + 1:
            self.missed += seq - self._last_seq - 1
        self._last_seq = seq
        self._latest(msg)

    def _open(self) -> None:
        ensure_node()
        import geometry_msgs.msg

        cls = getattr(geometry_msgs.msg, self.message)
        # every pose reaches the callback (counted, gaps found); the newest is read
        self._sub = subscriber(self.topic, cls, self._on_pose, queue_size=self.QUEUE)
        self._latest.wait(self.timeout_s, f"geometry_msgs/{self.message} on {self.topic}")

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> HandSample | None:
        self._require_connected()
        msg = self._latest.msg
        if msg is self._seen:
            return None
        self._seen = msg
        # the stream's own stamp; never after the tick that read it (clocks a hair apart)
        t = min(self._time.session_s(msg.header.stamp), now_s)
        sample = pose_sample(msg, self.message, self._dims, t, self._last_t)
        self._last_t = max(self._last_t, t)
        return sample

    def _close(self) -> None:
        if self._sub is not None:
            self._sub.unregister()
            self._sub = None


__all__ = [
    "POSE_OPTIONS",
    "RosArm",
    "RosGripper",
    "RosHandTracker",
    "pose_sample",
]
