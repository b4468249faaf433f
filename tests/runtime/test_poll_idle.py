"""A wall-clock loop holds the CPUs out of halt (a 0 µs PM QoS CPU-latency request) while it
runs, and gives the request back when it ends, also when its process is killed."""

from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from teleoplab.runtime.realtime import cpus_held_awake, realtime_process

QOS = "/dev/cpu_dma_latency"
pytestmark = pytest.mark.skipif(
    not os.access(QOS, os.W_OK), reason="needs Linux's PM QoS device, writable (root)"
)


def _limit_us() -> int:
    """The machine's CPU-latency limit now: the smallest request any process holds."""
    fd = os.open(QOS, os.O_RDONLY)
    try:
        return int(struct.unpack("i", os.read(fd, 4))[0])
    finally:
        os.close(fd)


def test_the_cpus_poll_while_the_loop_runs_and_not_after():
    before = _limit_us()
    with realtime_process(None):
        assert cpus_held_awake()
        assert _limit_us() == 0
        with realtime_process(None):  # nested: the outer request is the one held
            assert _limit_us() == 0
        assert _limit_us() == 0 and cpus_held_awake()
    assert not cpus_held_awake()
    assert _limit_us() == before


def test_it_can_be_left_to_the_lab():
    before = _limit_us()
    with realtime_process(None, poll_idle=False):
        assert not cpus_held_awake()
        assert _limit_us() == before


def test_a_killed_loop_gives_the_request_back():
    before = _limit_us()
    holder = "from teleoplab.runtime.realtime import realtime_process\nimport time\n"
    holder += "with realtime_process(None):\n    print('held', flush=True)\n    time.sleep(30)"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-c", holder], stdout=subprocess.PIPE, text=True, env=env
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
        assert _limit_us() == 0
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    assert _limit_us() == before
