"""What a power run simulates: a grid of subject counts, and per count many independent studies.

A power analysis asks how often a study of ``n`` subjects finds each effect. Each cell of the
grid (a subject count) holds ``studies`` simulated studies, each the study's full protocol and
full analysis on its own freshly drawn population: study ``k`` of ``n`` subjects has the seed
:func:`study_seed` derives from ``(base seed, n, k)`` (numpy ``SeedSequence``), so every study is
independent of every other, in its cell and across cells, and the same plan gives the same
studies wherever and in whatever order they run. A task is one whole study (coarse: it runs its
subjects one after the other, in the worker that got it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.io.provenance import source_fingerprint

if TYPE_CHECKING:
    from teleoplab.studies.base import AnyStudy, StudyConfig

#: Config fields a power run sets itself (or that do not change a study's numbers).
RUN_FIELDS = ("subjects", "seed", "scheduler", "workers", "progress")


def parse_subjects(text: str) -> tuple[int, ...]:
    """``"6,8,12"`` as ``(6, 8, 12)``: distinct whole numbers, sorted."""
    try:
        counts = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise ConfigError(
            f"--subjects takes comma-separated whole numbers (6,8,12); got {text!r}"
        ) from None
    if not counts:
        raise ConfigError("--subjects needs at least one subject count (e.g. 6,8,12)")
    if len(set(counts)) != len(counts):
        raise ConfigError(f"--subjects lists a count twice: {text!r}")
    return tuple(sorted(counts))


def study_seed(base_seed: int, subjects: int, index: int) -> int:
    """The population seed of study ``index`` of the ``subjects`` cell (a 32-bit number)."""
    return int(np.random.SeedSequence([base_seed, subjects, index]).generate_state(1)[0])


def config_key(study: AnyStudy, config: StudyConfig) -> str:
    """12 hex digits naming the study, the code that runs it
    (:func:`~teleoplab.io.provenance.source_fingerprint`) and every design setting of
    ``config`` except those a power run sets per task (:data:`RUN_FIELDS`): the key its stored
    studies are filed by, so studies made by other code are never mixed in."""
    fields = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)
              if f.name not in RUN_FIELDS}  # fmt: skip
    doc = {"study": study.name, "code": source_fingerprint(), **fields}
    text = json.dumps(doc, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def design_settings(config: StudyConfig) -> dict[str, Any]:
    """The design settings the key is made of, as JSON-safe values (for ``power.json``)."""
    return {f.name: json.loads(json.dumps(getattr(config, f.name), default=str))
            for f in dataclasses.fields(config) if f.name not in RUN_FIELDS}  # fmt: skip


def _with(config: StudyConfig, **changes: Any) -> StudyConfig:
    """``config`` with ``changes`` (fields of the study's own Config; it checks them)."""
    return dataclasses.replace(config, **changes)


@dataclass(frozen=True)
class PowerTask:
    """One simulated study of the grid: the study, its full config (subjects and seed set, run
    in the worker's own process, no bars), its place in the grid and its configuration key."""

    study: AnyStudy
    config: StudyConfig
    subjects: int
    index: int
    key: str

    @property
    def seed(self) -> int:
        return int(self.config.seed)

    @property
    def name(self) -> str:
        """``n08-k0003-seed1234567``: the task's name, in the store and on the scheduler."""
        return f"n{self.subjects:03d}-k{self.index:04d}-seed{self.seed}"


@dataclass(frozen=True)
class PowerPlan:
    """A power grid: ``studies`` simulated studies at each of ``subject_counts``, on the design
    ``base`` (whose seed is the grid's base seed), tested at ``alpha``."""

    study: AnyStudy
    base: StudyConfig
    subject_counts: tuple[int, ...]
    studies: int
    alpha: float = 0.05

    def __post_init__(self) -> None:
        if not self.subject_counts:
            raise ConfigError("subject_counts: give at least one subject count")
        if not hasattr(self.base, "subjects"):
            raise ConfigError(f"study {self.study.name} has no subjects setting to vary")
        if self.studies < 1:
            raise ConfigError(f"--studies must be at least 1, got {self.studies}")
        if not 0.0 < self.alpha < 1.0:
            raise ConfigError(f"--alpha must lie between 0 and 1, got {self.alpha}")
        if self.base.seed < 0:
            raise ConfigError(f"--seed must be 0 or more for a power run, got {self.base.seed}")
        for n in self.subject_counts:  # the study's own bounds on subjects, by its own message
            _with(self.base, subjects=n)

    @property
    def key(self) -> str:
        return config_key(self.study, self.base)

    @property
    def code(self) -> str:
        """The source fingerprint of the code this run is planned with (part of :attr:`key`)."""
        return source_fingerprint()

    def tasks(self) -> list[PowerTask]:
        """Every study of the grid, smallest subject count first."""
        key = self.key
        return [PowerTask(self.study, self._config(n, k), n, k, key)
                for n in self.subject_counts for k in range(self.studies)]  # fmt: skip

    def _config(self, subjects: int, index: int) -> StudyConfig:
        """Study ``index`` of the ``subjects`` cell: its own seed, run inline, no bars."""
        seed = study_seed(self.base.seed, subjects, index)
        return _with(self.base, subjects=subjects, seed=seed, workers=0, progress=False,
                     scheduler=None)  # fmt: skip


__all__ = ["PowerPlan", "PowerTask", "config_key", "parse_subjects", "study_seed"]
