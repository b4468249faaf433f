"""``ros2`` backends: the arm, the gripper and a mocap hand over ROS 2's DDS, no ROS 2 installed.

The ``ros1`` backends' topics and meaning (:mod:`teleoplab.runtime.backends.ros1`), spoken as a
ROS 2 node speaks them (:mod:`teleoplab.runtime.ros2.dds`: ``rt/`` topics, ``pkg::msg::dds_::
Type_`` types, ROS 2's default QoS, loopback only):

* ``robot.ros2`` — ``trajectory_msgs/JointTrajectory`` out, ``sensor_msgs/JointState`` back,
  meaning what they mean over ROS 1 (:class:`~teleoplab.runtime.backends.pr2_joint_arm.
  PR2JointArm`); the Cartesian arm is :mod:`.ros2_cartesian`;
* ``gripper.ros2`` — ``Pr2GripperCommand`` out, ``JointControllerState``, ``PressureState``
  and ``AccelerometerState`` back, meaning what they mean over ROS 1
  (:class:`~teleoplab.runtime.backends.pr2_gripper.PR2Gripper`);
* ``tracker.ros2`` — ``geometry_msgs/PoseStamped`` or ``TransformStamped``, on its own stamps.

Readings are taken from the DDS reader each tick (no receive thread of teleoplab's own); a
reading older than ``stale_after_s`` is invalid.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import DeviceError
from teleoplab.runtime.backend_spec import BackendSpec
from teleoplab.runtime.backends.pr2_gripper import GRIPPER_OPTIONS, PR2Gripper
from teleoplab.runtime.backends.pr2_joint_arm import JOINT_LEVEL_OPTIONS, PR2JointArm
from teleoplab.runtime.backends.ros1 import (
    POSE_OPTIONS,
    STALE,
    WAIT,
    pose_sample,
)
from teleoplab.runtime.devices import (
    HandSample,
    HandTracker,
)
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.node import RosTime
from teleoplab.runtime.ros2 import dds

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock


class Ros2Time(RosTime):
    """``builtin_interfaces/Time`` (sec, nanosec since the epoch) <-> session time."""

    def session_s(self, stamp: Any) -> float:
        return float(stamp.sec) + 1e-9 * float(stamp.nanosec) - self.epoch_at_zero_s

    def stamp(self, session_s: float) -> Any:
        from teleoplab.runtime.ros2.messages import Time

        ns = round((self.epoch_at_zero_s + session_s) * 1e9)
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _first(reader: Any, timeout_s: float, what: str) -> list[Any]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        samples = dds.take(reader)
        if samples:
            return samples
        time.sleep(0.005)
    raise DeviceError(
        f"no {what} within {timeout_s} s over DDS: is the robot (or its bridge) publishing on "
        "the loopback, in this ROS_DOMAIN_ID?"
    )


def _wait_matched(writer: Any, timeout_s: float, what: str) -> None:
    """Until a reader matches ``writer`` (a reliable, volatile write before that is lost)."""
    deadline = time.monotonic() + timeout_s
    while writer.get_publication_matched_status().current_count == 0:
        if time.monotonic() > deadline:
            raise DeviceError(
                f"nobody reads {what} over DDS within {timeout_s} s: is the controller (or its "
                "bridge) running, on the loopback, in this ROS_DOMAIN_ID?"
            )
        time.sleep(0.005)


class Ros2Arm(PR2JointArm):
    """The PR2-style planar arm through ``r_arm_controller`` over ROS 2's DDS
    (:class:`~teleoplab.runtime.backends.pr2_joint_arm.PR2JointArm`: the messages' meaning)."""

    SPEC = BackendSpec(
        "the planar arm over ROS 2 (DDS, Cyclone DDS; no ROS 2 install): JointTrajectory "
        "out, joint_states back, ROS 2 default QoS, loopback only (needs cyclonedds)",
        options=(*JOINT_LEVEL_OPTIONS, STALE, WAIT),
        clock="wall",
        needs=("ros2",),
    )
    TIME = Ros2Time

    def _open(self) -> None:
        from teleoplab.runtime.ros2.messages import JointState, JointTrajectory

        self._writer = dds.writer(self.topics[0], JointTrajectory)
        self._reader = dds.reader(self.topics[1], JointState)
        first = _first(self._reader, self.timeout_s, f"JointState on {self.topics[1]}")
        self.received = len(first)  # joint states taken
        self._check_first(first[-1])
        self._newest_msg = first[-1]
        _wait_matched(self._writer, self.timeout_s, f"JointTrajectory on {self.topics[0]}")

    def _newest(self) -> Any:
        samples = dds.take(self._reader)
        self.received += len(samples)
        if samples:
            self._newest_msg = samples[-1]
        return self._newest_msg

    def _write(self, positions_rad: list[float], now_s: float) -> None:
        from teleoplab.runtime.ros2 import messages

        m: Any = messages  # IDL structs: their field annotations are wire types, not for mypy
        ns = round(self.time_from_start_s * 1e9)
        point = m.JointTrajectoryPoint(
            positions=positions_rad,
            time_from_start=m.Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000),
        )
        self._writer.write(m.JointTrajectory(header=m.Header(stamp=self._time.stamp(now_s)),
                                           joint_names=list(topics.R_ARM_JOINTS),
                                           points=[point]))  # fmt: skip

    def _leave(self) -> None:
        self._writer = self._reader = None


