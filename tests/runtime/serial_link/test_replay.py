"""A session recorded with the serial device replays bit for bit: its wire's quantisation
and its fault (held safe from the tick that saw it) are played back by the replay device."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.replay import replay_log
from teleoplab.runtime.serial_link.emulator import DeviceEmulator
from teleoplab.runtime.serial_link.protocol import Status
from teleoplab.runtime.session import SessionConfig, run_session

pytestmark = pytest.mark.slow


def test_a_serial_session_with_a_fault_replays_exactly(tmp_path: Path) -> None:
    log = tmp_path / "serial.mcap"
    with DeviceEmulator() as emulator:

        def fault_at_half_a_second(runtime: object, t_s: float) -> None:
            if t_s >= 0.5 and not emulator.firmware.status & Status.FAULT_ENCODER:
                emulator.inject_fault(Status.FAULT_ENCODER)

        config = SessionConfig(
            haptic="serial", options={"haptic": {"port": emulator.port}}, duration_s=1.0
        )
        run_session(config, log, on_tick=fault_at_half_a_second)
    session = read_session(log)
    assert "haptic_fault" in [kind for _, kind, _ in session.events]
    sent = session.streams["haptic_command"]
    thumb_mn = sent.column("thumb_n") * 1e3
    assert (thumb_mn != -1000).any()  # feedback was on: vibration rides on the retraction
    assert (abs(thumb_mn - thumb_mn.round()) < 1e-6).all()  # in the wire's mN
    report = replay_log(log, tmp_path / "replay.mcap")
    assert report.reproduced, [
        (c.name, c.mismatched, c.first_mismatch_t_s) for c in report.comparisons
    ]
