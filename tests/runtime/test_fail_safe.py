"""Issue 15: any exception inside a tick ends in the safe stop (hold -> ramp -> stopped), logged
and reported with its reason; the failure is injected into the configured session."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.errors import SafeStopError
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.safety import SafetyState
from teleoplab.runtime.session import SessionConfig, run_session

FAIL_AT_S = 0.4


def _failing(runtime, t_s):
    if t_s >= FAIL_AT_S:
        raise ValueError("an answer with NaN reached the tick")


def test_an_exception_in_a_tick_ramps_the_robot_to_a_stop_and_says_why(tmp_path):
    path = tmp_path / "fail.mcap"
    with pytest.raises(SafeStopError, match=r"stopped safely .* ValueError: an answer") as caught:
        run_session(SessionConfig(duration_s=1.0), path, on_tick=_failing)
    fault = caught.value
    assert fault.reason == "ValueError: an answer with NaN reached the tick"
    assert fault.result.fault == fault.reason
    assert 400 < fault.result.ticks < 700  # stopped within the 200 ms ramp, not run to 1 s
    s = read_session(path)
    assert s.complete and s.metadata["fault"] == fault.reason
    kinds = [e.kind for e in s.events]
    assert kinds[-3:] == ["fault_stop", "tick_failed", "stopped"]
    cmd = s.streams["robot_command"]
    state = cmd.column("state")
    after = cmd.t_s > FAIL_AT_S
    assert state[-1] == SafetyState.STOPPED
    assert set(state[after]) <= {SafetyState.STOPPING, SafetyState.STOPPED}
    speed = np.hypot(*np.diff(cmd.values[:, :2], axis=0).T) / 1e-3
    moving = speed[np.flatnonzero(after)[0] - 1]
    assert moving > 0.01  # the robot was moving when the tick failed
    ramp = speed[np.flatnonzero(after)[0] :]
    assert np.all(np.diff(ramp) <= 1e-9) and ramp[-1] == 0.0  # slowed, never sped up
    hc = s.streams["haptic_command"]
    assert np.all(hc.column("torque_nm")[hc.t_s > FAIL_AT_S] == 0.0)  # the device safe
