"""The pick-and-place task on one chain: a live session (``run_session``, the per-tick path the
wall clock runs, on virtual time) and the simulated study's block (``live.run_block`` on the
virtual clock) give the same samples and events from the same person, seed and inputs; a
block that starts a whole number of camera frames later in a subject's session is the same
block shifted in time."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.haptics import HapticModes
from teleoplab.io.sessionlog import Session, SessionLogWriter, read_session
from teleoplab.operator.grasp_traits import draw_grasp_traits
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.studies.pick_and_place.live import (
    PickPlaceOnRuntime,
    RuntimeTrials,
    run_block,
    run_pick_and_place_session,
)
from teleoplab.studies.pick_and_place.trial import session_streams

ALL = HapticModes(grip=True, contact=True, vibration=True)
SPEC = RuntimeTrials(modes=ALL, trials=1, max_trial_s=3.0, seed=3, log_wrist=True)
#: every stream both logs write but the loop's timing: the runtime's (hand, commands, robot,
#: gripper, pressure frames, device, renderer) and the study's (gripper rows, platform, wrist)
COMPARED = (
    "hand",
    "robot_command",
    "robot_hand",
    "gripper_state",
    "pressure",
    "gripper_command",
    "device_state",
    "haptic_command",
    "renderer",
    "gripper",
    "platform",
    "wrist_accel",
)


def _study_block(path: Path, start_s: float = 0.0) -> PickPlaceOnRuntime:
    """The study's block of the same person: the world and traits from the same seed."""
    rng = np.random.default_rng(SPEC.seed)
    protocol = PickPlaceOnRuntime(SPEC, draw_grasp_traits(rng), rng, start_s=start_s)
    with SessionLogWriter(path, {}) as log:
        recorder = RuntimeRecorder(log, 1000.0, 100.0, dims=3, oriented=True)
        for stream in session_streams(SPEC.log_wrist):
            log.add_stream(stream)
        run_block(recorder, protocol)
    return protocol


def _events(s: Session, shift_s: float = 0.0) -> list[tuple[float, str, str]]:
    return [(round(e.t_s - shift_s, 9), e.kind, repr(e.data)) for e in s.events]


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Session, Session]:
    d = tmp_path_factory.mktemp("one_chain")
    _, live = run_pick_and_place_session(SPEC, d / "live.mcap")
    study = _study_block(d / "study.mcap")
    assert live.done and study.done and live.times == study.times
    return read_session(d / "live.mcap"), read_session(d / "study.mcap")


def test_a_live_session_and_the_studys_block_give_the_same_samples(
    logs: tuple[Session, Session],
) -> None:
    live, study = logs
    for name in COMPARED:
        a, b = live.streams[name], study.streams[name]
        assert len(a) > 0, name
        np.testing.assert_array_equal(a.t_s, b.t_s, err_msg=name)
        np.testing.assert_array_equal(a.values, b.values, err_msg=name)
    assert _events(live) == _events(study)
    kinds = {e.kind for e in study.events}
    assert {"block_start", "trial_start", "trial_end", "survey"} <= kinds
    # the supervisor ran the robot throughout (no dropout, no rejected sample)
    assert (study.streams["robot_command"].column("state") == 0).all()


def test_a_later_block_is_the_same_block_shifted(
    logs: tuple[Session, Session], tmp_path: Path
) -> None:
    """2 s later (30 frames of the person's 15 frames/s camera, which runs on the session
    clock: another phase would show them other moments) the session clock enters the chain's
    numbers only by the rounding of its time steps (the supervisor's rate limit divides by
    them): the same events, the samples to well below a micrometre."""
    _, study = logs
    _study_block(tmp_path / "later.mcap", start_s=2.0)
    later = read_session(tmp_path / "later.mcap")
    for name in ("robot_command", "haptic_command", "gripper", "platform"):
        a, b = study.streams[name], later.streams[name]
        np.testing.assert_allclose(b.t_s - 2.0, a.t_s, atol=1e-9, err_msg=name)
        np.testing.assert_allclose(b.values, a.values, rtol=0, atol=1e-9, err_msg=name)
    assert [e[:2] for e in _events(later, 2.0)] == [e[:2] for e in _events(study)]
