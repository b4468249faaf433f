"""A short targeting session written to a real session log: the agreed streams and events."""

from __future__ import annotations

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import SessionLogWriter, read_session
from teleoplab.mapping import population_mapping
from teleoplab.operator import draw_population
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.teleop_chain import TeleopChain
from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, TargetingSession


def test_short_session_writes_the_agreed_streams_and_events(tmp_path) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(0)
    person = with_reach_traits(draw_population(1, seed=5)[0], rng)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array([0.3, 0.55]), 0.0))
    chain = TeleopChain(population_mapping(), PR2_RIGHT_ARM,
                        SimulatedPlanarArm(geometry_of(PR2_RIGHT_ARM)))  # fmt: skip
    path = tmp_path / "session.mcap"
    cfg = TargetingConfig(n_sets=2, targets_per_set=3, rest_s=5.0)
    with SessionLogWriter(path, {"subject": "S01", "mapping_order": ["population_vs"]}) as log:
        TargetingSession(log, op, cfg).run_block("population_vs", chain,
                                                 TargetGenerator(PR2_RIGHT_ARM, rng))  # fmt: skip
    session = read_session(path)
    assert session.metadata["subject"] == "S01"
    assert {"hand", "robot_command", "robot_hand"} <= set(session.streams)
    hand = session.streams["hand"]
    assert hand.fields == ("x_m", "y_m") and hand.frame == "shoulder"
    assert session.streams["robot_hand"].frame == "robot_shoulder"
    shown = session.events_of("target_shown")
    assert len(shown) == 6
    assert {"index", "set", "mapping", "x_m", "y_m"} <= set(shown[0].data)
    assert [e.data["set"] for e in shown] == [1, 1, 1, 2, 2, 2]
    assert [e.data["index"] for e in shown] == list(range(6))
    ends = session.events_of("trial_end")
    assert len(ends) == 6 and all(e.t_s > s.t_s for s, e in zip(shown, ends, strict=True))
    # the rest between the sets leaves a gap in the streams, not samples
    gap = np.diff(hand.t_s).max()
    assert 4.9 < gap < 5.5
    assert session.events_of("rest")[0].data["duration_s"] == 5.0
