"""The chapter 3 study for one simulated subject, start to finish (3.3).

1. **Calibration** (3.3.1): the arm length is measured; the robot traces the four chapter 3
   motions, each mimicked twice in a row; the recordings are preprocessed (2.3's trim) and
   fitted with Cartesian scaling (arm lengths, offset of the means) and the individual variable
   similarity (refused if it folds, unless allowed).
2. **Targeting** (3.3.2) under the three mappings in the subject's counterbalanced order, each
   three sets of 40 targets, all in one session log: each mapping's block runs on the
   runtime's chain (mapping, safety supervisor, 1 kHz elbow-out IK, the MuJoCo arm) on the
   virtual clock (:func:`~teleoplab.studies.targeting.trial.run_block`), the same objects a
   live session runs on the wall clock.
3. After each mapping: the **NASA-TLX** (3.3.3) from the person's experience, and the
   **washout** (3.3.4): two one-minute mimicry recordings of the top-right motion, made by the
   person as the targeting left them (their adapted seen-to-hand mapping).
4. The **final preference** (3.3.5), asked of all but the first three subjects (3.4.4).

Everything random about subject ``i`` comes from ``SeedSequence([seed, i])``, so a subject's
results do not depend on where it ran (:func:`~teleoplab.studies.executor.run_subjects`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.calibration.preprocess import TRIM_CH2, Preprocessed, preprocess
from teleoplab.calibration.recording import write_recording
from teleoplab.calibration.trajectories import CHAPTER3_MOTIONS, WASHOUT_MOTION, Motion
from teleoplab.calibration.validation import TrainingSet
from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import SessionLogWriter
from teleoplab.mapping import (
    CartesianScaling,
    MappingModel,
    VariableSimilarity,
    load_mapping,
    population_mapping,
    save_mapping,
)
from teleoplab.operator import PersonTraits, draw_population
from teleoplab.operator.mechanisms import ablate as ablate_mechanisms
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.backends.sim import SimRobotArm
from teleoplab.runtime.mapping_check import check_mapping_one_to_one, fold_reason
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.studies.executor import subject_seed
from teleoplab.studies.mimicry import protocol as mimicry
from teleoplab.studies.mimicry.trial import record_viewing
from teleoplab.studies.targeting.mapping_order import (
    CARTESIAN,
    INDIVIDUAL,
    POPULATION,
    order_for_subject,
)
from teleoplab.studies.targeting.survey_stats import MODELLED
from teleoplab.studies.targeting.surveys import (
    draw_survey_traits,
    nasa_tlx,
    preferred_position,
)
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, run_block

PROTOCOL = "targeting-ch3"
CALIBRATION_PROTOCOL = "calibration-ch3"
WASHOUT_PROTOCOL = "washout-ch3"
VIEWINGS_PER_MOTION = 2  # 3.3.1: "each set of trajectories twice consecutively"
WASHOUT_VIEWINGS = 2  # 3.3.4: "two one-minute segments"
NOT_ASKED_FIRST = 3  # 3.4.4: "Preference data was not collected for the first three subjects."
HOME_XY_M = (0.30, 0.55)  # where the robot hand waits at the start of a block (assumed)
SURVEY_S = 120.0  # time filling in the TLX (assumed), the adaptation decays meanwhile
PERIOD_S = 1e-3  # the chain's tick (3.2.1: the joint PD at 1 kHz)


@dataclass(frozen=True)
class SubjectPlan:
    """One subject's session: who, in which order, with which settings, written where."""

    index: int
    person: PersonTraits
    study_seed: int
    out_dir: Path
    order: tuple[str, ...]
    config: TargetingConfig = field(default_factory=TargetingConfig)
    calibration_loops: int | None = None  # None: each motion's own loops (about a minute)
    washout_loops: int | None = None
    allow_fold: bool = False
    allow_folded_fit: bool = True
    population_file: str | None = None
    ask_preference: bool = True
    ablate: tuple[str, ...] = ()  # mechanisms switched off (operator.mechanisms)
    physics: str = "compiled"  # the arm's engine (runtime.backends.sim): compiled or mujoco


@dataclass(frozen=True)
class SubjectResult:
    """What a subject left behind (paths are relative to the study folder)."""

    subject: str
    index: int
    order: tuple[str, ...]
    arm_length_m: float
    session: str
    calibration: list[str]
    washout: list[tuple[str, str]]
    mappings: dict[str, str]
    tlx: list[dict[str, str | float]]  # subject, mapping, set and the six TLX ratings
    preference: str | None
    counts: dict[str, dict[str, int]]
    folds: dict[str, str]
    simulated_s: float
    wall_s: float
    cpu_s: float = 0.0  # the subject's process CPU time [s] (its worker's, while it ran)


