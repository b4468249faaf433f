"""The mimicry diagnostic (6.2): one person's scores against a reference population.

6.2 envisions software that scores a patient's mimicry "about how close his or her patient is
to having normal motor function" and shows "the areas in the subject's workspace in which
errors were most abnormal". Each score of :mod:`.diagnostic_scores` is given as the
percentile of the reference population's values (:func:`scipy.stats.percentileofscore`,
mean of the strict and weak ranks); the workspace map gives, per 5 cm cell, how many
reference standard deviations the person's error after the reference mapping (a variable
similarity fitted to the whole reference population, like Table 3.1) lies from the
reference's mean there. A person who is also in the reference is left out of it.

This is a research tool, not a medical device: percentiles against nine simulated people (or
a lab's own recordings) say how unusual a mimicry session is, not whether anyone is well.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import percentileofscore

from teleoplab.errors import InputError
from teleoplab.studies.mimicry.diagnostic_scores import SCORES, PersonScores, person_scores
from teleoplab.studies.mimicry.metrics import SubjectAnalysis
from teleoplab.validation import FloatArray

#: what each person's analysis fits (tests 1-3): the three the scores read
DIAGNOSTIC_MODELS = ("cartesian", "similarity", "variable-similarity")
MIN_REFERENCE_PER_CELL = 3


@dataclass(frozen=True)
class Diagnosis:
    person: PersonScores
    reference: list[PersonScores]
    percentiles: dict[str, float]
    cell_z: FloatArray  # (ny, nx): standard deviations from the reference mean; NaN: no data
    reference_name: str

    def most_unusual_cells(self, n: int = 3) -> list[tuple[float, float, float]]:
        """``(x_m, y_m, z)`` of the ``n`` cells farthest from the reference (cell centres)."""
        from teleoplab.studies.mimicry.diagnostic_scores import MAP_CELL_M, MAP_EXTENT_M

        z = np.nan_to_num(np.abs(self.cell_z), nan=-1.0)
        order = np.argsort(z, axis=None)[::-1][:n]
        out = []
        for flat in order:
            j, i = np.unravel_index(flat, z.shape)
            if z[j, i] < 0:
                break
            x = MAP_EXTENT_M[0] + (i + 0.5) * MAP_CELL_M
            y = MAP_EXTENT_M[1] + (j + 0.5) * MAP_CELL_M
            out.append((float(x), float(y), float(self.cell_z[j, i])))
        return out

    def to_json(self) -> dict[str, object]:
        ref = {k: [p.values[k] for p in self.reference] for k in SCORES}
        return {
            "subject": self.person.subject,
            "reference": self.reference_name,
            "n_reference": len(self.reference),
            "scores": {k: {"value": self.person.values[k], "unit": SCORES[k][1],
                           "percentile": self.percentiles[k],
                           "reference_median": float(np.median(ref[k]))} for k in SCORES},
            "most_unusual_cells": [{"x_m": x, "y_m": y, "z": z}
                                   for x, y, z in self.most_unusual_cells()],
            "note": "research tool, not a medical device",
        }  # fmt: skip


def analyze_people(
    folders: Sequence[Path], *, workers: int | None = None, progress: bool = False
) -> list[SubjectAnalysis]:
    """Each person's preprocessed recordings and tests 1-3 (of the three scored models)."""
    from teleoplab.studies.base import log_paths
    from teleoplab.studies.executor import run_subjects
    from teleoplab.studies.mimicry.metrics import VS_METHOD, analyze_subject, find_recordings

    found = find_recordings(log_paths(list(folders)))
    tasks = [(s, p, VS_METHOD, DIAGNOSTIC_MODELS) for s, p in found.items()]
    return list(run_subjects(analyze_subject, tasks, workers=workers, progress=progress,
                             desc="analyzing"))  # fmt: skip


def reference_mapping(subjects: Sequence[SubjectAnalysis]) -> object:
    """A variable similarity fitted to every reference recording at once (like Table 3.1)."""
    from teleoplab.calibration.validation import TrainingSet

    everyone = [r for s in subjects for r in s.recordings]
    arm = float(np.median([s.arm_length_m for s in subjects]))
    return TrainingSet.stack(everyone).fit("variable-similarity", arm)


def diagnose(
    people: Sequence[SubjectAnalysis], reference: Sequence[SubjectAnalysis], reference_name: str
) -> list[Diagnosis]:
    """One :class:`Diagnosis` per person; each is left out of the reference if in it."""
    out = []
    for person in people:
        ref = [s for s in reference if s.subject != person.subject]
        if len(ref) < 2:
            raise InputError(
                f"the reference needs two or more people besides {person.subject}, has {len(ref)}"
            )
        mapping = reference_mapping(ref)
        ref_scores = [person_scores(s, mapping) for s in ref]
        scores = person_scores(person, mapping)
        pct = {k: float(percentileofscore([r.values[k] for r in ref_scores], scores.values[k],
                                          kind="mean")) for k in SCORES}  # fmt: skip
        out.append(Diagnosis(scores, ref_scores, pct, _cell_z(scores, ref_scores), reference_name))
    return out


def _cell_z(person: PersonScores, reference: Sequence[PersonScores]) -> FloatArray:
    cells = np.stack([r.cell_error_mm for r in reference])
    enough = np.sum(np.isfinite(cells), axis=0) >= MIN_REFERENCE_PER_CELL
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN cells stay NaN
        mean = np.nanmean(np.where(enough, cells, np.nan), axis=0)
        sd = np.nanstd(np.where(enough, cells, np.nan), axis=0, ddof=1)
        z: FloatArray = np.where(enough & (sd > 0), (person.cell_error_mm - mean) / sd, np.nan)
    return z


__all__ = ["DIAGNOSTIC_MODELS", "Diagnosis", "analyze_people", "diagnose", "reference_mapping"]
