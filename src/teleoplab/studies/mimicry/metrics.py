"""One subject's part of the chapter 2 analysis (2.5): read the subject's mimicry recordings,
preprocess them (2.3: resample, align, trim, gaps; :mod:`teleoplab.calibration.preprocess`) and
run the within-subject validation tests 1-3 on the four models
(:mod:`teleoplab.calibration.validation`); their variable similarity fitted on all of them is
kept for Fig. 2.10.

The practice viewing (motion ``ch2/practice``) is not analyzed: 2.5 uses "the fourteen
recordings for one subject".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.errors import InputError
from teleoplab.studies.progress import report_progress

if TYPE_CHECKING:
    from teleoplab.calibration.preprocess import Preprocessed
    from teleoplab.calibration.validation import ValidationRow
    from teleoplab.mapping import VariableSimilarity

PRACTICE_MOTION = "ch2/practice"
VS_METHOD = "refined"
"""The mapping part's default: the segment-plane fit of 2.4.4, then least squares on all samples."""


@dataclass(frozen=True)
class SubjectAnalysis:
    """One subject's preprocessed recordings and rows of tests 1-3."""

    subject: str
    recordings: list[Preprocessed]
    rows: list[ValidationRow]
    vs_mapping: VariableSimilarity
    arm_length_m: float


def model_settings(vs_method: str) -> dict[str, dict[str, object]]:
    return {"variable-similarity": {"method": vs_method}}


def analyze_subject(
    task: tuple[str, list[Path], str] | tuple[str, list[Path], str, tuple[str, ...]],
) -> SubjectAnalysis:
    """Read, preprocess and validate (tests 1-3) one subject's recordings; the task is
    ``(subject, paths, vs_method[, models])`` (default models: 2.5's four)."""
    from teleoplab.calibration.preprocess import preprocess
    from teleoplab.calibration.recording import read_recording
    from teleoplab.calibration.validation import MODEL_NAMES, fit_mapping, run_validation

    subject, paths, vs_method = task[:3]
    models: tuple[str, ...] = task[3] if len(task) == 4 else MODEL_NAMES
    recs = []
    for k, path in enumerate(paths):
        rec = read_recording(path)
        if rec.metadata.motion != PRACTICE_MOTION:
            recs.append(preprocess(rec))
        report_progress(k + 1, len(paths) + 1)  # the last step: the validation tests
    if len(recs) < 2:
        raise InputError(f"subject {subject}: needs two or more recordings, found {len(recs)}")
    settings = model_settings(vs_method)
    rows = run_validation(recs, tests=(1, 2, 3), models=models, settings=settings)
    arm = recs[0].metadata.human_arm_length_m
    vs = fit_mapping("variable-similarity", recs, validation_arm_length_m=arm,
                     settings=settings["variable-similarity"])  # fmt: skip
    report_progress(len(paths) + 1, len(paths) + 1)
    return SubjectAnalysis(subject, recs, rows, vs, arm)


def find_recordings(folders: Sequence[Path]) -> dict[str, list[Path]]:
    """``<folder>/<subject>/*.mcap`` of every folder, by subject, in file-name order; a subject
    found in two folders is refused."""
    found: dict[str, list[Path]] = {}
    for folder in map(Path, folders):
        if not folder.is_dir():
            raise InputError(f"{folder}: no such folder of mimicry recordings")
        for d in sorted(p for p in folder.iterdir() if p.is_dir()):
            paths = sorted(d.glob("*.mcap"))
            if paths and d.name in found:
                raise InputError(f"subject {d.name} has recordings in two folders ({d})")
            if paths:
                found[d.name] = paths
    if not found:
        raise InputError(
            f"no recordings under {', '.join(map(str, folders))}; expected "
            "<subject>/<trial>.mcap folders as written by `teleoplab study mimicry`"
        )
    return found


def lags_s(subjects: Sequence[SubjectAnalysis]) -> list[float]:
    return [float(r.report.lag_s) for s in subjects for r in s.recordings]


def gap_counts(subjects: Sequence[SubjectAnalysis]) -> dict[str, int]:
    reports = [r.report.gaps for s in subjects for r in s.recordings]
    return {
        "filled_gaps": int(np.sum([g.filled_gaps for g in reports])),
        "cut_gaps": int(np.sum([g.cut_gaps for g in reports])),
    }


def rotation_slope_rad_per_m(vs_mapping: VariableSimilarity) -> float:
    """``a_theta``: how the variable similarity's rotation changes with lateral position.

    Positive means the mapping turns counter-clockwise more to the right, i.e. it undoes a
    person whose movements turn clockwise right of their axis (Ghez et al.; 2.5's Fig. 2.10).
    """
    return float(vs_mapping.params_.a_theta_rad_per_m)


__all__ = [
    "SubjectAnalysis",
    "analyze_subject",
    "find_recordings",
    "gap_counts",
    "lags_s",
    "model_settings",
    "rotation_slope_rad_per_m",
]
