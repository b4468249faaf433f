"""A tiny study for the power machinery's tests: two within-subject factors, one with an
effect the simulated people have (``shift``) and one they lack (``null``).

It is a real :class:`~teleoplab.studies.base.Study`: ``run`` draws each subject's values from
the subject's own generator (``executor.subject_rng``) and writes them to a CSV "log",
``analyze`` reads them back and runs the project's additive ANOVA (subject, factor) per
factor, and ``tested_effects`` reports both with the power module's ANOVA rows. A study here
costs milliseconds, so the grid, the store, resuming and the cluster can be tested at full
shape; each real study's tested effects are tested in test_studies.py.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import pandas as pd

from teleoplab.analysis.subject_anova import AnovaResult, additive_anova
from teleoplab.studies.base import Study, StudyConfig, log_paths, setting
from teleoplab.studies.executor import subject_rng
from teleoplab.studies.power.effects import anova_rows, effects_frame

LEVELS = ("off", "on")


@dataclass(frozen=True)
class SyntheticConfig(StudyConfig):
    QUICK: ClassVar[dict[str, int]] = {"subjects": 4}

    subjects: int = setting(6, "Simulated subjects.", low=2)
    shift_sd: float = setting(1.5, "The real effect, in units of the noise's SD.", low=0.0)
    hold_s: float = setting(0.0, "Seconds each study holds its worker (cluster tests).", low=0)


@dataclass
class SyntheticResults:
    per_subject: pd.DataFrame
    tests: dict[str, AnovaResult]

    def to_json(self) -> dict[str, object]:
        return {"subjects": int(self.per_subject["subject"].nunique())}

    def describe(self) -> list[str]:
        return [f"{len(self.per_subject)} rows"]


class SyntheticStudy(Study[SyntheticConfig, SyntheticResults]):
    name = "synthetic-power"
    summary = "Two factors, one real effect and one null (tests only)."
    Config = SyntheticConfig
    logs_help = "the run's values.csv"

    def run(self, config: SyntheticConfig, out_dir: Path) -> Path:
        rows = []
        for i in range(config.subjects):
            rng = subject_rng(config.seed, i)
            base = rng.normal()
            for shift in LEVELS:
                for null in LEVELS:
                    y = base + config.shift_sd * (shift == "on") + rng.normal()
                    rows.append({"subject": f"S{i:02d}", "shift": shift, "null": null, "y": y})
        time.sleep(config.hold_s)
        path = Path(out_dir) / "values.csv"
        pd.DataFrame(rows).to_csv(path, index=False)
        return path

    def analyze(self, logs: Path | Sequence[Path], config: SyntheticConfig) -> SyntheticResults:
        data = pd.concat([pd.read_csv(p) for p in log_paths(logs)], ignore_index=True)
        means = data.groupby(["subject", "shift", "null"], as_index=False)["y"].mean()
        tests = {f: additive_anova(means, "y", ("subject", f)) for f in ("shift", "null")}
        return SyntheticResults(means, tests)

    def report(self, results: SyntheticResults, out_dir: Path) -> list[Path]:
        return []

    def tested_effects(self, results: SyntheticResults) -> pd.DataFrame:
        rows = []
        for factor, test in results.tests.items():
            rows += anova_rows("factor", "y", test, ("subject", factor))
        return effects_frame(rows)

    def subject_table(self, results: SyntheticResults) -> pd.DataFrame:
        return results.per_subject


STUDY = SyntheticStudy()
