"""The session log written by a child process: the same file as a direct writer, the same
input checks, and a SIGKILLed loop loses nothing it wrote."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from teleoplab.errors import InputError
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec, read_session
from teleoplab.runtime.log_process import ProcessLog

SPECS = (
    StreamSpec("pose", ("x_m", "y_m"), "m", "shoulder", 1000.0),
    StreamSpec("cells", tuple(f"c{i:02d}_n" for i in range(44)), "N", rate_hz=24.4),
)


def _fill(log: SessionLogWriter | ProcessLog, n: int) -> None:
    rng = np.random.default_rng(3)
    for spec in SPECS:
        log.add_stream(spec)
    for i in range(n):
        t = i * 1e-3
        log.write("pose", t, (float(rng.normal()), float(i)))
        if i % 41 == 0:
            log.write("cells", t, rng.normal(size=44).tolist())
        if i % 500 == 0:
            log.event(t, "mark", {"i": i})
    log.update_metadata({"finished": True})


def test_a_child_written_log_holds_exactly_what_a_direct_writer_writes(tmp_path: Path):
    with ProcessLog(tmp_path / "child.mcap", {"subject": "s1"}, capacity_s=8.0) as log:
        _fill(log, 6000)  # ring of 8000 rows: never overrun, however slow the child starts
    with SessionLogWriter(tmp_path / "direct.mcap", {"subject": "s1"}) as direct:
        _fill(direct, 6000)
    a, b = read_session(tmp_path / "child.mcap"), read_session(tmp_path / "direct.mcap")
    assert a.complete and a.metadata["subject"] == "s1" and a.metadata["finished"] is True
    for spec in SPECS:
        sa, sb = a.streams[spec.name], b.streams[spec.name]
        assert sa.fields == sb.fields and sa.units == sb.units and sa.frame == sb.frame
        assert np.array_equal(sa.t_s, sb.t_s) and np.array_equal(sa.values, sb.values)
    assert [(e.t_s, e.kind, e.data) for e in a.events] == [
        (e.t_s, e.kind, e.data) for e in b.events
    ]
    assert not any(Path("/dev/shm").glob("teleoplab-pose-*"))  # ring files removed


def test_bad_samples_are_refused_in_the_loops_process(tmp_path: Path):
    with ProcessLog(tmp_path / "bad.mcap") as log:
        log.add_stream(SPECS[0])
        log.write("pose", 1.0, (0.0, 0.0))
        with pytest.raises(InputError, match="unknown stream"):
            log.write("nope", 1.0, (0.0, 0.0))
        with pytest.raises(InputError, match="time order"):
            log.write("pose", 0.5, (0.0, 0.0))
        with pytest.raises(InputError, match="expected 2 value"):
            log.write("pose", 2.0, (0.0, 0.0, 0.0))
        with pytest.raises(InputError, match="JSON"):
            log.event(2.0, "x", {"a": object()})
        with pytest.raises(InputError, match="set by the writer"):
            log.update_metadata({"format_version": 9})
        with pytest.raises(InputError, match="already declared"):
            log.add_stream(SPECS[0])
    assert len(read_session(tmp_path / "bad.mcap").streams["pose"]) == 1


LOOP = textwrap.dedent(
    """
    import sys, time
    from teleoplab.io.sessionlog import StreamSpec
    from teleoplab.runtime.log_process import ProcessLog
    log = ProcessLog(sys.argv[1], {"subject": "killed"})
    log.add_stream(StreamSpec("tick", ("i",), "1", rate_hz=1000.0))
    t0, i = time.monotonic(), 0
    while True:  # 1 kHz on the wall clock until killed
        log.write("tick", i * 1e-3, float(i))
        if i % 100 == 0:
            print(i, flush=True)
        i += 1
        time.sleep(max(0.0, t0 + i * 1e-3 - time.monotonic()))
    """
)


@pytest.mark.slow
def test_a_sigkilled_loop_loses_nothing_it_wrote(tmp_path: Path):
    path = tmp_path / "killed.mcap"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-c", LOOP, str(path)], stdout=subprocess.PIPE, text=True, env=env
    )
    assert proc.stdout is not None
    last = 0
    for line in proc.stdout:
        last = int(line)
        if last >= 1500:
            break
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    deadline = time.monotonic() + 10.0
    s = read_session(path)
    while not s.complete:  # the orphaned child drains the rings, then closes the log
        assert time.monotonic() < deadline, "the log process did not close the log"
        time.sleep(0.1)
        s = read_session(path)
    tick = s.streams["tick"]
    assert s.metadata["subject"] == "killed"
    assert len(tick) >= last + 1  # every sample up to the last one reported, and more
    assert np.array_equal(tick.values[:, 0], np.arange(len(tick)))


@pytest.mark.slow
@pytest.mark.skipif(os.geteuid() != 0, reason="SCHED_FIFO needs root")
def test_the_log_process_leaves_the_loops_priority_and_core(tmp_path: Path):
    from teleoplab.runtime.realtime import realtime_process

    cpus = sorted(os.sched_getaffinity(0))
    loop_cpu = cpus[-1]
    with realtime_process(50), ProcessLog(tmp_path / "rt.mcap", avoid_cpus={loop_cpu}) as log:
        log.add_stream(SPECS[0])  # answered by the child: it is up, numpy's threads started
        pid = log._proc.pid
        for tid in (int(t) for t in os.listdir(f"/proc/{pid}/task")):
            assert os.sched_getscheduler(tid) == os.SCHED_OTHER
            if len(cpus) > 1:
                assert loop_cpu not in os.sched_getaffinity(tid)


def test_a_stalled_child_never_blocks_the_loop_on_events(tmp_path: Path):
    """Issue 15: large events sent on the loop's thread filled the pipe of a child slow to
    read and stalled the tick (25.7 ms). With the child stopped outright, 1 MB of events must
    still return at once (the old path blocked until the child read again)."""
    import os
    import signal
    import threading

    data = {"answer": "x" * 4000}
    with ProcessLog(tmp_path / "stall.mcap") as log:
        log.add_stream(SPECS[0])
        os.kill(log._proc.pid, signal.SIGSTOP)
        try:
            sent = threading.Thread(target=lambda: [log.event(i, "a", data) for i in range(250)])
            sent.start()
            sent.join(30.0)
            assert not sent.is_alive()  # returned while the child could read nothing
        finally:
            os.kill(log._proc.pid, signal.SIGCONT)
    events = read_session(tmp_path / "stall.mcap").events
    assert [e.t_s for e in events if e.kind == "a"] == list(range(250))


def test_deferred_events_are_encoded_off_the_loop_in_order(tmp_path: Path):
    with ProcessLog(tmp_path / "d.mcap") as log:
        log.add_stream(SPECS[0])
        log.event(1.0, "a", {"n": 1})
        log.event_deferred(2.0, "answer", {"data": {"ratings": [1, 2]}})
        log.event_deferred(3.0, "answer", {"bad": object()})
        log.event(4.0, "b", {})
    events = [(e.t_s, e.kind) for e in read_session(tmp_path / "d.mcap").events]
    assert events == [(1.0, "a"), (2.0, "answer"), (3.0, "event_unencodable"), (4.0, "b")]