def plan_study(
    out_dir: Path,
    *,
    subjects: int = 12,
    seed: int = 0,
    config: TargetingConfig | None = None,
    calibration_loops: int | None = None,
    washout_loops: int | None = None,
    allow_fold: bool = False,
    allow_folded_fit: bool = True,
    population_file: str | Path | None = None,
    ablate: tuple[str, ...] = (),
    physics: str = "compiled",
) -> list[SubjectPlan]:
    """Plans for ``subjects`` people drawn with ``seed``; orders counterbalanced (3.3.2).

    allow_fold: drive the robot with a *given* mapping (``population_file``) even if it folds a
    subject's workspace; allow_folded_fit: use an individual fit that folds (outside the
    calibrated region, typically), as the dissertation used every subject's fit; either way the
    fold is reported. population_file: a saved mapping to use instead of Table 3.1's preset.
    physics: the arm's engine, ``compiled`` (default) or ``mujoco`` (the 1 ms reference).
    """
    people = draw_population(subjects, seed)
    return [
        SubjectPlan(
            index=i, person=p, study_seed=seed, out_dir=Path(out_dir),
            order=order_for_subject(i), config=config or TargetingConfig(),
            calibration_loops=calibration_loops, washout_loops=washout_loops,
            allow_fold=allow_fold, allow_folded_fit=allow_folded_fit,
            population_file=None if population_file is None else str(population_file),
            ask_preference=i >= NOT_ASKED_FIRST or subjects < 4, ablate=tuple(ablate),
            physics=physics,
        )
        for i, p in enumerate(people)
    ]  # fmt: skip


def run_subject(plan: SubjectPlan) -> SubjectResult:
    """Simulate one subject's whole session and write its files."""
    wall0, cpu0 = time.perf_counter(), time.process_time()
    rng = np.random.default_rng(subject_seed(plan.study_seed, plan.index))
    person = ablate_mechanisms(with_reach_traits(plan.person, rng), plan.ablate)
    folder = plan.out_dir / "subjects" / person.person_id
    folder.mkdir(parents=True, exist_ok=True)
    calib_paths, matched, seen_s = _calibrate(plan, person, folder, rng)
    arm_length_m = matched[0].metadata.human_arm_length_m
    mappings, folds = _fit_mappings(plan, matched, arm_length_m)
    mapping_paths = {
        n: str(save_mapping(folder / f"mapping_{n}.json", m)) for n, m in mappings.items()
    }
    survey = draw_survey_traits(rng)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    robot = create_device(
        "robot", "sim", BackendContext(period_s=PERIOD_S, seed=plan.index), engine=plan.physics
    )
    if not isinstance(robot, SimRobotArm):  # run_block puts the simulated arm at rest
        raise ConfigError(f"the study simulates the PR2 arm (SimRobotArm), not {type(robot)}")
    targets = TargetGenerator(PR2_RIGHT_ARM, rng)
    meta = {
        "subject": person.person_id,
        "protocol": PROTOCOL,
        "mapping_order": list(plan.order),
        "study_seed": plan.study_seed,
        "subject_index": plan.index,
        "human_arm_length_m": arm_length_m,
        "robot_arm_length_m": PR2_RIGHT_ARM.reach_m,
        "mapping_folds": folds,
    }
    tlx: list[dict[str, str | float]] = []
    washouts, counts, simulated = [], {}, seen_s
    session_path = folder / "targeting.mcap"
    with SessionLogWriter(session_path, meta) as log:
        recorder = RuntimeRecorder(log, 1.0 / PERIOD_S, plan.config.rate_hz)
        tick, trials = 0, 0  # the session clock in ticks; trials so far
        for position, name in enumerate(plan.order):
            t_s = tick * PERIOD_S
            op.place_hand(op.comfortable_hand(np.array(HOME_XY_M), t_s))
            block = run_block(recorder, op, mappings[name], name, targets, plan.config,
                              robot=robot, start_s=t_s, index_offset=trials)  # fmt: skip
            trials += plan.config.n_sets * plan.config.targets_per_set
            counts[name] = block.counts | {"timeouts": block.timeouts}
            tlx.append(
                {
                    "subject": person.person_id,
                    "mapping": name,
                    "set": position + 1,
                    **nasa_tlx(block, survey, rng),
                }
            )
            log.event(block.end_s, "survey_tlx", dict(tlx[-1]) | MODELLED)
            op.rest(SURVEY_S)
            paths, washout_s = _washout(plan, op, name, arm_length_m, folder, rng, seen_s)
            seen_s += washout_s
            washouts += [(name, str(p)) for p in paths]
            tick = round(block.end_s / PERIOD_S) + round((SURVEY_S + washout_s) / PERIOD_S)
            simulated += block.duration_s + washout_s
        preference = _preference(plan, tlx, rng)
        log.event(tick * PERIOD_S, "survey_preference", {"preferred": preference} | MODELLED)
        log.update_metadata({"chain_counts": counts})
    result = SubjectResult(
        subject=person.person_id, index=plan.index, order=plan.order,
        arm_length_m=arm_length_m, session=str(session_path), calibration=calib_paths,
        washout=washouts, mappings=mapping_paths, tlx=tlx, preference=preference,
        counts=counts, folds=folds, simulated_s=simulated, wall_s=time.perf_counter() - wall0,
        cpu_s=time.process_time() - cpu0,
    )  # fmt: skip
    (folder / "subject.json").write_text(json.dumps(result.__dict__, indent=2, default=str))
    return result


