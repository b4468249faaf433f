"""The serial haptic device (issue 22, docs/device-protocol.md): frame cost, round trip, loss.

1. Host frame encode + decode: one COMMAND encoded and one STATE parsed (what the host does
   per tick), timed call by call.
2. A 1 kHz wall-clock session with the whole chain running (sim tracker, robot and gripper,
   the haptic renderer with grip, contact and vibration, the safety supervisor, the session
   log) whose haptic device is ``serial`` on the pty of ``teleoplab device emulate`` run as its
   own process (the MuJoCo device model behind the firmware's logic, as a separate board
   would be). Reported: the round trip of each command (written -> the STATE that
   acknowledges it is parsed by the reader thread), the time the tick spends in the device's
   read + command (the 1 kHz tick must not wait on the port), frames lost each way (the
   device's count of missing command seqs, the host's of missing state seqs, commands never
   acknowledged) and the loop's own figures.

``--duration`` (default 60 s) sets part 2's length; ``--rt-priority N`` runs the session's
loop under ``SCHED_FIFO`` N on a core of its own (its reader thread inherits the policy, on the
other core) and the emulator under ``chrt -f N`` (root), as a lab machine and a board of its
own would.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from _harness import emit, parse_args

SRC = Path(__file__).parents[1] / "src"
sys.path.insert(0, str(SRC))

TARGETS = {
    "encode_decode_median_us": "<= 10",
    "encode_decode_p99_us": "<= 10",
    "round_trip_p99_ms": "<= 1",
    "lost_frames": "<= 0",
}


def frame_cost(n: int = 100_000) -> dict[str, float]:
    from teleoplab.runtime.serial_link.protocol import Command, FrameParser, State, encode

    parser = FrameParser()
    state = encode(7, State(123456, -4400, 1, 3630, -1000, 6700, 1))
    command = Command(1234, 2000, -1000, 20)
    pc = time.perf_counter_ns
    times = np.empty(n)
    for i in range(n):
        t0 = pc()
        encode(i & 0xFFFF, command)
        parser.feed(state)
        times[i] = pc() - t0
    return {
        "encode_decode_median_us": float(np.median(times) / 1e3),
        "encode_decode_mean_us": float(times.mean() / 1e3),
        "encode_decode_p99_us": float(np.percentile(times, 99) / 1e3),
    }


def _timed(fn: Callable[..., Any], into: list[float]) -> Callable[..., Any]:
    pc = time.perf_counter

    def wrapper(*args: Any) -> Any:
        t0 = pc()
        out = fn(*args)
        into.append(pc() - t0)
        return out

    return wrapper


def session(duration_s: float, rt_priority: int | None) -> dict[str, float]:
    from teleoplab.runtime.session import SessionConfig, build_devices, run_session

    env = {**os.environ, "PYTHONPATH": str(SRC)}
    cmd = [sys.executable, "-m", "teleoplab", "device", "emulate"]
    if rt_priority is not None:
        cmd = ["chrt", "-f", str(rt_priority), *cmd]
    emulator = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    try:
        assert emulator.stdout is not None
        port = emulator.stdout.readline().decode().split("port:")[1].strip()
        config = SessionConfig(
            haptic="serial",
            options={"haptic": {"port": port}},
            duration_s=duration_s,
            rt_priority=rt_priority,
        )
        devices = build_devices(config)
        dev: Any = devices.haptic
        reads: list[float] = []
        commands: list[float] = []
        dev.read = _timed(dev.read, reads)
        dev.command = _timed(dev.command, commands)
        links: list[Any] = []

        def on_tick(runtime: Any, t_s: float) -> None:
            if not links:
                links.append(runtime.devices.haptic.link)

        with tempfile.TemporaryDirectory() as tmp:
            result = run_session(config, Path(tmp) / "s.mcap", devices=devices, on_tick=on_tick)
    finally:
        emulator.send_signal(signal.SIGINT)
        _, err = emulator.communicate(timeout=30)
    served = [line for line in err.decode().splitlines() if line.startswith("served")]
    missing = int(served[-1].split("(")[1].split()[0]) if served else -1
    link = links[0]
    rtt = np.array(link.rtt_s)
    io = np.array(reads) + np.array(commands)
    unacked = link.sent - 1 - len(rtt)  # the safe command sent at close is not waited for
    t = result.timing
    return {
        "ticks": float(t["ticks"]),
        "round_trip_p50_ms": float(np.percentile(rtt, 50) * 1e3),
        "round_trip_p99_ms": float(np.percentile(rtt, 99) * 1e3),
        "round_trip_max_ms": float(rtt.max() * 1e3),
        "serial_io_p50_us": float(np.percentile(io, 50) * 1e6),
        "serial_io_p99_us": float(np.percentile(io, 99) * 1e6),
        "serial_io_max_us": float(io.max() * 1e6),
        "commands_sent": float(link.sent),
        "commands_missing_at_device": float(missing),
        "states_missing_at_host": float(link.state_gaps),
        "commands_unacknowledged": float(unacked),
        "crc_errors": float(link.parser.crc_errors),
        "lost_frames": float(max(missing, 0) + link.state_gaps + unacked),
        "haptic_faults": float(sum(k == "haptic_fault" for _, k, _ in result.events)),
        "tick_p99_ms": float(t.get("tick_p99_ms", 0.0)),
        "miss_pct": float(t["miss_pct"]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="session seconds")
    parser.add_argument("--rt-priority", type=int, default=None, help="SCHED_FIFO priority")
    args = parse_args(__doc__.splitlines()[0], parser)
    figures = frame_cost() | session(args.duration, args.rt_priority)
    emit("serial haptic device", figures, TARGETS, as_json=args.json)


if __name__ == "__main__":
    main()
