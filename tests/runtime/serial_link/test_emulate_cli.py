"""``teleoplab device emulate`` prints the port to open and serves the protocol there."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from teleoplab.runtime.backends.serial_device import SerialHapticDevice
from teleoplab.runtime.devices import HapticCommand
from teleoplab.runtime.registry import BackendContext

SRC = Path(__file__).resolve().parents[3] / "src"
pytestmark = pytest.mark.slow


def test_the_emulator_prints_its_port_and_serves_a_session() -> None:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    cmd = [sys.executable, "-m", "teleoplab", "device", "emulate", "--duration", "20"]
    emulator = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    try:
        assert emulator.stdout is not None
        line = emulator.stdout.readline().decode()
        assert line.startswith("port: /dev/")
        device = SerialHapticDevice(BackendContext(), port=line.split()[1])
        with device:
            for _ in range(200):
                now = time.monotonic()
                device.read(now)
                device.command(HapticCommand(0.05, 1.0, -1.0), now)
                time.sleep(1e-3)
            reading = device.read(time.monotonic())
            assert device.fault is None and reading.valid
            assert isinstance(reading.encoder_counts, int)
    finally:
        emulator.terminate()
        _, err = emulator.communicate(timeout=30)
    assert emulator.returncode is not None
    assert b"teleoplab run --haptic-device serial --port" in err
