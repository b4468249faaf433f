"""One small simulated targeting study through the Study interface (see conftest.short_study)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from teleoplab.studies.targeting.statistics import TargetingResults
from teleoplab.studies.targeting.study import STUDY, TargetingStudyConfig


@dataclass(frozen=True)
class ShortStudy:
    config: TargetingStudyConfig
    out: Path  # what `teleoplab study targeting --out OUT` holds
    logs: Path  # what STUDY.run returned
    results: TargetingResults  # what STUDY.analyze returned
    files: list[Path]  # what STUDY.report returned


def run_short_study(out: Path) -> ShortStudy:
    """Two subjects, one set of four targets per mapping: the ``--quick`` preset with fewer
    targets and two washout loops; run, analyzed and reported into ``out``."""
    config = TargetingStudyConfig.quick(
        seed=3, targets_per_set=4, washout_loops=2, workers=0, progress=False
    )
    logs = STUDY.run(config, out)
    results = STUDY.analyze(logs, config)
    files = STUDY.report(results, out)
    return ShortStudy(config, out, logs, results, files)
