"""The chapter 5 pick-and-place study (§5.3) on simulated people.

Two groups (the first half of the subjects with the flexible cup, the second half with the
rigid block, as in §5.3); each subject does one block of ten trials (white → blue → white ...)
under each of the eight haptic conditions, in a random order per subject, the conditions known
to the software but shown to everyone only as "condition 1..8" (blinded, §5.3). With
``gain_scheduling`` a ninth block runs grip-force feedback alone with the gain-scheduling
controller (§6.2's proposal), so it can be compared with the gain-switching grip-only block.
After each block the person answers the five presence sliders. Each block runs on the one
teleoperation chain a live session runs (:func:`teleoplab.studies.pick_and_place.live.run_block`:
the safety supervisor, the haptic chain, the grasp station's gripper, device and Cartesian arm),
on the virtual clock.

Every subject writes one session log (``logs/<subject>.mcap``): streams ``gripper`` (100 Hz),
``platform`` (1 kHz) and, when asked, ``wrist_accel`` (3 kHz); events ``block_start``,
``trial_start``, ``trial_end``, the experimenter's counted events, ``physics_unstable`` and
``survey``. Analysis reads only these logs (:mod:`teleoplab.studies.pick_and_place.metrics`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.haptics import HapticModes
from teleoplab.io.foxglove_view import FoxgloveView
from teleoplab.io.sessionlog import SessionLogWriter
from teleoplab.operator.grasp_traits import GraspTraits, draw_grasp_traits
from teleoplab.operator.mechanisms import ablate
from teleoplab.operator.population import draw_population
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.view3d import table_view
from teleoplab.studies.executor import run_subjects, subject_rng
from teleoplab.studies.pick_and_place.live import (
    DECISION_TICKS,
    PickPlaceOnRuntime,
    RuntimeTrials,
    run_block,
)
from teleoplab.studies.pick_and_place.trial import session_streams

GROUPS = ("cup", "block")
PERIOD_S = 1e-3  # the chain's tick
BLOCK_GAP_TICKS = 1000  # 1 s between blocks on the session clock (the survey, a new set-up)
SCHEDULING_MODES = HapticModes(grip=True, contact=False, vibration=False)


def validate_conditions(conditions: list[HapticModes]) -> list[HapticModes]:
    """A valid design is the full 2³ factorial, each condition once (§5.3)."""
    full = set(HapticModes.all_conditions())
    given = list(conditions)
    if len(given) != len(set(given)):
        raise ConfigError("condition list repeats a condition; each of the 2³ must appear once")
    missing = full - set(given)
    if missing or len(given) != 8:
        names = ", ".join(sorted(m.label for m in missing))
        raise ConfigError(
            f"condition list is not the full 2x2x2 design (missing: {names or 'none'}, "
            f"{len(given)} given); the rANOVA needs all eight"
        )
    return given


def parse_conditions(text: str) -> list[HapticModes]:
    """``"none,G,C,A,G+C,G+A,C+A,G+C+A"`` (any order) → the design, checked."""
    by_label = {m.label: m for m in HapticModes.all_conditions()}
    out = []
    for item in (p.strip() for p in text.split(",")):
        if item not in by_label:
            raise ConfigError(
                f"unknown condition {item!r}; use labels {', '.join(by_label)} (G grip force, "
                "C contact, A acceleration), comma-separated"
            )
        out.append(by_label[item])
    return validate_conditions(out)


@dataclass(frozen=True)
class Block:
    label: str  # what the experimenters see ("condition 3")
    modes: HapticModes
    controller: str  # "switching" or "scheduling"


@dataclass(frozen=True)
class SubjectSpec:
    """Everything one worker needs to run one subject (picklable)."""

    index: int
    subject_id: str
    group: str
    study_seed: int
    out_dir: str
    trials_per_block: int = 10
    gain_scheduling: bool = False
    log_wrist: bool = False
    max_trial_s: float = 30.0
    conditions: tuple[HapticModes, ...] = ()
    ablate: tuple[str, ...] = ()  # mechanisms switched off (operator.mechanisms)
    robot: str = "slides"  # what carries the gripper: "slides" or "pr2-arm" (docs/arm.md)


@dataclass
class SubjectResult:
    subject_id: str
    group: str
    log_path: str
    blocks: list[dict[str, object]] = field(default_factory=list)
    unstable_trials: int = 0
    sim_time_s: float = 0.0


def block_order(rng: np.random.Generator, spec: SubjectSpec) -> list[Block]:
    """The eight conditions in a random order, blinded; then the optional ninth."""
    conditions = validate_conditions(list(spec.conditions or HapticModes.all_conditions()))
    order = rng.permutation(len(conditions))
    blocks = [Block(f"condition {i + 1}", conditions[j], "switching") for i, j in enumerate(order)]
    if spec.gain_scheduling:
        blocks.append(Block(f"condition {len(blocks) + 1}", SCHEDULING_MODES, "scheduling"))
    return blocks


def _grasp_traits(spec: SubjectSpec) -> GraspTraits:
    """The subject's grasping traits, drawn from their own stream of the study seed."""
    return draw_grasp_traits(subject_rng(spec.study_seed, 10_000 + spec.index))


