"""LSL: a 120 Hz hand stream from another process on this machine drives the runtime."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from teleoplab.runtime.lsl_config import LSL_API_CFG

os.environ.setdefault("LSLAPICFG", str(LSL_API_CFG))  # before pylsl is ever imported
pylsl = pytest.importorskip("pylsl")

from teleoplab.io.sessionlog import read_session  # noqa: E402
from teleoplab.runtime.backends.sim import SimHandTracker  # noqa: E402
from teleoplab.runtime.registry import BackendContext  # noqa: E402
from teleoplab.runtime.replay import replay_log  # noqa: E402
from teleoplab.runtime.session import SessionConfig, build_devices, run_session  # noqa: E402

pytestmark = pytest.mark.lsl
SRC = Path(__file__).parents[2] / "src"


@pytest.mark.slow
def test_the_runtime_follows_a_120_hz_stream_from_another_process(tmp_path: Path):
    name = f"teleoplab_test_hand_{os.getpid()}"
    env = {**os.environ, "PYTHONPATH": str(SRC), "LSLAPICFG": str(LSL_API_CFG)}
    # As root (here and in CI) both sides run as a lab runs them: the publisher (a mocap PC's
    # stand-in) under SCHED_FIFO off the loop's core, so the other processes of a loaded
    # machine cannot starve it into bursts; the loop under SCHED_FIFO on its own core.
    root = os.geteuid() == 0
    cpus = sorted(os.sched_getaffinity(0))
    publisher = subprocess.Popen(
        [sys.executable, "-m", "teleoplab.runtime.lsl_source", "--name", name, "--duration", "8"]
        + (["--rt-priority", "40"] if root else []),
        env=env,
        stdout=subprocess.PIPE,
        text=True,
        preexec_fn=(lambda: os.sched_setaffinity(0, cpus[:-1])) if len(cpus) > 1 else None,
    )
    try:
        assert publisher.stdout is not None and "streaming" in publisher.stdout.readline()
        config = SessionConfig(
            tracker="lsl",
            clock="wall",
            duration_s=2.0,
            publish_lsl=True,
            rt_priority=50 if root else None,
            # the publisher says "streaming" before its imports and outlet: on a loaded
            # machine that can take seconds (resolving returns as soon as it is found)
            options={"tracker": {"name": name, "resolve_timeout_s": 30.0}},
        )
        devices = build_devices(config)
        result = run_session(config, tmp_path / "lsl.mcap", devices=devices)
    finally:
        publisher.kill()
        publisher.wait(timeout=5)

    s = read_session(tmp_path / "lsl.mcap")
    hand = s.streams["hand"]
    # ~240 samples at 120 Hz in 2 s; under load a late tick may find two and use the newest.
    assert devices.tracker.received >= 200 and len(hand) >= 100
    # Every sample is exactly one the publisher's operator produced (double64 end to end).
    operator = SimHandTracker(BackendContext(seed=0))
    sent = {operator.position(n / 120.0) for n in range(8 * 120)}
    assert all((x, y) in sent for x, y in hand.values[:, :2])
    # Samples arrive in order, ~8.3 ms apart, and are used within a tick or two.
    gaps = np.diff(hand.column("source_t_s"))
    assert np.median(gaps) == pytest.approx(1 / 120, rel=0.05)
    assert np.percentile(result.e2e_latency_s, 50) < 0.005
    # The robot follows the mapped hand (the PD lags ~0.1 s) until the safety supervisor stops
    # it, if it did: the watchdog e-stops a loop the machine stalled for 50 ms (this VM's host
    # does, now and then), a publisher starved for 100 ms is a dropout; the robot rightly
    # freezes then, and only the time before it can show the following.
    stops = [e.t_s for e in s.events if e.kind in ("estop", "dropout_stop")]
    until = min(stops, default=np.inf)
    state = s.streams["robot_hand"]
    at = np.searchsorted(state.t_s, hand.t_s + 0.15)
    ok = (at < len(state)) & (hand.t_s > 0.5) & (hand.t_s + 0.15 < until)
    if ok.sum() < 60:  # stopped early: then the stop must be the supervisor's answer to a fault
        stalled_ms = max(result.timing["longest_stall_ms"], result.timing["tick_max_ms"])
        assert stalled_ms >= 45 or "dropout_stop" in _kinds(s), s.events
        frozen = s.streams["robot_command"].values[s.streams["robot_command"].t_s > until + 0.3]
        assert np.ptp(frozen[:, :2], axis=0).max() < 1e-9  # and the command froze
    else:
        err = np.hypot(*(state.values[at[ok], :2] - hand.values[ok, 4:6]).T)
        assert np.median(err) < 0.03
    assert s.metadata["e2e_latency_ms"]["p50"] < 5.0
    # The real-time session replays exactly in simulated time (ticks, inputs, commands).
    assert replay_log(tmp_path / "lsl.mcap", tmp_path / "replay.mcap").reproduced


def _kinds(session: object) -> set[str]:
    return {e.kind for e in session.events}  # type: ignore[attr-defined]
