"""The chapter 5 pick-and-place study (§5.3) on simulated people.

Two groups (the first half of the subjects with the flexible cup, the second half with the
rigid block, as in §5.3); each subject does one block of ten trials (white → blue → white ...)
under each of the eight haptic conditions, in a random order per subject, the conditions known
to the software but shown to everyone only as "condition 1..8" (blinded, §5.3). With
``gain_scheduling`` a ninth block runs grip-force feedback alone with the gain-scheduling
controller (§6.2's proposal), so it can be compared with the gain-switching grip-only block.
After each block the person answers the five presence sliders.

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
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec
from teleoplab.operator.grasp_traits import GraspTraits, draw_grasp_traits
from teleoplab.operator.grasping import GraspMemory
from teleoplab.operator.population import draw_population
from teleoplab.studies.executor import run_subjects, subject_rng
from teleoplab.studies.pick_and_place.survey import rate_block
from teleoplab.studies.pick_and_place.trial import (
    GRIPPER_FIELDS,
    GRIPPER_UNITS,
    PLATFORM_FIELDS,
    PLATFORM_UNITS,
    TrialRecord,
    TrialSpec,
    run_trial,
)
from teleoplab.studies.pick_and_place.world import PickPlaceWorld

GROUPS = ("cup", "block")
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


def session_streams(log_wrist: bool) -> list[StreamSpec]:
    """The study's own streams of a pick-and-place session log (docs/pick-and-place.md):
    ``gripper`` (100 Hz), ``platform`` (1 kHz) and, with ``log_wrist``, ``wrist_accel``
    (3 kHz). The runtime's pick-and-place protocol adds the first two to its log."""
    specs = [
        StreamSpec(
            "gripper",
            GRIPPER_FIELDS,
            GRIPPER_UNITS,
            frame="table",
            rate_hz=100.0,
            description="robot and device apertures, tared pad forces, commands, hand "
            "and object pose (table frame), operator phase code",
        ),
        StreamSpec(
            "platform",
            PLATFORM_FIELDS,
            PLATFORM_UNITS,
            frame="table",
            rate_hz=1000.0,
            description="blue target load cell (tared) and two ADXL321 (A: x,z; B: y,z)",
        ),
    ]
    if log_wrist:
        specs.append(
            StreamSpec(
                "wrist_accel",
                ("x_m_s2", "y_m_s2", "z_m_s2"),
                "m/s^2",
                frame="table",
                rate_hz=3000.0,
                description="BMA150 wrist accelerometer as delivered",
            )
        )
    return specs


def _write_trial(log: SessionLogWriter, block: int, record: TrialRecord) -> None:
    s = record.spec
    log.event(
        record.t0_s,
        "trial_start",
        {"block": block, "trial": s.index, "from": s.start, "to": s.goal},
    )
    if len(record.gripper):
        log.write_block("gripper", record.gripper[:, 0], record.gripper[:, 1:])
    if len(record.platform):
        log.write_block("platform", record.platform[:, 0], record.platform[:, 1:])
    if record.wrist is not None and len(record.wrist):
        log.write_block("wrist_accel", record.wrist[:, 0], record.wrist[:, 1:])
    for t, kind, data in record.events:
        log.event(t, kind, {"block": block, "trial": s.index, **data})
    log.event(
        record.t1_s,
        "trial_end",
        {
            "block": block,
            "trial": s.index,
            "completed": record.completed,
            "physics_problem": record.physics_problem,
            "notes": record.notes,
        },
    )


def _grasp_traits(spec: SubjectSpec) -> GraspTraits:
    """The subject's grasping traits, drawn from their own stream of the study seed."""
    return draw_grasp_traits(subject_rng(spec.study_seed, 10_000 + spec.index))


def run_subject(spec: SubjectSpec) -> SubjectResult:
    """All blocks of one subject; writes the subject's session log (module-level: picklable)."""
    rng = subject_rng(spec.study_seed, spec.index)
    person = draw_population(spec.index + 1, spec.study_seed)[spec.index]
    traits = _grasp_traits(spec)
    person = replace(person, extra=(*person.extra, ("grasp", traits)))
    blocks = block_order(rng, spec)
    path = Path(spec.out_dir) / "logs" / f"{spec.subject_id}.mcap"
    path.parent.mkdir(parents=True, exist_ok=True)
    result = SubjectResult(spec.subject_id, spec.group, str(path))
    meta = {
        "protocol": "pick_and_place",
        "subject": spec.subject_id,
        "group": spec.group,
        "object": spec.group,
        "study_seed": spec.study_seed,
        "grasp_traits": asdict(traits),
        "body": asdict(person.body),
        "trials_per_block": spec.trials_per_block,
        "unblinding": {b.label: {**asdict(b.modes), "controller": b.controller} for b in blocks},
    }
    with SessionLogWriter(path, meta) as log:
        for stream in session_streams(spec.log_wrist):
            log.add_stream(stream)
        t_session = 0.0
        for b, block in enumerate(blocks):
            t_session = _run_block(log, spec, traits, rng, b, block, t_session, result)
    return result


def _run_block(
    log: SessionLogWriter,
    spec: SubjectSpec,
    traits: GraspTraits,
    rng: np.random.Generator,
    b: int,
    block: Block,
    t_session: float,
    result: SubjectResult,
) -> float:
    world = PickPlaceWorld(
        spec.group,
        seed=int(rng.integers(1 << 30)),
        grip_controller=block.controller,
        finger_stiffness_n_per_m=traits.finger_stiffness_n_per_m,
        finger_damping_ns_per_m=traits.finger_damping_ns_per_m,
    )
    world.start_block(block.modes, "white")
    t0 = t_session + 1.0
    log.event(
        t0,
        "block_start",
        {"block": b, "label": block.label, **asdict(block.modes), "controller": block.controller},
    )
    memory, experiences, times = GraspMemory(), [], []
    offset = t0
    for i in range(spec.trials_per_block):
        start, goal = ("white", "blue") if i % 2 == 0 else ("blue", "white")
        trial = TrialSpec(i, start, goal, block.modes, spec.max_trial_s)
        before = float(world.scene.data.time)
        record = run_trial(
            world, traits, rng, trial, memory, t_offset_s=offset - before, log_wrist=spec.log_wrist
        )
        _write_trial(log, b, record)
        experiences.append(record.experience)
        times.append(record.t1_s - record.t0_s)
        result.unstable_trials += record.physics_problem is not None
        result.sim_time_s += record.t1_s - record.t0_s
        offset = record.t1_s + 0.5  # a short pause between trials on the session clock
        if record.physics_problem is not None:  # the scene is no longer trustworthy
            world.start_block(block.modes, goal)
    ratings = rate_block(
        experiences, times, bias=traits.rating_bias, noise_sd=traits.rating_noise, rng=rng
    )
    log.event(offset, "survey", {"block": b, "label": block.label, **ratings})
    result.blocks.append(
        {"label": block.label, **asdict(block.modes), "controller": block.controller, **ratings}
    )
    return offset


def design_study(
    n_subjects: int,
    seed: int,
    out_dir: str | Path,
    *,
    trials_per_block: int = 10,
    gain_scheduling: bool = False,
    log_wrist: bool = False,
    conditions: list[HapticModes] | None = None,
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
