"""Session logs as ROS 1 bags of standard message types (written with ROS 1's ``rosbag``).

What a bag of a session holds (docs/ros.md, "Bags"):

=================================  ===========================  ================================
topic                              type                         from
=================================  ===========================  ================================
``/joint_states``                  ``sensor_msgs/JointState``   the measured planar arm
                                                                (``robot``: ``shoulder_rad,
                                                                elbow_rad``; or ``robot_hand``:
                                                                ``q0_rad, q1_rad``) as the seven
                                                                ``r_arm_controller`` joints
``/vrpn_client_node/hand/pose``    ``geometry_msgs/PoseStamped``  the ``hand`` stream's valid,
                                                                finite samples (``frame_id`` its
                                                                frame), as a mocap bridge sends
``/teleoplab/<stream>``            ``std_msgs/Float64MultiArray``  every stream, every row
``/teleoplab/events``              ``std_msgs/String``          each event as JSON
``/teleoplab/metadata``            ``std_msgs/String``          metadata and stream specs (JSON)
=================================  ===========================  ================================

Bag time is the log's ``created_utc`` plus the session time; header stamps equal the bag
time, so a reader sees the streams on the session clock. ``calibrate`` reads the first two
topics back (:mod:`teleoplab.calibration.rosbag_format`), as it reads a bag recorded on a PR2.
"""

from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import to_pr2_joints
from teleoplab.errors import InputError
from teleoplab.io.sessionlog import Session, Stream, read_session

METADATA_TOPIC = "/teleoplab/metadata"
EVENTS_TOPIC = "/teleoplab/events"
STREAM_TOPIC = "/teleoplab/{}"
#: the measured planar arm: (stream, its two joint fields), first found wins
JOINT_SOURCES = (("robot", ("shoulder_rad", "elbow_rad")), ("robot_hand", ("q0_rad", "q1_rad")))
ROS_MISSING = (
    "ROS 1's rosbag is not importable here: on Debian apt-get install python3-rosbag "
    "python3-sensor-msgs python3-geometry-msgs python3-std-msgs and run teleoplab with "
    "/usr/bin/python3 (or a venv made with --system-site-packages): docs/ros.md"
)


def import_rosbag() -> Any:
    """ROS 1's ``rosbag`` module, or an :class:`InputError` saying how to get it."""
    try:
        import rosbag
    except ImportError:
        raise InputError(ROS_MISSING) from None
    return rosbag


def export_rosbag(log: str | Path | Session, out: str | Path) -> Path:
    """Write the session log as a ROS 1 bag at ``out`` (layout above); return the path."""
    rosbag = import_rosbag()
    session = log if isinstance(log, Session) else read_session(log)
    t0_ns = _start_ns(session.metadata)
    out = Path(out)
    with rosbag.Bag(str(out), "w") as bag:
        for topic, msg, t_ns in _messages(session, t0_ns):
            bag.write(topic, msg, _time(t_ns))
    return out


def _start_ns(metadata: dict[str, Any]) -> int:
    """The session's start in Unix ns: ``created_utc``, else 1 s after the epoch (a zero
    stamp means "unset" in ROS)."""
    try:
        start = _dt.datetime.fromisoformat(str(metadata["created_utc"]))
    except (KeyError, ValueError):
        return 1_000_000_000
    return int(start.timestamp()) * 1_000_000_000


def _time(t_ns: int) -> Any:
    import genpy

    return genpy.Time(t_ns // 1_000_000_000, t_ns % 1_000_000_000)


def _stamps_ns(stream: Stream, t0_ns: int) -> np.ndarray:
    return t0_ns + np.round(np.asarray(stream.t_s) * 1e9).astype(np.int64)


def _messages(session: Session, t0_ns: int) -> list[tuple[str, Any, int]]:
    from std_msgs.msg import String

    doc = {"metadata": session.metadata,
           "streams": {n: s.spec.to_json() for n, s in session.streams.items()}}  # fmt: skip
    out: list[tuple[str, Any, int]] = [(METADATA_TOPIC, String(data=json.dumps(doc)), t0_ns)]
    out += _joint_states(session, t0_ns) + _hand_poses(session, t0_ns)
    for name, stream in session.streams.items():
        out += _arrays(name, stream, t0_ns)
    for event in session.events:
        data = json.dumps({"kind": event.kind, "t_s": event.t_s, "data": event.data})
        out.append((EVENTS_TOPIC, String(data=data), t0_ns + round(event.t_s * 1e9)))
    out.sort(key=lambda m: m[2])  # a bag's messages in time order, as a recorder writes them
    return out


def _column(stream: Stream, name: str) -> np.ndarray:
    return np.asarray(stream.values[:, list(stream.fields).index(name)], dtype=np.float64)


def _joint_states(session: Session, t0_ns: int) -> list[tuple[str, Any, int]]:
    from sensor_msgs.msg import JointState

    found = [(session.streams[n], f) for n, f in JOINT_SOURCES
             if n in session.streams and set(f) <= set(session.streams[n].fields)]  # fmt: skip
    if not found:
        return []
    stream, fields = found[0]
    q = np.stack([_column(stream, f) for f in fields], axis=-1)
    pr2 = to_pr2_joints(q)
    zeros = np.zeros(len(q))
    columns = [pr2.get(name, zeros) for name in topics.R_ARM_JOINTS]
    out = []
    for i, t_ns in enumerate(_stamps_ns(stream, t0_ns)):
        msg = JointState(name=list(topics.R_ARM_JOINTS), position=[float(c[i]) for c in columns])
        msg.header.seq, msg.header.stamp = i, _time(int(t_ns))
        out.append(("/" + topics.JOINT_STATES, msg, int(t_ns)))
    return out


def _hand_poses(session: Session, t0_ns: int) -> list[tuple[str, Any, int]]:
    from geometry_msgs.msg import PoseStamped

    stream = session.streams.get("hand")
    if stream is None or not {"x_m", "y_m"} <= set(stream.fields):
        return []
    axes = [_column(stream, f) if f in stream.fields else np.zeros(len(stream.t_s))
            for f in ("x_m", "y_m", "z_m")]  # fmt: skip
    xyz = np.stack(axes, axis=-1)
    keep = np.isfinite(xyz).all(axis=1)
    if "valid" in stream.fields:
        keep &= _column(stream, "valid") > 0.5
    stamps, out = _stamps_ns(stream, t0_ns), []
    for seq, i in enumerate(np.flatnonzero(keep)):
        t_ns = int(stamps[i])
        msg = PoseStamped()
        msg.header.seq, msg.header.stamp = seq, _time(t_ns)
        msg.header.frame_id = stream.spec.frame
        p = msg.pose.position
        p.x, p.y, p.z = (float(v) for v in xyz[i])
        msg.pose.orientation.w = 1.0
        out.append(("/" + topics.HAND_POSE, msg, t_ns))
    return out


def _arrays(name: str, stream: Stream, t0_ns: int) -> list[tuple[str, Any, int]]:
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

    n = len(stream.fields)
    layout = MultiArrayLayout(dim=[MultiArrayDimension(label=",".join(stream.fields), size=n,
                                                       stride=n)])  # fmt: skip
    topic = STREAM_TOPIC.format(name)
    return [
        (topic, Float64MultiArray(layout=layout, data=[float(v) for v in row]), int(t))
        for row, t in zip(stream.values, _stamps_ns(stream, t0_ns), strict=True)
    ]


__all__ = ["METADATA_TOPIC", "export_rosbag", "import_rosbag"]
