"""Mimicry recordings in ROS 1 bags, as recorded on a PR2 (read with ROS 1's ``rosbag``).

Chapter 2 recorded the PR2's joints and the motion capture "with timestamps" (2.3); a lab
with a PR2 records the same with ``rosbag record``. teleoplab reads two topics:

- ``joint_states`` (``sensor_msgs/JointState``): the PR2's mechanism state, every joint of the
  robot (45 on the PR2 that recorded jsk_pr2eus' ``pr1012_sensors.bag``) at 100 Hz
  (:data:`teleoplab.arm.pr2_topics.JOINT_STATES_HZ`); or the arm controller's state,
  ``r_arm_controller/state`` (``pr2_controllers_msgs/JointTrajectoryControllerState``, its
  ``actual`` positions of the seven arm joints, 100 Hz), which PR2 labs also record. The
  planar arm is ``r_shoulder_pan_joint`` and ``r_elbow_flex_joint``, found by name
  (:func:`teleoplab.arm.pr2.from_pr2_joints`, 3.2.1), the hand from forward kinematics;
- a tracker topic (``geometry_msgs/PoseStamped`` or ``TransformStamped``, as vrpn_client_ros
  and mocap_optitrack publish; default ``vrpn_client_node/hand/pose``): the human hand's
  position, x and y in the right-shoulder frame [m] (the convention of ``tracker.ros1``).

Both streams keep their own header stamps (the recorder's receive time is only used to find
clock jumps). The metadata comes from a ``/teleoplab/metadata`` topic (a bag teleoplab
exported) or the command line. Refused with a clear :class:`FileFormatError`: a file that is
not a bag, a missing topic, a topic of another type, joint states without the two joints,
unset (zero) stamps, and a clock jump: a stamp going back, or the stamp moving against the
recorder's clock by more than :data:`MAX_CLOCK_STEP_S` between two messages.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM, fk
from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import from_pr2_joints
from teleoplab.calibration.importers import metadata_from
from teleoplab.calibration.recording import Recording
from teleoplab.calibration.streams import HandStream, RobotStream
from teleoplab.errors import FileFormatError, TeleoplabError

#: the mechanism's joint states, or the arm controller's state (``actual`` is measured)
JOINT_STATE_TYPES = (
    "sensor_msgs/JointState",
    "pr2_controllers_msgs/JointTrajectoryControllerState",
)
POSE_TYPES = ("geometry_msgs/PoseStamped", "geometry_msgs/TransformStamped")
METADATA_TOPIC = "/teleoplab/metadata"
#: a header stamp may drift against the recorder's clock (queueing, a loaded PC) but not step:
#: 0.5 s is far beyond a 1 kHz queue's delay and far below an NTP step or a restarted clock
MAX_CLOCK_STEP_S = 0.5
PAN, FLEX = topics.R_ARM_JOINTS[0], topics.R_ARM_JOINTS[3]


@contextmanager
def _bag(path: Path) -> Iterator[Any]:
    """The bag open for reading; whatever rosbag or genpy raise on a damaged file (struct,
    index, decoding and deserialisation errors of many types) as one :class:`FileFormatError`."""
    from teleoplab.io.rosbag_export import import_rosbag

    rosbag = import_rosbag()
    try:
        with rosbag.Bag(str(path), "r") as bag:
            yield bag
    except TeleoplabError:
        raise
    except rosbag.ROSBagUnindexedException:
        raise FileFormatError(
            f"{path}: the bag has no index (its recording was cut short); run "
            "`rosbag reindex` on it first"
        ) from None
    except Exception as exc:  # the reader's errors have no common base
        raise FileFormatError(
            f"{path}: not a readable ROS 1 bag ({type(exc).__name__}: {str(exc)[:200]})"
        ) from None


def _check_topic(bag: Any, topic: str, types: tuple[str, ...], path: Path, role: str) -> str:
    """The topic's name as the bag stores it (older rosbag versions stored names without the
    leading slash: ``r_arm_controller/state`` in a 2010 PR2 bag), its type checked."""
    found = {t: info.msg_type for t, info in bag.get_type_and_topic_info().topics.items()}
    names = {"/" + t.lstrip("/"): t for t in found}
    want = "/" + topic.lstrip("/")
    topic = names.get(want, want)
    if topic not in found:
        listing = ", ".join(f"{t} ({m})" for t, m in sorted(found.items())) or "none"
        raise FileFormatError(
            f"{path}: no {role} topic {topic} in the bag (topics: {listing}); name it "
            "with --bag-joint-states / --bag-tracker"
        )
    if found[topic] not in types:
        raise FileFormatError(
            f"{path}: topic {topic} is {found[topic]}, not {' or '.join(types)} ({role})"
        )
    return str(topic)


def _read(bag: Any, topic: str, path: Path) -> tuple[list[Any], np.ndarray]:
    """The topic's messages and each one's (header stamp, record time) in ns, checked."""
    msgs, times = [], []
    for _, msg, t in bag.read_messages(topics=[topic]):
        msgs.append(msg)
        times.append((msg.header.stamp.to_nsec(), t.to_nsec()))
    if not msgs:
        raise FileFormatError(f"{path}: topic {topic} holds no messages")
    ns = np.asarray(times, dtype=np.int64)
    _check_clock(ns, topic, path)
    return msgs, ns[:, 0]


def _check_clock(ns: np.ndarray, topic: str, path: Path) -> None:
    if (ns[:, 0] == 0).any():
        i = int(np.flatnonzero(ns[:, 0] == 0)[0])
        raise FileFormatError(
            f"{path}: {topic} message {i} has an unset (zero) header stamp; teleoplab aligns "
            "on the stream's own stamps"
        )
    back = np.flatnonzero(np.diff(ns[:, 0]) < 0)
    if back.size:
        i = int(back[0]) + 1
        raise FileFormatError(
            f"{path}: clock jump on {topic}: message {i}'s stamp is "
            f"{(ns[i - 1, 0] - ns[i, 0]) * 1e-9:.6f} s before the previous one's"
        )
    step = np.abs(np.diff(ns[:, 0] - ns[:, 1])) * 1e-9
    if step.size and step.max() > MAX_CLOCK_STEP_S:
        i = int(np.argmax(step)) + 1
        raise FileFormatError(
            f"{path}: clock jump on {topic} at message {i}: its stamps moved {step[i - 1]:.3f} s "
            f"against the recorder's clock (more than {MAX_CLOCK_STEP_S} s); was a clock "
            "stepped (NTP) or restarted?"
        )


def _names_positions(msg: Any) -> tuple[tuple[str, ...], Any]:
    """A JointState's names and positions, or a controller state's and its measured ones."""
    if hasattr(msg, "joint_names"):
        return tuple(msg.joint_names), msg.actual.positions
    return tuple(msg.name), msg.position


def _joints(msgs: list[Any], topic: str, path: Path) -> np.ndarray:
    """``(n, 2)`` planar angles from each message's pan and flex (found by name)."""
    out = np.empty((len(msgs), 2))
    index: dict[tuple[str, ...], tuple[int, int]] = {}
    for k, msg in enumerate(msgs):
        names, position = _names_positions(msg)
        if names not in index:
            if PAN not in names or FLEX not in names:
                raise FileFormatError(
                    f"{path}: {topic} message {k} has no {PAN} or {FLEX} (it names "
                    f"{list(names)[:8]}): not a PR2 right arm's joint states"
                )
            index[names] = (names.index(PAN), names.index(FLEX))
        i, j = index[names]
        if len(position) <= max(i, j):
            raise FileFormatError(
                f"{path}: {topic} message {k} names {len(names)} joints but has "
                f"{len(position)} positions"
            )
        out[k] = position[i], position[j]
    return from_pr2_joints(out[:, 0], out[:, 1])


