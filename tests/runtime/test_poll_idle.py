"""A wall-clock loop holds its own core out of halt (a PM QoS resume-latency limit of 0 on that
CPU), or every CPU when it has no core of its own (a 0 µs machine-wide CPU-latency request),
while it runs, and gives it back when it ends, also when its process is killed."""

from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

from teleoplab.runtime.realtime import cpus_held_awake, realtime_process

# each test locks the process's memory or holds CPUs awake: seconds on a busy machine
pytestmark = pytest.mark.slow

QOS = "/dev/cpu_dma_latency"
CPU = sorted(os.sched_getaffinity(0))[-1]
PER_CPU = f"/sys/devices/system/cpu/cpu{CPU}/power/pm_qos_resume_latency_us"
needs_qos = pytest.mark.skipif(
    not os.access(QOS, os.W_OK), reason="needs Linux's PM QoS device, writable (root)"
)
needs_per_cpu = pytest.mark.skipif(
    not os.access(PER_CPU, os.W_OK), reason="needs the CPU's PM QoS setting, writable (root)"
)
SRC = str(Path(__file__).parents[2] / "src")


def _limit_us() -> int:
    """The machine's CPU-latency limit now: the smallest request any process holds."""
    fd = os.open(QOS, os.O_RDONLY)
    try:
        return int(struct.unpack("i", os.read(fd, 4))[0])
    finally:
        os.close(fd)


def _cpu_limit() -> str:
    with open(PER_CPU) as f:
        return f.read().strip()


def _holder(poll_idle: str) -> subprocess.Popen[str]:
    """Another process in a real-time context, told when it holds the CPUs."""
    code = "from teleoplab.runtime.realtime import realtime_process\nimport time\n"
    code += f"with realtime_process(None, poll_idle={poll_idle}):\n"
    code += "    print('held', flush=True)\n    time.sleep(30)"
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": SRC},
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    return proc


def _kill(proc: subprocess.Popen[str]) -> None:
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)


@needs_qos
def test_with_no_core_of_its_own_every_cpu_polls_while_the_loop_runs_and_not_after():
    before = _limit_us()
    with realtime_process(None):
        assert cpus_held_awake() == tuple(sorted(os.sched_getaffinity(0)))
        assert _limit_us() == 0
        with realtime_process(None):  # nested: the outer request is the one held
            assert _limit_us() == 0
        assert _limit_us() == 0 and cpus_held_awake()
    assert not cpus_held_awake()
    assert _limit_us() == before


@needs_qos
def test_it_can_be_left_to_the_lab():
    before = _limit_us()
    with realtime_process(None, poll_idle=False):
        assert not cpus_held_awake()
        assert _limit_us() == before


@needs_qos
def test_a_killed_loop_gives_the_machine_wide_request_back():
    before = _limit_us()
    proc = _holder("True")
    try:
        assert _limit_us() == 0
    finally:
        _kill(proc)
    assert _limit_us() == before


@needs_per_cpu
def test_the_loops_core_alone_polls_while_the_loop_runs_and_not_after():
    before = _cpu_limit()
    assert before != "n/a", "another process holds this CPU awake; run the test alone"
    machine_wide = _limit_us() if os.access(QOS, os.R_OK) else None
    with realtime_process(None, poll_idle=CPU):
        assert cpus_held_awake() == (CPU,)
        assert _cpu_limit() == "n/a"  # 0: no idle state but polling
        if machine_wide is not None:
            assert _limit_us() == machine_wide  # the other CPUs still halt when idle
        with realtime_process(None, poll_idle=CPU):  # nested: the outer one holds it
            assert cpus_held_awake() == (CPU,)
        assert _cpu_limit() == "n/a"
    assert not cpus_held_awake()
    assert _cpu_limit() == before


@needs_per_cpu
def test_a_killed_loop_has_its_cores_setting_put_back_by_its_guardian():
    before = _cpu_limit()
    proc = _holder(str(CPU))
    try:
        assert _cpu_limit() == "n/a"
        with realtime_process(None, poll_idle=CPU):  # the other process's to give back
            assert cpus_held_awake() == (CPU,)
        assert _cpu_limit() == "n/a"
    finally:
        _kill(proc)
    deadline = time.monotonic() + 10
    while _cpu_limit() != before and time.monotonic() < deadline:
        time.sleep(0.02)
    assert _cpu_limit() == before
