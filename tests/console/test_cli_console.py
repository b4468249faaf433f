"""`teleoplab console` as a process: prints its address, serves, and Ctrl-C mid-activity
closes the session log completely."""

from __future__ import annotations

import asyncio
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import aiohttp
import pytest

from teleoplab.io.sessionlog import read_session

SRC = Path(__file__).parents[2] / "src"


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_or_sigterm_mid_activity_stops_safely_and_leaves_a_complete_log(tmp_path, sig):
    env = {**os.environ, "PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"}
    cmd = [sys.executable, "-m", "teleoplab", "console", "--port", "0", "--out", str(tmp_path)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
    )
    try:
        line = proc.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert match, line
        t0 = time.monotonic()
        asyncio.run(_drive_then_interrupt(match.group(0), proc, sig))
        out, _ = proc.communicate(timeout=20)
        assert time.monotonic() - t0 < 8
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    logs = list(tmp_path.glob("console-*/free-1.mcap"))
    assert len(logs) == 1
    session = read_session(logs[0])
    assert session.complete
    events = [(k, d.get("reason")) for _, k, d in session.events]
    assert ("stop", "server_shutdown") in events
    assert events[-2:] == [("terminated", "server_shutdown"), ("stopped", None)]  # ramped


async def _drive_then_interrupt(url: str, proc: subprocess.Popen, sig: int) -> None:
    async with aiohttp.ClientSession() as s, s.ws_connect(url + "ws") as ws:
        await ws.send_json({"type": "hello", "role": "driver"})
        await ws.send_json({"type": "start", "activity": "free", "options": {"duration_s": 30}})
        seq, end, interrupted = 0, None, False
        async for frame in ws:
            msg = frame.json()
            if msg["type"] == "state":
                end = end or time.monotonic() + 0.3
                if time.monotonic() > end and not interrupted:
                    proc.send_signal(sig)  # Ctrl-C (or kill) while the page is still driving
                    interrupted = True
                seq += 1
                await ws.send_json(
                    {
                        "type": "pointer",
                        "seq": seq,
                        "canvas_px": [700, 600],
                        "samples": [[time.time() * 1e3, 350, 300, 0]],
                    }
                )
