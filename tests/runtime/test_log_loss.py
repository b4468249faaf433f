"""Issue 15: the session log lost in a wall-clock run (its process killed, its disk full):
the robot stops safely at once, or with ``on_log_loss="continue"`` the run goes on with a
loud warning; the reason is said wherever it still can be."""

from __future__ import annotations

import os
import resource
import signal

import pytest

from teleoplab.errors import SafeStopError
from teleoplab.runtime.session import SessionConfig, run_session

LOSE_AT_S = 0.3
DURATION_S = 1.5


def _config(**kw):
    return SessionConfig(duration_s=DURATION_S, clock="wall", gripper="none", haptic="none", **kw)


def _at(t0_s, act):
    done = []

    def on_tick(runtime, t_s):
        if t_s >= t0_s and not done:
            done.append(t_s)
            act(runtime.recorder.log)

    return on_tick


def _kill(log):
    os.kill(log._proc.pid, signal.SIGKILL)


def _fill_disk(log):
    """The child may write ~nothing more: RLIMIT_FSIZE is what a full disk looks like to it."""
    size = log.path.stat().st_size
    resource.prlimit(log._proc.pid, resource.RLIMIT_FSIZE, (size + 1, size + 1))


def _ticks_of_the_schedule(result):
    """Ticks run and ticks skipped on a busy machine: how far the run got."""
    return result.timing["ticks"] + result.timing.get("skipped_ticks", 0)


def _stopped_early(result):
    kinds = [k for _, k, _ in result.events]
    if "estop" in kinds:  # a loaded machine stalled the loop into the watchdog's e-stop first
        assert kinds[-2:] == ["fault", "tick_failed"]
    else:
        assert "fault_stop" in kinds and kinds[-1] == "stopped"
    assert _ticks_of_the_schedule(result) < 0.8 * DURATION_S * 1000  # not driven to the end


def test_a_killed_log_process_stops_the_robot_at_once(tmp_path):
    with pytest.raises(SafeStopError, match=r"session-log process .* died") as caught:
        run_session(_config(), tmp_path / "k.mcap", on_tick=_at(LOSE_AT_S, _kill))
    _stopped_early(caught.value.result)


def test_a_full_disk_stops_the_robot_and_names_the_error(tmp_path):
    with pytest.raises(SafeStopError, match=r"File too large") as caught:
        run_session(_config(), tmp_path / "f.mcap", on_tick=_at(LOSE_AT_S, _fill_disk))
    _stopped_early(caught.value.result)


def test_continue_runs_to_the_end_unlogged_with_a_loud_warning(tmp_path, capsys):
    config = _config(on_log_loss="continue")
    result = run_session(config, tmp_path / "c.mcap", on_tick=_at(LOSE_AT_S, _kill))
    assert "died" in result.log_lost and not result.fault
    assert "CONTINUES UNLOGGED" in capsys.readouterr().err
    assert _ticks_of_the_schedule(result) > 0.95 * DURATION_S * 1000  # to the end
    assert "log_lost" in [k for _, k, _ in result.events]
