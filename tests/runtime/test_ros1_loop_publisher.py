"""The twin's state publisher (:class:`~teleoplab.runtime.ros1.loop_publisher.LoopPublisher`):
a rospy subscriber gets every message whole and numbered as from a rospy publisher, and a
subscriber that stops reading makes it miss messages instead of stopping the loop that
publishes (issue 18, item 8). Needs a real roscore (``ros1_world.py``)."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from .ros1_world import RosWorld

pytestmark = [pytest.mark.ros, pytest.mark.slow]

TOPIC = "loop_publisher_test"
STOPPED_READER = f"""
import rospy
from sensor_msgs.msg import JointState
rospy.init_node("stopped_reader", anonymous=True, disable_signals=True, disable_rosout=True)
sub = rospy.Subscriber("{TOPIC}", JointState, lambda m: None, queue_size=1)
print("subscribed", flush=True)
rospy.spin()
"""


def _wait(condition: Callable[[], bool], what: str, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} within {timeout_s} s")
        time.sleep(0.001)


def test_a_reader_gets_every_message_and_a_stopped_one_does_not_stop_the_publisher(
    ros1_world: RosWorld,
) -> None:
    from sensor_msgs.msg import JointState

    from teleoplab.runtime.ros1.loop_publisher import LoopPublisher
    from teleoplab.runtime.ros1.node import subscriber

    pub = LoopPublisher(TOPIC, JointState)
    got: list[JointState] = []
    reader = subscriber(TOPIC, JointState, got.append, queue_size=10_000)
    stopped = subprocess.Popen(
        [sys.executable, "-c", STOPPED_READER],
        env=ros1_world.env,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert stopped.stdout is not None
        stopped.stdout.readline()
        _wait(lambda: pub.get_num_connections() == 2, "both readers connected")
        stopped.send_signal(signal.SIGSTOP)  # connected, and reading no more
        # 4 KB a message: the stopped reader's socket buffers (a few MB) fill within the run
        msg, n = JointState(position=[0.0] * 500), 3000
        sent: list[int] = []

        def publish_all() -> None:
            for i in range(n):
                msg.position[0] = float(i)
                sent.append(pub.publish(msg))
                _wait(lambda i=i: len(got) > i, f"message {i} at the reading subscriber")

        loop = threading.Thread(target=publish_all, daemon=True)
        loop.start()
        loop.join(timeout=120.0)
        assert not loop.is_alive(), "the publisher blocked on the stopped reader"
    finally:
        stopped.send_signal(signal.SIGCONT)
        stopped.kill()
        stopped.wait()
        reader.unregister()
        pub.unregister()
    assert [m.position[0] for m in got] == [float(i) for i in range(n)]
    seqs = [m.header.seq for m in got]
    assert seqs == list(range(seqs[0], seqs[0] + n))  # numbered as rospy numbers them
    assert all(len(m.position) == 500 for m in got)
    assert pub.missed > 0  # the stopped reader's socket filled: it missed messages
    assert sent.count(1) == pub.missed  # the reader alone took those
    assert sent.count(2) + sent.count(1) == n
