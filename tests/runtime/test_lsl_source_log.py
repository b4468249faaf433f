"""``lsl_source --from-log``: a recorded hand (here a Cartesian session's) streamed over LSL as
a mocap system would, sample for sample and at its recorded timing (loopback only)."""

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

from teleoplab.errors import InputError  # noqa: E402
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec, read_session  # noqa: E402
from teleoplab.runtime.lsl_source import CHANNELS_3D, recorded_hand  # noqa: E402
from teleoplab.runtime.orientation import QUAT_FIELDS  # noqa: E402

pytestmark = pytest.mark.lsl
SRC = Path(__file__).parents[2] / "src"


def _labels(info: object) -> list[str]:
    chan = info.desc().child("channels").child("channel")  # type: ignore[attr-defined]
    labels = []
    while not chan.empty():
        labels.append(chan.child_value("label"))
        chan = chan.next_sibling()
    return labels


@pytest.mark.slow
def test_a_recorded_3d_hand_is_streamed_sample_for_sample(pick_and_place_log: Path):
    hand = read_session(pick_and_place_log).streams["hand"]
    name = f"teleoplab_test_log_{os.getpid()}"
    env = {**os.environ, "PYTHONPATH": str(SRC), "LSLAPICFG": str(LSL_API_CFG)}
    cmd = [sys.executable, "-m", "teleoplab.runtime.lsl_source", "--name", name]
    publisher = subprocess.Popen(
        [*cmd, "--from-log", str(pick_and_place_log)], env=env, stdout=subprocess.PIPE, text=True
    )
    try:
        assert publisher.stdout is not None and "z_m" in publisher.stdout.readline()
        found = pylsl.resolve_byprop("name", name, 1, 30.0)
        assert found
        inlet = pylsl.StreamInlet(found[0], max_buflen=30)
        # the grasping person's hand turns: its orientation follows, labelled (issue 17)
        assert _labels(inlet.info(timeout=10.0)) == [*CHANNELS_3D, *QUAT_FIELDS]
        rows, stamps = [], []
        while len(rows) < 120:  # the first second of it
            sample, stamp = inlet.pull_sample(timeout=10.0)
            assert stamp is not None
            rows.append(sample)
            stamps.append(stamp)
    finally:
        publisher.kill()
        publisher.wait(timeout=5)
    rows_a = np.asarray(rows)
    first = int(rows_a[0, 4])  # the index channel: where in the recording the inlet joined
    expected = hand.values[first : first + len(rows), :4]  # x, y, z, valid
    assert np.array_equal(rows_a[:, :4], expected)
    assert np.array_equal(rows_a[:, 4], np.arange(first, first + len(rows)))
    quat = np.column_stack([hand.column(q) for q in QUAT_FIELDS])[first : first + len(rows)]
    assert np.array_equal(rows_a[:, 5:], quat)
    recorded = np.diff(hand.column("source_t_s")[first : first + len(rows)])
    assert np.median(np.diff(stamps)) == pytest.approx(np.median(recorded), rel=0.1)


def test_a_log_without_a_hand_is_refused(tmp_path: Path):
    empty = tmp_path / "empty.mcap"
    with SessionLogWriter(empty, {"subject": "x"}):
        pass
    with pytest.raises(InputError, match="no 'hand' stream"):
        recorded_hand(empty)
    env = {**os.environ, "PYTHONPATH": str(SRC), "LSLAPICFG": str(LSL_API_CFG)}
    cmd = [sys.executable, "-m", "teleoplab.runtime.lsl_source", "--from-log", str(empty)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode != 0 and "no 'hand' stream" in done.stderr


def test_a_hand_of_one_sample_is_refused(tmp_path: Path):
    one = tmp_path / "one.mcap"
    with SessionLogWriter(one, {"subject": "x"}) as log:
        log.add_stream(StreamSpec("hand", ("x_m", "y_m", "valid"), ("m", "m", "1"), "shoulder"))
        log.write_block("hand", np.array([0.0]), np.array([[0.1, 0.4, 1.0]]))
    with pytest.raises(InputError, match="1 sample"):
        recorded_hand(one)
