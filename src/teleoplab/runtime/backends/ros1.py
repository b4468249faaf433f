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

import collections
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
from teleoplab.runtime.backends.limits import clip_gripper
from teleoplab.runtime.devices import (
    ArmState,
    Gripper,
    GripperCommand,
    GripperState,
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
#: teleoplab's pressure scale for its own twin (the PR2 reports raw counts with "no explicit
#: unit", pr2_msgs/PressureState.msg): calibrate a real robot's and set pressure_n_per_count.
TWIN_N_PER_COUNT = 1e-3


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


class RosGripper(Gripper):
    """The PR2's right gripper: ``r_gripper_controller`` and the two sensor topics of its motor."""

    SPEC = BackendSpec(
        "the PR2's right gripper over ROS 1: Pr2GripperCommand out, its controller state, "
        "fingertip PressureState and AccelerometerState back (needs rospy)",
        options=(
            Option("command_topic", str, topics.GRIPPER_COMMAND, "Pr2GripperCommand"),
            Option("state_topic", str, topics.GRIPPER_STATE, "JointControllerState"),
            Option("pressure_topic", str, topics.PRESSURE, "pr2_msgs/PressureState"),
            Option("accelerometer_topic", str, topics.ACCELEROMETER, "AccelerometerState"),
            Option(
                "pressure_n_per_count",
                float,
                TWIN_N_PER_COUNT,
                "force of one raw pressure count (calibrate a real PR2's)",
                "N",
                gt=0.0,
            ),
            STALE,
            WAIT,
        ),
        clock="wall",
        needs=("ros1",),
    )
    SAMPLES_PER_TICK = 3
    MAX_QUEUED = 12  # 4 ms of 3 kHz samples: older ones are dropped, not played late

    def __init__(
        self,
        context: BackendContext,
        *,
        command_topic: str = topics.GRIPPER_COMMAND,
        state_topic: str = topics.GRIPPER_STATE,
        pressure_topic: str = topics.PRESSURE,
        accelerometer_topic: str = topics.ACCELEROMETER,
        pressure_n_per_count: float = TWIN_N_PER_COUNT,
        stale_after_s: float = 0.1,
        connect_timeout_s: float = 5.0,
    ) -> None:
        super().__init__()
        self.topics = (command_topic, state_topic, pressure_topic, accelerometer_topic)
        self.n_per_count = float(pressure_n_per_count)
        self.stale_after_s, self.timeout_s = float(stale_after_s), float(connect_timeout_s)
        self._state, self._pressure = _Latest(), _Latest()
        self._samples: collections.deque[tuple[float, float, float]] = collections.deque(
            maxlen=self.MAX_QUEUED
        )
        self._accel_msgs = 0
        self._accel_last = (0.0, 0.0, 0.0)
        self._frame = (np.zeros(22), np.zeros(22), -math.inf)
        self._time = RosTime()
        self._handles: list[Any] = []
        self._pub: Any = None
        self._t_last = -math.inf
        self._p_seen: Any = None  # the PressureState message last read
        self._pressure_ok = True  # its arrays had 22 cells each

    def _on_accel(self, msg: Any) -> None:
        self._samples.extend((s.x, s.y, s.z) for s in msg.samples)
        self._accel_msgs += 1

    def _open(self) -> None:
        ensure_node()
        from teleoplab.runtime.ros1.messages import pr2_messages

        m = pr2_messages()
        command, state, pressure, accel = self.topics
        self._pub = publisher(command, m.Pr2GripperCommand)
        self._handles = [
            subscriber(state, m.JointControllerState, self._state),
            subscriber(pressure, m.PressureState, self._pressure),
            subscriber(accel, m.AccelerometerState, self._on_accel, queue_size=self.MAX_QUEUED),
        ]
        self._state.wait(self.timeout_s, f"JointControllerState on {state}")
        self._pressure.wait(self.timeout_s, f"pr2_msgs/PressureState on {pressure}")
        _wait_subscribed(self._pub, self.timeout_s, "the gripper's Pr2GripperCommand")

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> GripperState:
        self._require_connected()
        st = self._state.msg
        t = min(self._time.session_s(st.header.stamp), now_s)
        self._t_last = t = max(t, self._t_last)
        p = self._pressure.msg
        if p is not self._p_seen:
            self._p_seen = p
            left = np.asarray(p.l_finger_tip, dtype=np.float64) * self.n_per_count
            right = np.asarray(p.r_finger_tip, dtype=np.float64) * self.n_per_count
            stamp = self._time.session_s(p.header.stamp)
            ok = left.shape == right.shape == (22,)
            self._frame = (left, right, stamp) if ok else (np.zeros(22), np.zeros(22), stamp)
            self._pressure_ok = ok
        left, right, stamp = self._frame
        accel = self._take_accel()
        fresh = now_s - t <= self.stale_after_s
        valid = fresh and self._pressure_ok
        return GripperState(
            t,
            float(st.process_value),
            float(st.process_value_dot),
            left,
            right,
            min(stamp, now_s),
            accel,
            float(st.command),
            bool(valid and math.isfinite(st.process_value)),
        )

    def _take_accel(self) -> np.ndarray:
        """The oldest three queued 3 kHz samples (the last one repeated if fewer came)."""
        out = np.empty((self.SAMPLES_PER_TICK, 3))
        for k in range(self.SAMPLES_PER_TICK):
            if self._samples:
                self._accel_last = self._samples.popleft()
            out[k] = self._accel_last
        return out

    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand:
        self._require_connected()
        sent = self.last_command = clip_gripper(cmd)
        self._send(sent)
        return sent

    def _send(self, sent: GripperCommand) -> None:
        from teleoplab.runtime.ros1.messages import pr2_messages

        # the PR2's controller: go to position with at most max_effort (0: the motor off)
        self._pub.publish(pr2_messages().Pr2GripperCommand(sent.setpoint_m, abs(sent.effort_n)))

    def _close(self) -> None:
        self.last_command = GripperCommand(self.last_command.setpoint_m, 0.0)
        try:
            if self._pub is not None:
                self._send(self.last_command)
        finally:
            for handle in (*self._handles, self._pub):
                if handle is not None:
                    handle.unregister()
            self._handles, self._pub = [], None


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
    "TWIN_N_PER_COUNT",
    "RosArm",
    "RosGripper",
    "RosHandTracker",
    "pose_sample",
]
