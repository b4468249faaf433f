"""The pick-and-place study's world on the PR2 arm (``--robot pr2-arm``): the finger
assignment of §4.3.2 from the arm's configuration, and one trial on the chain."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.replay import replay_log
from teleoplab.studies.pick_and_place.live import RuntimeTrials, run_pick_and_place_session
from teleoplab.studies.pick_and_place.world import PickPlaceWorld


def test_the_index_finger_is_the_lateral_one_whichever_way_the_wrist_is_turned() -> None:
    world = PickPlaceWorld("block", robot="pr2-arm")
    sc = world.scene
    # level and forward (its start): the right finger is on the operator's lateral side
    assert world.index_is_left() is False
    sc.data.qpos[sc.qadr_arm.start + 6] += np.pi  # the wrist rolled half a turn
    mujoco.mj_kinematics(sc.model, sc.data)
    assert world.index_is_left() is True
    assert PickPlaceWorld("block").index_is_left() is True  # the slides keep the default


@pytest.mark.slow
def test_a_trial_runs_on_the_arm(tmp_path: Path) -> None:
    spec = RuntimeTrials(object_name="block", trials=1, max_trial_s=15.0, robot="pr2-arm")
    _, protocol = run_pick_and_place_session(spec, tmp_path / "arm.mcap")
    session = read_session(tmp_path / "arm.mcap")
    assert protocol.done and len(protocol.times) == 1
    assert protocol.world.arm is not None
    assert session.metadata["renderer"]["robot"] == "pr2-arm"
    assert "trial_start" in {e.kind for e in session.events}
    assert session.metadata["renderer"]["index_is_left"] is False  # the arm's, at its start
    assert replay_log(tmp_path / "arm.mcap").reproduced  # the same assignment on replay


def test_the_gaps_are_measured_across_the_jaw_as_the_wrist_turns() -> None:
    world = PickPlaceWorld("block", robot="pr2-arm")
    sc = world.scene
    left, home = sc.model.body("finger_left").id, float(sc.data.qpos[sc.qadr_arm.start + 6])
    for roll in (0.0, 0.5, np.pi):
        sc.data.qpos[sc.qadr_arm.start + 6] = home + roll
        mujoco.mj_kinematics(sc.model, sc.data)
        axis = sc.jaw_axis()
        across = float(np.dot(sc.data.xpos[left] - sc.hand_pos_m(), axis))
        assert across > 0.01  # the left finger is on the axis' side, whichever way it turned
    np.testing.assert_allclose(axis, [0.0, -1.0, 0.0], atol=0.02)  # rolled half a turn
    np.testing.assert_allclose(PickPlaceWorld("block").scene.jaw_axis(), [0.0, 1.0, 0.0])
