"""``--foxglove``: a wall-clock session served live on a Foxglove WebSocket server (in the log's
child process, bound to 127.0.0.1). A client speaking the Foxglove WebSocket protocol
(subprotocol ``foxglove.websocket.v1``, the ``websockets`` library, not the SDK) subscribes
and decodes the arm's transforms; a viewer that never reads, and one that vanishes, do not
stop the loop or its log."""

from __future__ import annotations

import base64
import json
import socket
import struct
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from mcap.reader import make_reader
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory
from websockets.sync.client import ClientConnection, connect

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.loop import RunResult
from teleoplab.runtime.session import SessionConfig, run_session

pytestmark = pytest.mark.slow
#: the Foxglove SDK 0.30 server speaks the successor of ``foxglove.websocket.v1`` only
SUBPROTOCOL = "foxglove.sdk.v1"
DURATION_S = 4.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _start(path: Path, port: int) -> tuple[threading.Thread, dict[str, Any]]:
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            config = SessionConfig(clock="wall", duration_s=DURATION_S, foxglove_port=port)
            out["result"] = run_session(config, path)
        except Exception as exc:  # reported by the test
            out["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread, out


def _connect(port: int, timeout_s: float = 30.0) -> ClientConnection:
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            return connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], open_timeout=2)
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def _channels(ws: ClientConnection, wanted: set[str]) -> dict[str, dict[str, Any]]:
    """Read the server's text messages until every wanted topic is advertised."""
    found: dict[str, dict[str, Any]] = {}
    while not wanted <= set(found):
        message = ws.recv(timeout=10)
        if isinstance(message, str):
            doc = json.loads(message)
            if doc["op"] == "advertise":
                found |= {c["topic"]: c for c in doc["channels"]}
    return found


def test_a_viewer_subscribes_and_decodes_the_live_arm(tmp_path: Path) -> None:
    port = _free_port()
    thread, out = _start(tmp_path / "live.mcap", port)
    with _connect(port) as ws:
        assert ws.subprotocol == SUBPROTOCOL
        channels = _channels(ws, {"/tf", "/scene"})
        tf = channels["/tf"]
        assert tf["encoding"] == "protobuf" and tf["schemaName"] == "foxglove.FrameTransforms"
        ws.send(
            json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": tf["id"]}]})
        )
        schema = Schema(
            id=1, name=tf["schemaName"], encoding="protobuf", data=base64.b64decode(tf["schema"])
        )
        decode = DecoderFactory().decoder_for("protobuf", schema)
        assert decode is not None
        children: set[str] = set()
        stamps: list[int] = []  # the robot hand's, as they come
        while len(stamps) < 30:
            message = ws.recv(timeout=10)
            if isinstance(message, bytes) and message[0] == 0x01:  # message data
                sub, t_ns = struct.unpack_from("<IQ", message, 1)
                assert sub == 7
                decoded = decode(message[13:])
                children |= {t.child_frame_id for t in decoded.transforms}
                if decoded.transforms[-1].child_frame_id == "robot_hand":
                    stamps.append(t_ns)
    thread.join(60)
    assert "error" not in out, out.get("error")
    assert {"upper_arm", "forearm", "robot_hand"} <= children
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)  # live, in order
    assert read_session(tmp_path / "live.mcap").metadata["foxglove_live"].endswith(str(port))
    with (tmp_path / "live.mcap").open("rb") as f:  # the child wrote the same view to the file
        topics = {c.topic for _, c, _ in make_reader(f).iter_messages()}
    assert {"/tf", "/scene", "/plot/haptic_command", "robot_hand"} <= topics


def test_a_viewer_that_never_reads_or_vanishes_does_not_stop_the_session(
    tmp_path: Path,
) -> None:
    port = _free_port()
    path = tmp_path / "slow.mcap"
    thread, out = _start(path, port)
    with _connect(port) as stalled, _connect(port) as vanished:
        channels = _channels(stalled, {"/tf", "/scene"})  # subscribes, then never reads
        subs = [{"id": i, "channelId": c["id"]} for i, c in enumerate(channels.values())]
        stalled.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        _channels(vanished, {"/tf"})
        vanished.socket.close()  # gone without a closing handshake
        thread.join(60)
        stalled.socket.close()
    assert "error" not in out, out.get("error")
    result: RunResult = out["result"]
    session = read_session(path)
    robot = session.streams["robot_hand"]
    assert session.complete and len(robot) == result.ticks  # every tick run was logged
    assert robot.t_s[-1] >= DURATION_S - 0.01  # the loop went on to its end
