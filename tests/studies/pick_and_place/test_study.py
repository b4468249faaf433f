"""The pick-and-place protocol: a valid design, blinded random orders, the operator's cues
arriving through their channels with their latencies, and one trial end to end into a log."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from teleoplab.errors import ConfigError
from teleoplab.haptics import HapticModes
from teleoplab.io.sessionlog import Session, SessionLogWriter, read_session
from teleoplab.operator.grasp_perception import Stimuli
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.operator.grasping import PickAndPlaceOperator
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.studies.pick_and_place.live import PickPlaceOnRuntime, RuntimeTrials, run_block
from teleoplab.studies.pick_and_place.metrics import trial_table
from teleoplab.studies.pick_and_place.protocol import (
    block_order,
    design_study,
    parse_conditions,
    session_streams,
    validate_conditions,
)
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


def _block(
    path: Path,
    modes: HapticModes,
    *,
    max_trial_s: float = 30.0,
    setup: Callable[[PickPlaceWorld], None] | None = None,
    resume: bool = False,
    trials: int = 1,
) -> tuple[PickPlaceOnRuntime, Session]:
    """One trial of a default person on the chain (the study's block), logged to ``path``;
    ``setup`` changes the settled world first (a fault, an object moved)."""
    spec = RuntimeTrials(modes=modes, trials=trials, max_trial_s=max_trial_s, seed=1)
    protocol = PickPlaceOnRuntime(
        spec, GraspTraits(), np.random.default_rng(2), resume_after_problem=resume
    )
    if setup is not None:
        setup(protocol.world)
    with SessionLogWriter(path, {"subject": "T", "group": "block"}) as log:
        recorder = RuntimeRecorder(log, 1000.0, 100.0, dims=3, oriented=True)
        for spec in session_streams(False):
            log.add_stream(spec)
        run_block(recorder, protocol)
    return protocol, read_session(path)


@pytest.mark.slow
def test_one_trial_end_to_end_into_a_session_log(tmp_path: Path) -> None:
    # grip and contact feedback, no vibration: with vibration on, this person lets go when the
    # robot's own vibration during the lowering reaches their threshold and feels like the
    # table (3.8 cm up: a drop on placement; docs/reproduction.md, the chapter 5 causes)
    protocol, session = _block(tmp_path / "s.mcap", HapticModes(True, True, False))
    assert protocol.done and protocol.unstable_trials == 0
    row = trial_table(session).iloc[0]
    assert row["completed"]
    assert 0.01 < row["closing_speed_m_s"] <= 0.041  # the PR2's rate limit
    assert row["peak_grip_force_n"] > 1.0
    assert np.isfinite(row["platform_place_force_n"])  # it ended on the load cell
    assert row["trial_time_s"] > 0.5


def _nan_object(world: PickPlaceWorld) -> None:
    world.scene.data.qvel[world.scene.vadr_object] = np.nan  # inject the fault


def test_unstable_physics_is_marked_not_kept(tmp_path: Path) -> None:
    protocol, session = _block(tmp_path / "s.mcap", HapticModes(False, False, False),
                               setup=_nan_object)  # fmt: skip
    assert protocol.unstable_trials == 1 and protocol.done
    assert any(e.kind == "physics_unstable" for e in session.events)
    assert trial_table(session).iloc[0]["physics_unstable"]


def test_a_study_block_sets_the_world_up_again_after_unstable_physics(tmp_path: Path) -> None:
    """In the study the block stops at the trial that went unstable; the caller sets the
    scene up again (:meth:`PickPlaceOnRuntime.resume`) and the block goes on."""
    # the second trial only has to run and end (a 3 s cap ends it unfinished): what is tested
    # is that the block goes on in a settled scene, not the person's grasp
    protocol, _ = _block(tmp_path / "s.mcap", HapticModes(False, False, False), max_trial_s=3.0,
                         setup=_nan_object, resume=True, trials=2)  # fmt: skip
    assert not protocol.done and protocol.restart_s is not None and protocol.index == 1
    protocol.resume()
    assert protocol.restart_s is None and protocol.start_s > 0.0
    assert protocol.world.scene.physics_problem() is None  # a settled scene again
    with SessionLogWriter(tmp_path / "rest.mcap", {}) as log:  # the block's second trial
        recorder = RuntimeRecorder(log, 1000.0, 100.0, dims=3, oriented=True)
        for spec in session_streams(False):
            log.add_stream(spec)
        run_block(recorder, protocol)
    assert protocol.done and protocol.unstable_trials == 1 and len(protocol.times) == 2


def test_object_off_the_table_is_a_drop_and_the_trial_goes_on(tmp_path: Path) -> None:
    """The block pushed beyond the table's edge falls to the floor: the experimenter scores a
    drop, puts it on the goal, and the trial finishes."""

    def off_the_edge(world: PickPlaceWorld) -> None:
        sc = world.scene
        sc.data.qpos[sc.qadr_object : sc.qadr_object + 3] = (0.0, 0.52, 0.0)

    protocol, session = _block(tmp_path / "s.mcap", HapticModes(False, False, False),
                               max_trial_s=4.0, setup=off_the_edge)  # fmt: skip
    kinds = [e.kind for e in session.events]
    assert "object_off_table" in kinds and "drop" in kinds
    assert protocol.unstable_trials == 0
    assert protocol.world.scene.object_pos_m()[2] > -0.01  # back on the table for the next trial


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
