"""ROS 1 bags: ``teleoplab export --format rosbag`` writes standard messages (checked with the
independent ``rosbags`` reader), ``calibrate`` reads a bag laid out as a PR2 records it, and
bags with a missing topic, a wrong type or a clock jump are refused with the reason."""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import to_pr2_joints
from teleoplab.calibration.importers import load_recording
from teleoplab.calibration.recording import Recording, write_recording
from teleoplab.calibration.streams import HandStream, RobotStream
from teleoplab.cli import app
from teleoplab.errors import FileFormatError

from .fakes import fake_recording

pytestmark = pytest.mark.ros
JOINTS, HAND = "/" + topics.JOINT_STATES, "/" + topics.HAND_POSE
ARM_STATE = "r_arm_controller/state"  # without the slash, as a 2010 PR2 bag stores it
#: joint_states of a PR2 names every joint of the robot, in the mechanism's order (not the arm
#: controller's): the 45 names of jsk_pr2eus' pr2eus/test/pr1012_sensors.bag (commit 67b1b5a),
#: recorded on the PR2 "pr1012"
_SIDE = ("upper_arm_roll", "shoulder_pan", "shoulder_lift", "forearm_roll", "elbow_flex",
         "wrist_flex", "wrist_roll", "gripper", "gripper_l_finger", "gripper_r_finger",
         "gripper_r_finger_tip", "gripper_l_finger_tip", "gripper_motor_screw",
         "gripper_motor_slider")  # fmt: skip
PR2_JOINTS = (*(f"{c}_caster_{j}_joint" for c in ("fl", "fr", "bl", "br")
                for j in ("rotation", "l_wheel", "r_wheel")),
              "torso_lift_joint", "torso_lift_motor_screw_joint", "head_pan_joint",
              "head_tilt_joint", "laser_tilt_mount_joint",
              *(f"{s}_{j}_joint" for s in "rl" for j in _SIDE))  # fmt: skip
#: what that bag shows: joint_states at 100 Hz (pr2_controller_manager's default
#: joint_state_publish_rate), each recorded ~20 ms after its stamp (median 15-21 ms)
PR2_JOINT_STATES_EVERY_S, PR2_RECORD_LAG_S = 1 / topics.JOINT_STATES_HZ, 0.02
META = ["--subject", "s07", "--arm-length-m", "0.62", "--motion", "ch3/top-right",
        "--protocol", "calibration-ch3", "--model", "similarity"]  # fmt: skip


def require_rosbag() -> None:
    """Skip without ROS 1's rosbag and rosbags (a failure under CI=true: CI installs both)."""
    if importlib.util.find_spec("rosbag") is None or importlib.util.find_spec("rosbags") is None:
        reason = "needs ROS 1's rosbag (Debian python3-rosbag) and the rosbags package"
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI must run the bag tests: {reason}")
        pytest.skip(reason)


@pytest.fixture(autouse=True)
def _rosbag() -> None:
    require_rosbag()


def _short(rec: Recording, seconds: float) -> Recording:
    r, h = rec.robot.t_s < seconds, rec.hand.t_s < seconds
    robot = RobotStream(rec.robot.t_s[r], rec.robot.q_rad[r], rec.robot.hand_xy_m[r])
    return Recording(rec.metadata, robot, HandStream(rec.hand.t_s[h], rec.hand.xy_m[h]))


def _time(t_s: float) -> Any:
    import genpy

    return genpy.Time.from_sec(1.8e9 + t_s)  # a 2027 date, as a PR2's clock would give


