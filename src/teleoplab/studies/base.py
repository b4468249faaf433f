"""The one interface every study implements, so a reader who knows one study knows all three.

A study is three verbs over data on disk (STYLE: stages talk through data):

* ``run(config, out_dir) -> logs``: simulate the subjects and write their session logs;
* ``analyze(logs, config) -> results``: score and test them, from the logs alone, so logs
  recorded anywhere (the console, the runtime, another machine) are analyzed the same way;
* ``report(results, out_dir) -> files``: write ``results.json`` (``results.to_json()``), the
  tables, the figures and the study's page; return every file written.

A study's settings are one frozen :class:`StudyConfig` subclass whose fields carry their help,
bounds and choices (:func:`setting`); the config validates itself on construction and raises
:class:`~teleoplab.errors.ConfigError`, so a bad value gives the same message from Python as
from ``teleoplab study NAME`` (whose options are generated from these fields). ``quick()`` is
the preset for a look in about a minute.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from numbers import Real
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Generic, Protocol, Self, TypeAlias, TypeVar

from teleoplab.errors import ConfigError

if TYPE_CHECKING:
    import pandas as pd

T = TypeVar("T")


def setting(
    default: T,
    help: str,
    *,
    low: float | None = None,
    high: float | None = None,
    choices: Sequence[str] | None = None,
    cli: bool = True,
) -> T:
    """A config field with its help text, inclusive bounds ``low``/``high`` (``None`` passes
    them) and ``choices``; ``cli=False`` keeps it out of the command line."""
    meta = {"help": help, "low": low, "high": high, "choices": choices, "cli": cli}
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class StudyConfig:
    """What every study takes: the seed and where its subjects run. Subclasses add their own
    fields (all with defaults) and a ``QUICK`` preset; :meth:`check` adds checks beyond bounds.
    """

    QUICK: ClassVar[Mapping[str, object]] = {}

    seed: int = setting(0, "Study seed: the same seed gives the same study.")
    scheduler: str | None = setting(
        None,
        "Dask scheduler address (tcp://127.0.0.1:8786); its workers must see OUT (same "
        "machine or a shared disk). Default: local processes.",
    )
    workers: int | None = setting(
        None, "Local worker processes (default: one per core; 0: in this process).", low=0
    )
    progress: bool = setting(True, "Show progress bars.", cli=False)
    ablate: tuple[str, ...] = setting(
        (),
        "Switch this mechanism of the simulated people off (repeatable; --list-mechanisms "
        "lists them): an ablation, to see which mechanisms produce an effect.",
    )

    #: The study whose people's mechanisms ``ablate`` names (``operator.mechanisms``).
    MECHANISMS_OF: ClassVar[str | None] = None

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _check_field(f, getattr(self, f.name))
        object.__setattr__(self, "ablate", tuple(self.ablate))
        if self.ablate:
            if self.MECHANISMS_OF is None:
                raise ConfigError(f"{type(self).__name__} has no mechanisms to ablate")
            from teleoplab.operator.mechanisms import check_ablation

            check_ablation(self.MECHANISMS_OF, self.ablate)
        self.check()

    def check(self) -> None:
        """Checks that need more than one field or the study's own rules (raise ConfigError)."""

    @classmethod
    def quick(cls, **changes: object) -> Self:
        """The small preset of this study (a look in about a minute), with ``changes``."""
        fields: dict[str, Any] = {**cls.QUICK, **changes}  # by name; the config checks each
        return cls(**fields)


def _check_field(f: dataclasses.Field[object], value: object) -> None:
    low, high, choices = f.metadata.get("low"), f.metadata.get("high"), f.metadata.get("choices")
    if value is None or isinstance(value, bool):
        return
    if low is not None and isinstance(value, Real) and value < low:
        raise ConfigError(f"{f.name} must be at least {low}, got {value}")
    if high is not None and isinstance(value, Real) and value > high:
        raise ConfigError(f"{f.name} must be at most {high}, got {value}")
    if choices is not None and value not in choices:
        raise ConfigError(f"{f.name} must be one of {', '.join(choices)}; got {value!r}")


class Results(Protocol):
    """What ``analyze`` returns: everything the study reports, computed from the logs."""

    def to_json(self) -> dict[str, object]:
        """The numbers of ``results.json`` (plain JSON types; NaN as null)."""
        ...

    def describe(self) -> list[str]:
        """A few lines for the terminal: who was analyzed and what the tests found."""
        ...


C = TypeVar("C", bound=StudyConfig)
R = TypeVar("R", bound=Results)


class Study(ABC, Generic[C, R]):
    """One study: its name on the command line, a one-line summary, its config class and the
    three verbs. ``logs_help`` says what ``analyze`` reads (``--logs`` on the command line)."""

    name: ClassVar[str]
    summary: ClassVar[str]
    Config: type[C]
    logs_help: ClassVar[str]

    @abstractmethod
    def run(self, config: C, out_dir: Path) -> Path:
        """Simulate the study into ``out_dir``; return the folder of logs ``analyze`` reads."""

    @abstractmethod
    def analyze(self, logs: Path | Sequence[Path], config: C) -> R:
        """Score and test the session logs in ``logs`` (files, or folders holding them)."""

    @abstractmethod
    def report(self, results: R, out_dir: Path) -> list[Path]:
        """Write results.json, tables, figures and the study's page; return the files."""

    def tested_effects(self, results: R) -> pd.DataFrame:
        """Every effect ``analyze`` tested, one row each
        (:data:`teleoplab.studies.power.effects.EFFECT_COLUMNS`): what ``teleoplab study
        power`` counts. A study that does not say cannot be planned with it."""
        raise ConfigError(f"study {self.name} does not list the effects it tests, so its "
                          "power cannot be estimated (Study.tested_effects)")  # fmt: skip

    def subject_table(self, results: R) -> pd.DataFrame:
        """The per-subject values the study's tests ran on (what a power run stores)."""
        raise ConfigError(f"study {self.name} does not give its per-subject table "
                          "(Study.subject_table)")  # fmt: skip


#: A study of some config and results: what a registry of studies holds (each study's config
#: is made from its own ``Config``, so nothing is lost by not naming the types here).
AnyStudy: TypeAlias = Study[Any, Any]


def log_paths(logs: Path | str | Sequence[Path | str]) -> list[Path]:
    """``analyze``'s argument as a list of paths (one path or several)."""
    if isinstance(logs, str | Path):
        return [Path(logs)]
    return [Path(p) for p in logs]


__all__ = ["AnyStudy", "Results", "Study", "StudyConfig", "log_paths", "setting"]
