"""Run a power grid: resume from the store, simulate the rest on Dask, store each as it ends.

:func:`run_power` is the whole of it below the command line: the plan's studies already in the
store are loaded, the others go to the cluster (:mod:`.cluster`), and each study is stored
(:mod:`.store`) the moment its result comes back, so a run stopped at any point keeps every
study that had finished. One bar counts the grid's studies, the stored ones included, with
tqdm's estimate of the time left at the rate of this run.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pandas as pd
from tqdm.auto import tqdm

from teleoplab.errors import TeleoplabError
from teleoplab.io.provenance import source_fingerprint
from teleoplab.studies.power.cluster import stream
from teleoplab.studies.power.plan import PowerPlan, PowerTask, design_settings
from teleoplab.studies.power.store import PowerStore
from teleoplab.studies.power.task import TaskResult, run_power_task


class PowerTasksFailedError(TeleoplabError, RuntimeError):
    """Some studies of the grid raised; the others are stored, and a rerun retries these."""

    def __init__(self, failures: dict[str, str], stored: int, total: int) -> None:
        self.failures = failures
        lines = [f"{len(failures)} of {total} simulated studies failed ({stored} stored; the "
                 "same command again retries only the missing ones):"]  # fmt: skip
        lines += [f"  {name}: {text.strip().splitlines()[-1]}" for name, text in failures.items()]
        super().__init__("\n".join(lines))


def run_power(
    plan: PowerPlan,
    out_dir: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    on_stored: Callable[[PowerTask, TaskResult], None] | None = None,
) -> pd.DataFrame:
    """Every study of ``plan``, from ``out_dir/runs`` where stored, else simulated (and then
    stored); returns their effects, one row per effect and study (:meth:`PowerStore.effects`).
    ``on_stored`` is called after each study is stored (the bench's and tests' hook)."""
    tasks = plan.tasks()
    store = PowerStore(Path(out_dir) / "runs", plan).open(design_settings(plan.base))
    todo = [t for t in tasks if not store.has(t)]
    failures: dict[str, str] = {}
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), unit="study",
               desc=f"{plan.study.name} power grid", disable=not progress)  # fmt: skip
    code = source_fingerprint()
    with bar:
        if todo:
            for task, result, error in stream(run_power_task, todo, names=_name,
                                              scheduler=scheduler, workers=workers):  # fmt: skip
                if result is None:
                    failures[task.name] = error or "failed"
                elif result.code != code:  # a worker with another install: not this design
                    failures[task.name] = (
                        f"its worker runs other teleoplab code (source {result.code}, this "
                        f"run's {code}); install the same teleoplab on every worker"
                    )
                else:
                    store.save(task, result)
                    if on_stored is not None:
                        on_stored(task, result)
                bar.update(1)
    if failures:
        raise PowerTasksFailedError(failures, len(tasks) - len(failures), len(tasks))
    return store.effects(tasks)


def _name(task: PowerTask) -> str:
    return f"{task.key}-{task.name}"


def refused_studies(plan: PowerPlan, out_dir: Path) -> pd.DataFrame:
    """The plan's studies that the study's own code refused (subjects, seed, the reason)."""
    return PowerStore(Path(out_dir) / "runs", plan).failures(plan.tasks())


def resumable(plan: PowerPlan, out_dir: Path) -> int:
    """How many of the plan's studies ``out_dir`` already holds."""
    store = PowerStore(Path(out_dir) / "runs", plan)
    return sum(store.has(t) for t in plan.tasks())


__all__ = ["PowerTasksFailedError", "refused_studies", "resumable", "run_power"]