def _positions(msgs: list[Any]) -> np.ndarray:
    def xy(msg: Any) -> tuple[float, float]:
        p = msg.pose.position if hasattr(msg, "pose") else msg.transform.translation
        return float(p.x), float(p.y)

    return np.asarray([xy(m) for m in msgs], dtype=np.float64).reshape(-1, 2)


def _bag_metadata(bag: Any, path: Path) -> dict[str, Any]:
    """A teleoplab-exported bag's recording metadata (``/teleoplab/metadata``), else {}."""
    for _, msg, _ in bag.read_messages(topics=[METADATA_TOPIC]):
        try:
            doc = json.loads(msg.data)
        except (AttributeError, ValueError):
            raise FileFormatError(f"{path}: {METADATA_TOPIC} does not hold JSON text") from None
        meta = doc.get("metadata") if isinstance(doc, dict) else None
        if not isinstance(meta, dict):
            raise FileFormatError(f"{path}: {METADATA_TOPIC} has no metadata object")
        keep = ("recording", "mimicry_format_version", "format_version", "software_version")
        return {k: v for k, v in meta.items() if k not in keep}
    return {}


def read_rosbag(
    path: str | Path,
    *,
    overrides: dict[str, Any] | None = None,
    defaults: dict[str, Any] | None = None,
    joint_states_topic: str = topics.JOINT_STATES,
    tracker_topic: str = topics.HAND_POSE,
) -> Recording:
    """A recording from a ROS 1 bag's joint states and tracker topic (layout above)."""
    path = Path(path)
    with _bag(path) as bag:
        joint_topic = _check_topic(bag, joint_states_topic, JOINT_STATE_TYPES, path, "joint states")
        hand_topic = _check_topic(bag, tracker_topic, POSE_TYPES, path, "tracker")
        joint_msgs, joint_ns = _read(bag, joint_topic, path)
        hand_msgs, hand_ns = _read(bag, hand_topic, path)
        meta = _bag_metadata(bag, path)
        q, hand_xy = _joints(joint_msgs, joint_topic, path), _positions(hand_msgs)
    t0 = min(int(joint_ns[0]), int(hand_ns[0]))  # integers: ns since 1970 lose nothing
    robot = RobotStream((joint_ns - t0) * 1e-9, q, fk(q, PR2_RIGHT_ARM))
    hand = HandStream((hand_ns - t0) * 1e-9, hand_xy)
    return Recording(metadata_from(meta, overrides, path, defaults), robot, hand)


__all__ = ["MAX_CLOCK_STEP_S", "read_rosbag"]
