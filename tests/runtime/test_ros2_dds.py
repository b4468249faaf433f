"""ROS 2 without ROS 2: teleoplab's DDS types serialise to the bytes ROS 2 puts on the wire
(checked against the ``rosbags`` package's ROS 2 CDR serialiser, built from ROS 2's own
definitions), and the ``ros2`` backends talk to another process over DDS on the loopback."""

from __future__ import annotations

import time

import numpy as np
import pytest

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import to_pr2_joints

from .ros2_world import START_Q_RAD, Ros2World, require_dds


@pytest.fixture(autouse=True)
def _dds() -> None:
    require_dds()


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


def test_the_ros2_backends_talk_to_another_process_over_dds(ros2_world: Ros2World) -> None:
    """The arm commands the robot process and reads back where it went; the hand comes with
    the stream's own stamps."""
    from teleoplab.runtime.clock import WallClock
    from teleoplab.runtime.devices import JointCommand
    from teleoplab.runtime.registry import BackendContext, create_device

    clock = WallClock(spin_s=0.0)
    arm = create_device("robot", "ros2", BackendContext(), connect_timeout_s=30.0)
    tracker = create_device("tracker", "ros2", BackendContext(), connect_timeout_s=30.0)
    target = (START_Q_RAD[0] - 0.4, START_Q_RAD[1] + 0.2)
    with arm, tracker:
        clock.start()
        arm.on_start(clock)
        tracker.on_start(clock)
        assert arm.read(clock.now_s()).valid
        hand = tracker.read(clock.now_s())
        assert hand is not None and hand.valid and hand.y_m == 0.4
        assert abs(hand.x_m - 0.05) <= 0.02  # the bridge's hand, metres
        assert abs(hand.t_s - clock.now_s()) < 30.0  # its own stamp, on the session clock
        sent = arm.command(JointCommand(*target), clock.now_s())  # matched at connect
        deadline = time.monotonic() + 30.0
        while (arm.read(clock.now_s()).q0_rad, arm.read(clock.now_s()).q1_rad) != pytest.approx(
            target
        ):
            assert time.monotonic() < deadline, "the robot never went where it was sent"
            time.sleep(0.005)
    want = to_pr2_joints(np.array([sent.q0_rad, sent.q1_rad]))
    pan, flex = want["r_shoulder_pan_joint"], want["r_elbow_flex_joint"]
    executed = [c[0] == pytest.approx(pan) and c[3] == pytest.approx(flex)
                for c in ros2_world.commands]  # fmt: skip
    assert any(executed), "the robot executed the seven joints sent"
