"""The pick-and-place protocol: a valid design, blinded random orders, the operator's cues
arriving through their channels with their latencies, and one trial end to end into a log."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.errors import ConfigError
from teleoplab.haptics import HapticModes
from teleoplab.io.sessionlog import SessionLogWriter, read_session
from teleoplab.operator.grasp_perception import Stimuli
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.operator.grasping import GraspMemory, PickAndPlaceOperator
from teleoplab.studies.pick_and_place.metrics import trial_table
from teleoplab.studies.pick_and_place.protocol import (
    _write_trial,
    block_order,
    design_study,
    parse_conditions,
    session_streams,
    validate_conditions,
)
from teleoplab.studies.pick_and_place.trial import TrialSpec, run_trial
from teleoplab.studies.pick_and_place.world import PickPlaceWorld


def test_condition_list_must_be_the_full_factorial() -> None:
    full = HapticModes.all_conditions()
    assert validate_conditions(full) == full
    with pytest.raises(ConfigError, match="repeats"):
        validate_conditions([*full[:7], full[0]])
    with pytest.raises(ConfigError, match="missing"):
        validate_conditions(full[:7])
    assert set(parse_conditions("G+C+A,none,G,C,A,G+C,G+A,C+A")) == set(full)
    with pytest.raises(ConfigError, match="unknown condition"):
        parse_conditions("none,G,C,A,G+C,G+A,C+A,everything")


@pytest.mark.slow
def test_cli_refuses_an_invalid_design(tmp_path) -> None:
    import os
    import subprocess
    import sys
    from pathlib import Path

    src = str(Path(__file__).resolve().parents[3] / "src")
    env = {**os.environ, "PYTHONPATH": src}
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "teleoplab",
            "study",
            "pick-and-place",
            "--out",
            str(tmp_path),
            "--conditions",
            "none,G",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert result.returncode == 2
    assert "not the full 2x2x2 design" in result.stderr


def test_each_subject_gets_a_blinded_random_order() -> None:
    specs = design_study(4, seed=3, out_dir="/tmp/unused", gain_scheduling=True)
    assert [s.group for s in specs] == ["cup", "cup", "block", "block"]
    orders = [block_order(np.random.default_rng(i), specs[0]) for i in range(2)]
    for blocks in orders:
        assert [b.label for b in blocks] == [f"condition {i + 1}" for i in range(9)]
        assert set(b.modes for b in blocks[:8]) == set(HapticModes.all_conditions())
        assert blocks[8].controller == "scheduling"
    assert [b.modes for b in orders[0]] != [b.modes for b in orders[1]]


def _stimuli(t: float, *, felt: float, gaps: float) -> Stimuli:
    return Stimuli(
        t,
        np.array([0.0, 0.15, 0.03]),
        np.array([0.0, 0.15, 0.0]),
        0.0,
        (gaps, gaps),
        0.0,
        0.0,
        0.06,
        felt,
        (0.0, 0.0),
        (0.0, 0.0),
    )


def _contact_time(felt_step: bool, traits: GraspTraits) -> float:
    """When does the closing person notice contact that happens at t = 1 s?"""
    person = PickAndPlaceOperator(
        traits,
        np.random.default_rng(0),
        object_width_m=0.05,
        start_surface_m=np.zeros(3),
        goal_surface_m=np.zeros(3),
        hand_m=np.zeros(3),
    )
    person._start_closing(0.0)
    for k in range(300):
        t = k * 0.01
        touching = t >= 1.0
        person.step(
            _stimuli(
                t, felt=2.0 if (touching and felt_step) else 0.0, gaps=0.0 if touching else 0.02
            )
        )
        if person.phase != "close":
            return t
    return float("inf")


def test_force_feedback_is_noticed_sooner_than_vision() -> None:
    traits = GraspTraits()
    felt = _contact_time(True, traits)
    seen = _contact_time(False, traits)
    assert felt == pytest.approx(1.0 + traits.kinesthetic_latency_s, abs=0.03)
    assert seen >= 1.0 + traits.visual_latency_s
    assert felt < seen


@pytest.mark.slow
def test_one_trial_end_to_end_into_a_session_log(tmp_path) -> None:
    modes = HapticModes(True, True, True)
    world = PickPlaceWorld("block", seed=1)
    world.start_block(modes, "white")
    record = run_trial(
        world,
        GraspTraits(),
        np.random.default_rng(2),
        TrialSpec(0, "white", "blue", modes),
        GraspMemory(),
    )
    assert record.physics_problem is None and record.completed
    path = tmp_path / "s.mcap"
    with SessionLogWriter(path, {"subject": "T", "group": "block"}) as log:
        for spec in session_streams(False):
            log.add_stream(spec)
        log.event(
            0.0,
            "block_start",
            {
                "block": 0,
                "label": "condition 1",
                "grip": True,
                "contact": True,
                "vibration": True,
                "controller": "switching",
            },
        )
        _write_trial(log, 0, record)
    row = trial_table(read_session(path)).iloc[0]
    assert 0.01 < row["closing_speed_m_s"] <= 0.041  # the PR2's rate limit
    assert row["peak_grip_force_n"] > 1.0
    assert np.isfinite(row["platform_place_force_n"])  # it ended on the load cell
    assert row["trial_time_s"] > 0.5


def test_unstable_physics_is_marked_not_kept() -> None:
    modes = HapticModes(False, False, False)
    world = PickPlaceWorld("block", seed=1)
    world.start_block(modes, "white")
    world.scene.data.qvel[world.scene.vadr_object] = np.nan  # inject the fault
    record = run_trial(
        world,
        GraspTraits(),
        np.random.default_rng(2),
        TrialSpec(0, "white", "blue", modes),
        GraspMemory(),
    )
    assert record.physics_problem is not None
    assert any(kind == "physics_unstable" for _, kind, _ in record.events)


def test_object_off_the_table_is_a_drop_and_the_trial_goes_on() -> None:
    """The block pushed beyond the table's edge falls to the floor: the experimenter scores a
    drop, puts it on the goal, and the trial finishes."""
    modes = HapticModes(False, False, False)
    world = PickPlaceWorld("block", seed=1)
    world.start_block(modes, "white")
    sc = world.scene
    sc.data.qpos[sc.qadr_object : sc.qadr_object + 3] = (0.0, 0.52, 0.0)  # beyond the edge
    record = run_trial(
        world,
        GraspTraits(),
        np.random.default_rng(2),
        TrialSpec(0, "white", "blue", modes, max_time_s=4.0),
        GraspMemory(),
    )
    kinds = [kind for _, kind, _ in record.events]
    assert "object_off_table" in kinds and record.counts["drop"] >= 1
    assert record.physics_problem is None
    assert sc.object_pos_m()[2] > -0.01  # back on the table for the next trial


def test_ratings_follow_what_the_person_experienced() -> None:
    from teleoplab.operator.grasping import Experience
    from teleoplab.studies.pick_and_place.survey import rate_block

    def rate(**kw: float) -> dict[str, float]:
        e = Experience(grasps=1, hold_time_s=3.0, **kw)
        return rate_block(
            [e] * 10, [8.0] * 10, bias=0.0, noise_sd=0.0, rng=np.random.default_rng(0)
        )

    plain, felt = rate(), rate(contact_felt_first=1, hold_felt_s=3.0)
    assert felt["sensing"] > plain["sensing"] and felt["consistency"] > plain["consistency"]
    troubled = rate(problems_seen=2)
    assert troubled["ease"] < plain["ease"] and troubled["moving"] < plain["moving"]
    assert all(0.0 <= v <= 100.0 for v in troubled.values())
