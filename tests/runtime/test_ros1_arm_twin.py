"""``teleoplab ros twin --robot pr2-arm --foxglove PORT``: the 7-DOF arm's twin (the one the
conformance suite runs ``robot.ros1_cartesian`` against, ``ros1_world.py``) on the JT Cartesian
controller's topics and in a live Foxglove viewer. One test, reusing the running twin."""

from __future__ import annotations

import base64
import json
import math
import struct
import time
from typing import TYPE_CHECKING

import pytest
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

from teleoplab.arm import pr2_topics as topics
from teleoplab.runtime.ros1.messages import pr2_messages
from teleoplab.sim.pr2_description import JOINT_NAMES

from .test_foxglove_live import SUBPROTOCOL, _channels, _connect

if TYPE_CHECKING:
    from .ros1_world import RosWorld

pytestmark = [pytest.mark.ros, pytest.mark.slow]
NS = "cart"
JT_STATE = "robot_mechanism_controllers/JTCartesianControllerState"


def test_the_arm_twin_takes_a_pose_and_shows_its_scene(ros1_world: RosWorld) -> None:
    import rospy
    from geometry_msgs.msg import PoseStamped

    ros1_world.cartesian(NS)
    joints = ros1_world.wait_for(f"{NS}/{topics.JOINT_STATES}", "sensor_msgs/JointState")
    assert tuple(joints.name) == (*JOINT_NAMES, topics.GRIPPER_JOINT)  # pr2_description's
    assert len(joints.position) == len(joints.effort) == 8
    pr2_messages()  # the controller's state type, generated (roslib finds it then)
    state = ros1_world.wait_for(f"{NS}/{topics.CART_STATE}", JT_STATE)
    x0 = state.x  # as the PR2's JT Cartesian controller publishes it: the pose is the state's x
    assert x0.header.frame_id == state.x_desi.header.frame_id == "torso_lift_link"
    assert len(state.tau) == 7 and all(math.isfinite(v) for v in state.tau)

    # a pose 4 cm forward, turned 20 deg about z, in the controller's root frame
    half = math.radians(20) / 2
    target = PoseStamped()
    target.header.frame_id = "torso_lift_link"
    p = x0.pose.position
    target.pose.position.x, target.pose.position.y, target.pose.position.z = p.x + 0.04, p.y, p.z
    target.pose.orientation.z, target.pose.orientation.w = math.sin(half), math.cos(half)
    pub = rospy.Publisher(f"{NS}/{topics.CART_COMMAND_POSE}", PoseStamped, queue_size=1)
    deadline = time.monotonic() + 30
    while pub.get_num_connections() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    for _ in range(20):
        target.header.stamp = rospy.Time.now()
        pub.publish(target)
        time.sleep(0.05)
    time.sleep(1.5)  # the JT law settles in ~0.6 s (bench/jt_controller.py); a busy box is slower
    x = ros1_world.wait_for(f"{NS}/{topics.CART_STATE}", JT_STATE).x
    desi = ros1_world.wait_for(f"{NS}/{topics.CART_STATE_X_DESI}", "geometry_msgs/PoseStamped")
    back = PoseStamped(header=target.header, pose=x0.pose)  # hold where it started
    pub.publish(back)
    pub.unregister()
    assert abs(x.pose.position.x - (p.x + 0.04)) < 0.01
    assert desi.pose.position.x == pytest.approx(p.x + 0.04, abs=1e-9)  # the setpoint itself
    assert 2 * math.degrees(math.atan2(x.pose.orientation.z, x.pose.orientation.w)) == (
        pytest.approx(20, abs=3)
    )

    with _connect(ros1_world.foxglove_port) as ws:  # the scene, live
        channels = _channels(ws, {"/tf", "/scene"})
        tf = channels["/tf"]
        subscribe = {"op": "subscribe", "subscriptions": [{"id": 3, "channelId": tf["id"]}]}
        ws.send(json.dumps(subscribe))
        schema = Schema(
            id=1, name=tf["schemaName"], encoding="protobuf", data=base64.b64decode(tf["schema"])
        )
        decode = DecoderFactory().decoder_for("protobuf", schema)
        assert decode is not None
        children: set[str] = set()
        hand_z: list[float] = []
        while not {"robot_hand", "finger_left", "object"} <= children:
            message = ws.recv(timeout=10)
            if isinstance(message, bytes) and message[0] == 0x01:
                assert struct.unpack_from("<I", message, 1)[0] == 3
                for t in decode(message[13:]).transforms:
                    children.add(t.child_frame_id)
                    if t.child_frame_id == "robot_hand":
                        assert t.parent_frame_id == "table"
                        hand_z.append(t.translation.z)
    assert ws.subprotocol == SUBPROTOCOL
    assert all(math.isfinite(z) for z in hand_z)
