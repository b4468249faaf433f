"""The one rospy node of a teleoplab process, on the loopback, and ROS time on the session clock.

rospy allows one node per process: every ROS 1 backend (and the twin) shares the node
:func:`ensure_node` starts. Unless the environment says otherwise, ROS stays on the loopback
(``ROS_MASTER_URI=http://127.0.0.1:11311``, ``ROS_IP`` and ``ROS_HOSTNAME`` 127.0.0.1), and a
master that does not answer is a :class:`DeviceError` saying to start ``roscore``, not a hang.
Headers are stamped with the wall clock (``rospy.Time.now()``, no ``/use_sim_time``);
:class:`RosTime` turns a stamp into session time through the session clock's origin.
"""

from __future__ import annotations

import http.client
import os
import sys
import threading
import time
import warnings
import xmlrpc.client
from typing import TYPE_CHECKING, Any

from teleoplab.errors import DeviceError
from teleoplab.runtime.ros1.messages import require_ros

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock

LOOPBACK = {
    "ROS_MASTER_URI": "http://127.0.0.1:11311",
    "ROS_IP": "127.0.0.1",
    "ROS_HOSTNAME": "127.0.0.1",
}

#: the GIL switch interval of a process with a ROS node [s]
SWITCH_INTERVAL_S = 1e-4
_node_name: str | None = None


def loopback_env() -> None:
    """Default ROS's addresses to the loopback (an explicit setting is kept)."""
    for key, value in LOOPBACK.items():
        os.environ.setdefault(key, value)


def master_uri() -> str:
    loopback_env()
    return os.environ["ROS_MASTER_URI"]


class _TimeoutTransport(xmlrpc.client.Transport):
    """XML-RPC over HTTP with a connect and read timeout (no process-wide socket default)."""

    def __init__(self, timeout_s: float) -> None:
        super().__init__()
        self.timeout_s = timeout_s

    def make_connection(self, host: Any) -> http.client.HTTPConnection:
        connection = super().make_connection(host)
        connection.timeout = self.timeout_s
        return connection


def master_alive(timeout_s: float = 1.0) -> bool:
    """Whether the ROS master answers ``getPid`` within ``timeout_s``."""
    proxy = xmlrpc.client.ServerProxy(master_uri(), transport=_TimeoutTransport(timeout_s))
    try:
        reply: Any = proxy.getPid("/teleoplab_probe")  # (code, status message, pid)
        return bool(reply[0] == 1)
    except (OSError, xmlrpc.client.Error):
        return False


def ensure_node(name: str = "teleoplab", timeout_s: float = 5.0) -> str:
    """Start this process's node (anonymous, no signal handlers) once; its name."""
    global _node_name
    require_ros()
    if _node_name is not None:
        return _node_name
    deadline = time.monotonic() + timeout_s
    while not master_alive():
        if time.monotonic() > deadline:
            raise DeviceError(
                f"no ROS master answers at {master_uri()} within {timeout_s} s; start one "
                "(roscore) or set ROS_MASTER_URI"
            )
        time.sleep(0.1)
    import rospy

    # rospy receives and sends in threads: a thread that wants the GIL waits up to the switch
    # interval (5 ms by default) for a busy one, far longer than a 1 kHz tick
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    rospy.init_node(name, anonymous=True, disable_signals=True, disable_rosout=True)
    _node_name = rospy.get_name()
    return _node_name


def publisher(topic: str, cls: Any, queue_size: int | None = None) -> Any:
    """A ``rospy.Publisher``, Nagle off. ``queue_size`` None (commands to a robot):
    synchronous, ``publish`` writes to each subscriber's socket in the caller's thread.
    rospy's queued publisher hands each message to a thread and then calls ``time.sleep(0)``,
    which on a busy machine gives the core away for milliseconds, every message (measured:
    2 ms a command at 1 kHz). A number: queued, so a subscriber that stops reading loses
    messages instead of blocking the publisher once its socket buffer is full. A 1 kHz loop's
    state topics (the twin's) use :class:`~teleoplab.runtime.ros1.loop_publisher.
    LoopPublisher`: synchronous, and a full socket misses the message."""
    import rospy

    with warnings.catch_warnings():  # rospy warns that queue_size=None is synchronous
        warnings.simplefilter("ignore", SyntaxWarning)
        return rospy.Publisher(topic, cls, queue_size=queue_size, tcp_nodelay=True)


def subscriber(topic: str, cls: Any, callback: Any, queue_size: int = 1) -> Any:
    """A ``rospy.Subscriber``, Nagle off. ``queue_size``: how many messages that arrived
    together are each passed to ``callback`` (1: only the newest; a state topic's readers
    need no more)."""
    import rospy

    return rospy.Subscriber(topic, cls, callback, queue_size=queue_size, tcp_nodelay=True)


class MasterWatch:
    """Asks the master ``getPid`` every ``every_s`` in a thread; ``alive`` is the last answer.

    Topics keep flowing peer to peer when the master dies, but nothing can reconnect, and a
    robot driver restarted meanwhile is unreachable: a session treats the master's loss as the
    robot's (the supervisor ramps to a stop)."""

    def __init__(self, every_s: float = 0.5, timeout_s: float = 0.25) -> None:
        self.every_s, self.timeout_s = float(every_s), float(timeout_s)
        self.alive = True
        self.uri = master_uri()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        self._thread = threading.Thread(target=self._watch, name="ros-master-watch", daemon=True)
        self._thread.start()

    def _watch(self) -> None:
        while not self._stop.wait(self.every_s):
            self.alive = master_alive(self.timeout_s)

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None


class RosTime:
    """Header stamps (wall clock, epoch seconds) <-> session time of one session."""

    def __init__(self) -> None:
        self.epoch_at_zero_s = time.time()

    def on_start(self, clock: Clock) -> None:
        """Session time 0 is ``clock.origin`` on ``perf_counter``; a simulated clock (the
        conformance suite's) counts from now."""
        origin = clock.origin if clock.origin is not None else time.perf_counter()
        before = time.perf_counter()
        epoch = time.time()
        elapsed = 0.5 * (before + time.perf_counter()) - origin
        self.epoch_at_zero_s = epoch - elapsed

    def session_s(self, stamp: Any) -> float:
        """A ``rospy.Time`` as session time [s]."""
        return float(stamp.secs) + 1e-9 * float(stamp.nsecs) - self.epoch_at_zero_s

    def stamp(self, session_s: float) -> Any:
        """Session time as a ``rospy.Time``."""
        import rospy

        return rospy.Time.from_sec(self.epoch_at_zero_s + session_s)


__all__ = [
    "LOOPBACK",
    "MasterWatch",
    "RosTime",
    "ensure_node",
    "loopback_env",
    "master_alive",
    "publisher",
    "subscriber",
]
