"""The runtime end to end on the sim backends: following, determinism, exact replay, faults."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.errors import ConfigError, FileFormatError
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.devices import HandTracker
from teleoplab.runtime.faults import Faults, FaultyTracker
from teleoplab.runtime.registry import BackendContext, create_device, register_backend
from teleoplab.runtime.replay import _compare, replay_log
from teleoplab.runtime.session import SessionConfig, build_devices, run_session


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("rt") / "sim.mcap"
    run_session(SessionConfig(duration_s=3.0, metadata={"subject": "sim01"}), path)
    return path


def test_the_robot_follows_the_mapped_hand(sim_log: Path):
    s = read_session(sim_log)
    assert s.complete and s.metadata["subject"] == "sim01"
    assert s.metadata["mapping"]["model"] == "variable-similarity"
    hand, state = s.streams["hand"], s.streams["robot_hand"]
    assert len(hand) == 360 and len(state) == 3000  # 120 Hz samples, 1 kHz ticks
    mapped = hand.values[:, 4:6]
    at = np.searchsorted(state.t_s, hand.t_s + 0.15)  # the arm lags its PD by ~50-100 ms
    ok = at < len(state)
    err = np.hypot(*(state.values[at[ok], :2] - mapped[ok]).T)
    assert np.median(err[60:]) < 0.02  # after the first 0.5 s the arm tracks within 2 cm
    timing = s.streams["timing"]
    assert timing.fields[:2] == ("lateness_s", "tick_s") and len(timing) == 3000
    assert s.metadata["timing"]["ticks"] == 3000.0


def test_runs_are_deterministic_and_replays_reproduce_bit_for_bit(sim_log: Path, tmp_path):
    report = replay_log(sim_log, tmp_path / "replay.mcap")
    assert report.reproduced, report.comparisons
    assert {c.name for c in report.comparisons} == {
        "robot_command",
        "gripper_command",
        "haptic_command",
    }
    # The comparison can fail: a run with another seed differs.
    other = tmp_path / "seed1.mcap"
    run_session(SessionConfig(duration_s=3.0, seed=1), other)
    cmp = _compare(read_session(sim_log), read_session(other), "robot_command")
    assert cmp.mismatched > 2000 and cmp.max_abs_diff > 0.01


def test_dropout_puts_the_device_in_its_safe_state_and_stops_the_robot(tmp_path):
    config = SessionConfig(duration_s=1.5)
    devices = build_devices(config)
    devices.tracker = FaultyTracker(devices.tracker, Faults(dropout=[(0.5, 9.0)]))
    run_session(config, tmp_path / "drop.mcap", devices=devices)
    s = read_session(tmp_path / "drop.mcap")
    cmd, hc = s.streams["robot_command"], s.streams["haptic_command"]
    state = cmd.column("state")
    t_stop = cmd.t_s[np.flatnonzero(state == 2)[0]]
    last_sample = s.streams["hand"].t_s[-1]
    assert t_stop - last_sample == pytest.approx(0.100, abs=0.002)
    safe = hc.t_s >= t_stop
    assert np.all(hc.column("torque_nm")[safe] == 0.0)
    assert np.all(hc.column("thumb_n")[safe] < 0) and np.all(hc.column("index_n")[safe] < 0)
    xy = cmd.values[:, :2]
    assert np.all(xy[cmd.t_s > t_stop + 0.25] == xy[-1])  # stopped after the ramp
    assert [e.kind for e in s.events if e.kind.startswith("dropout")] == [
        "dropout_hold",
        "dropout_stop",
    ]


def test_clutch_after_a_dropout_resumes_and_the_replay_reapplies_it(tmp_path):
    config = SessionConfig(duration_s=1.2)
    devices = build_devices(config)
    devices.tracker = FaultyTracker(devices.tracker, Faults(dropout=[(0.3, 0.5)]))

    def operator(runtime, t_s):
        if round(t_s * 1000) in (800, 850):
            runtime.clutch(round(t_s * 1000) == 800)

    run_session(config, tmp_path / "c.mcap", devices=devices, on_tick=operator)
    s = read_session(tmp_path / "c.mcap")
    state = s.streams["robot_command"].column("state")
    t = s.streams["robot_command"].t_s
    assert state[t < 0.3].max() == 0 and state[(t > 0.7) & (t < 0.8)].min() == 3
    assert state[t > 0.9].max() == 0  # running again after the re-latch
    assert [e.data["input"] for e in s.events if e.kind == "input"] == ["clutch", "clutch"]
    assert replay_log(tmp_path / "c.mcap", tmp_path / "r.mcap").reproduced


def test_nan_and_jumps_are_rejected_in_a_full_run(tmp_path):
    config = SessionConfig(duration_s=1.0)
    devices = build_devices(config)
    devices.tracker = FaultyTracker(devices.tracker, Faults(nan=[(0.3, 0.35)], jump=[(0.6, 0.62)]))
    run_session(config, tmp_path / "nan.mcap", devices=devices)
    s = read_session(tmp_path / "nan.mcap")
    reasons = [e.data["reason"] for e in s.events if e.kind == "rejected_sample"]
    assert reasons.count("nan") == 6 and reasons.count("jump") == 3
    assert np.isfinite(s.streams["robot_command"].values).all()
    assert np.isnan(s.streams["hand"].column("x_m")).sum() == 6  # logged as received


@pytest.mark.slow
def test_a_stalled_tracker_trips_the_watchdog_in_real_time(tmp_path):
    config = SessionConfig(duration_s=0.6, clock="wall", gripper="none", haptic="none")
    devices = build_devices(config)
    devices.tracker = FaultyTracker(devices.tracker, Faults(stall=[(0.3, 0.31)], stall_s=0.12))
    result = run_session(config, tmp_path / "stall.mcap", devices=devices)
    s = read_session(tmp_path / "stall.mcap")
    # The stall is seen by the watchdog thread and by the next tick's lateness (on a loaded
    # machine either may also fire earlier; the stall's own trip must be there).
    trips = [
        e
        for e in s.events
        if e.kind == "input" and e.data["input"] == "estop" and 0.29 <= e.t_s <= 0.5
    ]
    assert trips and {e.data["reason"] for e in trips} <= {"watchdog", "loop stalled"}
    cmd = s.streams["robot_command"]
    assert np.all(cmd.column("state")[cmd.t_s > trips[0].t_s] == 5)
    assert result.timing["deadline_misses"] >= 1


def test_registry_finds_backends_by_name_and_accepts_new_ones():
    with pytest.raises(ConfigError, match=r"available: .*'lsl'.*'replay'.*'sim'"):
        create_device("tracker", "vicon", BackendContext())

    class StillHand(HandTracker):
        def __init__(self, context, *, x_m=0.1):
            super().__init__()
            self.x_m = x_m

        def read(self, now_s):
            from teleoplab.runtime.devices import HandSample

            return HandSample(now_s, self.x_m, 0.4)

    register_backend("tracker", "still", StillHand)
    device = create_device("tracker", "still", BackendContext(), x_m=0.2)
    with device:
        assert device.read(0.0).x_m == 0.2
    with pytest.raises(ConfigError, match="unknown device kind"):
        register_backend("camera", "x", StillHand)


def test_a_replay_without_out_leaves_nothing_in_the_temp_folder(sim_log, tmp_path, monkeypatch):
    import tempfile

    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    report = replay_log(sim_log)
    assert report.reproduced and report.replayed is None
    assert list(scratch.iterdir()) == []  # no full-size copy of the log left behind


def test_replay_needs_a_runtime_log(tmp_path):
    from teleoplab.io.sessionlog import SessionLogWriter

    with SessionLogWriter(tmp_path / "x.mcap", {"subject": "s"}):
        pass
    with pytest.raises(FileFormatError, match="not a runtime session log"):
        replay_log(tmp_path / "x.mcap")


def test_backend_options_reach_the_devices(tmp_path):
    config = SessionConfig(
        duration_s=0.5,
        gripper="none",
        haptic="none",
        options={"tracker": {"motion": "reaches", "span_m": 0.1}, "robot": {"engine": "analytic"}},
    )
    run_session(config, tmp_path / "o.mcap")
    s = read_session(tmp_path / "o.mcap")
    assert s.metadata["configuration"]["options"]["robot"] == {"engine": "analytic"}
    assert "haptic_command" not in s.streams or len(s.streams["haptic_command"]) == 0
    hand = s.streams["hand"].values[:, :2]
    assert np.allclose(hand[0], (0.05, 0.40))  # the reaches start at their centre
    with pytest.raises(ConfigError, match="engine"):
        run_session(
            SessionConfig(duration_s=0.1, options={"robot": {"engine": "ode"}}), tmp_path / "x.mcap"
        )
