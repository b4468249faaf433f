"""``robot.ros2_cartesian``: chapter 5's arm under a JT Cartesian controller, over ROS 2's DDS.

The device is :class:`~teleoplab.runtime.backends.jt_cartesian.JTCartesianArm` (the topics,
frames and orientation rule, as ``robot.ros1_cartesian``); here Cyclone DDS carries it
(:mod:`teleoplab.runtime.ros2.dds`: ``rt/`` topics, ROS 2's default QoS, loopback only). ROS 2
has no parameter server, and reading another node's parameters takes a ROS 2 service call, so
the box commands are clamped to is an option here: ``workspace_m``, six comma-separated
metres ``x0,x1,y0,y1,z0,z1`` in the controller's root frame (the reach the lab allows).
"""

from __future__ import annotations

import math
from typing import Any

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import ConfigError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.jt_cartesian import (
    CARTESIAN_OPTIONS,
    CARTESIAN_TOPIC_OPTIONS,
    JTCartesianArm,
    Quat,
)
from teleoplab.runtime.backends.ros1 import STALE, WAIT
from teleoplab.runtime.backends.ros2 import Ros2Time, _first, _wait_matched
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros2 import dds


def parse_box(text: str) -> list[list[float]] | None:
    """``workspace_m``: ``x0,x1,y0,y1,z0,z1`` [m] as ``[[x0, x1], [y0, y1], [z0, z1]]``, or
    None (empty: not stated)."""
    if not text:
        return None
    try:
        v = [float(c) for c in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 6 or not all(math.isfinite(c) for c in v):
        raise ConfigError(
            f"workspace_m must be six comma-separated metres x0,x1,y0,y1,z0,z1, got {text!r}"
        )
    return [v[0:2], v[2:4], v[4:6]]


class Ros2CartesianArm(JTCartesianArm):
    """The hand through the JT Cartesian controller's topics over ROS 2's DDS."""

    SPEC = BackendSpec(
        "the PR2-style arm over ROS 2 (DDS, Cyclone DDS; no ROS 2 install) under a JT "
        "Cartesian controller (chapter 5): PoseStamped targets, the hand from its state, the box "
        "given as workspace_m; takes a 3-D tracker (needs cyclonedds)",
        options=(
            *CARTESIAN_TOPIC_OPTIONS,
            Option(
                "workspace_m",
                str,
                "",
                "the box commands are clamped to: x0,x1,y0,y1,z0,z1 in the root frame",
                "m",
            ),
            *CARTESIAN_OPTIONS,
            STALE,
            WAIT,
        ),
        clock="wall",
        needs=("ros2", "ros2_cartesian"),  # DDS and a JT Cartesian controller
    )
    TIME = Ros2Time

    def __init__(
        self,
        context: BackendContext,
        *,
        command_topic: str = topics.CART_COMMAND_POSE,
        posture_topic: str = topics.CART_COMMAND_POSTURE,
        state_topic: str = topics.CART_STATE,
        workspace_m: str = "",
        posture_rad: str = "",
        frame: str = "start",
        stale_after_s: float = 0.1,
        connect_timeout_s: float = 5.0,
    ) -> None:
        super().__init__(
            context,
            command_topic=command_topic,
            posture_topic=posture_topic,
            state_topic=state_topic,
            posture_rad=posture_rad,
            frame=frame,
            stale_after_s=stale_after_s,
            connect_timeout_s=connect_timeout_s,
        )
        self.workspace = parse_box(workspace_m)
        self.workspace_hint = "give it as the option workspace_m=x0,x1,y0,y1,z0,z1"
        self._reader: Any = None
        self._writers: tuple[Any, ...] = ()
        self._newest: Any = None

    def _wait_first_state(self) -> Any:
        from teleoplab.runtime.ros2.messages import JTCartesianControllerState as State

        self._reader = dds.reader(self.topics[2], State)
        self._newest = _first(self._reader, self.timeout_s, f"the state on {self.topics[2]}")[-1]
        return self._newest.x

    def _newest_state(self) -> Any:
        samples = dds.take(self._reader)
        if samples:
            self._newest = samples[-1]
        return self._newest.x

    def _workspace_box(self) -> Any:
        return self.workspace

    def _open_commands(self) -> None:
        from teleoplab.runtime.ros2.messages import Float64MultiArray, PoseStamped

        self._writers = (
            dds.writer(self.topics[0], PoseStamped),
            dds.writer(self.topics[1], Float64MultiArray),
        )
        _wait_matched(self._writers[0], self.timeout_s, f"PoseStamped on {self.topics[0]}")
        if self.posture_rad:
            _wait_matched(self._writers[1], self.timeout_s, f"the posture on {self.topics[1]}")

    def _write_pose(self, now_s: float, xyz: tuple[float, float, float], xyzw: Quat) -> None:
        from teleoplab.runtime.ros2 import messages

        m: Any = messages  # IDL structs: their field annotations are wire types, not for mypy
        header = m.Header(self._time.stamp(now_s), self.frame_id)
        self._writers[0].write(m.PoseStamped(header, m.Pose(m.Point(*xyz), m.Quaternion(*xyzw))))

    def _write_posture(self, q_rad: tuple[float, ...]) -> None:
        from teleoplab.runtime.ros2 import messages

        m: Any = messages
        self._writers[1].write(m.Float64MultiArray(data=list(q_rad)))

    def _leave(self) -> None:
        self._reader, self._writers = None, ()


__all__ = ["Ros2CartesianArm", "parse_box"]
