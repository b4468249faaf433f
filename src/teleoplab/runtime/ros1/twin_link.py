"""What the PR2 twin needs of a transport, and ROS 1's (rospy) answer.

The twin (:mod:`.twin`, :mod:`.twin_arms`) is one node for both ROS versions: it builds its
messages from :attr:`TwinLink.msgs` (the classes by their ROS names: genpy's over ROS 1, the
DDS structs of :mod:`teleoplab.runtime.ros2.messages` over ROS 2, the same fields), publishes
and subscribes through the link and stamps with :meth:`TwinLink.now`. ROS 1 delivers
subscriptions on rospy's threads; a link without threads delivers them in :meth:`TwinLink.poll`,
which the twin calls at the start of every tick. ROS 2's link is
:class:`teleoplab.runtime.ros2.twin_link.DdsLink`.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from teleoplab.runtime.ros1.loop_publisher import LoopPublisher


class TwinLink(Protocol):
    """A transport for the twin."""

    name: str  # "ROS 1", "ROS 2": for messages
    msgs: Any  # the message classes by ROS name (JointState, Pr2GripperCommand, ...)

    def open(self) -> None:
        """Join the ROS graph (and load :attr:`msgs`)."""

    def publisher(self, topic: str, cls: Any) -> Any:
        """A handle whose ``publish(msg)`` sends on ``topic`` (a state topic: a subscriber that
        stops reading loses messages, it never blocks the tick)."""

    def subscribe(self, topic: str, cls: Any, callback: Callable[[Any], None]) -> None:
        """Call ``callback(msg)`` with each message on ``topic`` (the newest, at least)."""

    def poll(self) -> None:
        """Deliver what arrived since the last call (a link with receive threads: nothing)."""

    def now(self) -> Any:
        """A header stamp: the wall clock now."""

    def set_param(self, name: str, value: Any) -> None:
        """Make a parameter of the twin's known (the Cartesian arm's box)."""

    def warm(self, msg: Any) -> None:
        """Serialise ``msg`` once and touch every publisher (first calls cost milliseconds)."""

    def close(self) -> None:
        """Leave every topic this link publishes or subscribes."""


class Ros1Link:
    """ROS 1 through rospy (:mod:`.node`): a node named ``pr2_twin``."""

    name = "ROS 1"

    def __init__(self) -> None:
        self.msgs: Any = None
        self._handles: list[Any] = []
        self._publishers: list[LoopPublisher] = []

    def open(self) -> None:
        from geometry_msgs.msg import PoseStamped, Vector3
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray
        from trajectory_msgs.msg import JointTrajectory

        from teleoplab.runtime.ros1.messages import pr2_messages
        from teleoplab.runtime.ros1.node import ensure_node

        ensure_node("pr2_twin")
        pr2 = pr2_messages()
        self.msgs = SimpleNamespace(
            JointState=JointState,
            JointTrajectory=JointTrajectory,
            PoseStamped=PoseStamped,
            Vector3=Vector3,
            Float64MultiArray=Float64MultiArray,
            **vars(pr2),
        )

    def publisher(self, topic: str, cls: Any) -> Any:
        """A :class:`~teleoplab.runtime.ros1.loop_publisher.LoopPublisher`: written in the
        tick's thread; a subscriber whose socket is full misses the message (:attr:`missed`)."""
        from teleoplab.runtime.ros1.loop_publisher import LoopPublisher

        handle = LoopPublisher(topic, cls)
        self._publishers.append(handle)
        self._handles.append(handle)
        return handle

    @property
    def missed(self) -> int:
        """State messages a subscriber's full socket could not take, on every topic."""
        return sum(p.missed for p in self._publishers)

    def subscribe(self, topic: str, cls: Any, callback: Callable[[Any], None]) -> None:
        from teleoplab.runtime.ros1.node import subscriber

        self._handles.append(subscriber(topic, cls, callback))

    def poll(self) -> None:
        pass  # rospy's receive threads call the callbacks

    def now(self) -> Any:
        import rospy

        return rospy.Time.now()

    def set_param(self, name: str, value: Any) -> None:
        import rospy

        rospy.set_param(name, value)

    def warm(self, msg: Any) -> None:
        for handle in self._handles:
            if hasattr(handle, "get_num_connections"):
                handle.get_num_connections()
        msg.serialize(io.BytesIO())

    def close(self) -> None:
        for handle in self._handles:
            handle.unregister()
        self._handles = []


__all__ = ["Ros1Link", "TwinLink"]
