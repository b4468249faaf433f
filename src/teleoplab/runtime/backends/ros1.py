"""``ros1`` backends: a PR2 (or its twin, ``teleoplab ros twin``) and a mocap hand over ROS 1.

The same device interfaces as the ``sim`` backends, on the PR2's topics and message types
(:mod:`teleoplab.arm.pr2_topics`; every name an option):

* ``robot.ros1`` — the planar arm of chapters 2-3 at joint level
  (:mod:`~teleoplab.runtime.backends.pr2_joint_arm`): ``trajectory_msgs/JointTrajectory`` to
  ``r_arm_controller``, ``sensor_msgs/JointState`` back;
* ``gripper.ros1`` — (:mod:`~teleoplab.runtime.backends.pr2_gripper`)
  ``pr2_controllers_msgs/Pr2GripperCommand`` out, ``JointControllerState``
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

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import DeviceError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.pr2_gripper import (
    GRIPPER_OPTIONS,
    AccelSamples,
    PR2Gripper,
)
from teleoplab.runtime.backends.pr2_joint_arm import JOINT_LEVEL_OPTIONS, PR2JointArm
from teleoplab.runtime.devices import (
    HandSample,
    HandTracker,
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


class RosArm(PR2JointArm):
    """The PR2's right arm at joint level over rospy (:class:`~teleoplab.runtime.backends.
    pr2_joint_arm.PR2JointArm`: the messages' meaning); it watches the ROS master."""

    SPEC = BackendSpec(
        "the PR2's right arm over ROS 1 at joint level (chapters 2-3): JointTrajectory "
        "commands to r_arm_controller, joint_states back (needs rospy)",
        options=(*JOINT_LEVEL_OPTIONS, STALE, WAIT),
        clock="wall",
        needs=("ros1",),
    )
    TIME = RosTime

    def _open(self) -> None:
        ensure_node()
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory

        self._states, self._master = _Latest(), MasterWatch()
        self._pub = publisher(self.topics[0], JointTrajectory)
        self._sub = subscriber(self.topics[1], JointState, self._states)
        self._check_first(
            self._states.wait(self.timeout_s, f"sensor_msgs/JointState on {self.topics[1]}")
        )
        _wait_subscribed(self._pub, self.timeout_s, "the arm's JointTrajectory commands")
        self._master.start()

    def _newest(self) -> Any:
        return self._states.msg

    def _link_fault(self) -> str:
        if self._master.alive:
            return ""
        return f"the ROS master at {self._master.uri} stopped answering"

    def _write(self, positions_rad: list[float], now_s: float) -> None:
        import rospy
        from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

        point = JointTrajectoryPoint(
            positions=positions_rad,
            time_from_start=rospy.Duration.from_sec(self.time_from_start_s),
        )
        msg = JointTrajectory(joint_names=list(topics.R_ARM_JOINTS), points=[point])
        msg.header.stamp = self._time.stamp(now_s)
        self._pub.publish(msg)

    def _leave(self) -> None:
        self._master.stop()
        for handle in (self._sub, self._pub):
            handle.unregister()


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
