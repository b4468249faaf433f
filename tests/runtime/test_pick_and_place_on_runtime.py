"""Pick-and-place on the runtime: a trial run through run_session is scored by the study's own
analysis (that the study's block gives the same samples: tests/studies/pick_and_place/
test_one_chain.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.session import SessionConfig, run_session
from teleoplab.studies.pick_and_place.metrics import trial_table

COMPARED = ("closing_speed_m_s", "peak_grip_force_n", "average_grip_force_n")


@pytest.fixture(scope="module")
def runtime_log(pick_and_place_log: Path) -> Path:
    return pick_and_place_log


def test_the_runtime_session_is_scored_by_the_studys_analysis(runtime_log: Path):
    s = read_session(runtime_log)
    assert s.complete and s.metadata["protocol"] == "pick_and_place"
    gripper, platform = s.streams["gripper"], s.streams["platform"]
    assert np.median(np.diff(gripper.t_s)) == pytest.approx(0.01)
    assert np.median(np.diff(platform.t_s)) == pytest.approx(0.001)
    assert s.streams["robot_command"].fields[:3] == ("x_m", "y_m", "z_m")
    table = trial_table(s)
    assert len(table) == 1
    row = table.iloc[0]
    assert row["condition"] == "G" and not row["physics_unstable"] and row["to"] == "blue"
    lifted = s.streams["gripper"].column("object_lift_m").max()
    assert lifted > 0.02  # the block left the white target in the robot's hand
    for metric in (*COMPARED, "trial_time_s"):
        assert np.isfinite(row[metric]) and row[metric] > 0, metric
    # the robot's hand lifted the block and followed the supervisor's commands
    state = s.streams["robot_command"].column("state")
    assert (state == 0).all()  # running throughout: no dropout, no rejected sample


def test_a_cartesian_arm_refuses_a_planar_mapping(pick_and_place_log: Path, tmp_path: Path):
    from teleoplab.mapping import population_mapping

    three_d = {"tracker": {"log": pick_and_place_log}}  # a 3-D hand: only the mapping is wrong
    config = SessionConfig(robot="cartesian", tracker="replay", duration_s=0.1, options=three_d)
    with pytest.raises(ConfigError, match="3-D mapping"):
        run_session(config, tmp_path / "bad.mcap", mapping=population_mapping())


def test_a_cartesian_arm_refuses_a_planar_tracker(tmp_path: Path):
    config = SessionConfig(robot="cartesian", duration_s=0.1)  # the sim operator is planar
    with pytest.raises(ConfigError, match=r"works in 3-D but the hand tracker .* gives 2-D"):
        run_session(config, tmp_path / "bad.mcap")
    assert not (tmp_path / "bad.mcap").exists()
