"""The pick-and-place scene seen over ROS 1 (:class:`TwinScene`): a robot's scene — the PR2
twin (``teleoplab ros twin --robot pr2-arm``) or a lab's — as its observers receive it.

Where each part of :class:`~teleoplab.studies.pick_and_place.seen.SceneSeen` comes from
(topic names :mod:`teleoplab.arm.pr2_topics`, each an argument; docs/ros.md):

* the object: ``object_pose`` (``geometry_msgs/PoseStamped`` of a motion-capture rigid body
  on it, table frame): its position, tilt, heading and lift above the surface under it; it
  stands on a support while its base is less than :data:`ON_SUPPORT_M` above it;
* the hand and the jaw: the JT Cartesian controller's state ``r_cart/state`` (its ``x``: the
  tool frame's pose in the controller's root frame; the root's position in the table frame
  from the ROS parameter ``r_cart/root_in_table_m``; the jaw across the tool frame's y);
* the gripper's opening: ``r_gripper_controller/state`` (``process_value``), each finger half
  of it (the PR2's jaw is symmetric);
* how hard the fingers press: the fingertip arrays as the session's haptic renderer tared
  them (the world's last :class:`~teleoplab.haptics.HapticOutput`: the robot's own sensors);
* the platform: ``platform`` (the DAQ's blocks of tared load cell and ADXL321 samples),
  their stamps turned into session time;
* the experimenter's hands: ``teleoplab/reset_object`` (the pose to stand the object at);
  until a pose measured after the request arrives, the object is seen where it was put.

Not seen over these topics, so never reported: the hand hitting the table (no contact
topic), the cup's wall (no mocap on a wall: the cup is refused,
:func:`teleoplab.studies.pick_and_place.live.session_config`), the twin's physics guard.
"""

from __future__ import annotations

import collections
import threading
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import ConfigError, DeviceError
from teleoplab.runtime.backends.ros1 import _Latest, _wait_subscribed
from teleoplab.runtime.ros1.node import RosTime, ensure_node, publisher, subscriber
from teleoplab.sim import HELD_FORCE_N
from teleoplab.sim.scene import target_surface_m, tilt_rad, yaw_rad
from teleoplab.studies.pick_and_place.seen import Look, jaw_gaps_m, support_height_m

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock
    from teleoplab.studies.pick_and_place.world import PickPlaceWorld

#: The object stands on its support while its base is this close above it [m]: the
#: experimenter's reset puts it 0.5 mm above (:meth:`PickPlaceScene.place_object`); the
#: project's threshold, not the dissertation's.
ON_SUPPORT_M = 0.003
_PLACE_ABOVE_M = 0.0005  # as PickPlaceScene.place_object
_COLUMNS = len(topics.PLATFORM_COLUMNS)


