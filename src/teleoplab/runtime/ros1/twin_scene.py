"""The twin's pick-and-place scene as a lab observes it (§5.3), and the experimenter's hands.

A lab running chapter 5's task sees the object through a motion-capture rigid body on it and
reads the load-cell platform under the blue target through its DAQ; between trials a person
stands the object back up. The twin serves the same (:mod:`teleoplab.arm.pr2_topics`):

* ``object_pose`` (``geometry_msgs/PoseStamped``, frame ``table``): the object's pose every
  :data:`OBJECT_POSE_EVERY_TICKS` ticks (100 Hz, the rate the simulated person and the
  experimenter look at it: every 10 ms; a Vicon bridge publishes at 100-250 Hz);
* ``platform`` (``std_msgs/Float64MultiArray``): the platform's 1 kHz samples through its sensor
  model (:class:`teleoplab.sim.sensors.PlatformSensors`: the load cell tared at rest, the two
  ADXL321s), :data:`PLATFORM_EVERY_TICKS` rows a message, each row
  :data:`~teleoplab.arm.pr2_topics.PLATFORM_COLUMNS` (the stamp, seconds since the epoch, the
  tick's), row after row;
* ``teleoplab/reset_object`` (``geometry_msgs/PoseStamped``, frame ``table`` or empty) in: the
  experimenter's hands — the object is put at that pose, at rest, at the next tick (on a PR2 a
  person does it when asked). A pose that is not finite, or in another frame, is refused and
  counted.

The gripper's scene is the twin's :class:`~teleoplab.runtime.backends.grasp_station.
GraspStation` (the ``sim`` gripper's); the table frame is its MuJoCo world frame. The topics
go out on the twin's link (:class:`~teleoplab.runtime.ros1.twin_link.TwinLink`: ROS 1 or 2).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.arm import pr2_topics as topics
from teleoplab.sim.sensors import PlatformSensors

if TYPE_CHECKING:
    from teleoplab.runtime.backends.grasp_station import GraspStation
    from teleoplab.runtime.ros1.twin_link import TwinLink

OBJECT_POSE_EVERY_TICKS = 10  # 100 Hz
PLATFORM_EVERY_TICKS = 10  # 10 rows of 1 kHz samples a message


def epoch_s(stamp: Any) -> float:
    """A ROS 1 (``secs``, ``nsecs``) or ROS 2 (``sec``, ``nanosec``) stamp in seconds."""
    if hasattr(stamp, "nanosec"):
        return float(stamp.sec) + 1e-9 * float(stamp.nanosec)
    return float(stamp.secs) + 1e-9 * float(stamp.nsecs)


class SceneTopics:
    """The object's pose and the platform out, the experimenter's resets in, for one twin."""

    def __init__(self, station: GraspStation, *, seed: int = 0) -> None:
        self.station = station
        self.platform = PlatformSensors(seed=seed + 2)  # the study world's stream of the seed
        self.resets = 0
        self.refused = 0
        self._reset: tuple[tuple[float, ...], tuple[float, ...]] | None = None
        ss = station.scene.sensors
        self._cells = np.r_[ss.adxl_a, ss.adxl_b, ss.loadcell]  # A (3), B (3), load cell
        self._raw = np.empty((PLATFORM_EVERY_TICKS, 8))  # stamp, A, B, load cell
        self._n = 0
        self._ticks = 0
        self._pubs: dict[str, Any] = {}

    def connect(self, link: TwinLink) -> None:
        m = link.msgs
        sd = self.station.scene.data.sensordata
        self.platform.tare(float(sd[self.station.scene.sensors.loadcell]))  # at rest, as set up
        self._pubs = {
            "pose": link.publisher(topics.OBJECT_POSE, m.PoseStamped),
            "platform": link.publisher(topics.PLATFORM, m.Float64MultiArray),
        }
        link.subscribe(topics.RESET_OBJECT, m.PoseStamped, self._on_reset)
        self._pose = m.PoseStamped()
        self._pose.header.frame_id = topics.TABLE_FRAME
        self._block = m.Float64MultiArray()

    def _on_reset(self, msg: Any) -> None:
        p, o = msg.pose.position, msg.pose.orientation
        pos = (float(p.x), float(p.y), float(p.z))
        quat = (float(o.w), float(o.x), float(o.y), float(o.z))
        norm = math.sqrt(math.fsum(v * v for v in quat))
        frame_ok = msg.header.frame_id.lstrip("/") in ("", topics.TABLE_FRAME)
        if not frame_ok or not all(math.isfinite(v) for v in (*pos, norm)) or norm < 0.5:
            self.refused += 1
            return
        self._reset = (pos, tuple(v / norm for v in quat))

    def tick(self, stamp: Any) -> None:
        """After the tick's physics: a pending reset, this tick's platform sample, and every
        10th tick the object's pose and the platform's block, stamped ``stamp``."""
        if self._reset is not None:
            (pos, quat), self._reset = self._reset, None
            self._place(pos, quat)
        row = self._raw[self._n]
        row[0] = epoch_s(stamp)
        row[1:] = self.station.scene.data.sensordata[self._cells]
        self._n += 1
        if self._n == PLATFORM_EVERY_TICKS:
            self._publish_platform()
        self._ticks += 1
        if (self._ticks - 1) % OBJECT_POSE_EVERY_TICKS == 0:
            self._publish_pose(stamp)

    def _place(self, pos: tuple[float, ...], quat: tuple[float, ...]) -> None:
        sc = self.station.scene
        q, v = sc.qadr_object, sc.vadr_object
        sc.data.qpos[q : q + 3] = pos
        sc.data.qpos[q + 3 : q + 7] = quat
        sc.data.qvel[v : v + 6] = 0.0
        self.resets += 1

    def _publish_platform(self) -> None:
        raw, self._n = self._raw, 0
        values = self.platform.read_block(raw[:, 7], raw[:, 1:4], raw[:, 4:7])
        self._block.data = np.column_stack((raw[:, 0], values)).ravel().tolist()
        self._pubs["platform"].publish(self._block)

    def _publish_pose(self, stamp: Any) -> None:
        sc = self.station.scene
        q = sc.qadr_object
        x, y, z, w, qx, qy, qz = sc.data.qpos[q : q + 7].tolist()
        msg = self._pose
        msg.header.stamp = stamp
        p, o = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = x, y, z
        o.w, o.x, o.y, o.z = w, qx, qy, qz
        self._pubs["pose"].publish(msg)


__all__ = ["OBJECT_POSE_EVERY_TICKS", "PLATFORM_EVERY_TICKS", "SceneTopics", "epoch_s"]
