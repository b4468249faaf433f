"""The targeting task on one chain, two clocks: a live session's per-tick path and the
simulated study's block (virtual clock, in blocks) give the same samples from the same person,
seed and inputs; and a session of its own (run_targeting, through run_session) too."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import Session, SessionLogWriter, read_session
from teleoplab.mapping import population_mapping
from teleoplab.operator import draw_person
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.arm_control import ArmController
from teleoplab.runtime.clock import SimClock
from teleoplab.runtime.loop import Devices, Runtime
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.safety import SafetySupervisor
from teleoplab.studies.targeting.live import run_targeting
from teleoplab.studies.targeting.protocol import HOME_XY_M
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import (
    OperatorTracker,
    TargetingConfig,
    TargetingProtocol,
    run_block,
)

CONFIG = TargetingConfig(n_sets=2, targets_per_set=3, rest_s=0.5)
SAMPLES = ("hand", "robot_command", "robot_hand")


def _operator() -> tuple[ReachingOperator, np.random.Generator]:
    rng = np.random.default_rng(1)
    person = with_reach_traits(draw_person(rng, "s01"), rng)
    rng = np.random.default_rng(1)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array(HOME_XY_M), 0.0))
    return op, rng


def _live_per_tick(path: Path) -> None:
    """A live session's composition, the wall clock's per-tick path, on virtual time."""
    op, rng = _operator()
    mapping = population_mapping()
    start = mapping.transform_point(*op.hand_at(np.array([0.0]))[0])
    robot = create_device("robot", "sim", BackendContext(), home_xy_m=tuple(start))
    arm = ArmController(PR2_RIGHT_ARM)
    tracker = OperatorTracker(op, CONFIG.rate_hz)
    protocol = TargetingProtocol(
        tracker, TargetGenerator(PR2_RIGHT_ARM, rng), CONFIG, "population", stop_when_done=True
    )
    with SessionLogWriter(path, {}) as log, tracker, robot:
        Runtime(
            Devices(tracker=tracker, robot=robot),  # type: ignore[arg-type]
            mapping,
            arm,
            clock=SimClock(blocks=False),
            safety=SafetySupervisor(clamp=arm.clamp),
            recorder=RuntimeRecorder(log, 1000.0, CONFIG.rate_hz),
            on_tick=protocol,
        ).run(600.0)


def _study_block(path: Path):  # type: ignore[no-untyped-def]
    """The simulated study's block: run_block on the virtual clock, in blocks."""
    op, rng = _operator()
    robot = create_device("robot", "sim", BackendContext())
    with SessionLogWriter(path, {}) as log:
        recorder = RuntimeRecorder(log, 1000.0, CONFIG.rate_hz)
        return run_block(recorder, op, population_mapping(), "population",
                         TargetGenerator(PR2_RIGHT_ARM, rng), CONFIG, robot=robot)  # fmt: skip


@pytest.fixture(scope="module")
def sessions(tmp_path_factory) -> tuple[Session, Session, Session, object]:  # type: ignore[no-untyped-def]
    folder = tmp_path_factory.mktemp("one_chain")
    _live_per_tick(folder / "live.mcap")
    summary = _study_block(folder / "study.mcap")
    op, _ = _operator()
    person = op.person
    run_targeting(person, population_mapping(), folder / "session.mcap",
                  mapping_name="population", config=CONFIG, seed=1)  # fmt: skip
    paths = ("live.mcap", "study.mcap", "session.mcap")
    live, study, session = (read_session(folder / p) for p in paths)
    return live, study, session, summary


def _same_samples(a: Session, b: Session) -> None:
    for name in SAMPLES:
        np.testing.assert_array_equal(a.streams[name].t_s, b.streams[name].t_s, err_msg=name)
        np.testing.assert_array_equal(a.streams[name].values, b.streams[name].values, name)
    assert [(e.t_s, e.kind, e.data) for e in a.events] == [
        (e.t_s, e.kind, e.data) for e in b.events
    ]


def test_a_live_session_and_the_simulated_study_give_the_same_samples(sessions) -> None:  # type: ignore[no-untyped-def]
    live, study, _, _ = sessions
    _same_samples(live, study)
    kinds = [e.kind for e in study.events]
    assert kinds.count("target_shown") == 6 and kinds.count("rest") == 1
    # the study coasted most ticks: a timing row per full tick, a robot row per tick
    assert len(study.streams["timing"]) < 0.3 * len(study.streams["robot_command"])
    assert len(live.streams["timing"]) == len(live.streams["robot_command"])


def test_a_session_of_its_own_is_the_same_chain(sessions) -> None:  # type: ignore[no-untyped-def]
    _, study, session, _ = sessions
    _same_samples(session, study)
    assert session.metadata["mapping_order"] == ["population"]


def test_the_block_summary_counts_what_the_log_shows(sessions) -> None:  # type: ignore[no-untyped-def]
    _, study, _, summary = sessions
    assert len(summary.trials) == 6
    assert summary.timeouts == len(study.events_of("trial_timeout"))
    assert summary.counts["samples"] == len(study.streams["hand"])
    end = study.events_of("mapping_end")[0]
    assert summary.end_s == end.t_s == study.streams["robot_command"].t_s[-1]
    assert end.data["samples"] == summary.counts["samples"]
    assert 0.1 < summary.hand_path_m < 6 * 0.5  # six reaches of a few to 25 cm, with corrections
