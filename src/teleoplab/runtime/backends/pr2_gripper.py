"""The PR2 gripper's messages as teleoplab's gripper readings, whatever carries them.

One gripper, two transports: ``gripper.ros1`` (rospy) and ``gripper.ros2`` (DDS) differ only in
how messages arrive and leave; what they mean is here, once (4.2.1; the PR2's definitions,
``teleoplab/runtime/ros1/msg``):

* ``pr2_controllers_msgs/Pr2GripperCommand`` — ``position``: the gap to go to [m];
  ``max_effort``: the most force the controller may use [N] (0: the motor off);
* ``pr2_controllers_msgs/JointControllerState`` — ``process_value`` the gap [m],
  ``process_value_dot`` its rate [m/s], ``command`` the effort applied [N];
* ``pr2_msgs/PressureState`` — 22 raw int16 counts per fingertip, "no explicit unit"
  (PressureState.msg): forces are counts times ``pressure_n_per_count``;
* ``pr2_msgs/AccelerometerState`` — the ~3 kHz samples of one 1 kHz cycle (normally three, at
  most four), re-cut here into the three a tick the haptic renderer takes.

:class:`PR2Gripper` is the device on those meanings; a transport subclass says how its
messages come (:meth:`PR2Gripper._receive`) and go (:meth:`PR2Gripper._send`).
"""

from __future__ import annotations

import collections
import math
from abc import abstractmethod
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.arm import pr2_topics as topics
from teleoplab.runtime.backend_spec import Option
from teleoplab.runtime.backends.limits import clip_gripper
from teleoplab.runtime.devices import Gripper, GripperCommand, GripperState
from teleoplab.runtime.registry import BackendContext

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock
    from teleoplab.runtime.ros1.node import RosTime

FINGER_CELLS = 22  # cells per fingertip array (PR2 fingertip sensor, 4.2.1)
INT16_MAX = 32767  # PressureState's counts are int16
#: teleoplab's pressure scale for its own twin (the PR2 reports raw counts with "no explicit
#: unit", pr2_msgs/PressureState.msg): calibrate a real robot's and set pressure_n_per_count.
TWIN_N_PER_COUNT = 1e-3

#: the gripper's topics and scale, over ROS 1 and ROS 2 (each backend adds its link options)
GRIPPER_OPTIONS = (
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
)


def pressure_n(
    left_counts: Iterable[int], right_counts: Iterable[int], n_per_count: float
) -> tuple[np.ndarray, np.ndarray, bool]:
    """The two fingertip frames in N per cell, and whether each had its 22 cells (if not: zeros
    and False, a malformed message)."""
    left = np.asarray(list(left_counts), dtype=np.float64) * n_per_count
    right = np.asarray(list(right_counts), dtype=np.float64) * n_per_count
    if left.shape == right.shape == (FINGER_CELLS,):
        return left, right, True
    return np.zeros(FINGER_CELLS), np.zeros(FINGER_CELLS), False


def pressure_counts(force_n: np.ndarray, n_per_count: float = TWIN_N_PER_COUNT) -> list[int]:
    """One fingertip frame [N per cell] as the raw int16 counts a PressureState carries."""
    counts = np.clip(np.rint(np.asarray(force_n) / n_per_count), -INT16_MAX, INT16_MAX)
    return [int(c) for c in counts]


def command_fields(sent: GripperCommand) -> tuple[float, float]:
    """A gripper command as Pr2GripperCommand's ``(position [m], max_effort [N])``: the PR2's
    controller goes to the gap with at most that force (0: the motor off)."""
    return float(sent.setpoint_m), abs(float(sent.effort_n))


class AccelSamples:
    """The accelerometer's queued 3 kHz samples, taken three a tick (4.2.1's 3 kHz stream on a
    1 kHz loop). At most ``MAX_QUEUED`` wait: older ones are dropped, not played late."""

    SAMPLES_PER_TICK = 3  # haptics.renderer's (not imported: it loads numba)
    MAX_QUEUED = 12  # 4 ms of 3 kHz samples

    def __init__(self) -> None:
        self._queue: collections.deque[tuple[float, float, float]] = collections.deque(
            maxlen=self.MAX_QUEUED
        )
        self._last = (0.0, 0.0, 0.0)
        self.messages = 0  # AccelerometerState messages added

    def add(self, msg: Any) -> None:
        """An AccelerometerState's samples (``geometry_msgs/Vector3``), oldest first."""
        self._queue.extend((float(s.x), float(s.y), float(s.z)) for s in msg.samples)
        self.messages += 1

    def take(self) -> np.ndarray:
        """The oldest three queued samples ``(3, 3)`` [m/s^2] (the last repeated if fewer)."""
        out = np.empty((self.SAMPLES_PER_TICK, 3))
        for k in range(self.SAMPLES_PER_TICK):
            if self._queue:
                self._last = self._queue.popleft()
            out[k] = self._last
        return out


class PR2Gripper(Gripper):
    """The PR2's right gripper from its controller's state and the two sensor topics of its
    motor; commands to ``r_gripper_controller``. Readings carry their messages' stamps on the
    session clock; older than ``stale_after_s`` (or a malformed pressure frame): invalid."""

    TIME: type[RosTime]  # header stamps <-> session time, per transport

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
        self.accel = AccelSamples()
        self._time = self.TIME()
        self._state_msg: Any = None  # the newest JointControllerState (set by _receive)
        self._pressure_msg: Any = None  # the newest PressureState (set by _receive)
        self._p_seen: Any = None  # the PressureState last converted
        self._frame = (np.zeros(FINGER_CELLS), np.zeros(FINGER_CELLS), -math.inf)
        self._pressure_ok = True
        self._t_last = -math.inf

    @abstractmethod
    def _receive(self) -> None:
        """Bring the newest state and pressure messages into ``_state_msg``/``_pressure_msg``
        and every accelerometer message into :attr:`accel`."""

    @abstractmethod
    def _send(self, position_m: float, max_effort_n: float) -> None:
        """Publish one Pr2GripperCommand."""

    @abstractmethod
    def _leave(self) -> None:
        """Drop the transport's publishers and subscriptions."""

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> GripperState:
        self._require_connected()
        self._receive()
        st, p = self._state_msg, self._pressure_msg
        t = min(self._time.session_s(st.header.stamp), now_s)
        self._t_last = t = max(t, self._t_last)
        if p is not self._p_seen:
            self._p_seen = p
            left, right, self._pressure_ok = pressure_n(
                p.l_finger_tip, p.r_finger_tip, self.n_per_count
            )
            self._frame = (left, right, self._time.session_s(p.header.stamp))
        left, right, stamp = self._frame
        valid = now_s - t <= self.stale_after_s and self._pressure_ok
        return GripperState(
            t,
            float(st.process_value),
            float(st.process_value_dot),
            left,
            right,
            min(stamp, now_s),
            self.accel.take(),
            float(st.command),
            bool(valid and math.isfinite(st.process_value)),
        )

    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand:
        self._require_connected()
        sent = self.last_command = clip_gripper(cmd)
        self._send(*command_fields(sent))
        return sent

    def _close(self) -> None:
        """The motor off (no effort) at the last set point, then leave the topics."""
        self.last_command = GripperCommand(self.last_command.setpoint_m, 0.0)
        try:
            self._send(*command_fields(self.last_command))
        finally:
            self._leave()


__all__ = [
    "FINGER_CELLS",
    "GRIPPER_OPTIONS",
    "TWIN_N_PER_COUNT",
    "AccelSamples",
    "PR2Gripper",
    "command_fields",
    "pressure_counts",
    "pressure_n",
]