def _calibrate(
    plan: SubjectPlan, person: PersonTraits, folder: Path, rng: np.random.Generator
) -> tuple[list[str], list[Preprocessed], float]:
    """The four chapter 3 motions, each mimicked twice (3.3.1); recordings and matched data.

    The arm length is measured once (3.3.1), with the first recording, and kept for all."""
    mplan = mimicry.SubjectPlan(plan.index, person, plan.study_seed, plan.out_dir)
    paths, matched, seen_total = [], [], 0.0
    trial, arm_length_m = 0, None
    for motion in CHAPTER3_MOTIONS.values():
        motion = _loops(motion, plan.calibration_loops)
        for viewing in range(VIEWINGS_PER_MOTION):
            rec = record_viewing(
                mplan, motion, trial, rng, seen_before_s=viewing * motion.duration_s
            )
            arm_length_m = arm_length_m or rec.metadata.human_arm_length_m
            rec = rec.with_metadata(protocol=CALIBRATION_PROTOCOL, human_arm_length_m=arm_length_m)
            name = f"calibration_{trial:02d}_{motion.name.replace('/', '-')}.mcap"
            paths.append(str(write_recording(folder / name, rec)))
            matched.append(preprocess(rec, trim=TRIM_CH2))
            seen_total += motion.duration_s
            trial += 1
    return paths, matched, seen_total


def _fit_mappings(
    plan: SubjectPlan, matched: list[Preprocessed], arm_length_m: float
) -> tuple[dict[str, MappingModel], dict[str, str]]:
    """Cartesian scaling and the individual variable similarity from the calibration, and the
    population fit (Table 3.1, or ``plan.population_file``) unchanged (3.3.1).

    Every mapping is checked for folds over the subject's workspace (3.5); the reasons of those
    that fold are returned. A given mapping that folds is refused unless ``allow_fold``; a
    folded individual fit unless ``allow_folded_fit``.
    """
    training = TrainingSet.stack(matched)  # labelled so no segment straddles two recordings
    human, robot = training.human_xy_m, training.robot_xy_m
    cart = CartesianScaling(
        human_arm_length_m=arm_length_m, robot_arm_length_m=PR2_RIGHT_ARM.reach_m
    ).fit(human, robot)
    individual = VariableSimilarity(
        rate_hz=training.rate_hz, allow_fold=True, workspace_radius_m=arm_length_m
    ).fit(human, robot, recording_ids=training.recording_ids)
    given = load_mapping(plan.population_file) if plan.population_file else None
    mappings = {CARTESIAN: cart, POPULATION: given or population_mapping(), INDIVIDUAL: individual}
    allowed = {
        CARTESIAN: plan.allow_fold,
        POPULATION: plan.allow_fold,
        INDIVIDUAL: plan.allow_folded_fit,
    }
    folds = {}
    for name, mapping in mappings.items():
        reason = fold_reason(mapping, arm_length_m)
        if reason:
            folds[name] = reason
            check_mapping_one_to_one(mapping, arm_length_m, allow_fold=allowed[name])
    return mappings, folds


def _washout(
    plan: SubjectPlan, op: ReachingOperator, tested: str, arm_length_m: float, folder: Path,
    rng: np.random.Generator, seen_before_s: float,
) -> tuple[list[Path], float]:  # fmt: skip
    """Two one-minute mimicry recordings of the top-right motion (3.3.4), by the person as the
    targeting left them; the adaptation keeps decaying between them."""
    motion = _loops(WASHOUT_MOTION, plan.washout_loops)
    paths, spent = [], 0.0
    for k in range(WASHOUT_VIEWINGS):
        mplan = mimicry.SubjectPlan(plan.index, op.adapted_person(), plan.study_seed, plan.out_dir)
        rec = record_viewing(mplan, motion, k, rng, seen_before_s=seen_before_s + spent)
        rec = rec.with_metadata(
            protocol=WASHOUT_PROTOCOL,
            human_arm_length_m=arm_length_m,
            extra={**rec.metadata.extra, "tested_before": tested},
        )
        paths.append(write_recording(folder / f"washout_{tested}_{k + 1}.mcap", rec))
        op.rest(motion.duration_s)
        spent += motion.duration_s
    return paths, spent


def _preference(
    plan: SubjectPlan, tlx: list[dict[str, str | float]], rng: np.random.Generator
) -> str | None:
    """3.3.5: the mapping the person liked best, by its position; ``None`` when not asked."""
    if not plan.ask_preference:
        return None
    return plan.order[preferred_position(tlx, rng)]


def _loops(motion: Motion, loops: int | None) -> Motion:
    return motion if loops is None else replace(motion, n_loops=loops)


__all__ = [
    "PROTOCOL",
    "SubjectPlan",
    "SubjectResult",
    "plan_study",
    "run_subject",
]
