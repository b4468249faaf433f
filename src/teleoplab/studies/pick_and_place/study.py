"""The chapter 5 pick-and-place study as a :class:`~teleoplab.studies.base.Study` (5.3-5.4).

``run``: eight haptic conditions (grip force, contact, acceleration on/off) in a random blinded
order per subject, ten trials each (white -> blue -> white), the experimenter's counted events
and the presence ratings (:mod:`.protocol`, :mod:`.trial`); one session log per subject in
``OUT/logs``. ``analyze``: the sensor-based metrics of Table 5.1 per trial (:mod:`.metrics`),
outliers beyond 1.5 SD removed and a three-factor repeated-measures ANOVA (:mod:`.statistics`).
``report``: tables like 5.1 and 5.2, figures like 5.4-5.21, report.md (:mod:`.report`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from teleoplab.studies.base import Study, StudyConfig, setting

if TYPE_CHECKING:
    import pandas as pd

    from teleoplab.studies.pick_and_place.statistics import PickAndPlaceResults


@dataclass(frozen=True)
class PickAndPlaceStudyConfig(StudyConfig):
    """The pick-and-place study's design (5.3)."""

    MECHANISMS_OF: ClassVar[str | None] = "pick-and-place"
    QUICK: ClassVar[dict[str, int]] = {"subjects": 2, "trials": 1}

    subjects: int = setting(
        30, "Subjects; the first half use the flexible cup, the rest the rigid block (5.3).", low=2
    )
    trials: int = setting(10, "Trials per condition block (5.3: 10).", low=1)
    gain_scheduling: bool = setting(
        False,
        "Add a ninth block: grip-force feedback with the gain-scheduling controller (6.2), "
        "compared with switching.",
    )
    wrist: bool = setting(False, "Also log the 3 kHz wrist accelerometer.")
    robot: str = setting(
        "pr2-arm",
        "What carries the gripper: the PR2's 7-joint right arm under Jacobian-transpose pose "
        "control (5.2.3; docs/arm.md), or its 3-axis Cartesian slides (a stiff servo, the "
        "faster option; docs/pick-and-place.md).",
        choices=("pr2-arm", "slides"),
    )
    conditions: str | None = setting(
        None,
        "The design as comma-separated labels (default all eight: none,G,C,A,G+C,G+A,C+A,"
        "G+C+A); it must be the full 2x2x2 factorial.",
    )

    export: str | None = setting(
        None,
        "Also write the simulated demonstrations as one dataset in OUT/lerobot: lerobot "
        "(a LeRobot dataset, one episode per trial, the condition in its episode table; "
        "docs/datasets.md; needs teleoplab[lerobot]).",
        choices=("lerobot",),
    )

    def check(self) -> None:
        from teleoplab.studies.pick_and_place.protocol import parse_conditions

        if self.conditions is not None:
            parse_conditions(self.conditions)


class PickAndPlaceStudy(Study[PickAndPlaceStudyConfig, "PickAndPlaceResults"]):
    """Simulate the pick-and-place study of chapter 5 and analyze it as 5.4 did.

    Eight haptic conditions (grip force, contact, acceleration on/off) in a random blinded
    order per subject, ten trials each (white -> blue -> white), the experimenter's counted
    events, the sensor-based metrics of Table 5.1 with outliers beyond 1.5 SD removed and a
    three-factor repeated-measures ANOVA, the presence ratings, tables like 5.1 and 5.2 and
    figures like 5.4-5.21 in OUT, with report.md. Everything is recomputed from the session
    logs written to OUT/logs.
    """

    name = "pick-and-place"
    summary = "The chapter 5 pick-and-place study: eight haptic feedback conditions (5.3-5.4)."
    Config = PickAndPlaceStudyConfig
    logs_help = "pick-and-place session logs (.mcap), or folders holding them (OUT/logs)"

    def run(self, config: PickAndPlaceStudyConfig, out_dir: Path) -> Path:
        from teleoplab.studies.pick_and_place.protocol import (
            design_study,
            parse_conditions,
            run_study,
        )

        design = parse_conditions(config.conditions) if config.conditions else None
        specs = design_study(
            config.subjects,
            config.seed,
            out_dir,
            trials_per_block=config.trials,
            gain_scheduling=config.gain_scheduling,
            log_wrist=config.wrist,
            conditions=design,
            ablate=config.ablate,
            robot=config.robot,
        )
        run_study(specs, scheduler=config.scheduler, workers=config.workers,
                  progress=config.progress)  # fmt: skip
        logs = Path(out_dir) / "logs"
        if config.export == "lerobot":
            from teleoplab.studies.pick_and_place.dataset import export_study

            export_study(
                sorted(logs.glob("*.mcap")),
                Path(out_dir) / "lerobot",
                scheduler=config.scheduler,
                workers=config.workers,
                progress=config.progress,
            )
        return logs

    def analyze(
        self, logs: Path | Sequence[Path], config: PickAndPlaceStudyConfig
    ) -> PickAndPlaceResults:
        from teleoplab.studies.pick_and_place.statistics import analyze_logs

        return analyze_logs(logs)

    def report(self, results: PickAndPlaceResults, out_dir: Path) -> list[Path]:
        from teleoplab.studies.pick_and_place.report import write_report

        return write_report(results, out_dir)

    def tested_effects(self, results: PickAndPlaceResults) -> pd.DataFrame:
        from teleoplab.studies.pick_and_place.effects import tested_effects

        return tested_effects(results)

    def subject_table(self, results: PickAndPlaceResults) -> pd.DataFrame:
        from teleoplab.studies.pick_and_place.effects import subject_table

        return subject_table(results)


STUDY = PickAndPlaceStudy()

__all__ = ["STUDY", "PickAndPlaceStudy", "PickAndPlaceStudyConfig"]