def _pr2_bag(
    path: Path,
    rec: Recording,
    *,
    every: int = 1,
    edit: Callable | None = None,
    controller_state: bool = False,
) -> Path:
    """``rec`` as ``rosbag record joint_states /vrpn_client_node/hand/pose`` on a PR2 writes
    it: every joint named in the PR2's order, a TransformStamped mocap, stamps
    :data:`PR2_RECORD_LAG_S` before the receive time; with ``controller_state`` the arm as
    ``r_arm_controller/state`` (its seven joints' ``actual`` positions) instead.
    ``edit(kind, i, msg, t_s)`` may change a message or its receive time."""
    import rosbag
    from geometry_msgs.msg import TransformStamped
    from sensor_msgs.msg import JointState

    from teleoplab.runtime.ros1.messages import pr2_messages

    arm = to_pr2_joints(rec.robot.q_rad)
    rows = [(t, "joint", i) for i, t in enumerate(rec.robot.t_s[::every])]
    rows += [(t, "hand", i) for i, t in enumerate(rec.hand.t_s)]
    with rosbag.Bag(str(path), "w") as bag:
        for t_s, kind, i in sorted(rows):
            if kind == "joint" and controller_state:
                msg = pr2_messages().JointTrajectoryControllerState(
                    joint_names=list(topics.R_ARM_JOINTS)
                )
                k = i * every
                msg.actual.positions = [float(arm[n][k]) if n in arm else 0.0
                                        for n in topics.R_ARM_JOINTS]  # fmt: skip
                topic = ARM_STATE
            elif kind == "joint":
                k = i * every
                msg = JointState(name=list(PR2_JOINTS),
                                 position=[float(arm[n][k]) if n in arm else 0.0
                                           for n in PR2_JOINTS])  # fmt: skip
                topic = JOINTS
            else:
                msg, topic = TransformStamped(child_frame_id="hand"), HAND
                msg.header.frame_id = "r_shoulder"
                msg.transform.translation.x, msg.transform.translation.y = rec.hand.xy_m[i]
                msg.transform.rotation.w = 1.0
            msg.header.seq, msg.header.stamp = i, _time(t_s)
            received = t_s + PR2_RECORD_LAG_S
            if edit is not None:
                received = edit(kind, i, msg, received)
            bag.write(topic, msg, _time(received))
    return path


def test_export_writes_standard_messages_that_read_back(tmp_path: Path) -> None:
    from rosbags.rosbag1 import Reader
    from rosbags.typesys import Stores, get_typestore

    rec = _short(fake_recording("ch2/3"), 2.0)
    log = write_recording(tmp_path / "r.mcap", rec)
    bag = tmp_path / "r.bag"
    out = CliRunner().invoke(app, ["export", str(log), "--format", "rosbag", "--out", str(bag)])
    assert out.exit_code == 0 and bag.is_file(), out.output
    again = CliRunner().invoke(app, ["export", str(log), "--format", "rosbag", "--out", str(bag)])
    assert again.exit_code != 0 and "exists" in again.output
    store = get_typestore(Stores.ROS1_NOETIC)
    with Reader(bag) as reader:  # an independent reader and the standard definitions
        conns = {c.topic: c for c in reader.connections}
        for topic, kind in ((JOINTS, "sensor_msgs/msg/JointState"),
                            (HAND, "geometry_msgs/msg/PoseStamped")):  # fmt: skip
            assert conns[topic].msgtype == kind
            assert conns[topic].digest == store.generate_msgdef(kind)[1]
        first = next(reader.messages(connections=[conns[JOINTS]]))
    msg = store.deserialize_ros1(first[2], "sensor_msgs/msg/JointState")
    assert tuple(msg.name) == topics.R_ARM_JOINTS
    want = to_pr2_joints(rec.robot.q_rad[0])
    assert msg.position[0] == want["r_shoulder_pan_joint"]
    assert msg.position[3] == want["r_elbow_flex_joint"]
    back = load_recording(bag)  # and teleoplab's importer reads the robot and the hand back
    np.testing.assert_allclose(back.robot.t_s, rec.robot.t_s, atol=1e-9)
    np.testing.assert_allclose(back.robot.q_rad, rec.robot.q_rad, atol=1e-12)
    np.testing.assert_allclose(back.hand.xy_m, rec.hand.xy_m, atol=1e-12)
    assert back.metadata.subject == rec.metadata.subject
    assert back.metadata.motion == rec.metadata.motion


