"""The device's own logic (the firmware's, run by the emulator): limits of §4.2.2 whatever
the host sends, the watchdog on host silence, sequencing, the handshake and latched faults."""

from __future__ import annotations

import pytest

from teleoplab.haptics.device import PAPER_DEVICE
from teleoplab.runtime.backends.limits import COIL_PEAK_N as LIMITS_COIL_PEAK_N
from teleoplab.runtime.backends.limits import DEVICE_TORQUE_NM
from teleoplab.runtime.serial_link.firmware import TICK_US, DeviceFirmware, Outputs
from teleoplab.runtime.serial_link.protocol import (
    COIL_CONTINUOUS_N,
    COIL_PEAK_N,
    COUNTS_PER_REV,
    MOTOR_CONTINUOUS_NM,
    PROTOCOL_VERSION,
    RETRACT_FORCE_N,
    Command,
    Frame,
    Hello,
    HelloAck,
    Release,
    Status,
    to_wire_force,
    to_wire_torque,
)

SAFE = Outputs(0.0, -RETRACT_FORCE_N, -RETRACT_FORCE_N)


def armed(version: int = PROTOCOL_VERSION) -> DeviceFirmware:
    fw = DeviceFirmware()
    ack = fw.on_frame(Frame(0, Hello(version)), 0)
    assert isinstance(ack, HelloAck) and ack.version == PROTOCOL_VERSION
    return fw


def send(
    fw: DeviceFirmware,
    seq: int,
    now_us: int,
    torque_nm: float,
    thumb_n: float,
    index_n: float,
    watchdog_ms: int = 20,
) -> None:
    cmd = Command(
        to_wire_torque(torque_nm), to_wire_force(thumb_n), to_wire_force(index_n), watchdog_ms
    )
    fw.on_frame(Frame(seq, cmd), now_us)


def test_the_protocol_limits_are_the_paper_devices() -> None:
    assert (
        PAPER_DEVICE.motor_continuous_torque_nm,
        PAPER_DEVICE.coil_peak_force_n,
        PAPER_DEVICE.coil_continuous_force_n,
        PAPER_DEVICE.counts_per_output_rev,
    ) == (MOTOR_CONTINUOUS_NM, COIL_PEAK_N, COIL_CONTINUOUS_N, COUNTS_PER_REV)
    assert (MOTOR_CONTINUOUS_NM, COIL_PEAK_N) == (DEVICE_TORQUE_NM, LIMITS_COIL_PEAK_N)


def test_an_in_range_command_is_applied_as_sent() -> None:
    fw = armed()
    send(fw, 1, 0, 0.1, 2.0, -1.0)
    assert fw.out == Outputs(0.1, 2.0, -1.0)
    assert fw.state(0, 42).ack_seq == 1 and fw.state(0, 42).encoder_counts == 42


def test_torque_and_coil_peaks_are_clipped_and_flagged() -> None:
    fw = armed()
    send(fw, 1, 0, 3.0, -30.0, 30.0)
    assert fw.out == Outputs(MOTOR_CONTINUOUS_NM, -COIL_PEAK_N, COIL_PEAK_N)
    flags = Status(fw.state(0, 0).status)
    assert Status.MOTOR_CLIPPED in flags and Status.THUMB_CLIPPED in flags
    assert Status.INDEX_CLIPPED in flags


def test_a_sustained_peak_settles_at_the_continuous_force() -> None:
    """6.7 N asked for 8 s: the coil gives 6.7 N at first and 2.7 N in the end (I²t)."""
    fw = armed()
    forces = []
    for k in range(8_000):
        now = k * TICK_US
        send(fw, k + 1, now, 0.0, COIL_PEAK_N, COIL_PEAK_N)
        fw.tick(now)
        forces.append(fw.out.index_n)
    assert forces[0] == COIL_PEAK_N
    assert forces[-1] == pytest.approx(COIL_CONTINUOUS_N, abs=1e-6)


def test_host_silence_makes_the_device_safe_within_the_deadline_and_a_tick() -> None:
    fw = armed()
    send(fw, 1, 0, 0.2, 3.0, 3.0, watchdog_ms=20)
    fw.tick(20 * TICK_US)  # at the deadline: still commanded
    assert fw.out == Outputs(0.2, 3.0, 3.0)
    fw.tick(21 * TICK_US)  # the first tick past it: safe
    assert fw.out == SAFE and Status.WATCHDOG in Status(fw.state(0, 0).status)
    send(fw, 2, 22 * TICK_US, 0.1, 0.0, 0.0)  # a new command resumes
    assert fw.out == Outputs(0.1, 0.0, 0.0)


def test_the_deadline_cannot_exceed_100_ms() -> None:
    fw = armed()
    send(fw, 1, 0, 0.2, 0.0, 0.0, watchdog_ms=60_000)
    fw.tick(101 * TICK_US)
    assert fw.out == SAFE


def test_an_old_or_repeated_command_is_dropped_and_flagged() -> None:
    fw = armed()
    send(fw, 10, 0, 0.1, 0.0, 0.0)
    send(fw, 9, 0, 0.3, 0.0, 0.0)
    send(fw, 10, 0, 0.3, 0.0, 0.0)
    assert fw.out.torque_nm == 0.1
    assert Status.RX_OUT_OF_ORDER in Status(fw.state(0, 0).status)
    assert Status.RX_OUT_OF_ORDER not in Status(fw.state(0, 0).status)  # reported once


def test_a_host_of_another_version_is_refused_and_the_device_stays_safe() -> None:
    fw = DeviceFirmware()
    ack = fw.on_frame(Frame(0, Hello(PROTOCOL_VERSION + 1)), 0)
    assert isinstance(ack, HelloAck) and ack.version == PROTOCOL_VERSION
    send(fw, 1, 0, 0.2, 5.0, 5.0)
    flags = Status(fw.state(0, 0).status)
    assert Status.FAULT_VERSION in flags and Status.ARMED not in flags
    assert fw.out == SAFE


def test_commands_before_the_handshake_and_after_release_are_ignored() -> None:
    fw = DeviceFirmware()
    send(fw, 1, 0, 0.2, 5.0, 5.0)
    assert fw.out == SAFE
    fw = armed()
    send(fw, 1, 0, 0.2, 5.0, 5.0)
    fw.on_frame(Frame(2, Release()), 0)
    send(fw, 3, 0, 0.2, 5.0, 5.0)
    assert fw.out == SAFE and not fw.session


def test_a_hardware_fault_latches_until_the_next_handshake() -> None:
    fw = armed()
    send(fw, 1, 0, 0.2, 1.0, 1.0)
    fw.inject_fault(Status.FAULT_ENCODER)
    send(fw, 2, 0, 0.2, 1.0, 1.0)
    fw.tick(TICK_US)
    assert fw.out == SAFE and Status.FAULT_ENCODER in Status(fw.state(0, 0).status)
    fw.on_frame(Frame(3, Hello()), 0)
    send(fw, 1, 0, 0.2, 1.0, 1.0)
    assert fw.out == Outputs(0.2, 1.0, 1.0)
