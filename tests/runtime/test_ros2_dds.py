"""ROS 2 without ROS 2: teleoplab's DDS types serialise to the bytes ROS 2 puts on the wire
(checked against the ``rosbags`` package's ROS 2 CDR serialiser, built from ROS 2's own
definitions), and the ``ros2`` backends talk to another process over DDS on the loopback."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import to_pr2_joints

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.fixture(autouse=True)
def _dds() -> None:
    for module in ("cyclonedds", "rosbags"):
        try:
            __import__(module)
        except ImportError:
            if os.environ.get("CI") == "true":
                pytest.fail(f"CI must run the ROS 2 tests: {module} is missing (.[test])")
            pytest.skip(f"needs {module} (pip install 'teleoplab[test]')")


def _pairs():  # type: ignore[no-untyped-def]
    """The same message as teleoplab's DDS type and as rosbags' ROS 2 type."""
    from rosbags.typesys import Stores, get_typestore

    from teleoplab.runtime.ros2 import messages as m

    ts = get_typestore(Stores.ROS2_HUMBLE)
    t = ts.types
    stamp, rstamp = m.Time(1_800_000_000, 123_456_789), t["builtin_interfaces/msg/Time"](
        1_800_000_000, 123_456_789)  # fmt: skip
    header, rheader = m.Header(stamp, "torso_lift_link"), t["std_msgs/msg/Header"](
        rstamp, "torso_lift_link")  # fmt: skip
    q = [0.1, -0.2, -1.5707963267948966, -1.1, 0.0, 0.0, 0.0]
    f64 = np.asarray
    js = m.JointState(header, list(topics.R_ARM_JOINTS), q, [0.5] * 7, [])
    rjs = t["sensor_msgs/msg/JointState"](rheader, list(topics.R_ARM_JOINTS), f64(q),
                                          f64([0.5] * 7), f64([], float))  # fmt: skip
    point = m.JointTrajectoryPoint(q, [], [], [], m.Duration(0, 10_000_000))
    rpoint = t["trajectory_msgs/msg/JointTrajectoryPoint"](
        f64(q), *(f64([], float),) * 3, t["builtin_interfaces/msg/Duration"](0, 10_000_000)
    )
    traj = m.JointTrajectory(header, list(topics.R_ARM_JOINTS), [point, point])
    rtraj = t["trajectory_msgs/msg/JointTrajectory"](rheader, list(topics.R_ARM_JOINTS),
                                                     [rpoint, rpoint])  # fmt: skip
    g = "geometry_msgs/msg/"
    pose = m.PoseStamped(header, m.Pose(m.Point(0.1, 0.4, -0.05), m.Quaternion(0, 0, 0.6, 0.8)))
    rpose = t[g + "PoseStamped"](rheader, t[g + "Pose"](
        t[g + "Point"](0.1, 0.4, -0.05), t[g + "Quaternion"](0.0, 0.0, 0.6, 0.8)))  # fmt: skip
    tf = m.TransformStamped(header, "hand", m.Transform(m.Vector3(0.1, 0.4, 0.0)))
    rtf = t[g + "TransformStamped"](rheader, "hand", t[g + "Transform"](
        t[g + "Vector3"](0.1, 0.4, 0.0), t[g + "Quaternion"](0.0, 0.0, 0.0, 1.0)))  # fmt: skip
    return ts, [(js, rjs, "sensor_msgs/msg/JointState"),
                (traj, rtraj, "trajectory_msgs/msg/JointTrajectory"),
                (pose, rpose, g + "PoseStamped"), (tf, rtf, g + "TransformStamped")]  # fmt: skip


def test_the_dds_types_are_ros2s_bytes_and_names() -> None:
    ts, pairs = _pairs()
    for ours, theirs, name in pairs:
        wire = bytes(ts.serialize_cdr(theirs, name))
        assert ours.serialize() == wire, name  # CDR little-endian, encapsulation header
        assert type(ours).deserialize(wire) == ours, name
        pkg, _, kind = name.split("/")
        assert type(ours).__idl_typename__ == f"{pkg}::msg::dds_::{kind}_"


ROBOT = """
import sys, time
from teleoplab.arm import pr2_topics as topics
from teleoplab.runtime.ros2 import dds
from teleoplab.runtime.ros2.messages import Header, JointState, JointTrajectory, PoseStamped
from teleoplab.runtime.ros2.messages import Pose, Point, Time

joints = dds.writer(topics.JOINT_STATES, JointState)
hand = dds.writer(topics.HAND_POSE, PoseStamped)
commands = dds.reader(topics.ARM_COMMAND, JointTrajectory)
q = [float(v) for v in sys.argv[1:8]]
end = time.monotonic() + 60
while time.monotonic() < end:
    ns = time.time_ns()
    stamp = Time(ns // 10**9, ns % 10**9)
    joints.write(JointState(Header(stamp), list(topics.R_ARM_JOINTS), q, [], []))
    hand.write(PoseStamped(Header(stamp, "shoulder"), Pose(Point(0.05, 0.4, 0.0))))
    got = commands.take(8)
    if got:
        print(" ".join(repr(v) for v in got[-1].points[0].positions), flush=True)
        break
    time.sleep(0.002)
"""


def test_the_ros2_backends_talk_to_another_process_over_dds() -> None:
    from teleoplab.runtime.clock import WallClock
    from teleoplab.runtime.devices import JointCommand
    from teleoplab.runtime.registry import BackendContext, create_device

    q = to_pr2_joints(np.array([1.2, 0.9]))
    positions = [float(q.get(n, 0.0)) for n in topics.R_ARM_JOINTS]
    env = dict(os.environ, PYTHONPATH=str(SRC), ROS_DOMAIN_ID="17")
    os.environ["ROS_DOMAIN_ID"] = "17"  # this process's participant, made on first use
    robot = subprocess.Popen([sys.executable, "-c", ROBOT, *map(repr, positions)], env=env,
                             stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        clock = WallClock(spin_s=0.0)
        arm = create_device("robot", "ros2", BackendContext(), connect_timeout_s=30.0)
        tracker = create_device("tracker", "ros2", BackendContext(), connect_timeout_s=30.0)
        with arm, tracker:
            clock.start()
            arm.on_start(clock)
            tracker.on_start(clock)
            state = arm.read(clock.now_s())
            assert state.valid and (state.q0_rad, state.q1_rad) == pytest.approx((1.2, 0.9))
            hand = tracker.read(clock.now_s())
            assert hand is not None and hand.valid and (hand.x_m, hand.y_m) == (0.05, 0.4)
            assert abs(hand.t_s - clock.now_s()) < 30.0  # its own stamp, on the session clock
            deadline = time.monotonic() + 60.0
            while robot.poll() is None and time.monotonic() < deadline:  # until it matched
                sent = arm.command(JointCommand(0.8, 1.1), clock.now_s())
                time.sleep(0.01)
            out, _ = robot.communicate(timeout=10)
    finally:
        robot.kill()
        robot.wait()
    got = [float(v) for v in out.split()]
    want = to_pr2_joints(np.array([sent.q0_rad, sent.q1_rad]))
    assert got[0] == pytest.approx(want["r_shoulder_pan_joint"])
    assert got[3] == pytest.approx(want["r_elbow_flex_joint"])
