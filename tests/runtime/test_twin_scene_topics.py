"""The twin's scene topics without a transport: the experimenter's reset request is taken only
as a finite pose in the table frame; the object is put there at the next tick, at rest."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import ConfigError
from teleoplab.runtime.backends.grasp_station import GraspStation
from teleoplab.runtime.ros1.twin_scene import SceneTopics
from teleoplab.runtime.ros2 import messages


class _Link:
    """A transport that keeps what is published and the reset callback (messages: ROS 2's)."""

    msgs = messages

    def __init__(self) -> None:
        self.published: list[tuple[str, Any]] = []
        self.callbacks: dict[str, Any] = {}

    def publisher(self, topic: str, cls: Any) -> Any:
        return SimpleNamespace(publish=lambda msg: self.published.append((topic, msg)))

    def subscribe(self, topic: str, cls: Any, callback: Any) -> None:
        self.callbacks[topic] = callback


def _request(x: float, frame: str = "table", w: float = 1.0) -> Any:
    msg = messages.PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, 0.05, 0.1
    msg.pose.orientation.w = w
    return msg


def test_a_reset_is_taken_only_as_a_finite_pose_in_the_table_frame() -> None:
    station = GraspStation(seed=0)
    scene = SceneTopics(station)
    link = _Link()
    scene.connect(link)
    (reset,) = link.callbacks.values()
    for bad in (_request(float("nan")), _request(0.1, frame="map"), _request(0.1, w=0.0)):
        reset(bad)
    assert scene.refused == 3 and scene.resets == 0
    reset(_request(0.1, frame="/table"))
    scene.tick(messages.Time(sec=1, nanosec=0))
    assert scene.resets == 1
    sc = station.scene
    np.testing.assert_array_equal(sc.object_pos_m(), (0.1, 0.05, 0.1))
    assert not sc.data.qvel[sc.vadr_object : sc.vadr_object + 6].any()
    topic, pose = link.published[-1]  # the first tick shows where it was put
    assert topic == topics.OBJECT_POSE
    assert (pose.pose.position.x, pose.header.frame_id) == (0.1, topics.TABLE_FRAME)


def test_frame_table_is_refused_where_the_transport_cannot_say_where_the_root_is() -> None:
    from teleoplab.runtime.backends.ros2_cartesian import Ros2CartesianArm
    from teleoplab.runtime.registry import BackendContext

    with pytest.raises(ConfigError, match="frame is start, controller or table, got 'world'"):
        Ros2CartesianArm(BackendContext(), workspace_m="0,1,0,1,0,1", frame="world")
    arm = Ros2CartesianArm(BackendContext(), workspace_m="0,1,0,1,0,1", frame="table")
    with pytest.raises(ConfigError, match="frame=table is not available over Ros2CartesianArm"):
        arm.controller()
