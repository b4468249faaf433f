"""The PR2 twin over ROS 2's DDS (:class:`~teleoplab.runtime.ros1.twin_link.TwinLink`).

The twin's topics as a ROS 2 PR2 driver would serve them (:mod:`.dds`: ``rt/`` topics, ROS 2's
default QoS, loopback only, ``ROS_DOMAIN_ID``), its messages the DDS structs of
:mod:`.messages`. Subscriptions are taken and delivered in :meth:`DdsLink.poll` (once a tick:
the twin has no receive thread of its own). ROS 2 has no parameter server: a parameter (the
Cartesian arm's box, which ``robot.ros2_cartesian`` takes as its option ``workspace_m``) is
kept in :attr:`DdsLink.params` and handed to ``announce``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from teleoplab.runtime.ros2 import dds


class _Writer:
    """A DDS writer as a publisher (``publish``)."""

    def __init__(self, topic: str, cls: Any) -> None:
        self._writer = dds.writer(topic, cls)

    def publish(self, msg: Any) -> None:
        self._writer.write(msg)


class DdsLink:
    """ROS 2 over Cyclone DDS; ``namespace``: every topic under it (``ns/joint_states``)."""

    name = "ROS 2"

    def __init__(
        self, namespace: str = "", announce: Callable[[str, Any], None] | None = None
    ) -> None:
        self.namespace = namespace.strip("/")
        self.announce = announce
        self.msgs: Any = None
        self.params: dict[str, Any] = {}
        self._readers: list[tuple[Any, Callable[[Any], None]]] = []
        self._writers: list[_Writer] = []

    def _name(self, topic: str) -> str:
        return f"{self.namespace}/{topic}" if self.namespace else topic

    def open(self) -> None:
        from teleoplab.runtime.ros2 import messages

        dds.participant()
        self.msgs = messages

    def publisher(self, topic: str, cls: Any) -> _Writer:
        writer = _Writer(self._name(topic), cls)
        self._writers.append(writer)
        return writer

    def subscribe(self, topic: str, cls: Any, callback: Callable[[Any], None]) -> None:
        self._readers.append((dds.reader(self._name(topic), cls), callback))

    def poll(self) -> None:
        for reader, callback in self._readers:
            for msg in dds.take(reader):
                callback(msg)

    def now(self) -> Any:
        import time

        ns = time.time_ns()
        return self.msgs.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def set_param(self, name: str, value: Any) -> None:
        self.params[name] = value
        if self.announce is not None:
            self.announce(name, value)

    def warm(self, msg: Any) -> None:
        msg.serialize()

    def close(self) -> None:
        self._readers, self._writers = [], []


__all__ = ["DdsLink"]
