"""ROS 2 without ROS 2: teleoplab's DDS types serialise to the bytes ROS 2 puts on the wire
(checked against the ``rosbags`` package's ROS 2 CDR serialiser, built from ROS 2's own
definitions and, for the PR2's types, from their ``.msg`` files), and the ``ros2`` backends
(arm, Cartesian arm, gripper, tracker) talk to another process over DDS on the loopback."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np
import pytest

from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import to_pr2_joints

from .ros2_world import (
    ACCEL_M_S2,
    CART_BOX_M,
    CART_START_M,
    PRESSURE_COUNTS,
    START_Q_RAD,
    Ros2World,
    require_dds,
)


@pytest.fixture(autouse=True)
def _dds() -> None:
    require_dds()


def _typestore():  # type: ignore[no-untyped-def]
    """rosbags' ROS 2 Humble types, with the PR2's registered from their ``.msg`` files (the
    ROS 1 definitions teleoplab ships; ``Header`` read as ROS 2's ``std_msgs/msg/Header``)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from teleoplab.runtime.ros1.messages import MSG_DIR

    ts = get_typestore(Stores.ROS2_HUMBLE)
    for f in sorted(MSG_DIR.glob("*/*.msg")):
        ts.register(get_types_from_msg(f.read_text(), f"{f.parent.name}/msg/{f.stem}"))
    return ts


def _pairs():  # type: ignore[no-untyped-def]
    """The same message as teleoplab's DDS type and as rosbags' ROS 2 type."""
    from teleoplab.runtime.ros2 import messages as m

    ts = _typestore()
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
    cells = list(range(-11, 11))
    pressure = m.PressureState(header, cells, [32767, -32767, *cells[2:]])
    i16 = [np.asarray(f, np.int16) for f in (pressure.l_finger_tip, pressure.r_finger_tip)]
    rpressure = t["pr2_msgs/msg/PressureState"](rheader, *i16)
    xyz = [(0.1, -0.2, 9.81), (0.2, -0.1, 9.8), (0.3, 0.0, 9.79), (0.4, 0.1, 9.78)]
    accel = m.AccelerometerState(header, [m.Vector3(*v) for v in xyz])
    raccel = t["pr2_msgs/msg/AccelerometerState"](rheader, [t[g + "Vector3"](*v) for v in xyz])
    c = "pr2_controllers_msgs/msg/"
    grip, rgrip = m.Pr2GripperCommand(0.042, 35.0), t[c + "Pr2GripperCommand"](0.042, 35.0)
    state_values = (0.04, 0.041, -0.01, 0.001, 0.001, 12.5, 2000.0, 0.0, 50.0, 0.0)
    state = m.JointControllerState(header, *state_values)
    rstate = t[c + "JointControllerState"](rheader, *state_values)
    q7 = [0.1, 0.2, 0.3, -0.4, 0.5, -0.6, 0.7]
    dims = [m.MultiArrayDimension("joints", 7, 7)]
    posture = m.Float64MultiArray(m.MultiArrayLayout(dims, 0), q7)
    s = "std_msgs/msg/"
    rposture = t[s + "Float64MultiArray"](t[s + "MultiArrayLayout"](
        [t[s + "MultiArrayDimension"]("joints", 7, 7)], 0), f64(q7))  # fmt: skip
    jt_name = "robot_mechanism_controllers/msg/JTCartesianControllerState"
    tw, wr = m.Twist(m.Vector3(0.1, 0.2, 0.3), m.Vector3(-0.1, 0, 0)), m.Wrench(m.Vector3(1, 2, 3))
    jt = m.JTCartesianControllerState(header, pose, pose, pose, tw, tw, tw, wr, q7, [], q7,
                                      posture, posture)  # fmt: skip
    v3 = t[g + "Vector3"]
    rtw = t[g + "Twist"](v3(0.1, 0.2, 0.3), v3(-0.1, 0.0, 0.0))
    rwr = t[g + "Wrench"](v3(1.0, 2.0, 3.0), v3(0.0, 0.0, 0.0))
    rjt = t[jt_name](rheader, rpose, rpose, rpose, rtw, rtw, rtw, rwr, f64(q7), f64([], float),
                     f64(q7), rposture, rposture)  # fmt: skip
    return ts, [(js, rjs, "sensor_msgs/msg/JointState"), (jt, rjt, jt_name),
                (traj, rtraj, "trajectory_msgs/msg/JointTrajectory"),
                (pose, rpose, g + "PoseStamped"), (tf, rtf, g + "TransformStamped"),
                (pressure, rpressure, "pr2_msgs/msg/PressureState"),
                (accel, raccel, "pr2_msgs/msg/AccelerometerState"),
                (grip, rgrip, c + "Pr2GripperCommand"), (state, rstate, c + "JointControllerState"),
                (posture, rposture, s + "Float64MultiArray")]  # fmt: skip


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
    _until(lambda: any(c[0] == pytest.approx(pan) and c[3] == pytest.approx(flex)
                       for c in ros2_world.commands["arm"]),
           "the robot executed the seven joints sent")  # fmt: skip


def _until(ok: Callable[[], bool], what: str) -> None:
    deadline = time.monotonic() + 30.0
    while not ok():
        assert time.monotonic() < deadline, what
        time.sleep(0.005)


def test_the_ros2_gripper_and_cartesian_arm_talk_to_another_process(ros2_world: Ros2World) -> None:
    """The gripper's counts arrive as forces and its accelerometer as consecutive samples, its
    command reaches the robot; the Cartesian hand is commanded in the frame of its first
    state's x (from where it started, clipped to the box) and reads back where it went."""
    from teleoplab.runtime.backends.pr2_gripper import TWIN_N_PER_COUNT
    from teleoplab.runtime.clock import WallClock
    from teleoplab.runtime.devices import CartesianCommand, GripperCommand
    from teleoplab.runtime.registry import BackendContext, create_device

    clock = WallClock(spin_s=0.0)
    gripper = create_device("gripper", "ros2", BackendContext(), connect_timeout_s=30.0)
    arm = create_device("robot", "ros2_cartesian", BackendContext(), workspace_m=CART_BOX_M,
                        connect_timeout_s=30.0)  # fmt: skip
    with gripper, arm:
        clock.start()
        gripper.on_start(clock)
        arm.on_start(clock)
        _until(lambda: gripper.read(clock.now_s()).accel_m_s2[0, 2] != 0.0, "no accelerometer")
        state = gripper.read(clock.now_s())
        assert state.valid and state.aperture_m > 0.0
        close = np.testing.assert_allclose
        close(state.pressure_left_n, [PRESSURE_COUNTS * TWIN_N_PER_COUNT] * 22)
        close(state.pressure_right_n, 2 * state.pressure_left_n)
        close(state.accel_m_s2[:, 1:], [ACCEL_M_S2[1:]] * 3)
        close(np.diff(state.accel_m_s2[:, 0]), [1e-3, 1e-3])  # three consecutive samples
        sent = gripper.command(GripperCommand(0.03, 20.0), clock.now_s())
        _until(lambda: [0.03, 20.0] in ros2_world.commands["gripper"], "no gripper command")
        _until(lambda: abs(gripper.read(clock.now_s()).aperture_m - 0.03) < 1e-3, "gap")
        hand = arm.read(clock.now_s())  # frame start: metres from where the hand was
        assert hand.valid and (hand.x_m, hand.y_m, hand.z_m) == pytest.approx((0, 0, 0), abs=1e-12)
        far = arm.command(CartesianCommand(1.0, 1.0, 1.0), clock.now_s())
        box = [float(v) for v in CART_BOX_M.split(",")]
        assert (far.x_m, far.y_m, far.z_m) == pytest.approx(
            [hi - o for hi, o in zip(box[1::2], CART_START_M, strict=True)])  # fmt: skip
        arm.command(CartesianCommand(0.05, -0.02, 0.01), clock.now_s())
        want = [o + d for o, d in zip(CART_START_M, (0.05, -0.02, 0.01), strict=True)]
        _until(lambda: any(p == pytest.approx([*want, 0.0, 0.0, 0.0, 1.0])
                           for p in ros2_world.commands["pose"]), "no pose command")  # fmt: skip
        _until(lambda: arm.read(clock.now_s()).x_m == pytest.approx(0.05), "the hand")
    _until(lambda: ros2_world.commands["gripper"][-1] == [sent.setpoint_m, 0.0],
           "closed, the gripper's motor is off")  # fmt: skip


def test_the_twin_serves_the_ros2_backends_over_dds(ros2_world: Ros2World) -> None:
    """``teleoplab ros twin --ros2``: the same twin as over ROS 1, its link DDS (here in this
    process, under the namespace ``twin``): the gripper reads its sensors and is obeyed, the
    planar arm goes where it is sent."""
    from teleoplab.runtime.clock import WallClock
    from teleoplab.runtime.devices import GripperCommand, JointCommand
    from teleoplab.runtime.registry import BackendContext, create_device
    from teleoplab.runtime.ros1.twin import PR2Twin
    from teleoplab.runtime.ros2.twin_link import DdsLink

    twin = PR2Twin(spin_s=0.0, link=DdsLink("twin"))
    serving = threading.Thread(target=twin.run, args=(120.0,), daemon=True)
    serving.start()
    ns = "twin/"
    try:
        gripper = create_device("gripper", "ros2", BackendContext(), connect_timeout_s=30.0,
                                command_topic=ns + topics.GRIPPER_COMMAND,
                                state_topic=ns + topics.GRIPPER_STATE,
                                pressure_topic=ns + topics.PRESSURE,
                                accelerometer_topic=ns + topics.ACCELEROMETER)  # fmt: skip
        arm = create_device("robot", "ros2", BackendContext(), connect_timeout_s=30.0,
                            command_topic=ns + topics.ARM_COMMAND,
                            joint_states_topic=ns + topics.JOINT_STATES)  # fmt: skip
        clock = WallClock(spin_s=0.0)
        with gripper, arm:
            clock.start()
            gripper.on_start(clock)
            arm.on_start(clock)
            grip = gripper.read(clock.now_s())
            assert grip.valid and grip.pressure_left_n.shape == (22,)
            gripper.command(GripperCommand(0.02, 30.0), clock.now_s())
            _until(lambda: twin.stats.gripper_commands > 0, "the twin got no gripper command")
            start = arm.read(clock.now_s())
            assert start.valid
            target = (start.q0_rad - 0.1, start.q1_rad + 0.1)
            arm.command(JointCommand(*target), clock.now_s())
            _until(lambda: twin.stats.arm_commands > 0, "the twin got no arm command")
            _until(lambda: abs(arm.read(clock.now_s()).q0_rad - target[0]) < 0.02, "the arm")
    finally:
        twin.stop()
        serving.join(timeout=30)
    assert not serving.is_alive()
