"""Issue 15: ``teleoplab run`` stops gracefully on SIGTERM (and Ctrl-C): the robot ramped to
a stop, the log closed and complete, the reason said."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.safety import SafetyState

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_or_ctrl_c_ends_a_wall_clock_run_with_the_safe_stop(tmp_path: Path, sig):
    log = tmp_path / "term.mcap"
    cmd = [sys.executable, "-m", "teleoplab", "run", "--log", str(log), "--clock", "wall"]
    cmd += ["--duration", "60", "--gripper", "none", "--haptic", "none"]
    src = str(Path(__file__).resolve().parents[2] / "src")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        deadline = time.monotonic() + 60
        while not log.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.5)  # running by now
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 2, err
    name = signal.Signals(sig).name
    assert "stopped safely" in err and f"{name} was received" in err
    assert "Traceback" not in err
    s = read_session(log)
    assert s.complete
    kinds = [e.kind for e in s.events]
    # a loaded machine may have stalled the loop into the watchdog's e-stop before: then the
    # robot is still already ("fault") and stays so
    if "estop" in kinds:
        assert kinds[-2:] == ["fault", "terminated"]
    else:
        assert kinds[-3:] == ["fault_stop", "terminated", "stopped"]
    assert s.streams["robot_command"].column("state")[-1] in (
        SafetyState.STOPPED,
        SafetyState.ESTOP,
    )
    assert s.metadata["fault"] == f"{name} was received"
    assert s.streams["robot_command"].t_s[-1] < 30  # long before its 60 s
