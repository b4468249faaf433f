"""Whole studies, one sub-package each, all of one shape (protocol, trial, metrics, statistics,
figures, report, study): protocols run on simulated subjects, then analyzed and reported.

Every study implements :class:`~teleoplab.studies.base.Study` (``run``, ``analyze``,
``report``); ``STUDIES`` maps each study's name to it, plug-ins included
(:mod:`.registry`). Above :mod:`teleoplab.analysis` in the direction of dependencies (a study
both simulates and analyzes); the console, the command line and the demo call these.
:mod:`.executor` runs a study's subjects in parallel and :mod:`.progress` shows one bar per
running subject.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from teleoplab.studies.base import AnyStudy

    STUDIES: dict[str, AnyStudy]

_studies: dict[str, AnyStudy] = {}


def __getattr__(name: str) -> dict[str, AnyStudy]:
    """``STUDIES`` is built on first use, so importing a study module (as a plug-in does)
    never loads every other study first."""
    if name == "STUDIES":
        if not _studies:
            from teleoplab.studies.registry import load_studies

            _studies.update(load_studies())
        return _studies
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["STUDIES"]
