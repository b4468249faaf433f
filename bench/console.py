"""The operator console's round trip: a pointer sample to the state that reflects it.

``teleoplab console`` runs as its own process (as a person starts it) on 127.0.0.1; this
script is the page: it says hello as the driver, starts the ``free`` activity (the MuJoCo arm
under the population mapping at 1 kHz, session log on) and sends a pointer message every
8.3 ms (120 Hz, a circle of 40 px radius at 0.5 Hz) plus a ping every 50 ms, as the page does.
The round trip of message ``seq`` is the time from sending it to receiving the first ``state``
with ``ack_seq >= seq`` (the runtime consumed it; docs/console-protocol.md). Run once with the
page alone and once with ten viewers (another process holding ten WebSockets, so their JSON
decoding does not load this one); the viewers' lag is from the driver's send to a viewer
receiving the state that reflects it (``perf_counter`` is one clock for every process). The
server's loop figures (deadline misses, tick p99) come from the session log it wrote.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from _harness import emit, parse_args

SRC = Path(__file__).parents[1] / "src"
sys.path.insert(0, str(SRC))

TARGETS = {"rtt_p99_ms": "<= 10", "rtt_10_viewers_p99_ms": "<= 10"}
RATE_HZ = 120.0
CANVAS_PX = (700, 600)


# -- the server ------------------------------------------------------------------------------
def start_server(out_dir: Path, rt_priority: int) -> tuple[subprocess.Popen[str], str]:
    env = {**os.environ, "PYTHONPATH": str(SRC), "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "teleoplab", "console", "--port", "0", "--out", str(out_dir)]
    cmd += ["--rt-priority", str(rt_priority)]  # 0: ordinary scheduling
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
    )
    assert proc.stdout is not None
    for line in proc.stdout:
        match = re.search(r"http://127\.0\.0\.1:\d+/", line)
        if match:
            return proc, match.group(0)
    raise RuntimeError("teleoplab console printed no address")


def stop_server(proc: subprocess.Popen[str]) -> None:
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()


# -- the page (driver) ------------------------------------------------------------------------
async def drive(url: str, duration_s: float, warmup_s: float = 1.0) -> dict[str, Any]:
    import aiohttp

    sent: dict[int, float] = {}
    rtts: list[float] = []
    states = 0
    ended: dict[str, Any] = {}
    async with aiohttp.ClientSession() as session, session.ws_connect(url + "ws") as ws:
        await ws.send_json({"type": "hello", "role": "driver"})
        options = {"duration_s": duration_s + warmup_s + 30}
        await ws.send_json({"type": "start", "activity": "free", "options": options})
        first_state = asyncio.get_running_loop().create_future()

        async def read() -> None:
            nonlocal states
            async for frame in ws:
                msg = json.loads(frame.data)
                if msg["type"] == "state":
                    now = time.perf_counter()
                    states += 1
                    if not first_state.done():
                        first_state.set_result(now)
                    ack = msg["ack_seq"]
                    for seq in [s for s in sent if s <= ack]:
                        rtts.append((seq, now - sent.pop(seq)))
                elif msg["type"] == "activity_ended":
                    ended.update(msg)
                    return

        reader = asyncio.create_task(read())
        await first_state
        all_sent = await _send_pointer(ws, sent, warmup_s + duration_s)
        await ws.send_json({"type": "stop"})
        await asyncio.wait_for(reader, 30)
    t_measure = min(all_sent.values()) + warmup_s
    kept = [(seq, rtt) for seq, rtt in rtts if all_sent[seq] >= t_measure]
    return {
        "rtt_s": np.array([rtt for _, rtt in kept]),
        "sent": {seq: t for seq, t in all_sent.items() if t >= t_measure},
        "unacked": len(sent),
        "states": states,
        "log_url": ended.get("log_url"),
    }


async def _send_pointer(ws: Any, pending: dict[int, float], duration_s: float) -> dict[int, float]:
    """120 Hz pointer messages on a schedule (not sleep-after-send), pings every 50 ms."""
    period = 1.0 / RATE_HZ
    start = time.perf_counter()
    all_sent: dict[int, float] = {}
    seq, next_ping = 0, start
    while (now := time.perf_counter()) - start < duration_s:
        seq += 1
        phase = 2 * math.pi * 0.5 * (now - start)
        x, y = 350 + 40 * math.cos(phase), 300 + 40 * math.sin(phase)
        msg = {
            "type": "pointer",
            "seq": seq,
            "canvas_px": list(CANVAS_PX),
            "samples": [[time.time() * 1e3, x, y, 0]],
        }
        t_send = time.perf_counter()
        pending[seq] = all_sent[seq] = t_send
        await ws.send_str(json.dumps(msg))
        if now >= next_ping:
            await ws.send_json({"type": "ping", "t_ms": time.time() * 1e3})
            next_ping += 0.05
        await asyncio.sleep(max(0.0, start + seq * period - time.perf_counter()))
    return all_sent


# -- the viewers (another process) ------------------------------------------------------------
async def view(url: str, count: int, duration_s: float, result: Path) -> None:
    import aiohttp

    records: list[list[tuple[float, int]]] = [[] for _ in range(count)]

    async def one(session: Any, i: int) -> None:
        async with session.ws_connect(url + "ws") as ws:
            await ws.send_json({"type": "hello", "role": "viewer"})
            async for frame in ws:
                msg = json.loads(frame.data)
                if msg["type"] == "state":
                    records[i].append((time.perf_counter(), msg["ack_seq"]))

    async with aiohttp.ClientSession() as session:
        tasks = [asyncio.create_task(one(session, i)) for i in range(count)]
        await asyncio.sleep(duration_s)
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
    result.write_text(json.dumps(records))


def viewer_lags_s(sent: dict[int, float], records: list[list[tuple[float, int]]]) -> np.ndarray:
    """Per viewer and sent seq: first receipt of a state with ack_seq >= seq, minus the send."""
    seqs = np.array(sorted(sent))
    t_sent = np.array([sent[s] for s in seqs])
    lags = []
    for rec in records:
        if not rec:
            continue
        t, ack = np.array(rec).T
        ack = np.maximum.accumulate(ack)
        idx = np.searchsorted(ack, seqs, side="left")
        ok = idx < len(ack)
        lags.append(t[idx[ok]] - t_sent[ok])
    return np.concatenate(lags) if lags else np.empty(0)


# -- one condition ----------------------------------------------------------------------------
def measure(duration_s: float, viewers: int, rt_priority: int) -> dict[str, Any]:
    from teleoplab.io.sessionlog import read_session

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        server, url = start_server(out / "sessions", rt_priority)
        watcher = None
        try:
            if viewers:
                result = out / "viewers.json"
                watcher = subprocess.Popen(
                    [
                        sys.executable,
                        __file__,
                        "--viewer-of",
                        url,
                        "--viewers",
                        str(viewers),
                        "--duration",
                        str(duration_s + 6),
                        "--result",
                        str(result),
                    ],
                )
                time.sleep(2.0)  # the viewers have connected
            run = asyncio.run(drive(url, duration_s))
            if watcher is not None:
                watcher.wait(timeout=60)
                run["viewer_lag_s"] = viewer_lags_s(run["sent"], json.loads(result.read_text()))
        finally:
            if watcher is not None and watcher.poll() is None:
                watcher.kill()
            stop_server(server)
        log = out / "sessions" / run["log_url"].removeprefix("/files/")
        run["timing"] = read_session(log).metadata["timing"]
    return run


def figures(run: dict[str, Any], prefix: str, duration_s: float) -> dict[str, float]:
    rtt_ms = run["rtt_s"] * 1e3
    p50, p95, p99 = np.percentile(rtt_ms, [50, 95, 99])
    out = {
        f"{prefix}p50_ms": p50,
        f"{prefix}p95_ms": p95,
        f"{prefix}p99_ms": p99,
        f"{prefix}max_ms": rtt_ms.max(),
        f"{prefix}acked_pct": 100.0 * len(rtt_ms) / max(len(run["sent"]), 1),
        f"{prefix}driver_states_per_s": run["states"] / duration_s,
        f"{prefix}loop_miss_pct": run["timing"].get("miss_pct", float("nan")),
        f"{prefix}loop_tick_p99_ms": run["timing"].get("tick_p99_ms", float("nan")),
    }
    if "viewer_lag_s" in run:
        lag_ms = run["viewer_lag_s"] * 1e3
        out[f"{prefix}viewer_lag_p50_ms"] = float(np.percentile(lag_ms, 50))
        out[f"{prefix}viewer_lag_p99_ms"] = float(np.percentile(lag_ms, 99))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="seconds per condition")
    parser.add_argument("--viewers", type=int, default=10)
    parser.add_argument(
        "--rt-priority",
        type=int,
        default=0,
        help="`teleoplab console --rt-priority` (0: ordinary scheduling)",
    )
    parser.add_argument(
        "--page-rt-priority",
        type=int,
        default=0,
        help="SCHED_FIFO priority of this process and the viewers' (the page; 0: none)",
    )
    parser.add_argument("--viewer-of", help=argparse.SUPPRESS)
    parser.add_argument("--result", type=Path, help=argparse.SUPPRESS)
    args = parse_args(__doc__, parser)
    if args.viewer_of:  # the viewers' process
        asyncio.run(view(args.viewer_of, args.viewers, args.duration, args.result))
        return
    if args.page_rt_priority:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.page_rt_priority))
    alone = measure(args.duration, 0, args.rt_priority)
    crowd = measure(args.duration, args.viewers, args.rt_priority)
    result = {
        **figures(alone, "rtt_", args.duration),
        **figures(crowd, f"rtt_{args.viewers}_viewers_", args.duration),
    }
    emit(
        "console: pointer sample -> state round trip (loopback, real server process)",
        result,
        TARGETS,
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
