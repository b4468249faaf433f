"""A haptic device that reports a ``fault`` is held safe by the loop, and each change is an
event in the session log (the ``serial`` device's faults reach the session this way)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.backends.sim_grasp import SimHapticDevice
from teleoplab.runtime.devices import DeviceState
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.session import SessionConfig, build_devices, run_session

WINDOW_S = (0.3, 0.5)
pytestmark = pytest.mark.slow  # a 0.8 s MuJoCo session


class FaultsForAWhile(SimHapticDevice):
    """The sim device, reporting a fault inside ``WINDOW_S`` (it keeps sending what it is
    asked: holding safe is the loop's job here)."""

    reason = "the test device lost its link"

    def read(self, now_s: float) -> DeviceState:
        self._now_s = now_s
        return super().read(now_s)

    @property
    def fault(self) -> str | None:
        inside = WINDOW_S[0] <= getattr(self, "_now_s", 0.0) < WINDOW_S[1]
        return self.reason if inside else None


def test_the_loop_holds_a_faulting_device_safe_and_logs_it(tmp_path: Path) -> None:
    config = SessionConfig(duration_s=0.8, modalities=("grip",))
    context = BackendContext(period_s=config.period_s, seed=0, duration_s=config.duration_s)
    devices = build_devices(config, context)
    devices.haptic = FaultsForAWhile(context)
    log = tmp_path / "s.mcap"
    run_session(config, log, devices=devices)
    session = read_session(log)
    events = [(round(t, 3), kind, data) for t, kind, data in session.events]
    assert (WINDOW_S[0], "haptic_fault", {"reason": FaultsForAWhile.reason}) in events
    assert (WINDOW_S[1], "haptic_recovered", {"reason": ""}) in events
    sent = session.streams["haptic_command"]
    t = sent.t_s
    inside = (t >= WINDOW_S[0]) & (t < WINDOW_S[1])
    torque = sent.column("torque_nm")
    assert np.all(torque[inside] == 0.0)
    assert np.all(sent.column("thumb_n")[inside] < 0) and np.all(sent.column("index_n")[inside] < 0)
    assert np.any(torque[~inside] != 0.0)  # outside the window the grip feedback is on
