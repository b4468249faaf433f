"""The power run's store: every finished study on disk as it finishes, so a run resumes.

``OUT/runs/KEY/`` holds the studies of one design (``KEY``: :func:`.plan.config_key`, its
settings in ``design.json``); each study is two Parquet files named by its place in the grid
and its seed (``n008-k0003-seed1234567.subjects.parquet`` and ``.effects.parquet``), the
effects written last, each to a temporary name first and then renamed, so a study is either
stored whole or not at all. A run that stops (interrupted, a crash, a lost cluster) leaves
every finished study; the same command again loads them and simulates only the rest, and
because each study's numbers depend only on its seed and design, the resumed run's numbers
are the uninterrupted run's.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.errors import ConfigError, FileFormatError
from teleoplab.io.outputs import writing
from teleoplab.studies.power.task import TaskResult

if TYPE_CHECKING:
    from teleoplab.studies.power.plan import PowerPlan, PowerTask

#: Columns the store adds to each study's effects: where in the grid, and its cost.
TASK_COLUMNS = ("subjects", "study_index", "seed", "cpu_s")


def _check_parquet() -> None:
    try:
        import pyarrow  # noqa: F401
    except ImportError:  # pragma: no cover - depends on the environment
        raise ConfigError(
            "a power run stores its studies as Parquet, which needs pyarrow; "
            "pip install 'teleoplab[power]'"
        ) from None


class PowerStore:
    """The studies of one design under ``root`` (``OUT/runs``)."""

    def __init__(self, root: Path, plan: PowerPlan) -> None:
        _check_parquet()
        self.folder = Path(root) / plan.key
        self._design = {"study": plan.study.name, "key": plan.key, "code": plan.code}

    def open(self, settings: dict[str, object]) -> PowerStore:
        """Create the folder and its ``design.json`` (the settings the key stands for)."""
        with writing(self.folder):
            self.folder.mkdir(parents=True, exist_ok=True)
            doc = {**self._design, "settings": settings}
            (self.folder / "design.json").write_text(json.dumps(doc, indent=2, sort_keys=True))
        return self

    def _path(self, task: PowerTask, part: str) -> Path:
        return self.folder / f"{task.name}.{part}.parquet"

    def _failed_path(self, task: PowerTask) -> Path:
        return self.folder / f"{task.name}.failed.json"

    def has(self, task: PowerTask) -> bool:
        """Whether ``task`` finished and was stored (its effects, or its refusal)."""
        return self._path(task, "effects").is_file() or self._failed_path(task).is_file()

    def save(self, task: PowerTask, result: TaskResult) -> None:
        """Store one finished study: its subjects, then its effects (the completion mark); a
        refused study as ``NAME.failed.json`` with the reason."""
        if result.failed or result.effects is None or result.subjects is None:
            doc = {"study": task.name, "subjects": task.subjects, "study_index": task.index,
                   "seed": task.seed, "cpu_s": result.cpu_s, "failed": result.failed}  # fmt: skip
            with writing(self._failed_path(task)):
                self._failed_path(task).write_text(json.dumps(doc, indent=2))
            return
        effects = result.effects.assign(subjects=task.subjects, study_index=task.index,
                                        seed=task.seed, cpu_s=result.cpu_s)  # fmt: skip
        for part, table in (("subjects", result.subjects), ("effects", effects)):
            path = self._path(task, part)
            tmp = path.with_suffix(".tmp")
            with writing(path):
                table.to_parquet(tmp, index=False)
                os.replace(tmp, path)

    def load(self, task: PowerTask) -> TaskResult:
        """A stored study, as it was stored."""
        if self._failed_path(task).is_file():
            doc = json.loads(self._failed_path(task).read_text())
            return TaskResult(None, None, float(doc["cpu_s"]), failed=str(doc["failed"]),
                              code=self._design["code"])  # fmt: skip
        effects = self._read(task, "effects")
        cpu_s = float(effects["cpu_s"].iloc[0]) if len(effects) else float("nan")
        subjects = self._read(task, "subjects")
        return TaskResult(subjects, effects.drop(columns=list(TASK_COLUMNS)), cpu_s,
                          code=self._design["code"])  # fmt: skip

    def effects(self, tasks: list[PowerTask]) -> pd.DataFrame:
        """The stored effects of ``tasks``, one table, with :data:`TASK_COLUMNS` (refused
        studies have none: :meth:`failures`)."""
        done = [self._read(t, "effects") for t in tasks if self._path(t, "effects").is_file()]
        if not done:
            raise ConfigError(f"none of the {len(tasks)} simulated studies could be analyzed; "
                              f"the reasons are in {self.folder}/*.failed.json")  # fmt: skip
        return pd.concat(done, ignore_index=True)

    def failures(self, tasks: list[PowerTask]) -> pd.DataFrame:
        """The refused studies of ``tasks``: subjects, seed, the reason."""
        rows = [self.load(t) for t in tasks if self._failed_path(t).is_file()]
        names = [t for t in tasks if self._failed_path(t).is_file()]
        return pd.DataFrame([{"subjects": t.subjects, "seed": t.seed, "failed": r.failed}
                             for t, r in zip(names, rows, strict=True)],
                            columns=["subjects", "seed", "failed"])  # fmt: skip

    def _read(self, task: PowerTask, part: str) -> pd.DataFrame:
        return read_stored(self._path(task, part))


def read_stored(path: Path) -> pd.DataFrame:
    """One stored table (``*.subjects.parquet`` or ``*.effects.parquet``); a damaged or
    foreign file is one clear error naming it and what to do."""
    try:
        table = pd.read_parquet(path)
    except Exception as exc:  # pyarrow raises its own errors for a damaged file
        raise FileFormatError(
            f"{path}: not a readable stored study ({type(exc).__name__}); "
            "delete it and run again to simulate that study anew"
        ) from None
    if path.name.endswith(".effects.parquet") and not set(TASK_COLUMNS) <= set(table.columns):
        raise FileFormatError(f"{path}: not a stored study's effects (no "
                              f"{', '.join(TASK_COLUMNS)}); delete it and run again")  # fmt: skip
    return table


__all__ = ["TASK_COLUMNS", "PowerStore", "read_stored"]