def test_calibrate_runs_on_a_bag_recorded_as_on_a_pr2(tmp_path: Path) -> None:
    """joint_states at the PR2's 100 Hz (every 10th of the 1 kHz robot stream)."""
    every = round(PR2_JOINT_STATES_EVERY_S * 1000)
    bag = _pr2_bag(tmp_path / "pr2.bag", fake_recording("ch3/top-right", seed=3), every=every)
    result = CliRunner().invoke(app, ["calibrate", "--recording", str(bag),
                                      "--bag-tracker", topics.HAND_POSE, *META])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "GO:" in result.output and "s07 ch3/top-right" in result.output


def test_the_arm_controllers_state_reads_as_the_joint_states(tmp_path: Path) -> None:
    """r_arm_controller/state (its seven joints' actual positions) gives the same robot; the
    name is found with or without its leading slash."""
    rec = _short(fake_recording("ch2/3"), 0.3)
    meta = {"subject": "s01", "motion": "ch2/3", "trial": 1, "human_arm_length_m": 0.62,
            "protocol": "mimicry-ch2"}  # fmt: skip
    a = load_recording(_pr2_bag(tmp_path / "js.bag", rec, every=10), overrides=meta)
    b = load_recording(_pr2_bag(tmp_path / "arm.bag", rec, every=10, controller_state=True),
                       overrides=meta, joint_states_topic="/" + ARM_STATE)  # fmt: skip
    assert len(b.robot.t_s) == len(rec.robot.t_s[::10]) > 10
    np.testing.assert_array_equal(b.robot.t_s, a.robot.t_s)
    np.testing.assert_allclose(b.robot.q_rad, rec.robot.q_rad[::10], atol=1e-12)


def _jump_back(kind: str, i: int, msg: Any, received: float) -> float:
    if kind == "hand" and i == 5:
        msg.header.stamp = _time(0.0)
    return received


def _step(kind: str, i: int, msg: Any, received: float) -> float:
    return received + (2.0 if kind == "joint" and i >= 7 else 0.0)  # receive clock stepped 2 s


def _unset(kind: str, i: int, msg: Any, received: float) -> float:
    if kind == "joint" and i == 3:
        msg.header.stamp = _time(-1.8e9)
    return received


def _left_arm(kind: str, i: int, msg: Any, received: float) -> float:
    if kind == "joint":
        msg.name = [n for n in msg.name if not n.startswith("r_")]
        msg.position = msg.position[: len(msg.name)]
    return received


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (_jump_back, "clock jump on /vrpn_client_node/hand/pose: message 5.s stamp"),
        (_step, "clock jump on /joint_states at message 7"),
        (_unset, r"message 3 has an unset \(zero\) header stamp"),
        (_left_arm, "has no r_shoulder_pan_joint or r_elbow_flex_joint"),
    ],
)
def test_a_bag_with_a_clock_jump_or_without_the_arm_is_refused(tmp_path, edit, words) -> None:
    rec = _short(fake_recording("ch2/3"), 0.1)
    bag = _pr2_bag(tmp_path / "bad.bag", rec, edit=edit)
    with pytest.raises(FileFormatError, match=words):
        load_recording(bag, overrides={"subject": "s01"}, defaults={"trial": 1})


def test_missing_topics_wrong_types_and_damage_are_named(tmp_path: Path) -> None:
    rec = _short(fake_recording("ch2/3"), 0.1)
    bag = _pr2_bag(tmp_path / "pr2.bag", rec)
    with pytest.raises(FileFormatError, match=r"no tracker topic /mocap/hand .*topics: /joint"):
        load_recording(bag, tracker_topic="mocap/hand")
    with pytest.raises(
        FileFormatError,
        match="topic /joint_states is sensor_msgs/JointState, "
        "not geometry_msgs/PoseStamped or geometry_msgs/TransformStamped",
    ):
        load_recording(bag, tracker_topic="joint_states")
    cut = tmp_path / "cut.bag"
    cut.write_bytes(bag.read_bytes()[: bag.stat().st_size // 2])
    with pytest.raises(FileFormatError, match="rosbag reindex"):
        load_recording(cut)
    with pytest.raises(FileFormatError, match="not a readable ROS 1 bag"):
        (tmp_path / "text.bag").write_text("not a bag")
        load_recording(tmp_path / "text.bag")
