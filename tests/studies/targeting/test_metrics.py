"""Cutting a targeting session into trials and scoring them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.io.sessionlog import Session, SessionLogWriter, StreamSpec, read_session
from teleoplab.studies.targeting.metrics import cut_trials, score_session
from tests.analysis import reaches


def _session(
    tmp_path: Path, targets: list[np.ndarray], *, drop: str = "", set_end_s: float | None = None
) -> tuple[Session, float]:
    """A session log reaching to each target in turn (1.6 s per trial), written and read back.

    The robot's hand is the human's shifted by 10 cm, recorded at 1 kHz; ``drop`` leaves out a
    stream; ``set_end_s`` adds a ``set_end`` event.
    """
    t_trial = reaches.times()
    duration = t_trial[-1] + 1 / reaches.RATE_HZ
    hand, events, t_all = [], [], []
    here = np.array([0.0, 0.35])
    for i, target in enumerate(targets):
        hand.append(reaches.straight(here, target, t_trial))
        t_all.append(t_trial + i * duration)
        events.append(
            (
                i * duration,
                {
                    "index": i,
                    "set": 1 + i // 2,
                    "mapping": "cartesian",
                    "x_m": target[0] + 0.1,
                    "y_m": target[1] + 0.1,
                },
            )
        )
        here = target
    t_s, hand_xy = np.concatenate(t_all), np.concatenate(hand)
    t_robot = np.arange(t_s[0], t_s[-1], 0.001)
    robot = np.column_stack([np.interp(t_robot, t_s, hand_xy[:, k]) + 0.1 for k in range(2)])
    streams = {
        "hand": (t_s, hand_xy, 120.0),
        "robot_hand": (t_robot, robot, 1000.0),
        "robot_command": (t_robot, robot, 1000.0),
    }
    path = tmp_path / "targeting.mcap"
    with SessionLogWriter(path, {"subject": "s07", "mapping_order": ["cartesian"]}) as log:
        for name, (t, xy, rate) in streams.items():
            if name == drop:
                continue
            log.add_stream(StreamSpec(name, ("x_m", "y_m"), "m", frame="shoulder", rate_hz=rate))
            log.write_block(name, t, xy)
        for t_event, data in events:
            log.event(t_event, "target_shown", data)
        if set_end_s is not None:
            log.event(set_end_s, "set_end", {"set": 1})
        for t_event, _ in events[1:]:  # the protocol's trial_end, at the next target's time
            log.event(t_event, "trial_end", {})
    return read_session(path), duration


def test_trials_run_from_one_target_to_the_next(tmp_path: Path) -> None:
    targets = [np.array([0.1, 0.4]), np.array([0.0, 0.45]), np.array([-0.05, 0.35])]
    session, duration = _session(tmp_path, targets)
    trials = cut_trials(session)
    assert [t.index for t in trials] == [0, 1, 2] and [t.set for t in trials] == [1, 1, 2]
    assert all(t.subject == "s07" and t.mapping == "cartesian" for t in trials)
    assert trials[1].t_s[0] == pytest.approx(duration) and trials[1].t_s[-1] < 2 * duration
    assert len(trials) == 3  # a trial_end at the next target's time makes no empty trial
    np.testing.assert_allclose(trials[1].robot_xy_m, trials[1].human_xy_m + 0.1, atol=1e-5)


def test_score_session_reaches_every_target(tmp_path: Path) -> None:
    targets = [np.array([0.1, 0.4]), np.array([0.0, 0.45])]
    table = score_session(_session(tmp_path, targets)[0])
    assert list(table["index"]) == [0, 1] and (table["error"] == "").all()
    assert (table["final_distance_error_m"] < 1e-3).all()


def test_unscorable_trial_keeps_its_row_with_the_reason(tmp_path: Path) -> None:
    targets = [np.array([0.1, 0.4]), np.array([0.1, 0.4])]  # second reach goes nowhere
    table = score_session(_session(tmp_path, targets)[0])
    assert table.loc[1, "error"].startswith("the hand never moves")
    assert np.isnan(table.loc[1, "min_jerk_error_m"])


def test_missing_stream_is_named(tmp_path: Path) -> None:
    session, _ = _session(tmp_path, [np.array([0.1, 0.4])], drop="robot_hand")
    with pytest.raises(ValueError, match="no 'robot_hand' stream"):
        cut_trials(session)


def test_set_end_closes_the_last_trial_of_a_set(tmp_path: Path) -> None:
    targets = [np.array([0.1, 0.4]), np.array([0.0, 0.45])]
    session, duration = _session(tmp_path, targets, set_end_s=1.5)
    first, second = cut_trials(session)
    assert first.t_s[-1] < 1.5 <= second.t_s[0] + duration
    assert second.t_s[0] == pytest.approx(duration)


def test_the_robot_metrics_are_scored_on_the_command_too(tmp_path: Path) -> None:
    from teleoplab.studies.targeting.metrics import COMMAND_METRICS, ROBOT_METRICS, command_column

    # command and hand are the same recording here: every command metric equals the hand's
    session, _ = _session(tmp_path, [np.array([0.1, 0.35]), np.array([0.1, 0.45])])
    table = score_session(session)
    assert len(COMMAND_METRICS) == len(ROBOT_METRICS) == 9
    for metric in ROBOT_METRICS:
        np.testing.assert_allclose(table[command_column(metric)], table[metric], atol=1e-9)
    assert command_column("initial_direction_error_deg") == "initial_direction_error_command_deg"
    assert command_column("robot_inefficiency") == "robot_inefficiency_command"
