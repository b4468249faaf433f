"""The chapter 2 mimicry study's protocol on simulated people (2.2, 2.3).

2.3: "The subject was first shown the constant-speed practice motion from Fig. 2.2, then each
of the numbered motions twice. The seven motions were presented in random order for each
subject, and the two viewings of each motion occurred sequentially." Nine subjects took part.
Each viewing (:mod:`teleoplab.studies.mimicry.trial`) is written as one mimicry recording
(session log, MCAP) in ``<out>/recordings/<subject>/``. The practice viewing is recorded too
(trial 0) and left out of the analysis, as in 2.5 ("fourteen recordings for one subject").

Subjects are independent and run through :func:`~teleoplab.studies.executor.run_subjects`;
everything random about subject ``i`` comes from ``SeedSequence([seed, i])``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from teleoplab.calibration.recording import write_recording
from teleoplab.calibration.trajectories import CHAPTER2_MOTIONS, Motion
from teleoplab.errors import ConfigError
from teleoplab.operator import PersonTraits, draw_population
from teleoplab.operator.capture import CaptureSettings
from teleoplab.operator.mechanisms import ablate as ablate_mechanisms
from teleoplab.studies.executor import run_subjects, subject_seed
from teleoplab.studies.mimicry.trial import measured_arm_length_m, record_viewing
from teleoplab.studies.progress import report_progress

PRACTICE = "ch2/practice"
NUMBERED = tuple(f"ch2/{i}" for i in range(1, 8))
VIEWINGS_PER_MOTION = 2
N_SUBJECTS = 9
"""2.3: "Nine subjects participated in the study"."""


@dataclass(frozen=True)
class SubjectPlan:
    """One subject's session: who, in which order, and where the recordings go."""

    index: int
    person: PersonTraits
    study_seed: int
    out_dir: Path
    loops: int | None = None  # None: each motion's own 6-10 loops (2.2); fewer for demos
    motions: tuple[str, ...] = NUMBERED  # the numbered motions shown; fewer for demos
    capture: CaptureSettings = field(default_factory=CaptureSettings)


def motion_order(rng: np.random.Generator, motions: tuple[str, ...] = NUMBERED) -> list[str]:
    """The practice motion, then each numbered motion twice in a row, in random order (2.3)."""
    order = [PRACTICE]
    for name in rng.permutation(np.array(motions)):
        order += [str(name)] * VIEWINGS_PER_MOTION
    return order


def plan_study(
    out_dir: Path,
    *,
    subjects: int = N_SUBJECTS,
    seed: int = 0,
    loops: int | None = None,
    motions: tuple[str, ...] = NUMBERED,
    ablate: tuple[str, ...] = (),
) -> list[SubjectPlan]:
    """Plans for ``subjects`` people drawn with ``seed`` (all of 2.3 by default; fewer loops
    or motions make the short versions used by the demo and the tests)."""
    if subjects < 1:
        raise ConfigError(f"the study needs at least one subject, got {subjects}")
    if loops is not None and loops < 1:
        raise ConfigError(f"loops must be >= 1, got {loops}")
    unknown = sorted(set(motions) - set(NUMBERED))
    if unknown or not motions:
        raise ConfigError(f"motions must be some of {', '.join(NUMBERED)}; got {list(motions)}")
    people = [ablate_mechanisms(p, ablate) for p in draw_population(subjects, seed)]
    return [SubjectPlan(i, p, seed, Path(out_dir), loops, tuple(motions))
            for i, p in enumerate(people)]  # fmt: skip


def run_subject(plan: SubjectPlan) -> list[Path]:
    """Simulate one subject's session and write its recordings; return their paths."""
    rng = np.random.default_rng(subject_seed(plan.study_seed, plan.index))
    folder = plan.out_dir / "recordings" / plan.person.person_id
    folder.mkdir(parents=True, exist_ok=True)
    arm_length_m = measured_arm_length_m(plan.person, rng)
    paths, seen_s = [], dict.fromkeys((PRACTICE, *NUMBERED), 0.0)
    order = motion_order(rng, plan.motions)
    for trial, name in enumerate(order):
        motion = _motion(name, plan.loops)
        rec = record_viewing(plan, motion, trial, rng, seen_before_s=seen_s[name],
                             arm_length_m=arm_length_m)  # fmt: skip
        seen_s[name] += motion.duration_s
        paths.append(write_recording(folder / f"{trial:02d}_{name.replace('/', '-')}.mcap", rec))
        report_progress(trial + 1, len(order))
    return paths


def run_study(
    plans: list[SubjectPlan],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> list[list[Path]]:
    """Run every subject (local processes, or Dask with ``scheduler``); paths per subject."""
    return run_subjects(
        run_subject, plans, scheduler=scheduler, workers=workers, progress=progress,
        desc="mimicry subjects",
    )  # fmt: skip


def _motion(name: str, loops: int | None) -> Motion:
    motion = CHAPTER2_MOTIONS[name]
    return motion if loops is None else replace(motion, n_loops=loops)


__all__ = [
    "NUMBERED",
    "N_SUBJECTS",
    "PRACTICE",
    "SubjectPlan",
    "motion_order",
    "plan_study",
    "run_study",
    "run_subject",
]