class Ros2Gripper(PR2Gripper):
    """The PR2's right gripper over ROS 2's DDS (:class:`~teleoplab.runtime.backends.
    pr2_gripper.PR2Gripper`: the messages' meaning): each reader drained every tick."""

    SPEC = BackendSpec(
        "the PR2's right gripper over ROS 2 (DDS, Cyclone DDS; no ROS 2 install): "
        "Pr2GripperCommand out, its controller state, PressureState and AccelerometerState "
        "back, ROS 2 default QoS, loopback only (needs cyclonedds)",
        options=(*GRIPPER_OPTIONS, STALE, WAIT),
        clock="wall",
        needs=("ros2",),
    )
    TIME = Ros2Time

    def _open(self) -> None:
        from teleoplab.runtime.ros2 import messages as m

        command, state, pressure, accel = self.topics
        self._writer = dds.writer(command, m.Pr2GripperCommand)
        self._readers: tuple[Any, ...] = (
            dds.reader(state, m.JointControllerState),
            dds.reader(pressure, m.PressureState),
            dds.reader(accel, m.AccelerometerState),
        )
        wait = self.timeout_s
        self._state_msg = _first(self._readers[0], wait, f"JointControllerState on {state}")[-1]
        self._pressure_msg = _first(self._readers[1], wait, f"PressureState on {pressure}")[-1]
        _wait_matched(self._writer, self.timeout_s, f"Pr2GripperCommand on {command}")

    def _receive(self) -> None:
        state, pressure, accel = (dds.take(r) for r in self._readers)
        if state:
            self._state_msg = state[-1]
        if pressure:
            self._pressure_msg = pressure[-1]
        for msg in accel:
            self.accel.add(msg)

    def _send(self, position_m: float, max_effort_n: float) -> None:
        from teleoplab.runtime.ros2.messages import Pr2GripperCommand

        self._writer.write(Pr2GripperCommand(position_m, max_effort_n))

    def _leave(self) -> None:
        self._writer, self._readers = None, ()


class Ros2HandTracker(HandTracker):
    """The operator's hand from a mocap pose topic over ROS 2's DDS, on its own stamps."""

    SPEC = BackendSpec(
        "a motion-capture hand over ROS 2 (DDS, Cyclone DDS; PoseStamped or TransformStamped),"
        " stamped by the stream; metres (needs cyclonedds)",
        options=(*POSE_OPTIONS, WAIT),
        clock="wall",
        needs=("ros2",),
    )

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
        self._time = Ros2Time()
        self._reader: Any = None
        self._pending: list[Any] = []
        self._last_t = -math.inf
        self.count = 0  # poses taken

    @property
    def dims(self) -> int:
        return self._dims

    @property
    def received(self) -> int:
        return self.count

    def _open(self) -> None:
        from teleoplab.runtime.ros2 import messages

        self._reader = dds.reader(self.topic, getattr(messages, self.message))
        self._pending = _first(self._reader, self.timeout_s, f"{self.message} on {self.topic}")

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> HandSample | None:
        self._require_connected()
        samples, self._pending = self._pending + dds.take(self._reader), []
        if not samples:
            return None
        self.count += len(samples)
        msg = samples[-1]
        t = min(self._time.session_s(msg.header.stamp), now_s)
        sample = pose_sample(msg, self.message, self._dims, t, self._last_t)
        self._last_t = max(self._last_t, t)
        return sample

    def _close(self) -> None:
        self._reader = None


__all__ = ["Ros2Arm", "Ros2Gripper", "Ros2HandTracker", "Ros2Time"]
