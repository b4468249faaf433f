"""The reaching operator through the whole chain: it ends near its target, corrects what it sees
and adapts to a mapping it was not told about."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import Session, SessionLogWriter, read_session
from teleoplab.mapping import Similarity, SimilarityParams
from teleoplab.operator import comfort_mapping, draw_population
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.sim.pr2_safety import ELBOW_SAFETY, SHOULDER_SAFETY
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, run_block

HOME = np.array([0.30, 0.55])


def _person(*, quiet: bool):  # type: ignore[no-untyped-def]
    person = with_reach_traits(draw_population(1, seed=11)[0], np.random.default_rng(2))
    if quiet:  # no bias, drift or noise: the planned reach is the executed one
        person = person.with_mimic(person.mimic.without_distortion(noise=False))
        person = person.with_mimic(dataclasses.replace(person.mimic, drift_rate_m_s=0.0))
    return person


def _their_own_mapping(person, gain: float = 1.0) -> Similarity:  # type: ignore[no-untyped-def]
    """The person's comfortable mapping, its gain changed about HOME (HOME stays put, so the
    changed gain keeps the targets inside the robot's reach)."""
    c = comfort_mapping(person, PR2_RIGHT_ARM.reach_m)
    offset = HOME + gain * (np.asarray(c.offset_xy_m) - HOME)
    return Similarity.from_params(
        SimilarityParams(  # type: ignore[return-value]
            scale=c.scale * gain,
            theta_rad=c.rotation_rad,
            offset_x_m=float(offset[0]),
            offset_y_m=float(offset[1]),
            reflection=False,
        )
    )


#: The PR2 arm within its safety controller's soft limits (teleoplab.sim.pr2_safety): the arm
#: cannot come to rest beyond them, so targets there are never reached.
WITHIN_SOFT_LIMITS = dataclasses.replace(
    PR2_RIGHT_ARM,
    shoulder_limits_rad=(SHOULDER_SAFETY.soft_lower_rad, SHOULDER_SAFETY.soft_upper_rad),
    elbow_limits_rad=(ELBOW_SAFETY.soft_lower_rad, ELBOW_SAFETY.soft_upper_rad),
)


def _run(person, mapping, n_targets: int, folder: Path, seed: int = 0, arm=PR2_RIGHT_ARM):  # type: ignore[no-untyped-def]
    op = ReachingOperator(
        person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=np.random.default_rng(seed)
    )
    op.place_hand(op.comfortable_hand(HOME, 0.0))
    path = folder / f"block_{seed}_{n_targets}.mcap"
    with SessionLogWriter(path, {}) as log:
        summary = run_block(
            RuntimeRecorder(log, 1000.0, 120.0),
            op,
            mapping,
            "test",
            TargetGenerator(arm, np.random.default_rng(seed + 1)),
            TargetingConfig(n_sets=1, targets_per_set=n_targets),
            robot=create_device("robot", "sim", BackendContext()),
        )
    return op, read_session(path), summary


def _final_errors(log: Session) -> np.ndarray:
    robot = log.streams["robot_hand"]
    t, xy = robot.t_s, robot.values[:, :2]
    errors = []
    for shown, end in zip(log.events_of("target_shown"), log.events_of("trial_end"), strict=True):
        k = np.searchsorted(t, end.t_s, side="right") - 1
        errors.append(np.hypot(xy[k, 0] - shown.data["x_m"], xy[k, 1] - shown.data["y_m"]))
    return np.array(errors)


def test_one_trial_ends_near_its_target(tmp_path: Path) -> None:
    person = _person(quiet=True)
    _, log, summary = _run(person, _their_own_mapping(person), 1, tmp_path)
    assert summary.timeouts == 0
    tolerance = person.traits("reach").tolerance_m
    memory = person.traits("reach").target_memory_sd_m
    assert _final_errors(log)[0] < tolerance + 3 * memory
    kinds = [e.kind for e in log.events]
    assert kinds[:4] == ["start", "mapping_start", "set_start", "target_shown"]
    assert "target_hidden" in kinds and "trial_end" in kinds


def test_a_noisy_person_still_lands_on_target_by_correcting(tmp_path: Path) -> None:
    person = _person(quiet=False)
    _, log, summary = _run(person, _their_own_mapping(person), 12, tmp_path, seed=4)
    errors = _final_errors(log)
    assert np.median(errors) < 0.012
    assert summary.timeouts <= 3  # a few targets lie beyond where this person can reach


def _within_reach_of_the_targets(person):  # type: ignore[no-untyped-def]
    """The same person with the population's median comfortable scale and working centre
    (teleoplab.operator.population), so that their arm's reach never shortens a reach and
    what they learn comes from the mapping alone."""
    from teleoplab.operator.population import COMFORT_CENTRE_XY_M, ROBOT_WORKSPACE_CENTRE_M

    scale = PR2_RIGHT_ARM.reach_m / person.body.arm_length_m  # the population's median
    offset = np.asarray(COMFORT_CENTRE_XY_M) - np.asarray(ROBOT_WORKSPACE_CENTRE_M) / scale
    mimic = dataclasses.replace(
        person.mimic,
        comfort_extent=PR2_RIGHT_ARM.reach_m / person.body.arm_length_m / scale,
        comfort_rotation_rad=0.0,
        comfort_offset_xy_m=(float(offset[0]), float(offset[1])),
    )
    return person.with_mimic(mimic)


def test_it_adapts_to_a_gain_it_was_never_told_about(tmp_path: Path) -> None:
    person = _within_reach_of_the_targets(_person(quiet=True))
    # 20 targets: this seed's 23rd lies on the robot's reach (r = 0.999 m), where the robot's
    # clamp, not the mapping, stops the 1.3x overshoot and the person learns a smaller gain;
    # targets the robot can reach under its safety limits, for the same reason
    mapping = _their_own_mapping(person, gain=1.3)
    op, _, summary = _run(person, mapping, 20, tmp_path, seed=7, arm=WITHIN_SOFT_LIMITS)
    # the robot went 30 % further than expected; the person's mapping gain rises toward that
    assert 0.5 * np.log(1.3) < op.adaptation.log_gain < 1.5 * np.log(1.3)
    first, last = summary.trials[:5], summary.trials[-5:]
    assert sum(t.corrections for t in last) <= sum(t.corrections for t in first)


def test_the_streams_share_one_clock(tmp_path: Path) -> None:
    """Hand samples on the tracker's 120 Hz clock, logged at the 1 kHz tick that read them;
    robot command and hand at every tick."""
    person = _person(quiet=True)
    _, log, _ = _run(person, _their_own_mapping(person), 2, tmp_path)
    hand, command, robot = (log.streams[n] for n in ("hand", "robot_command", "robot_hand"))
    source = hand.column("source_t_s")
    assert np.allclose(np.diff(source), 1 / 120.0)
    assert np.all((hand.t_s >= source - 1e-12) & (hand.t_s < source + 1e-3))
    np.testing.assert_array_equal(command.t_s, robot.t_s)
    assert np.allclose(np.diff(robot.t_s), 1e-3)
