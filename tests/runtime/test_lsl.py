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


def test_the_runtime_follows_a_120_hz_stream_from_another_process(tmp_path: Path):
    name = f"teleoplab_test_hand_{os.getpid()}"
    env = {**os.environ, "PYTHONPATH": str(SRC), "LSLAPICFG": str(LSL_API_CFG)}
    publisher = subprocess.Popen(
        [sys.executable, "-m", "teleoplab.runtime.lsl_source", "--name", name, "--duration", "8"],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert publisher.stdout is not None and "streaming" in publisher.stdout.readline()
        config = SessionConfig(
            tracker="lsl",
            clock="wall",
            duration_s=2.0,
            publish_lsl=True,
            rt_priority=50 if os.geteuid() == 0 else None,  # as a lab runs it (root here, in CI)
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
    # The robot follows the mapped hand (the PD lags ~0.1 s) until the watchdog e-stops a loop
    # the loaded machine stalled for 50 ms, if it did (the robot rightly freezes then).
    estops = [e.t_s for e in s.events if e.kind == "estop"]
    until = min(estops, default=np.inf)
    state = s.streams["robot_hand"]
    at = np.searchsorted(state.t_s, hand.t_s + 0.15)
    ok = (at < len(state)) & (hand.t_s > 0.5) & (hand.t_s + 0.15 < until)
    assert ok.sum() >= 60, f"e-stopped at {until} s: too little to compare"
    err = np.hypot(*(state.values[at[ok], :2] - hand.values[ok, 4:6]).T)
    assert np.median(err) < 0.03
    assert s.metadata["e2e_latency_ms"]["p50"] < 5.0
    # The real-time session replays exactly in simulated time (ticks, inputs, commands).
    assert replay_log(tmp_path / "lsl.mcap", tmp_path / "replay.mcap").reproduced
