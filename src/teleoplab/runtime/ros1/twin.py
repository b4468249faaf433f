"""The PR2 twin: teleoplab's MuJoCo PR2 as a ROS node on the PR2's own topics (Gazebo's role in
chapter 3), over ROS 1 (rospy) or ROS 2 (DDS): the transport is a
:class:`~teleoplab.runtime.ros1.twin_link.TwinLink` (``teleoplab ros twin --ros2``).

One 1 kHz wall-clock loop steps the ``sim`` backends a session would use (an arm of
:data:`~teleoplab.runtime.ros1.twin_arms.TWIN_ARMS`: the planar arm's MuJoCo twin under
``r_arm_controller``, or chapter 5's Cartesian hand under the JT Cartesian controller's topics;
and the gripper of the pick-and-place scene with its sensor models, :class:`~teleoplab.
runtime.backends.sim_grasp.SimGripper`) and serves, at the PR2's rates
(:mod:`teleoplab.arm.pr2_topics`):

* ``joint_states`` every tick: the arm's joints (the planar arm's seven right-arm joints) and
  ``r_gripper_joint``; the arm's own command and state topics (:mod:`.twin_arms`);
* ``r_gripper_controller/state`` every tick; ``r_gripper_controller/command``
  (``Pr2GripperCommand``) is executed as the PR2's gripper controller does: a PD on the gap
  (the PR2's gains, :mod:`teleoplab.haptics.robot_gripper`) with its effort capped at
  ``max_effort``;
* ``accelerometer/r_gripper_motor`` every tick with that tick's three 3 kHz samples;
  ``pressure/r_gripper_motor`` at each new fingertip frame (24.4 Hz), in raw counts
  (:data:`~teleoplab.runtime.backends.pr2_gripper.TWIN_N_PER_COUNT` N each);
* the scene as a lab observes it (:mod:`.twin_scene`): ``object_pose`` (a mocap rigid body on
  the object) and ``platform`` (the load-cell platform's DAQ) out, ``teleoplab/reset_object``
  (the experimenter's hands) in.

Each message is built once and refilled every tick; over ROS 1 the state topics go out through
:class:`~teleoplab.runtime.ros1.loop_publisher.LoopPublisher` in the tick's own thread
(rospy's queued publisher cost 0.55 ms a tick in thread hand-offs; a subscriber whose socket
is full misses a message rather than stopping the twin). With ``rt_priority`` the twin runs
under ``SCHED_FIFO``, as the PR2's controllers do.

With ``foxglove_port`` the twin's scene is served live to a Foxglove viewer on the loopback
(:mod:`.twin_view`, the session's 3-D view).

A session against the twin is a session against a PR2: ``teleoplab run --robot ros1`` (planar)
or ``--robot ros1_cartesian`` (``teleoplab ros twin --robot cartesian``); over ROS 2 the
``ros2`` backends.
"""

from __future__ import annotations

import collections
import math
import threading
from dataclasses import dataclass, field
from typing import Any

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import ConfigError
from teleoplab.haptics.robot_gripper import PR2_GRIPPER_KD_N_S_PER_M, PR2_GRIPPER_KP_N_PER_M
from teleoplab.io.foxglove_sink import DEFAULT_HOST
from teleoplab.runtime.backends.pr2_gripper import pressure_counts
from teleoplab.runtime.backends.sim_grasp import SimGripper
from teleoplab.runtime.clock import WallClock
from teleoplab.runtime.devices import GripperCommand
from teleoplab.runtime.realtime import realtime_process
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.twin_arms import TWIN_ARMS
from teleoplab.runtime.ros1.twin_link import Ros1Link, TwinLink
from teleoplab.runtime.ros1.twin_scene import SceneTopics
from teleoplab.runtime.ros1.twin_view import TwinView

SKIP_AFTER_S = 0.01  # a tick this late: the ticks missed meanwhile are skipped, not caught up


@dataclass
class TwinStats:
    """What the twin did: ticks, late ticks (over one period), commands received."""

    ticks: int = 0
    late_ticks: int = 0
    worst_late_s: float = 0.0
    arm_commands: int = 0
    gripper_commands: int = 0
    skipped_ticks: int = 0
    pressure_frames: int = 0
    elapsed_s: float = 0.0  # from tick 0 to the end of the last tick
    missed_messages: int = 0  # state messages a subscriber's full socket could not take
    lateness_s: collections.deque[float] = field(
        default_factory=lambda: collections.deque(maxlen=600_000)
    )  # the last 10 minutes


