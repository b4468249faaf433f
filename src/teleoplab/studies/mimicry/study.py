"""The chapter 2 mimicry study as a :class:`~teleoplab.studies.base.Study` (2.2-2.5).

``run``: each simulated person watches the robot trace the practice motion, then each of the
seven numbered motions twice (random order, 2.3), while a simulated motion capture records
their markers at 120 Hz (:mod:`.protocol`); one recording per viewing in
``OUT/recordings/SUBJECT/``. ``analyze``: the recordings are read back, preprocessed and
validated per subject (:mod:`.metrics`), then the four tests of 2.5 with a two-way ANOVA and
Tukey-Kramer comparisons (:mod:`.statistics`). ``report``: results.json,
per_subject_errors.csv, validation_rows.csv, Fig. 2.3 and Fig. 2.10 (:mod:`.report`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from teleoplab.studies.base import Study, StudyConfig, setting

if TYPE_CHECKING:
    import pandas as pd

    from teleoplab.studies.mimicry.statistics import MimicryResults

# Kept light (no numpy, no scipy): the command line builds its options from this module.
VS_METHODS = ("refined", "segments")


@dataclass(frozen=True)
class MimicryStudyConfig(StudyConfig):
    """The mimicry study's design (2.3) and the variable-similarity fit of its analysis."""

    MECHANISMS_OF: ClassVar[str | None] = "mimicry"
    QUICK: ClassVar[dict[str, int]] = {"subjects": 3, "loops": 3}

    subjects: int = setting(9, "Simulated people (2.3: nine).", low=1)
    loops: int | None = setting(
        None,
        "Loops per motion (default: each motion's own 6-10, about 90 s); 3 or more, since "
        "2.3 drops the first 20 s.",
        low=1,
    )
    vs_method: str = setting(
        "refined",
        "Variable-similarity fit: 'refined' (2.4.4's segment fit, then least squares on all "
        "samples) or 'segments' (2.4.4 as written).",
        choices=VS_METHODS,
    )

    def check(self) -> None:
        if self.loops is not None:
            from teleoplab.calibration.preprocess import TRIM_CH2, check_loops
            from teleoplab.calibration.trajectories import CHAPTER2_MOTIONS

            numbered = [m for name, m in CHAPTER2_MOTIONS.items() if not name.endswith("practice")]
            check_loops("loops", numbered, self.loops, TRIM_CH2)


class MimicryStudy(Study[MimicryStudyConfig, "MimicryResults"]):
    """Simulate the mimicry study of chapter 2 and analyze it as 2.5 did.

    Each simulated person watches the robot trace the practice motion, then each of the seven
    numbered motions twice (random order, 2.3), while a simulated motion capture records their
    markers at 120 Hz; the recordings go to OUT/recordings/SUBJECT/. The analysis reads them
    back, preprocesses them (resample, align, trim, gaps), runs the four validation tests of
    2.5 on the four mappings, a two-way ANOVA per test (mapping fixed, subject random) with
    Tukey-Kramer comparisons, and writes OUT/results.json, per_subject_errors.csv,
    validation_rows.csv, fig_2_3_errors.png and fig_2_10_variable_similarity.png. Subjects run
    in parallel; results do not depend on where they ran.
    """

    name = "mimicry"
    summary = "The chapter 2 mimicry study: fit four motion mappings and compare them (2.5)."
    Config = MimicryStudyConfig
    logs_help = "folders of SUBJECT/TRIAL.mcap mimicry recordings (a study's OUT/recordings)"

    def run(self, config: MimicryStudyConfig, out_dir: Path) -> Path:
        from teleoplab.studies.mimicry.protocol import plan_study, run_study

        plans = plan_study(out_dir, subjects=config.subjects, seed=config.seed, loops=config.loops,
                           ablate=config.ablate)  # fmt: skip
        run_study(plans, scheduler=config.scheduler, workers=config.workers,
                  progress=config.progress)  # fmt: skip
        return Path(out_dir) / "recordings"

    def analyze(self, logs: Path | Sequence[Path], config: MimicryStudyConfig) -> MimicryResults:
        from teleoplab.studies.mimicry.statistics import analyze_study

        return analyze_study(logs, scheduler=config.scheduler, workers=config.workers,
                             progress=config.progress, vs_method=config.vs_method)  # fmt: skip

    def report(self, results: MimicryResults, out_dir: Path) -> list[Path]:
        from teleoplab.studies.mimicry.report import write_report

        return list(write_report(results, out_dir).values())

    def tested_effects(self, results: MimicryResults) -> pd.DataFrame:
        from teleoplab.studies.mimicry.effects import tested_effects

        return tested_effects(results)

    def subject_table(self, results: MimicryResults) -> pd.DataFrame:
        from teleoplab.studies.mimicry.effects import subject_table

        return subject_table(results)


STUDY = MimicryStudy()

__all__ = ["STUDY", "MimicryStudy", "MimicryStudyConfig"]
