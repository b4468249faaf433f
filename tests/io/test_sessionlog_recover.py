"""A sim-clock run killed with SIGKILL: the log is recovered into one every MCAP reader opens.

The check is the independent reader of the ``mcap`` package (``make_reader``, which seeks to
the footer and summary), not teleoplab's own.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader

from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec, read_session
from teleoplab.io.sessionlog_reader import Records
from teleoplab.io.sessionlog_recover import recover_session


def _messages(path: Path) -> int:
    with path.open("rb") as f:
        return sum(1 for _ in make_reader(f).iter_messages())


def _killed_run(tmp_path: Path) -> Path:
    """A ``teleoplab run`` on the virtual clock, SIGKILLed once its log holds some chunks."""
    log = tmp_path / "killed.mcap"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    args = ["run", "--log", str(log), "--clock", "sim", "--duration", "3600"]
    proc = subprocess.Popen([sys.executable, "-m", "teleoplab", *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and proc.poll() is None:
            if log.exists() and log.stat().st_size > 300_000:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    return log


@pytest.mark.slow
def test_a_killed_sim_clock_run_is_recovered_for_standard_readers(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from teleoplab.cli import app

    log = _killed_run(tmp_path)
    with pytest.raises(McapError):  # the independent reader refuses the killed file
        _messages(log)
    fixed = tmp_path / "fixed.mcap"
    result = CliRunner().invoke(app, ["recover", str(log), "--out", str(fixed)])
    assert result.exit_code == 0, result.output
    assert "cut short" in result.output
    before, after = read_session(log), read_session(fixed)
    assert not before.complete and after.complete
    assert _messages(fixed) > 0
    assert len(before.streams["robot_command"]) > 0
    for name, stream in before.streams.items():
        assert np.array_equal(after.streams[name].t_s, stream.t_s)
        assert np.array_equal(after.streams[name].values, stream.values, equal_nan=True)
    assert after.events == before.events
    assert after.metadata == before.metadata
    again = CliRunner().invoke(app, ["recover", str(log), "--out", str(fixed)])
    assert again.exit_code == 2 and "exists" in again.output


def test_recovery_keeps_every_message_of_a_complete_log(tmp_path: Path) -> None:
    src = tmp_path / "whole.mcap"
    with SessionLogWriter(src, {"subject": "s"}) as log:
        log.add_stream(StreamSpec("tick", ("i",), ("1",), rate_hz=1000.0))
        log.write_block("tick", [0.0, 0.001, 0.002], [[0.0], [1.0], [2.0]])
        log.event(0.001, "mark", {"i": 1})
    done = recover_session(src, tmp_path / "copy.mcap")
    assert done.was_complete and done.messages == _messages(src) == _messages(done.path)
    assert read_session(done.path).streams["tick"].values.ravel().tolist() == [0.0, 1.0, 2.0]


def test_a_log_cut_anywhere_recovers_to_a_readable_file(tmp_path: Path) -> None:
    src = tmp_path / "whole.mcap"
    with SessionLogWriter(src, {"subject": "s"}, block_samples=4) as log:
        log.add_stream(StreamSpec("tick", ("i",), ("1",), rate_hz=1000.0))
        for i in range(40):
            log.write("tick", i * 1e-3, float(i))
            if i % 8 == 7:
                log.flush()
    data = src.read_bytes()
    for cut in range(200, len(data), max(1, len(data) // 25)):
        part = tmp_path / f"cut{cut}.mcap"
        part.write_bytes(data[:cut])
        fixed = recover_session(part, tmp_path / f"fixed{cut}.mcap").path
        cut_short, recovered = read_session(part), read_session(fixed)
        assert _messages(fixed) == sum(1 for _ in Records(part) if type(_).__name__ == "Message")
        assert {n: len(s) for n, s in recovered.streams.items()} == {
            n: len(s) for n, s in cut_short.streams.items()
        }
