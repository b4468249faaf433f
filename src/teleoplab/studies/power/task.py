"""One task of a power run: a whole simulated study, from its population to its tests.

The task runs the study as ``teleoplab study NAME`` would (``run``: the full protocol on a
freshly drawn population, its logs in a temporary folder of the worker; ``analyze``: the
study's own analysis of those logs, outlier rule, per-subject means, ANOVAs and corrections)
and returns only what a power analysis keeps: the per-subject table the tests ran on and the
tested effects (:meth:`~teleoplab.studies.base.Study.tested_effects`), with the process CPU
time it took. A study that the study's own code refuses (a :class:`TeleoplabError`, e.g. a
subject's fitted mapping its reader rejects) is returned as failed, with the reason; any other
error (a bug, a lost worker) propagates, and the study is retried on the next run. The logs
are deleted with the folder; nothing is written outside it, so a task
runs the same on any worker of any cluster.
"""

from __future__ import annotations

import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from teleoplab.errors import TeleoplabError
from teleoplab.io.provenance import source_fingerprint

if TYPE_CHECKING:
    import pandas as pd

    from teleoplab.studies.power.plan import PowerTask


@dataclass(frozen=True)
class TaskResult:
    """What a finished study gives: its per-subject table, its effects, its CPU time [s];
    or, for a study its own run or analysis refused (``failed``: the error, one line), no
    tables. Such a refusal is a property of the seed and the design, so it is stored too.
    ``code``: the source fingerprint of the teleoplab that ran it (on a worker of a remote
    cluster, that worker's install)."""

    subjects: pd.DataFrame | None
    effects: pd.DataFrame | None
    cpu_s: float
    failed: str = ""
    code: str = ""


def run_power_task(task: PowerTask) -> TaskResult:
    """Simulate and analyze one study of the grid (a module-level function: it is pickled)."""
    cpu0 = time.process_time()
    study = task.study
    folder = tempfile.TemporaryDirectory(prefix=f"teleoplab-power-{task.name}-")
    with folder as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a thousand studies' analysis notes: not read
        try:
            logs = study.run(task.config, Path(tmp))
            results = study.analyze(logs, task.config)
        except TeleoplabError as exc:  # the study's own refusal: the same for this seed
            why = f"{type(exc).__name__}: {str(exc).replace(tmp, '<study>')}"
            return TaskResult(None, None, time.process_time() - cpu0, failed=why,
                              code=source_fingerprint())  # fmt: skip
        subjects = study.subject_table(results)
        effects = study.tested_effects(results)
    return TaskResult(subjects, effects, time.process_time() - cpu0, code=source_fingerprint())


__all__ = ["TaskResult", "run_power_task"]
