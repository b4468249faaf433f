"""On the virtual clock the per-tick path gathers the rows of its every-tick streams and writes
them in blocks (``RuntimeRecorder.buffer_rows``): the log holds the same rows, bit for bit, as
one write per row gives."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.session import SessionConfig, run_session

#: the loop's own measured durations differ from run to run; every other stream is compared
UNTIMED = "timing"


def _log(path: Path) -> Path:
    config = SessionConfig(duration_s=0.4, seed=2)  # sim tracker, arm, gripper and device
    run_session(config, path)
    return path


def test_buffered_rows_are_the_rows_written_one_by_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    buffered = read_session(_log(tmp_path / "buffered.mcap"))
    monkeypatch.setattr(RuntimeRecorder, "buffer_rows", lambda self, on: None)
    direct = read_session(_log(tmp_path / "direct.mcap"))
    assert set(buffered.streams) == set(direct.streams)
    for name in (n for n in direct.streams if n != UNTIMED):
        a, b = buffered.streams[name], direct.streams[name]
        assert len(b) > 0, name
        np.testing.assert_array_equal(a.t_s, b.t_s, err_msg=name)
        np.testing.assert_array_equal(a.values, b.values, err_msg=name)
    assert len(buffered.streams[UNTIMED]) == len(direct.streams[UNTIMED])
    assert [(e.t_s, e.kind) for e in buffered.events] == [(e.t_s, e.kind) for e in direct.events]
