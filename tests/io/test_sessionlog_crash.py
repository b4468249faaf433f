"""Crash safety: a writer killed with SIGKILL leaves everything older than a second readable."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from teleoplab.io.sessionlog import read_session

WRITER = textwrap.dedent(
    """
    import sys, time
    from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec
    log = SessionLogWriter(sys.argv[1], {"subject": "killed"})
    log.add_stream(StreamSpec("tick", ("i", "sq"), ("1", "1"), rate_hz=1000.0))
    t0 = time.monotonic()
    i = 0
    while True:  # 1 kHz of samples on the wall clock until killed
        t = time.monotonic() - t0
        log.write("tick", t, (i, i * i))
        if i % 50 == 0:
            log.event(t, "mark", {"i": i})
            print(f"{i} {t!r}", flush=True)
        i += 1
        time.sleep(max(0.0, t0 + i * 1e-3 - time.monotonic()))
    """
)


@pytest.mark.slow
def test_sigkilled_writer_loses_at_most_the_last_second(tmp_path: Path):
    path = tmp_path / "killed.mcap"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE, text=True, env=env
    )
    assert proc.stdout is not None
    last_i, last_t = 0, 0.0
    for line in proc.stdout:  # the writer reports progress; kill it mid-stream
        last_i, last_t = int(line.split()[0]), float(line.split()[1])
        if last_t >= 2.2:
            break
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL

    s = read_session(path)
    tick = s.streams["tick"]
    assert not s.complete and s.metadata["subject"] == "killed"
    # Everything up to a second before the last sample we know was written is there ...
    assert tick.t_s[-1] >= last_t - 1.0
    # ... contiguous from the start, and exactly what was written.
    n = len(tick)
    assert np.array_equal(tick.values[:, 0], np.arange(n))
    assert np.array_equal(tick.values[:, 1], np.arange(n, dtype=float) ** 2)
    assert [e.data["i"] for e in s.events] == list(range(0, 50 * len(s.events), 50))
    assert last_i >= 1500
