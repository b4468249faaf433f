"""The chapter 3 targeting study as a :class:`~teleoplab.studies.base.Study` (3.3-3.5).

``run``: each simulated subject is calibrated (3.3.1), then runs the targeting task (3.3.2,
:mod:`.trial`) under the three mappings in a balanced order (:mod:`.mapping_order`), with the
NASA-TLX and a washout after each and a final preference (:mod:`.protocol`); subjects run in
workers (:func:`~teleoplab.studies.executor.run_subjects`: local processes, or Dask with a
scheduler address) and write ``OUT/subjects/SNN/``, and ``OUT/study.json`` gets the timing
and each subject's order and chain counts. ``analyze``: the logs are read as recorded logs
are (:func:`~teleoplab.studies.targeting.logs.analyze_targeting_logs`): every reach scored
(3.4.1, :mod:`.metrics`), then the statistics of 3.4-3.5 (:mod:`.statistics`). ``report``:
results.json, the CSV tables, the figures of 3.4 (:mod:`.report`), logs.json and index.html.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from teleoplab.analysis.segmentation import END_RULES
from teleoplab.errors import ConfigError
from teleoplab.studies.base import Study, StudyConfig, setting

if TYPE_CHECKING:
    import pandas as pd

    from teleoplab.studies.targeting.logs import TargetingAnalysis
    from teleoplab.studies.targeting.protocol import SubjectResult

# Kept light (no numpy, no pandas): the command line builds its options from this module.


@dataclass(frozen=True)
class TargetingStudyConfig(StudyConfig):
    """The targeting study's design (3.3) and how its logs are read (3.4)."""

    MECHANISMS_OF: ClassVar[str | None] = "targeting"
    QUICK: ClassVar[dict[str, int]] = {
        "subjects": 2, "sets": 1, "targets_per_set": 12, "calibration_loops": 3,
    }  # fmt: skip

    subjects: int = setting(12, "Simulated subjects (3.3: twelve; orders balanced per 6).", low=1)
    sets: int = setting(3, "Sets per mapping (3.3.2: three).", low=1)
    targets_per_set: int = setting(40, "Targets per set (3.3.2: forty).", low=1)
    physics: str = setting(
        "compiled",
        "The arm's physics: compiled (the MuJoCo model and integrator in numba, the fast "
        "default) or mujoco (MuJoCo at 1 ms, the reference).",
        choices=("compiled", "mujoco"),
    )
    calibration_loops: int | None = setting(
        None, "Loops per calibration motion (default: the motion's own).", low=1
    )
    washout_loops: int | None = setting(
        None, "Loops per washout motion (default: the motion's own).", low=1
    )
    population_mapping: Path | None = setting(  # noqa: RUF009 (a dataclasses.field)
        None, "A saved mapping (JSON) to use instead of Table 3.1's population fit."
    )
    allow_fold: bool = setting(
        False, "Drive the robot with a given mapping even if it folds a workspace."
    )
    refuse_folded_fits: bool = setting(
        False, "Stop when a subject's individual fit folds (default: use it, and report it)."
    )
    refuse_incomplete: bool = setting(
        False,
        "Stop at a log its writer never closed (default: analyze what it holds, note it).",
    )
    end_of_motion: str = setting(
        "settled",
        "Where a reach ends (3.4.1): 'settled' (after the last sample above δ) or "
        "'first_below' (the text read literally: where the speed first falls below δ).",
        choices=END_RULES,
    )
    subject_from: str = setting(
        "metadata",
        "Who a log belongs to: metadata (its `subject`) or folder (the log's folder name, "
        "e.g. console sessions all run under the default id `console`).",
        choices=("metadata", "folder"),
    )

    def check(self) -> None:
        if self.population_mapping is not None and not Path(self.population_mapping).is_file():
            raise ConfigError(f"population_mapping: no such file {self.population_mapping}")
        if self.calibration_loops is not None or self.washout_loops is not None:
            from teleoplab.calibration.preprocess import TRIM_CH2, TRIM_WASHOUT, check_loops
            from teleoplab.calibration.trajectories import CHAPTER3_MOTIONS, WASHOUT_MOTION

            check_loops("calibration_loops", CHAPTER3_MOTIONS.values(), self.calibration_loops,
                        TRIM_CH2)  # fmt: skip
            check_loops("washout_loops", [WASHOUT_MOTION], self.washout_loops, TRIM_WASHOUT)


