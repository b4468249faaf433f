"""The chapter 2 analysis (2.5) of mimicry recordings, from the session logs on disk.

Every subject is analyzed in parallel through the executor
(:func:`~teleoplab.studies.mimicry.metrics.analyze_subject`: tests 1-3); then test 4 (leave one
subject out) runs over everyone (:mod:`teleoplab.calibration.validation`). Per test, the errors
are averaged per subject and model, and a two-way ANOVA with the fixed factor mapping and the
random factor subject (one value per cell, so the mapping effect is tested against the mapping
x subject interaction) is followed by Tukey-Kramer comparisons at alpha = 0.05
(:mod:`teleoplab.analysis.subject_anova`).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypedDict

import pandas as pd

from teleoplab.analysis.subject_anova import AnovaResult, anova_with_posthoc
from teleoplab.studies.base import log_paths
from teleoplab.studies.executor import SubjectsFailedError, run_subjects
from teleoplab.studies.mimicry.metrics import (
    VS_METHOD,
    SubjectAnalysis,
    analyze_subject,
    find_recordings,
    model_settings,
)


class MimicrySettings(TypedDict, total=False):
    """How the analysis ran: the variable similarity's fit method, who was left out, and
    (when not 2.5's four) the models compared."""

    vs_method: str
    failed_subjects: dict[str, str]  # subject -> why
    models: list[str]


@dataclass
class MimicryResults:
    """Everything 2.5 reports, computed from the recordings."""

    rows: pd.DataFrame  # one row per test, model, subject and validation recording
    per_subject: pd.DataFrame  # mean error per test, model and subject
    anovas: dict[int, AnovaResult]
    eta_squared: dict[int, float]
    subjects: list[SubjectAnalysis]
    settings: MimicrySettings = field(
        default_factory=lambda: MimicrySettings(vs_method=VS_METHOD, failed_subjects={})
    )

    @property
    def models(self) -> tuple[str, ...]:
        """The models analysed, in their order (2.5's four unless told otherwise)."""
        return tuple(self.settings.get("models") or _models())

    def mean_errors_m(self) -> pd.DataFrame:
        """Mean over subjects: tests as rows, models as columns [m]."""
        table = self.per_subject.groupby(["test", "model"]).error_m.mean().unstack()
        return table[[m for m in self.models if m in table.columns]]

    def to_json(self) -> dict[str, object]:
        """results.json (:mod:`teleoplab.studies.mimicry.results_json`)."""
        from teleoplab.studies.mimicry.results_json import results_to_json

        return results_to_json(self)

    def describe(self) -> list[str]:
        """Who was left out, the mean error per test and model, and each test's ANOVA."""
        failed = self.settings.get("failed_subjects", {})
        lines = [f"left out: {s}: {why}" for s, why in failed.items()]
        table = (self.mean_errors_m() * 1000).round(1)
        lines += ["mean error per test and model [mm] (2.5):", *table.to_string().splitlines()]
        for test, anova in self.anovas.items():
            e = anova.effects["model"]
            pairs = ", ".join(f"{p.a}<>{p.b}" for p in anova.pairs if p.significant) or "none"
            lines.append(
                f"test {test}: F({e.df:.0f},{e.df_resid:.0f}) = {e.f:.2f}, p = {e.p:.4g}, "
                f"{e.correction_text()}, eta^2 = {self.eta_squared[test]:.3f}; Tukey-Kramer "
                f"pairs: {pairs}"
            )
        return lines


def _models() -> tuple[str, ...]:
    from teleoplab.calibration.validation import MODEL_NAMES

    return tuple(MODEL_NAMES)


def analyze_study(
    recordings: Path | Sequence[Path],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    vs_method: str = VS_METHOD,
    models: Sequence[str] | None = None,
) -> MimicryResults:
    """The whole of 2.5 over the recordings in ``recordings``: a folder of subject folders
    (``<out>/recordings``), or several. ``models``: 2.5's four by default (``teleoplab
    mapping compare`` passes every model)."""
    from teleoplab.calibration.validation import rows_to_frame, validation_test

    names = tuple(models or _models())
    tasks = [(s, p, vs_method, names) for s, p in find_recordings(log_paths(recordings)).items()]
    subjects, failed = _analyze_subjects(tasks, scheduler, workers, progress)
    rows = [row for s in subjects for row in s.rows]
    if len(subjects) > 1:
        everyone = [r for s in subjects for r in s.recordings]
        # test 4's nine large fits run here, after the subjects: one thread per core (the
        # rows do not depend on it; numpy and the fits release the GIL)
        threads = workers if workers else (os.cpu_count() or 1)
        rows += validation_test(4, everyone, names, settings=model_settings(vs_method),
                                threads=threads)  # fmt: skip
    frame = rows_to_frame(rows)
    per_subject = frame.groupby(["test", "model", "subject"], as_index=False).error_m.mean()
    anovas, eta = {}, {}
    for test, data in per_subject.groupby("test"):
        if data.subject.nunique() >= 2:
            anovas[int(test)] = anova_with_posthoc(data, "error_m", ["model", "subject"],
                                                   posthoc="model", levels=names)  # fmt: skip
            eta[int(test)] = eta_squared(data, "error_m", "model")
    settings = MimicrySettings(vs_method=vs_method, failed_subjects=failed)
    if models is not None:
        settings["models"] = list(names)
    return MimicryResults(frame, per_subject, anovas, eta, subjects, settings)


def _analyze_subjects(
    tasks: list[tuple[str, list[Path], str, tuple[str, ...]]],
    scheduler: str | None,
    workers: int | None,
    progress: bool,
) -> tuple[list[SubjectAnalysis], dict[str, str]]:
    """Analyse every subject; a subject whose recordings fail is left out and named, as long
    as two or more subjects remain (nothing computed for the others is lost)."""
    try:
        subjects = run_subjects(analyze_subject, tasks, scheduler=scheduler, workers=workers,
                                progress=progress, desc="analyzing subjects")  # fmt: skip
        return subjects, {}
    except SubjectsFailedError as exc:
        done = [s for s in exc.results if isinstance(s, SubjectAnalysis)]
        if len(done) < 2:
            raise
        failed = {tasks[i][0]: text.strip().splitlines()[-1] for i, text in exc.failures.items()}
        warnings.warn(f"left out of the analysis: {failed}", stacklevel=3)
        return done, failed


def eta_squared(data: pd.DataFrame, dv: str, factor: str) -> float:
    """``SS_factor / SS_total`` (the share of all variance the factor explains)."""
    grand = data[dv].mean()
    ss_total = float(((data[dv] - grand) ** 2).sum())
    groups = data.groupby(factor)[dv]
    ss_factor = float((groups.count() * (groups.mean() - grand) ** 2).sum())
    return ss_factor / ss_total if ss_total > 0 else float("nan")


__all__ = [
    "MimicryResults",
    "analyze_study",
    "eta_squared",
]
