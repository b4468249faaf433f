"""Gripper mode through the console's own runner (wall clock, as the server runs it)."""

from __future__ import annotations

import threading
import time

import pytest
from flows_support import context

from teleoplab.console.activities.gripper import GripperActivity
from teleoplab.console.pointer import PointerFeed
from teleoplab.console.runner import ActivityRunner
from teleoplab.io.sessionlog import read_session


@pytest.mark.slow
def test_gripper_through_the_runner_reaches_every_client(tmp_path):
    sent: list[dict] = []
    lock = threading.Lock()

    def send(msg: dict) -> None:  # the hub's post: any thread
        with lock:
            sent.append(msg)

    runner = ActivityRunner(PointerFeed(), send)
    activity = GripperActivity({}, context(tmp_path))
    log = runner.start(activity, tmp_path)
    seq = 0
    deadline = time.monotonic() + 20.0  # the MuJoCo scene loads first
    while time.monotonic() < deadline:
        with lock:
            n = sum(m["type"] == "haptics" for m in sent)
        if n >= 20:
            break
        seq += 1
        activity.handle({"type": "aperture", "seq": seq, "value": 0.5})  # as the hub would
        time.sleep(0.01)
    runner.stop()
    runner.join(10.0)
    with lock:
        kinds = [m["type"] for m in sent]
        acks = [m["ack_seq"] for m in sent if m["type"] == "state"]
        vib = [m for m in sent if m["type"] == "vibration"]
    assert kinds.count("haptics") >= 20 and len(vib) >= 20, kinds[-5:]
    assert all(m["rate_hz"] == 3000 and m["samples"] for m in vib)
    assert 0 < max(acks) <= seq  # the console haptic device acknowledges aperture messages
    assert kinds[-1] == "activity_ended"
    session = read_session(log)
    assert session.complete and "device_state" in session.streams
    assert not any(e.kind == "screen_shown" for e in session.events)  # haptics are not logged