class TwinScene:
    """The scene of a robot over ROS 1, for one session (see the module docstring)."""

    def __init__(
        self,
        world: PickPlaceWorld,
        *,
        object_at: str = "white",
        object_topic: str = topics.OBJECT_POSE,
        platform_topic: str = topics.PLATFORM,
        reset_topic: str = topics.RESET_OBJECT,
        state_topic: str = topics.CART_STATE,
        gripper_state_topic: str = topics.GRIPPER_STATE,
        root_in_table_param: str = topics.CART_ROOT_IN_TABLE_PARAM,
        timeout_s: float = 5.0,
    ) -> None:
        if world.scene.wall is not None:
            raise ConfigError(
                "the cup's wall is not seen over ROS (no motion capture on it): run the "
                "pick-and-place task against the twin with the block"
            )
        ensure_node()
        import rospy
        from geometry_msgs.msg import PoseStamped
        from std_msgs.msg import Float64MultiArray

        from teleoplab.runtime.ros1.messages import pr2_messages

        m = pr2_messages()
        self.world = world
        self.timeout_s = float(timeout_s)
        self._object, self._hand, self._gripper = _Latest(), _Latest(), _Latest()
        self._rows: collections.deque[list[float]] = collections.deque()
        self._lock = threading.Lock()
        self._time = RosTime()
        self._placed: tuple[np.ndarray, float] | None = None  # the pose put, when (epoch s)
        self.resets = 0
        self._handles = [
            subscriber(object_topic, PoseStamped, self._object),
            subscriber(state_topic, m.JTCartesianControllerState, self._hand),
            subscriber(gripper_state_topic, m.JointControllerState, self._gripper),
            subscriber(platform_topic, Float64MultiArray, self._on_platform, queue_size=64),
        ]
        self._reset = publisher(reset_topic, PoseStamped)
        self._handles.append(self._reset)
        self._object.wait(self.timeout_s, f"geometry_msgs/PoseStamped on {object_topic}")
        self._hand.wait(self.timeout_s, f"JTCartesianControllerState on {state_topic}")
        self._gripper.wait(self.timeout_s, f"JointControllerState on {gripper_state_topic}")
        root = rospy.get_param(root_in_table_param, None)
        try:
            self._root_m = np.array([float(v) for v in root], dtype=float).reshape(3)
        except (TypeError, ValueError):
            raise DeviceError(
                f"ROS parameter {root_in_table_param} must be the controller root's position "
                f"[x, y, z] in the table frame (m), got {root!r}: set it, or run the twin"
            ) from None
        _wait_subscribed(self._reset, self.timeout_s, "the experimenter's object resets")
        self._reset_msg = PoseStamped()
        self._reset_msg.header.frame_id = topics.TABLE_FRAME
        self.place_object(object_at)  # the block's set-up: the object on its start
        self._wait_seen_after_reset()

    # -- the topics ------------------------------------------------------------------------
    def _on_platform(self, msg: Any) -> None:
        data = list(msg.data)
        if len(data) % _COLUMNS:
            return  # not rows of the platform's columns: dropped
        with self._lock:
            for i in range(0, len(data), _COLUMNS):
                self._rows.append(data[i : i + _COLUMNS])

    def _wait_seen_after_reset(self) -> None:
        import time

        deadline = time.monotonic() + self.timeout_s
        while self._placed is not None:
            self._object_pose()  # forgets the put pose once a newer measurement arrives
            if time.monotonic() > deadline:
                raise DeviceError(
                    "the object's pose did not follow the reset request within "
                    f"{self.timeout_s} s: does the twin (or the lab's reset node) listen on "
                    f"{self._reset.resolved_name}?"
                )
            time.sleep(0.01)

    def _object_pose(self) -> np.ndarray:
        """The object's position and orientation (x, y, z, w, qx, qy, qz) as last seen."""
        msg = self._object.msg
        if self._placed is not None:
            pose, asked_s = self._placed
            if msg.header.stamp.to_sec() <= asked_s:
                return pose
            self._placed = None
        p, o = msg.pose.position, msg.pose.orientation
        return np.array([p.x, p.y, p.z, o.w, o.x, o.y, o.z], dtype=float)

    # -- SceneSeen -------------------------------------------------------------------------
    def look(self) -> Look:
        pose = self._object_pose()
        obj, hand = pose[:3], self.hand_pos_m()
        obj.flags.writeable = hand.flags.writeable = False
        lift = float(obj[2] - support_height_m(float(obj[0]), float(obj[1])))
        w, x, y, z = (float(v) for v in pose[3:])
        return Look(hand, obj, tilt_rad(w, x, y, z), (0.0, 0.0), lift, yaw_rad(w, x, y, z))

    def hand_pos_m(self) -> np.ndarray:
        p = self._hand.msg.x.pose.position
        hand: np.ndarray = np.array([p.x, p.y, p.z], dtype=float) + self._root_m
        return hand

    def _jaw_axis(self) -> np.ndarray:
        o = self._hand.msg.x.pose.orientation
        axis: np.ndarray = Rotation.from_quat([o.x, o.y, o.z, o.w]).as_matrix()[:, 1]
        return axis

    def gaps_m(self, look: Look) -> tuple[float, float]:
        half = 0.5 * self.aperture_m()
        o = self.world.scene.object  # the same object as the robot's (its size)
        return jaw_gaps_m(look, half, half, self._jaw_axis(), o.half_width_m, o.height_m)

    def aperture_m(self) -> float:
        return float(self._gripper.msg.process_value)

    def finger_forces_n(self) -> tuple[float, float]:
        out = self.world.out
        if out is None:
            return (0.0, 0.0)
        return (max(out.pressure_index_n, 0.0), max(out.pressure_thumb_n, 0.0))

    def held(self) -> bool:
        return min(self.finger_forces_n()) > HELD_FORCE_N

    def on_support(self) -> bool:
        pose = self._object_pose()
        return bool(pose[2] - support_height_m(float(pose[0]), float(pose[1])) < ON_SUPPORT_M)

    def hand_hits_support(self) -> bool:
        return False  # not seen over these topics (module docstring)

    def wall_deflection_m(self) -> tuple[float, float]:
        return (0.0, 0.0)

    def wall_dent_m(self) -> float:
        return 0.0

    def object_now_m(self) -> list[float]:
        values: list[float] = self._object_pose()[:3].tolist()
        return values

    def place_object(self, target: str) -> None:
        """Ask for the object upright at rest on ``target`` (the experimenter's hands)."""
        import rospy

        pos = target_surface_m(target) + np.array([0.0, 0.0, _PLACE_ABOVE_M])
        msg = self._reset_msg
        now = rospy.Time.now()
        msg.header.stamp = now
        p, o = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = (float(v) for v in pos)
        o.w, o.x, o.y, o.z = 1.0, 0.0, 0.0, 0.0
        self._reset.publish(msg)
        self._placed = (np.array([*pos, 1.0, 0.0, 0.0, 0.0]), now.to_sec())
        self.resets += 1

    def renew_cup(self) -> None:
        pass  # the block only (the cup is refused)

    def queue_platform(self, t_s: float) -> None:
        pass  # the DAQ's samples arrive by themselves

    def platform_block(self) -> tuple[np.ndarray, np.ndarray]:
        with self._lock:
            rows = list(self._rows)
            self._rows.clear()
        if not rows:
            return np.empty(0), np.empty((0, _COLUMNS - 1))
        block = np.array(rows, dtype=float)
        t = block[:, 0] - self._time.epoch_at_zero_s
        keep = t >= 0.0  # measured before the session started: not its samples
        return t[keep], block[keep, 1:]

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)
        with self._lock:
            self._rows.clear()  # before session time 0

    def close(self) -> None:
        for handle in self._handles:
            handle.unregister()
        self._handles = []


__all__ = ["ON_SUPPORT_M", "TwinScene"]