class PR2Twin:
    """The node; :meth:`run` serves until ``duration_s`` passes or :meth:`stop` is called."""

    def __init__(
        self,
        *,
        period_s: float = 1e-3,
        seed: int = 0,
        object_name: str = "block",
        accelerometer: bool = True,
        pressure: bool = True,
        spin_s: float = 6e-4,
        robot: str = "planar",
        foxglove_port: int | None = None,
        link: TwinLink | None = None,
        rt_priority: int | None = None,
    ) -> None:
        if robot not in TWIN_ARMS:
            raise ConfigError(f"the twin's robot is one of {sorted(TWIN_ARMS)}, got {robot!r}")
        context = BackendContext(period_s=period_s, seed=seed)
        self.link: TwinLink = link if link is not None else Ros1Link()
        self.period_s = float(period_s)
        self.spin_s = float(spin_s)  # the wall clock's spin before each deadline
        if rt_priority is not None and not 1 <= rt_priority <= 99:
            raise ConfigError(f"rt_priority must be None or in 1..99, got {rt_priority!r}")
        self.rt_priority = rt_priority
        self.arm = TWIN_ARMS[robot](context)  # first: the gripper's station finds it
        self.gripper = SimGripper(context, object_name=object_name)
        self.scene = SceneTopics(self.gripper.station, seed=seed)  # object pose, platform
        self.publish_accel, self.publish_pressure = bool(accelerometer), bool(pressure)
        self.stats = TwinStats()
        self._stop = threading.Event()
        self._grip_target: tuple[float, float] = (0.0, 0.0)  # position, max_effort
        self.view: TwinView | None = None
        if foxglove_port is not None:
            self.view = TwinView(
                self.arm.dims,
                workspace_m=getattr(self.arm.device, "workspace", None),
                object_name=object_name,
                host=DEFAULT_HOST,  # loopback only
                port=foxglove_port,
                period_s=period_s,
            )

    def stop(self) -> None:
        self._stop.set()

    # -- the topics ------------------------------------------------------------------------
    def _on_gripper(self, msg: Any) -> None:
        self._grip_target = (float(msg.position), float(msg.max_effort))
        self.stats.gripper_commands += 1

    def _connect(self) -> None:
        link = self.link
        link.open()
        m = self.messages = link.msgs
        self._pubs = {
            "joints": link.publisher(topics.JOINT_STATES, m.JointState),
            "gripper": link.publisher(topics.GRIPPER_STATE, m.JointControllerState),
            "accel": link.publisher(topics.ACCELEROMETER, m.AccelerometerState),
            "pressure": link.publisher(topics.PRESSURE, m.PressureState),
        }
        link.subscribe(topics.GRIPPER_COMMAND, m.Pr2GripperCommand, self._on_gripper)
        self.arm.connect(link)
        self.arm.device.connect()
        self.gripper.connect()
        self.scene.connect(link)
        # each message built once, its fields set every tick (each is sent before the next tick)
        self._joint_msg = m.JointState(name=[*self.arm.joint_names, topics.GRIPPER_JOINT])
        self._gripper_msg = m.JointControllerState(
            time_step=self.period_s, p=PR2_GRIPPER_KP_N_PER_M, d=PR2_GRIPPER_KD_N_S_PER_M
        )
        self._accel_msg = m.AccelerometerState()
        self._pressure_msg = m.PressureState()

    def _close(self) -> None:
        self.link.close()
        self.arm.close()
        self.gripper.close()
        if self.view is not None:
            self.view.close()

    def run(self, duration_s: float | None = None) -> TwinStats:
        """Serve the topics at 1 kHz on the wall clock (until ``duration_s``, if given); with
        ``rt_priority``, under ``SCHED_FIFO`` (:func:`~teleoplab.runtime.realtime.
        realtime_process`: no garbage-collector pauses, memory locked; the transport's threads,
        started inside, inherit the policy; no core held out of halt)."""
        if self.rt_priority is None:
            return self._serve(duration_s)
        with realtime_process(self.rt_priority, poll_idle=False):
            return self._serve(duration_s)

    def _serve(self, duration_s: float | None) -> TwinStats:
        self._connect()
        clock = WallClock(spin_s=self.spin_s)
        clock.start()
        self.arm.device.on_start(clock)
        self.gripper.on_start(clock)
        self._warm_up()
        clock.start()  # after the warm-up: tick 0 is now
        last_stamp = -math.inf
        try:
            k, end_s = 0, math.inf if duration_s is None else duration_s
            while not self._stop.is_set() and k * self.period_s < end_s:
                t = k * self.period_s
                late = clock.wait_until(t)
                self._record_lateness(late)
                last_stamp = self._tick(t, last_stamp)
                k += 1
                if late > SKIP_AFTER_S:  # far behind: go on from now, as a robot's loop does
                    now_k = int(clock.now_s() / self.period_s)
                    self.stats.skipped_ticks += max(now_k - k, 0)
                    k = max(k, now_k)
        finally:
            self.stats.elapsed_s = clock.now_s()
            self.stats.missed_messages = int(getattr(self.link, "missed", 0))
            self._close()
        return self.stats

    def _warm_up(self) -> None:
        """A tick's work once before the clock starts: the first message of each type and the
        sensor kernels' first call cost milliseconds, which would make tick 0 late."""
        grip = self.gripper.read(0.0)
        self._pd(grip.aperture_m, grip.velocity_m_s)
        self.link.warm(self._joint_msg)

    def _record_lateness(self, late_s: float) -> None:
        s = self.stats
        s.ticks += 1
        s.lateness_s.append(late_s)
        if late_s > self.period_s:
            s.late_ticks += 1
        s.worst_late_s = max(s.worst_late_s, late_s)

    def _tick(self, t: float, last_pressure_stamp: float) -> float:
        self.link.poll()  # commands that came since the last tick (ROS 2; ROS 1: its threads)
        arm_q = self.arm.step(t)
        self.stats.arm_commands = self.arm.commands
        grip = self.gripper.read(t)
        self.gripper.command(self._pd(grip.aperture_m, grip.velocity_m_s), t)
        self.gripper.advance(t)
        stamp = self.link.now()  # when measured: the tick's time, or later if the tick is late
        self._publish_joints(stamp, arm_q, grip.aperture_m, grip.effort_n)
        self.arm.publish(stamp)
        self._publish_gripper(stamp, grip)
        self.scene.tick(stamp)
        if self.view is not None:
            scene = self.gripper.station.scene
            self.view.tick(t, self.arm.device.read(t), grip, scene.object_pos_m())
        if self.publish_pressure and grip.pressure_stamp_s > last_pressure_stamp:
            self._publish_pressure(grip)
            last_pressure_stamp = grip.pressure_stamp_s
        return last_pressure_stamp

    def _pd(self, aperture_m: float, velocity_m_s: float) -> GripperCommand:
        """The PR2 gripper controller: PD to ``position``, effort within ``max_effort``."""
        position, max_effort = self._grip_target
        effort = PR2_GRIPPER_KP_N_PER_M * (position - aperture_m)
        effort -= PR2_GRIPPER_KD_N_S_PER_M * velocity_m_s
        effort = min(max(effort, -max_effort), max_effort)
        return GripperCommand(position, effort)

    def _publish_joints(
        self, stamp: Any, arm_q: list[float], aperture_m: float, effort_n: float
    ) -> None:
        msg = self._joint_msg
        msg.header.stamp = stamp
        msg.position = [*arm_q, float(aperture_m)]
        msg.effort = [*self.arm.efforts, float(effort_n)]
        self._pubs["joints"].publish(msg)

    def _publish_gripper(self, stamp: Any, grip: Any) -> None:
        state, set_point = self._gripper_msg, self._grip_target[0]
        state.header.stamp = stamp
        state.set_point = set_point
        state.process_value = float(grip.aperture_m)
        state.process_value_dot = float(grip.velocity_m_s)
        state.error = float(grip.aperture_m - set_point)
        state.command = float(grip.effort_n)
        self._pubs["gripper"].publish(state)
        if self.publish_accel:
            accel = self._accel_msg
            rows = grip.accel_m_s2.tolist()
            if len(accel.samples) != len(rows):
                accel.samples = [self.messages.Vector3() for _ in rows]
            for sample, (x, y, z) in zip(accel.samples, rows, strict=True):
                sample.x, sample.y, sample.z = x, y, z
            accel.header.stamp = stamp
            self._pubs["accel"].publish(accel)

    def _publish_pressure(self, grip: Any) -> None:
        msg = self._pressure_msg
        msg.l_finger_tip = pressure_counts(grip.pressure_left_n)
        msg.r_finger_tip = pressure_counts(grip.pressure_right_n)
        msg.header.stamp = self.link.now()
        self._pubs["pressure"].publish(msg)
        self.stats.pressure_frames += 1


__all__ = ["PR2Twin", "TwinStats"]
