"""The reaching operator through the whole chain: it ends near its target, corrects what it sees
and adapts to a mapping it was not told about."""

from __future__ import annotations

import dataclasses
from collections import defaultdict

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.mapping import Similarity, SimilarityParams
from teleoplab.operator import comfort_mapping, draw_population
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.teleop_chain import TeleopChain
from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, TargetingSession

HOME = np.array([0.30, 0.55])


class MemoryLog:
    """Holds what a session writes (the session-log writer's three calls)."""

    def __init__(self) -> None:
        self.streams: dict[str, list[tuple[np.ndarray, np.ndarray]]] = defaultdict(list)
        self.specs: dict[str, object] = {}
        self.events: list[tuple[float, str, dict]] = []

    def add_stream(self, spec) -> None:  # type: ignore[no-untyped-def]
        self.specs[spec.name] = spec

    def write_block(self, name: str, t_s, values) -> None:  # type: ignore[no-untyped-def]
        self.streams[name].append((np.asarray(t_s), np.asarray(values)))

    def event(self, t_s: float, kind: str, data: dict | None = None) -> None:
        self.events.append((t_s, kind, data or {}))

    def stream(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        t, v = zip(*self.streams[name], strict=True)
        return np.concatenate(t), np.concatenate(v)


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


def _run(person, mapping, n_targets: int, seed: int = 0):  # type: ignore[no-untyped-def]
    op = ReachingOperator(
        person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=np.random.default_rng(seed)
    )
    op.place_hand(op.comfortable_hand(HOME, 0.0))
    chain = TeleopChain(mapping, PR2_RIGHT_ARM, SimulatedPlanarArm(geometry_of(PR2_RIGHT_ARM)))
    log = MemoryLog()
    session = TargetingSession(log, op, TargetingConfig(n_sets=1, targets_per_set=n_targets))
    summary = session.run_block(
        "test", chain, TargetGenerator(PR2_RIGHT_ARM, np.random.default_rng(seed + 1))
    )
    return op, log, summary


def _final_errors(log: MemoryLog) -> np.ndarray:
    t, robot = log.stream("robot_hand")
    shown = [e for e in log.events if e[1] == "target_shown"]
    ends = [e for e in log.events if e[1] == "trial_end"]
    errors = []
    for (_, _, target), (t_end, _, _) in zip(shown, ends, strict=True):
        k = np.searchsorted(t, t_end) - 1
        errors.append(np.hypot(robot[k, 0] - target["x_m"], robot[k, 1] - target["y_m"]))
    return np.array(errors)


def test_one_trial_ends_near_its_target() -> None:
    person = _person(quiet=True)
    _, log, summary = _run(person, _their_own_mapping(person), n_targets=1)
    assert summary.timeouts == 0
    tolerance = person.traits("reach").tolerance_m
    memory = person.traits("reach").target_memory_sd_m
    assert _final_errors(log)[0] < tolerance + 3 * memory
    kinds = [e[1] for e in log.events]
    assert kinds[:3] == ["mapping_start", "set_start", "target_shown"]
    assert "target_hidden" in kinds and "trial_end" in kinds


def test_a_noisy_person_still_lands_on_target_by_correcting() -> None:
    person = _person(quiet=False)
    _, log, summary = _run(person, _their_own_mapping(person), n_targets=12, seed=4)
    errors = _final_errors(log)
    assert np.median(errors) < 0.012
    assert summary.timeouts <= 3  # a few targets lie beyond where this person can reach


def _within_reach_of_the_targets(person):  # type: ignore[no-untyped-def]
    """The same person with the population's median comfortable scale and working centre
    (teleoplab.operator.population), so that their arm's reach never shortens a reach and
    what they learn comes from the mapping alone."""
    from teleoplab.operator.population import (
        COMFORT_CENTRE_XY_M,
        COMFORT_LOG_SCALE,
        ROBOT_WORKSPACE_CENTRE_M,
    )

    scale = float(np.exp(COMFORT_LOG_SCALE[0]))
    offset = np.asarray(COMFORT_CENTRE_XY_M) - np.asarray(ROBOT_WORKSPACE_CENTRE_M) / scale
    mimic = dataclasses.replace(
        person.mimic,
        comfort_extent=PR2_RIGHT_ARM.reach_m / person.body.arm_length_m / scale,
        comfort_rotation_rad=0.0,
        comfort_offset_xy_m=(float(offset[0]), float(offset[1])),
    )
    return person.with_mimic(mimic)


def test_it_adapts_to_a_gain_it_was_never_told_about() -> None:
    person = _within_reach_of_the_targets(_person(quiet=True))
    # 20 targets: this seed's 23rd lies on the robot's reach (r = 0.999 m), where the robot's
    # clamp, not the mapping, stops the 1.3x overshoot and the person learns a smaller gain
    op, _, summary = _run(person, _their_own_mapping(person, gain=1.3), n_targets=20, seed=7)
    # the robot went 30 % further than expected; the person's mapping gain rises toward that
    assert 0.5 * np.log(1.3) < op.adaptation.log_gain < 1.5 * np.log(1.3)
    first, last = summary.trials[:5], summary.trials[-5:]
    assert sum(t.corrections for t in last) <= sum(t.corrections for t in first)


@pytest.mark.parametrize("name", ["hand", "robot_command", "robot_hand", "robot_desired"])
def test_streams_share_one_clock(name: str) -> None:
    person = _person(quiet=True)
    _, log, _ = _run(person, _their_own_mapping(person), n_targets=2)
    t, values = log.stream(name)
    assert values.shape == (len(t), 2) and np.all(np.diff(t) > 0)
    assert np.allclose(np.diff(t), 1 / 120.0)
