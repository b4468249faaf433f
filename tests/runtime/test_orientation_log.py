"""The hand's orientation in session logs (issue 17): an oriented tracker's samples are
logged with ``qw, qx, qy, qz``, replayed as ``quat_wxyz`` bit for bit; a log without them
(every log before) replays position only, its layout unchanged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec, read_session
from teleoplab.runtime.backends.replay import ReplayHandTracker
from teleoplab.runtime.lsl_source import recorded_hand
from teleoplab.runtime.recorder import QUAT_FIELDS, runtime_streams
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.replay import replay_log
from teleoplab.runtime.session import SessionConfig, run_session

RATE_HZ = 120.0


@pytest.fixture(scope="module")
def recorded_pose(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A recorded 6-DOF hand (a recording imported into a log): x, y and a turning yaw."""
    path = tmp_path_factory.mktemp("pose") / "recorded.mcap"
    t = np.arange(0.0, 0.5, 1.0 / RATE_HZ)
    yaw = 0.5 * np.sin(4.0 * t)
    quat = Rotation.from_euler("z", yaw[:, None]).as_quat(canonical=True, scalar_first=True)
    xy = np.column_stack((0.05 + 0.02 * np.sin(2.0 * t), 0.40 + 0.0 * t))
    quat[5] = np.nan  # one sample without an orientation (the rigid body lost)
    spec = StreamSpec("hand", ("x_m", "y_m", *QUAT_FIELDS), ("m", "m", "1", "1", "1", "1"),
                      "shoulder", RATE_HZ, "a recorded hand with its orientation")  # fmt: skip
    with SessionLogWriter(path, {"source": "test"}) as log:
        log.add_stream(spec)
        log.write_block("hand", t, np.hstack((xy, quat)))
    return path


def test_an_oriented_tracker_is_logged_with_its_orientation(recorded_pose: Path, tmp_path) -> None:
    options = {"tracker": {"log": recorded_pose}}
    config = SessionConfig(tracker="replay", duration_s=0.4, options=options)
    run_session(config, tmp_path / "s.mcap")
    source = read_session(recorded_pose).streams["hand"]
    hand = read_session(tmp_path / "s.mcap").streams["hand"]
    assert hand.fields[-4:] == QUAT_FIELDS
    n = len(hand)
    assert n > 40
    logged = np.column_stack([hand.column(q) for q in QUAT_FIELDS])
    recorded = np.column_stack([source.column(q) for q in QUAT_FIELDS])[:n]
    assert np.array_equal(logged, recorded, equal_nan=True)  # as read, bit for bit
    report = replay_log(tmp_path / "s.mcap", tmp_path / "r.mcap")
    assert report.reproduced
    again = read_session(tmp_path / "r.mcap").streams["hand"]
    assert np.array_equal(again.values, hand.values, equal_nan=True)


def test_a_log_without_orientation_replays_position_only(recorded_pose: Path, tmp_path) -> None:
    session = read_session(recorded_pose)
    assert ReplayHandTracker(BackendContext(), log=session).oriented
    planar = runtime_streams(1000.0, RATE_HZ)[0]
    old = tmp_path / "old.mcap"
    with SessionLogWriter(old, {}) as log:  # the hand stream of every log before issue 17
        log.add_stream(planar)
        log.write_block("hand", np.array([0.0, 0.01]), np.tile([0.05, 0.4, 1, 0, 0, 0], (2, 1)))
    tracker = ReplayHandTracker(BackendContext(), log=old)
    assert not tracker.oriented
    with tracker:
        sample = tracker.read(0.0)
    assert sample is not None and sample.quat_wxyz is None and sample.x_m == 0.05
    assert not set(QUAT_FIELDS) & set(planar.fields)  # a position-only log's layout is as before


def test_a_recorded_orientation_is_streamed_with_its_labels(recorded_pose: Path) -> None:
    """``lsl_source --from-log`` sends qw..qz labelled so: the lsl tracker finds them."""
    _, rows, labels = recorded_hand(recorded_pose)
    assert labels[-4:] == QUAT_FIELDS
    source = read_session(recorded_pose).streams["hand"]
    recorded = np.column_stack([source.column(q) for q in QUAT_FIELDS])
    assert np.array_equal(rows[:, -4:], recorded, equal_nan=True)


def test_a_received_quaternion_is_renormalised_or_refused() -> None:
    """What an LSL stream or a file sends becomes a unit quaternion, or no orientation."""
    from teleoplab.runtime.orientation import unit_quaternion, yaw_quaternion

    rounded = unit_quaternion((0.7071, 0.0, 0.0, 0.7071))  # four printed digits
    assert rounded is not None and abs(sum(c * c for c in rounded) - 1.0) < 1e-15
    assert unit_quaternion((2.0, 0.0, 0.0, 0.0)) is None  # not a rotation: a broken sample
    assert unit_quaternion((float("nan"), 0.0, 0.0, 1.0)) is None  # the rigid body lost
    expected = Rotation.from_rotvec([0.0, 0.0, -2.5]).as_quat(scalar_first=True)
    np.testing.assert_allclose(yaw_quaternion(-2.5), expected, atol=1e-15)