class TargetingStudy(Study[TargetingStudyConfig, "TargetingAnalysis"]):
    """Simulate the targeting study of chapter 3 and analyze it as 3.4-3.5 did.

    Each simulated subject is calibrated (3.3.1), then runs the targeting task (3.3.2) under
    the three mappings (Cartesian scaling, population- and individually-fit variable
    similarity) in a balanced order, with the NASA-TLX and a washout after each and a final
    preference; the logs go to OUT/subjects/SNN/ and the timing to OUT/study.json. Every reach
    is scored (3.4.1) and OUT gets results.json, trials.csv, subject_means.csv, tlx.csv,
    washout.csv, the figures of 3.4, logs.json and index.html. With --logs, recorded sessions
    (the console, `teleoplab run`, LSL) are analyzed the same way: targeting logs are grouped
    per subject, their TLX and preference events, washout recordings and mappings (the log's
    mapping_switch events, a console folder's kept calibration.json, mapping_NAME.json beside
    the log) feed the statistics; other logs are skipped with a note.
    """

    name = "targeting"
    summary = "The chapter 3 targeting study: three motion mappings compared in reaching (3.4)."
    Config = TargetingStudyConfig
    logs_help = (
        "targeting session logs (.mcap), or folders searched recursively for them: console "
        "session folders, `teleoplab run` logs, a study's OUT/subjects"
    )

    def run(self, config: TargetingStudyConfig, out_dir: Path) -> Path:
        from teleoplab.studies.executor import run_subjects
        from teleoplab.studies.targeting.protocol import plan_study, run_subject
        from teleoplab.studies.targeting.trial import TargetingConfig

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        wall0 = time.perf_counter()
        plans = plan_study(
            out,
            subjects=config.subjects,
            seed=config.seed,
            config=TargetingConfig(n_sets=config.sets, targets_per_set=config.targets_per_set),
            calibration_loops=config.calibration_loops,
            washout_loops=config.washout_loops,
            allow_fold=config.allow_fold,
            allow_folded_fit=not config.refuse_folded_fits,
            population_file=config.population_mapping,
            ablate=config.ablate,
            physics=config.physics,
        )
        results = run_subjects(run_subject, plans, scheduler=config.scheduler,
                               workers=config.workers, progress=config.progress,
                               desc="targeting subjects")  # fmt: skip
        _write_summary(out, results, time.perf_counter() - wall0)
        return out / "subjects"

    def analyze(
        self, logs: Path | Sequence[Path], config: TargetingStudyConfig
    ) -> TargetingAnalysis:
        from teleoplab.studies.base import log_paths
        from teleoplab.studies.targeting.logs import analyze_targeting_logs

        return analyze_targeting_logs(
            log_paths(logs),
            refuse_incomplete=config.refuse_incomplete,
            subject_from=config.subject_from,
            progress=config.progress,
            scheduler=config.scheduler,
            workers=config.workers,
            end_rule=config.end_of_motion,
        )

    def report(self, results: TargetingAnalysis, out_dir: Path) -> list[Path]:
        from teleoplab.studies.targeting.logs import write_logs_report

        return write_logs_report(results, out_dir)

    def tested_effects(self, results: TargetingAnalysis) -> pd.DataFrame:
        from teleoplab.studies.targeting.effects import tested_effects

        return tested_effects(results)

    def subject_table(self, results: TargetingAnalysis) -> pd.DataFrame:
        from teleoplab.studies.targeting.effects import subject_table

        return subject_table(results)


def _write_summary(out: Path, subjects: list[SubjectResult], wall_s: float) -> None:
    """study.json: the simulation's timing, and per subject the order, the chain's counts and
    the preference. ``realtime_factor`` is simulated over wall time of the whole run (all its
    workers); ``realtime_factor_per_core`` simulated over the subjects' summed process CPU
    time (a subject's CPU time is its worker's while it ran, so busy cores do not count)."""
    simulated_s = sum(s.simulated_s for s in subjects)
    cpu_s = sum(s.cpu_s for s in subjects)
    doc = {
        "timing": {"simulated_s": simulated_s, "wall_subjects_s": wall_s,
                   "subject_cpu_s": cpu_s,
                   "subject_wall_s": sum(s.wall_s for s in subjects),
                   "realtime_factor": simulated_s / wall_s,
                   "realtime_factor_per_core": simulated_s / cpu_s if cpu_s > 0 else None},
        "subjects": [
            {"subject": s.subject, "order": list(s.order), "arm_length_m": s.arm_length_m,
             "preference": s.preference, "chain_counts": s.counts, "mapping_folds": s.folds,
             "simulated_s": s.simulated_s, "wall_s": s.wall_s, "cpu_s": s.cpu_s,
             "session": s.session}
            for s in subjects
        ],
    }  # fmt: skip
    (out / "study.json").write_text(json.dumps(doc, indent=2))


STUDY = TargetingStudy()

__all__ = ["STUDY", "TargetingStudy", "TargetingStudyConfig"]
