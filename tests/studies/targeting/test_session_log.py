"""A short targeting block written to a real session log: the agreed streams and events."""

from __future__ import annotations

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import SessionLogWriter, read_session
from teleoplab.mapping import population_mapping
from teleoplab.operator import draw_population
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, run_block


def test_short_session_writes_the_agreed_streams_and_events(tmp_path) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(0)
    person = with_reach_traits(draw_population(1, seed=5)[0], rng)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array([0.3, 0.55]), 0.0))
    path = tmp_path / "session.mcap"
    cfg = TargetingConfig(n_sets=2, targets_per_set=3, rest_s=5.0)
    robot = create_device("robot", "sim", BackendContext())
    with SessionLogWriter(path, {"subject": "S01", "mapping_order": ["population_vs"]}) as log:
        recorder = RuntimeRecorder(log, 1000.0, cfg.rate_hz)
        targets = TargetGenerator(PR2_RIGHT_ARM, rng)
        run_block(recorder, op, population_mapping(), "population_vs", targets, cfg, robot=robot)
    session = read_session(path)
    assert session.metadata["subject"] == "S01"
    assert {"hand", "robot_command", "robot_hand"} <= set(session.streams)
    hand = session.streams["hand"]
    assert hand.fields[:2] == ("x_m", "y_m") and hand.frame == "shoulder"
    assert session.streams["robot_hand"].frame == "robot_shoulder"
    shown = session.events_of("target_shown")
    assert len(shown) == 6
    assert {"index", "set", "mapping", "x_m", "y_m"} <= set(shown[0].data)
    assert [e.data["set"] for e in shown] == [1, 1, 1, 2, 2, 2]
    assert [e.data["index"] for e in shown] == list(range(6))
    ends = session.events_of("trial_end")
    assert len(ends) == 6 and all(e.t_s > s.t_s for s, e in zip(shown, ends, strict=True))
    # the rest between the sets: the chain runs on (a live session's robot follows the resting
    # hand), the person holds still, and the next set starts when it is over
    rest = session.events_of("rest")[0]
    assert rest.data["duration_s"] == 5.0
    second = session.events_of("set_start")[1]
    assert 5.0 - 1e-9 <= second.t_s - rest.t_s < 5.0 + 2e-3
    during = (hand.t_s > rest.t_s + 1.0) & (hand.t_s < second.t_s)
    assert during.sum() >= 4 * 120 - 1  # four seconds of 120 Hz samples
    robot = session.streams["robot_hand"]
    still = robot.values[(robot.t_s > rest.t_s + 1.0) & (robot.t_s < second.t_s), :2]
    assert np.ptp(still, axis=0).max() < 0.01  # tremor and sway, not a reach
