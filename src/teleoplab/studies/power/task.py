"""One task of a power run: a whole simulated study, from its population to its tests.

The task runs the study as ``teleoplab study NAME`` would (``run``: the full protocol on a
freshly drawn population, its logs in a temporary folder of the worker; ``analyze``: the
study's own analysis of those logs, outlier rule, per-subject means, ANOVAs and corrections)
and returns only what a power analysis keeps: the per-subject table the tests ran on and the
tested effects (:meth:`~teleoplab.studies.base.Study.tested_effects`), with the process CPU
time it took. The logs are deleted with the folder; nothing is written outside it, so a task
runs the same on any worker of any cluster.
"""

from __future__ import annotations

import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from teleoplab.studies.power.plan import PowerTask


@dataclass(frozen=True)
class TaskResult:
    """What a finished study gives: its per-subject table, its effects, its CPU time [s]."""

    subjects: pd.DataFrame
    effects: pd.DataFrame
    cpu_s: float


def run_power_task(task: PowerTask) -> TaskResult:
    """Simulate and analyze one study of the grid (a module-level function: it is pickled)."""
    cpu0 = time.process_time()
    study = task.study
    folder = tempfile.TemporaryDirectory(prefix=f"teleoplab-power-{task.name}-")
    with folder as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a thousand studies' analysis notes: not read
        logs = study.run(task.config, Path(tmp))
        results = study.analyze(logs, task.config)
        subjects = study.subject_table(results)
        effects = study.tested_effects(results)
    return TaskResult(subjects, effects, time.process_time() - cpu0)


__all__ = ["TaskResult", "run_power_task"]
