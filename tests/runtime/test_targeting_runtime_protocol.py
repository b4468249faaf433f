"""The targeting task with the study's simulated person, run as a runtime session of its own,
scored by the study's analysis, and replayed bit for bit (that it is the same chain as the
simulated study's: tests/studies/targeting/test_one_chain.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import Session, read_session
from teleoplab.mapping import Similarity, SimilarityParams
from teleoplab.operator import comfort_mapping, draw_person
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.runtime.replay import replay_log
from teleoplab.studies.targeting.live import run_targeting
from teleoplab.studies.targeting.metrics import score_session
from teleoplab.studies.targeting.trial import TargetingConfig

CONFIG = TargetingConfig(n_sets=2, targets_per_set=3, rest_s=0.5)


def _person():  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(1)
    return with_reach_traits(draw_person(rng, "s01"), rng)


def _own_mapping(person) -> Similarity:  # type: ignore[no-untyped-def]
    """The person's own comfortable mapping. (Table 3.1's population fit was made from people
    who moved their hands more than Cartesian scaling assumes; this drawn person, who moves as
    it assumes (population.py, issue 16), cannot reach the robot's far right under it.)"""
    c = comfort_mapping(person, PR2_RIGHT_ARM.reach_m)
    params = SimilarityParams(scale=c.scale, theta_rad=c.rotation_rad, offset_x_m=c.offset_xy_m[0],
                              offset_y_m=c.offset_xy_m[1], reflection=False)  # fmt: skip
    return Similarity.from_params(params)  # type: ignore[return-value]


@pytest.fixture(scope="module")
def runtime_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("tr") / "t.mcap"
    person = _person()
    return run_targeting(
        person, _own_mapping(person), path, mapping_name="own", config=CONFIG, seed=1
    )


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
    assert s.streams["robot_command"].t_s[-1] == s.events_of("set_end")[-1].t_s
    assert replay_log(runtime_log, tmp_path / "r.mcap").reproduced
