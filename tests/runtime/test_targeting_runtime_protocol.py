"""The targeting task with the study's simulated person, run on the runtime, scored by the
study's analysis; and a runtime-made log and a study-made one read by the same code."""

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
from teleoplab.runtime.replay import replay_log
from teleoplab.runtime.teleop_chain import TeleopChain
from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of
from teleoplab.studies.targeting.live import run_targeting
from teleoplab.studies.targeting.metrics import score_session
from teleoplab.studies.targeting.protocol import HOME_XY_M
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, TargetingSession

CONFIG = TargetingConfig(n_sets=2, targets_per_set=3, rest_s=0.5)
ANALYSIS_STREAMS = ("hand", "robot_command", "robot_hand")  # what targeting_trials reads


def _person():  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(1)
    return with_reach_traits(draw_person(rng, "s01"), rng)


@pytest.fixture(scope="module")
def runtime_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("tr") / "t.mcap"
    mapping = population_mapping()
    return run_targeting(_person(), mapping, path, mapping_name="population", config=CONFIG, seed=1)


@pytest.fixture(scope="module")
def study_log(tmp_path_factory) -> Session:
    """The same person and task through the study's own batched chain and writer."""
    person, rng = _person(), np.random.default_rng(1)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array(HOME_XY_M), 0.0))
    chain = TeleopChain(
        population_mapping(), PR2_RIGHT_ARM, SimulatedPlanarArm(geometry_of(PR2_RIGHT_ARM))
    )
    path = tmp_path_factory.mktemp("st") / "study.mcap"
    meta = {
        "subject": person.person_id,
        "protocol": "targeting-ch3",
        "mapping_order": ["population"],
        "human_arm_length_m": person.body.arm_length_m,
        "robot_arm_length_m": PR2_RIGHT_ARM.reach_m,
    }
    with SessionLogWriter(path, meta) as log:
        session = TargetingSession(log, op, CONFIG)
        session.run_block("population", chain, TargetGenerator(PR2_RIGHT_ARM, rng))
    return read_session(path)


def _only_timeouts_unscored(session: Session, scores) -> None:  # type: ignore[no-untyped-def]
    """A trial the analysis cannot score (the hand never stopped) is one the person never
    finished: the protocol gave up on it with a ``trial_timeout``; at most one of six."""
    timed_out = {e.data["index"] for e in session.events_of("trial_timeout")}
    unscored = set(scores.loc[scores["error"].ne(""), "index"])
    assert unscored <= timed_out and len(unscored) <= 1


def test_a_simulated_person_does_targeting_through_the_runtime(runtime_log: Path, tmp_path):
    s = read_session(runtime_log)
    kinds = [e.kind for e in s.events]
    assert kinds.count("target_shown") == 6 and kinds.count("set_end") == 2
    assert s.metadata["subject"] == "s01"
    scores = score_session(s)
    assert len(scores) == 6
    _only_timeouts_unscored(s, scores)
    scored = scores[scores["error"].eq("")]
    assert np.median(scored["final_distance_error_m"]) < 0.03  # the person lands on target
    assert np.all(scored["robot_peak_speed_m_s"] > 0.05)
    # The session stopped when the task ended, and it replays exactly.
    assert s.streams["timing"].t_s[-1] == s.events_of("set_end")[-1].t_s
    assert replay_log(runtime_log, tmp_path / "r.mcap").reproduced


def test_runtime_and_study_logs_share_their_layout(runtime_log: Path, study_log: Session):
    rt, st = read_session(runtime_log), study_log
    for name in ANALYSIS_STREAMS:
        a, b = rt.streams[name], st.streams[name]
        assert a.frame == b.frame, name
        for field in ("x_m", "y_m"):
            assert a.units[a.fields.index(field)] == b.units[b.fields.index(field)] == "m"
    assert rt.streams["hand"].frame == "shoulder"  # the human's
    assert rt.streams["robot_hand"].frame == "robot_shoulder"
    assert {e.kind for e in st.events} <= {e.kind for e in rt.events}
    for kind in ("target_shown", "trial_end", "set_start", "rest"):
        assert set(st.events_of(kind)[0].data) <= set(rt.events_of(kind)[0].data), kind
    for key in ("subject", "mapping_order", "human_arm_length_m", "robot_arm_length_m"):
        assert rt.metadata[key] == st.metadata[key], key


def test_one_analysis_scores_a_runtime_log_and_a_study_log(runtime_log: Path, study_log):
    """Same person, same task, two drivers: the study's scoring reads both, trial by trial,
    and finds the same kind of reaches (both land on their targets)."""
    rt, st = score_session(read_session(runtime_log)), score_session(study_log)
    assert list(rt.columns) == list(st.columns)
    assert len(rt) == len(st) == 6
    _only_timeouts_unscored(read_session(runtime_log), rt)
    _only_timeouts_unscored(study_log, st)
    assert (rt["set"].tolist(), rt["mapping"].tolist()) == (
        st["set"].tolist(),
        st["mapping"].tolist(),
    )
    for scores in (rt, st):
        scored = scores[scores["error"].eq("")]
        assert len(scored) >= 5
        assert np.median(scored["final_distance_error_m"]) < 0.03
        assert np.all(scored["robot_peak_speed_m_s"] > 0.05)
    # The first trial starts from the same state in both (same person, seed, start and
    # target): the 1 kHz runtime and the batched chain give the same reach, metric by metric.
    first_rt, first_st = rt.iloc[0], st.iloc[0]
    target = ["target_x_m", "target_y_m"]
    assert first_rt[target].to_numpy(float) == pytest.approx(first_st[target].to_numpy(float))
    assert first_rt["final_distance_error_m"] == pytest.approx(
        first_st["final_distance_error_m"], abs=0.001
    )
    assert first_rt["initial_direction_error_deg"] == pytest.approx(
        first_st["initial_direction_error_deg"], abs=1.0
    )
    assert first_rt["robot_peak_speed_m_s"] == pytest.approx(
        first_st["robot_peak_speed_m_s"], rel=0.1
    )
