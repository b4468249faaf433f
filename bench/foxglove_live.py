"""The 1 kHz loop's lateness with the live Foxglove server on and off (``--foxglove``).

Runs the default simulated session on the wall clock for ``--seconds`` (10) twice: without the
live server, then with it and a viewer subscribed to every channel (a Foxglove WebSocket
client reading in a process of its own, as the Foxglove app is). The server and the 3-D view
run in the log's child process, so the loop's p99 lateness should be unchanged within this
machine's noise.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import multiprocessing.queues
import socket
import tempfile
import time
from pathlib import Path

from _harness import emit, parse_args
from teleoplab.runtime.session import SessionConfig, run_session


def _viewer(port: int, seconds: float, out: multiprocessing.queues.Queue[int]) -> None:
    """A viewer in a process of its own (as the Foxglove app is): subscribe to every
    channel, count the messages received, report the count."""
    from websockets.sync.client import connect

    stop_at = time.monotonic() + seconds + 30
    count = 0

    deadline = time.monotonic() + 30
    while True:
        try:
            ws = connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"])
            break
        except OSError:
            if time.monotonic() > deadline:
                out.put(0)
                return
            time.sleep(0.05)
    with ws:
        while time.monotonic() < stop_at:
            try:
                message = ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            except Exception:  # the session ended and its server went away
                break
            if isinstance(message, str):
                doc = json.loads(message)
                if doc["op"] == "advertise":
                    subs = [{"id": c["id"], "channelId": c["id"]} for c in doc["channels"]]
                    ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            elif isinstance(message, bytes):
                count += 1
    out.put(count)


def _run(seconds: float, live: bool) -> tuple[dict[str, float], int]:
    port = None
    if live:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = int(s.getsockname()[1])
    spawn = multiprocessing.get_context("spawn")
    counts: multiprocessing.queues.Queue[int] = spawn.Queue()
    viewer = None
    if port is not None:
        viewer = spawn.Process(target=_viewer, args=(port, seconds, counts), daemon=True)
        viewer.start()
    with tempfile.TemporaryDirectory() as tmp:
        config = SessionConfig(clock="wall", duration_s=seconds, foxglove_port=port)
        result = run_session(config, Path(tmp) / "b.mcap")
    received = counts.get(timeout=60) if viewer is not None else 0
    if viewer is not None:
        viewer.join(5)
    return result.timing, received


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__)
    extra.add_argument("--seconds", type=float, default=10.0)
    args = parse_args(__doc__ or "", extra)
    off, _ = _run(args.seconds, live=False)
    on, received = _run(args.seconds, live=True)
    figures = {
        "lateness_p99_off_ms": off["lateness_p99_ms"],
        "lateness_p99_on_ms": on["lateness_p99_ms"],
        "lateness_p50_off_ms": off["lateness_p50_ms"],
        "lateness_p50_on_ms": on["lateness_p50_ms"],
        "miss_off_pct": off["miss_pct"],
        "miss_on_pct": on["miss_pct"],
        "viewer_messages_per_s": received / args.seconds,
    }
    emit("loop lateness with the live Foxglove server off / on", figures, as_json=args.json)


if __name__ == "__main__":
    main()