def run_subject(spec: SubjectSpec) -> SubjectResult:
    """All blocks of one subject; writes the subject's session log (module-level: picklable)."""
    rng = subject_rng(spec.study_seed, spec.index)
    person = draw_population(spec.index + 1, spec.study_seed)[spec.index]
    person = ablate(replace(person, extra=(*person.extra, ("grasp", _grasp_traits(spec)))),
                    spec.ablate)  # fmt: skip
    traits: GraspTraits = person.traits("grasp")
    blocks = block_order(rng, spec)
    path = Path(spec.out_dir) / "logs" / f"{spec.subject_id}.mcap"
    path.parent.mkdir(parents=True, exist_ok=True)
    result = SubjectResult(spec.subject_id, spec.group, str(path))
    meta = {
        "protocol": "pick_and_place",
        "subject": spec.subject_id,
        "group": spec.group,
        "object": spec.group,
        "robot": spec.robot,
        "study_seed": spec.study_seed,
        "grasp_traits": asdict(traits),
        "body": asdict(person.body),
        "trials_per_block": spec.trials_per_block,
        "unblinding": {b.label: {**asdict(b.modes), "controller": b.controller} for b in blocks},
    }
    with SessionLogWriter(path, meta) as log:
        recorder = RuntimeRecorder(  # the grasping person's hand: position and heading
            log, 1.0 / PERIOD_S, 1.0 / (DECISION_TICKS * PERIOD_S), dims=3, oriented=True
        )
        for stream in session_streams(spec.log_wrist):
            log.add_stream(stream)
        FoxgloveView.on_writer(log, table_view(object_name=spec.group))  # docs/foxglove.md
        end_k = 0  # the last tick so far
        for b, block in enumerate(blocks):
            start_s = (end_k + BLOCK_GAP_TICKS) * PERIOD_S
            end_s = _run_block(recorder, spec, traits, rng, b, block, start_s, result)
            end_k = round(end_s / PERIOD_S)
    return result


def _run_block(
    recorder: RuntimeRecorder,
    spec: SubjectSpec,
    traits: GraspTraits,
    rng: np.random.Generator,
    b: int,
    block: Block,
    start_s: float,
    result: SubjectResult,
) -> float:
    """One block of trials on the chain (:func:`live.run_block`), from ``start_s`` on the
    session clock; returns the block's last tick (its survey's)."""
    trials = RuntimeTrials(
        object_name=spec.group,
        modes=block.modes,
        controller=block.controller,
        trials=spec.trials_per_block,
        max_trial_s=spec.max_trial_s,
        subject=spec.subject_id,
        seed=spec.study_seed,
        block=b,
        label=block.label,
        log_wrist=spec.log_wrist,
        robot=spec.robot,
    )
    protocol = PickPlaceOnRuntime(trials, traits, rng, start_s=start_s, resume_after_problem=True)
    run_block(recorder, protocol)
    while protocol.restart_s is not None:  # the scene is no longer trustworthy
        protocol.resume()
        run_block(recorder, protocol)
    result.unstable_trials += protocol.unstable_trials
    result.sim_time_s += sum(protocol.times)
    result.blocks.append(
        {
            "label": block.label,
            **asdict(block.modes),
            "controller": block.controller,
            **protocol.ratings,
        }
    )
    return protocol.end_s


def design_study(
    n_subjects: int,
    seed: int,
    out_dir: str | Path,
    *,
    trials_per_block: int = 10,
    gain_scheduling: bool = False,
    log_wrist: bool = False,
    conditions: list[HapticModes] | None = None,
    ablate: tuple[str, ...] = (),
    robot: str = "pr2-arm",
) -> list[SubjectSpec]:
    """Subjects S01.. with the first half on the cup and the second half on the block (§5.3)."""
    if n_subjects < 2:
        raise ConfigError(f"the study needs at least 2 subjects (one per object), got {n_subjects}")
    if trials_per_block < 1:
        raise ConfigError(f"trials_per_block must be >= 1, got {trials_per_block}")
    conds = tuple(validate_conditions(conditions)) if conditions is not None else ()
    n_cup = (n_subjects + 1) // 2
    return [
        SubjectSpec(
            i,
            f"S{i + 1:02d}",
            "cup" if i < n_cup else "block",
            seed,
            str(out_dir),
            trials_per_block,
            gain_scheduling,
            log_wrist,
            conditions=conds,
            ablate=tuple(ablate),
            robot=robot,
        )
        for i in range(n_subjects)
    ]


def run_study(
    specs: list[SubjectSpec],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> list[SubjectResult]:
    """Run every subject through the shared executor (local processes or Dask)."""
    return run_subjects(
        run_subject,
        specs,
        scheduler=scheduler,
        workers=workers,
        progress=progress,
        desc="pick-and-place subjects",
    )


__all__ = [
    "Block",
    "SubjectResult",
    "SubjectSpec",
    "block_order",
    "design_study",
    "parse_conditions",
    "run_study",
    "run_subject",
    "session_streams",
    "validate_conditions",
]
