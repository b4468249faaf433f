"""One Cyclone DDS participant per process, on the loopback only, with ROS 2's naming and QoS.

ROS 2 maps a topic ``/joint_states`` to the DDS topic ``rt/joint_states`` (``rt/`` for ROS
topics; rmw_cyclonedds_cpp) and ``pkg/msg/Type`` to the DDS type ``pkg::msg::dds_::Type_``
(:mod:`.messages`). Readers and writers here use ROS 2's default QoS profile
(``rmw_qos_profile_default``: reliable, keep last 10, volatile), which a ROS 2 node's
publisher and subscription get unless they ask otherwise; a ROS 2 sensor-data subscription
(best effort) still receives a reliable writer's samples. The domain is ``ROS_DOMAIN_ID``
(default 0). DDS stays on the loopback: the ``lo`` interface only, multicast off, discovery by
unicast to the peer 127.0.0.1 (participant indices probed there).
"""

from __future__ import annotations

import os
import threading
from typing import Any

from teleoplab.errors import DeviceError

#: ROS 2's default QoS depth (rmw_qos_profile_default: KEEP_LAST 10, RELIABLE, VOLATILE)
DEFAULT_DEPTH = 10
RELIABLE_BLOCKING_MS = 100  # rmw_cyclonedds' max blocking time of a reliable write
LOOPBACK_CONFIG = """<CycloneDDS xmlns="https://cdds.io/config"><Domain id="any">
<General><Interfaces><NetworkInterface name="lo"/></Interfaces>
<AllowMulticast>false</AllowMulticast></General>
<Discovery><ParticipantIndex>auto</ParticipantIndex>
<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
<Peers><Peer address="127.0.0.1"/></Peers></Discovery>
</Domain></CycloneDDS>"""

_lock = threading.Lock()
_participant: Any = None
_domain: Any = None
_topics: dict[str, tuple[Any, type]] = {}


def require_dds() -> None:
    """A clear error unless Cyclone DDS's Python binding is importable."""
    try:
        import cyclonedds.domain  # noqa: F401
    except ImportError:
        raise DeviceError(
            "ROS 2 over DDS needs Cyclone DDS's Python binding: pip install 'teleoplab[ros2]'"
        ) from None


def domain_id() -> int:
    text = os.environ.get("ROS_DOMAIN_ID", "0")
    if not text.isdigit() or int(text) > 232:
        raise DeviceError(f"ROS_DOMAIN_ID must be 0-232 (ROS 2's range), got {text!r}")
    return int(text)


def participant() -> Any:
    """This process's participant on the loopback (made at first use)."""
    global _participant, _domain
    require_dds()
    from cyclonedds.domain import Domain, DomainParticipant

    with _lock:
        if _participant is None:
            did = domain_id()
            _domain = Domain(did, LOOPBACK_CONFIG)
            _participant = DomainParticipant(did)
        return _participant


def default_qos() -> Any:
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration

    return Qos(
        Policy.Reliability.Reliable(duration(milliseconds=RELIABLE_BLOCKING_MS)),
        Policy.History.KeepLast(DEFAULT_DEPTH),
        Policy.Durability.Volatile,
    )


def dds_topic(name: str) -> str:
    """A ROS 2 topic name as its DDS topic: ``rt/`` and the name without its leading slash."""
    return "rt/" + name.lstrip("/")


def _topic(name: str, cls: type) -> Any:
    """One DDS topic per name in this process (a writer and a reader share it)."""
    from cyclonedds.topic import Topic

    p, key = participant(), dds_topic(name)
    with _lock:
        if key not in _topics:
            _topics[key] = (Topic(p, key, cls), cls)
        topic, used = _topics[key]
    if used is not cls:
        raise DeviceError(f"DDS topic {key} is already used with {used.__name__}")
    return topic


TAKE = 64  # samples taken from a reader at a time at most (64 ms of a 1 kHz stream)


def take(reader: Any) -> list[Any]:
    """Every sample with data the reader holds, oldest first (all taken from it); a writer
    leaving shows up as an ``InvalidSample`` (no data), skipped."""
    from cyclonedds.internal import InvalidSample

    return [s for s in reader.take(TAKE) if not isinstance(s, InvalidSample)]


def writer(name: str, cls: type) -> Any:
    from cyclonedds.pub import DataWriter

    return DataWriter(participant(), _topic(name, cls), qos=default_qos())


def reader(name: str, cls: type) -> Any:
    from cyclonedds.sub import DataReader

    return DataReader(participant(), _topic(name, cls), qos=default_qos())


__all__ = ["DEFAULT_DEPTH", "dds_topic", "default_qos", "participant", "reader", "take", "writer"]
