"""Faults of the serial device, each injected through the emulator (the bytes a real device
would send): the backend holds the device safe, says why in ``fault``, and recovers where the
fault is transient; the session logs each change and the command line says it."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.errors import DeviceError
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.backends.serial_device import SerialHapticDevice
from teleoplab.runtime.clock import WallClock
from teleoplab.runtime.devices import HapticCommand, safe_haptic_command
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.serial_link.emulator import DeviceEmulator
from teleoplab.runtime.serial_link.protocol import PROTOCOL_VERSION, Status

PUSH = HapticCommand(0.1, 2.0, 2.0)  # feedback the renderer asks for
SAFE = safe_haptic_command()
WAIT_S = 10.0  # the most a condition may take on a loaded machine (outcomes, not timings)


@pytest.fixture
def emulator() -> Iterator[DeviceEmulator]:
    with DeviceEmulator() as emu:
        yield emu


@pytest.fixture
def device(emulator: DeviceEmulator) -> Iterator[SerialHapticDevice]:
    dev = SerialHapticDevice(BackendContext(), port=emulator.port)
    clock = WallClock(spin_s=0.0)
    with dev:
        clock.start()
        dev.on_start(clock)
        yield dev


def tick_until(dev: SerialHapticDevice, done: Callable[[HapticCommand], bool]) -> HapticCommand:
    """Tick (read, command PUSH) about every millisecond until ``done(sent)``."""
    end = time.monotonic() + WAIT_S
    while time.monotonic() < end:
        now = time.monotonic()
        dev.read(now)
        sent = dev.command(PUSH, now)
        if done(sent):
            return sent
        time.sleep(1e-3)
    raise AssertionError(f"not reached in {WAIT_S} s; fault: {dev.fault}")


def healthy(dev: SerialHapticDevice) -> None:
    tick_until(dev, lambda sent: sent == PUSH and dev.read(time.monotonic()).valid)
    assert dev.fault is None


def test_a_healthy_link_sends_what_the_renderer_asks(device: SerialHapticDevice) -> None:
    healthy(device)
    assert device.read(time.monotonic()).valid


def test_unplugged_mid_session_holds_safe_and_says_so(
    device: SerialHapticDevice, emulator: DeviceEmulator
) -> None:
    healthy(device)
    emulator.unplug()
    assert tick_until(device, lambda sent: sent == SAFE) == SAFE
    assert device.fault is not None and "unplugged" in device.fault
    assert not device.read(time.monotonic()).valid
    device.close()  # closing a lost port is quiet
    assert device.last_command == SAFE


def test_a_burst_of_crc_errors_holds_safe_then_recovers(
    device: SerialHapticDevice, emulator: DeviceEmulator
) -> None:
    healthy(device)
    emulator.corrupt(400)  # ~0.2-0.4 s of frames, all bad
    link = device.link
    assert link is not None
    tick_until(device, lambda sent: sent == SAFE and link.parser.crc_errors >= 100)
    assert device.fault is not None and "no good state" in device.fault
    healthy(device)


def test_a_single_bad_frame_is_dropped_without_a_fault(
    device: SerialHapticDevice, emulator: DeviceEmulator
) -> None:
    healthy(device)
    emulator.corrupt(1)
    link = device.link
    assert link is not None
    tick_until(device, lambda sent: link.parser.crc_errors >= 1 and link.states > 50)
    assert device.fault is None


def test_stale_out_of_order_frames_are_dropped_and_hold_safe(
    device: SerialHapticDevice, emulator: DeviceEmulator
) -> None:
    healthy(device)
    emulator.reorder(400)  # every STATE numbered 1000 behind: old news
    link = device.link
    assert link is not None
    tick_until(device, lambda sent: sent == SAFE and link.out_of_order >= 50)
    assert device.fault is not None and "out-of-order" in device.fault
    healthy(device)


def test_a_silent_device_holds_safe(device: SerialHapticDevice, emulator: DeviceEmulator) -> None:
    healthy(device)
    emulator.mute(0.5)
    tick_until(device, lambda sent: sent == SAFE)
    healthy(device)


def test_a_fault_bit_holds_safe_and_names_the_fault(
    device: SerialHapticDevice, emulator: DeviceEmulator
) -> None:
    healthy(device)
    emulator.inject_fault(Status.FAULT_OVERCURRENT)
    tick_until(device, lambda sent: sent == SAFE)
    assert device.fault is not None and "FAULT_OVERCURRENT" in device.fault
    assert emulator.firmware.out.torque_nm == 0.0  # the device holds itself safe too


def test_a_device_of_another_protocol_version_is_refused_at_connect() -> None:
    with DeviceEmulator(version=PROTOCOL_VERSION + 1) as emu:
        dev = SerialHapticDevice(BackendContext(), port=emu.port)
        with pytest.raises(DeviceError, match=r"speaks protocol version 2; this teleoplab"):
            dev.connect()
        assert not dev.connected
        assert Status.ARMED not in emu.firmware.status and emu.firmware.out.torque_nm == 0.0


def test_no_port_and_a_wrong_port_say_what_to_do() -> None:
    with pytest.raises(DeviceError, match="--port PORT"):
        SerialHapticDevice(BackendContext()).connect()
    with pytest.raises(DeviceError, match="cannot open the serial device"):
        SerialHapticDevice(BackendContext(), port="/dev/does-not-exist").connect()


@pytest.mark.slow
def test_a_session_logs_the_fault_and_the_command_line_says_it(
    tmp_path: Path, emulator: DeviceEmulator
) -> None:
    """`teleoplab run --haptic-device serial --port PORT` against the emulator; the device
    is unplugged after 100 commands: the run ends normally, the log has the event, the
    command line says it."""
    import threading

    def unplug_later() -> None:
        end = time.monotonic() + 60.0
        while emulator.firmware.commands < 100 and time.monotonic() < end:
            time.sleep(0.01)
        emulator.unplug()

    threading.Thread(target=unplug_later, daemon=True).start()
    log = tmp_path / "s.mcap"
    args = ["run", "--haptic-device", "serial", "--port", emulator.port, "--log", str(log)]
    result = CliRunner().invoke(app, [*args, "--duration", "3"])
    assert result.exit_code == 0, result.output
    assert "haptic device held safe" in result.output and "unplugged" in result.output
    events = [(kind, data) for _, kind, data in read_session(log).events]
    assert any(k == "haptic_fault" and "unplugged" in d["reason"] for k, d in events)


@pytest.mark.slow
def test_the_command_line_refuses_a_device_of_another_version(tmp_path: Path) -> None:
    with DeviceEmulator(version=PROTOCOL_VERSION + 1) as emu:
        args = ["run", "--haptic-device", "serial", "--port", emu.port]
        result = CliRunner().invoke(app, [*args, "--log", str(tmp_path / "s.mcap")])
    assert result.exit_code == 2
    assert "error: the device on" in result.output and "protocol version 2" in result.output
