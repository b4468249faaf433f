"""The console with an LSL hand stream as the tracker (a lab's motion capture): the robot
follows the stream, not the pointer, and a vanished page clutches the robot still."""

from __future__ import annotations

import asyncio
import math
import os
import threading
import time
from pathlib import Path

import pytest
from wsclient import connect, running_console

from teleoplab.runtime.lsl_config import LSL_API_CFG

os.environ.setdefault("LSLAPICFG", str(LSL_API_CFG))  # before pylsl is ever imported
pylsl = pytest.importorskip("pylsl")

from teleoplab.io.sessionlog import read_session  # noqa: E402
from teleoplab.mapping import population_mapping  # noqa: E402

pytestmark = [pytest.mark.lsl, pytest.mark.slow]
HAND_M = (0.10, 0.45)


class HandStream:
    """A 120 Hz mocap-like stream (x_m, y_m, valid) of a hand held at ``HAND_M``."""

    def __init__(self, name: str) -> None:
        info = pylsl.StreamInfo(name, "Mocap", 3, 120.0, "double64", name)
        self.outlet = pylsl.StreamOutlet(info)
        self.running = True
        self.thread = threading.Thread(target=self._push, daemon=True)
        self.thread.start()

    def _push(self) -> None:
        while self.running:
            self.outlet.push_sample([*HAND_M, 1.0], pylsl.local_clock())
            time.sleep(1 / 120)

    def stop(self) -> None:
        self.running = False
        self.thread.join()


def test_an_lsl_hand_stream_drives_the_robot_and_a_lost_page_clutches(tmp_path: Path):
    name = f"teleoplab_console_test_{os.getpid()}"
    stream = HandStream(name)
    goal = population_mapping().transform_point(*HAND_M)

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as viewer:
            await viewer.hello("viewer")
            async with connect(con) as driver:
                await driver.hello("driver")
                options = {"tracker": "lsl", "lsl_stream": name, "duration_s": 20}
                await driver.send({"type": "start", "activity": "free", "options": options})
                await driver.wait_for(
                    lambda m: m["type"] == "state" and m["hand_m"] is not None, timeout_s=15
                )
                await asyncio.sleep(0.5)  # the robot moves to the mapped hand
                following = driver.of_type("state")[-1]
            last = await viewer.wait_for(  # the run pauses: the experimenter resumes or stops
                lambda m: m["type"] == "state" and m.get("paused") is not None, timeout_s=10
            )
            async with connect(con) as driver:
                await driver.hello("driver")
                await driver.send({"type": "stop"})
                ended = await driver.wait_for(lambda m: m["type"] == "activity_ended")
            return following, ended, last

    try:
        for _ in range(3):  # again if the busy machine starved the publisher (a dropout stop)
            following, ended, last = asyncio.run(scenario())
            session = read_session(tmp_path / ended["log_url"].removeprefix("/files/"))
            kinds = [k for _, k, _ in session.events]
            if "dropout_stop" not in kinds and "estop" not in kinds:
                break
    finally:
        stream.stop()
    assert following["hand_m"] == pytest.approx(HAND_M)
    assert math.dist(following["robot"]["command_m"], goal) < 1e-6
    assert following["ack_seq"] == -1  # no pointer was consumed
    assert last["paused"]["reason"] == "client_lost" and last["safety"]["state"] == "CLUTCHED"
    assert ended["reason"] == "operator"
    assert session.complete and session.metadata["configuration"]["tracker"] == "lsl"
    assert kinds.index("clutch") < kinds.index("client_lost")


def test_a_missing_lsl_stream_fails_the_activity_with_a_clear_error(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as driver:
            await driver.hello("driver")
            options = {"tracker": "lsl", "lsl_stream": "no_such_stream_here", "lsl_timeout_s": 0.2}
            await driver.send({"type": "start", "activity": "free", "options": options})
            error = await driver.wait_for(lambda m: m["type"] == "error", timeout_s=10)
            ended = await driver.wait_for(lambda m: m["type"] == "activity_ended")
            return error, ended

    error, ended = asyncio.run(scenario())
    assert error["code"] == "activity_failed" and "no_such_stream_here" in error["message"]
    assert ended["reason"] == "failed"
