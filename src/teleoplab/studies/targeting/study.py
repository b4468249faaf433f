"""The chapter 3 targeting study end to end: simulate the subjects, score them, report (3.3-3.5).

Each subject runs in a worker (:func:`~teleoplab.studies.executor.run_subjects`: local
processes, or Dask with a scheduler address) and is scored there too, so the expensive parts
spread over the cores: the session is simulated and written (:mod:`teleoplab.studies.
targeting.protocol`), then cut into trials and scored (:func:`teleoplab.studies.targeting.metrics.
score_session`), and its washout recordings aligned (:func:`teleoplab.analysis.washout.
washout_recording`). The parent gathers the tables, runs the statistics and writes the report
(:func:`teleoplab.studies.targeting.report.write_targeting_report`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from teleoplab.studies.targeting.protocol import SubjectPlan, SubjectResult, plan_study, run_subject


@dataclass(frozen=True)
class ScoredSubject:
    """A subject's result with its per-trial scores and aligned washout recordings."""

    result: SubjectResult
    trials: pd.DataFrame
    washout: list[Any]
    score_wall_s: float


@dataclass
class StudyOutcome:
    """Where the study went and how long it took."""

    out_dir: Path
    subjects: list[SubjectResult]
    report: Any
    timing: dict[str, float] = field(default_factory=dict)


def simulate_and_score(plan: SubjectPlan) -> ScoredSubject:
    """One subject in a worker: simulate, then score the session and align the washouts."""
    from teleoplab.analysis.washout import washout_recording
    from teleoplab.calibration.recording import read_recording
    from teleoplab.io.sessionlog import read_session
    from teleoplab.studies.targeting.metrics import score_session

    result = run_subject(plan)
    t0 = time.perf_counter()
    trials = score_session(read_session(result.session))
    washout = [washout_recording(read_recording(p), tested) for tested, p in result.washout]
    return ScoredSubject(result, trials, washout, time.perf_counter() - t0)


def run_targeting_study(
    out_dir: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    **design: Any,
) -> StudyOutcome:
    """Simulate the subjects through chapter 3 and write everything into ``out_dir``.

    ``design`` holds the keywords of :func:`~teleoplab.studies.targeting.protocol.plan_study`
    (``subjects=12``, ``seed=0``, ``config``, ``calibration_loops``, ``washout_loops``,
    ``allow_fold``, ``allow_folded_fit``, ``population_file``); an unknown keyword is refused
    there. ``scheduler``/``workers``/``progress`` go to
    :func:`~teleoplab.studies.executor.run_subjects`.
    """
    from teleoplab.studies.executor import run_subjects

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    plans = plan_study(out, **design)
    scored = run_subjects(simulate_and_score, plans, scheduler=scheduler, workers=workers,
                          progress=progress, desc="targeting subjects")  # fmt: skip
    wall_sim = time.perf_counter() - wall0
    timing = {
        "simulated_s": sum(s.result.simulated_s for s in scored),
        "wall_subjects_s": wall_sim,
        "subject_cpu_s": sum(s.result.wall_s + s.score_wall_s for s in scored),
    }
    timing["realtime_factor"] = timing["simulated_s"] / timing["wall_subjects_s"]
    _write_summary(out, scored, timing)  # first, so a failing report loses nothing
    pd.concat([s.trials for s in scored], ignore_index=True).to_csv(out / "trials.csv", index=False)
    report = _report(scored, out)
    timing["wall_total_s"] = time.perf_counter() - wall0
    _write_summary(out, scored, timing)
    return StudyOutcome(out, [s.result for s in scored], report, timing)


def _report(scored: list[ScoredSubject], out: Path) -> Any:
    from teleoplab.mapping import load_mapping
    from teleoplab.studies.targeting.mapping_order import INDIVIDUAL

    mappings = {s.result.subject: {n: load_mapping(p) for n, p in s.result.mappings.items()}
                for s in scored}  # fmt: skip
    return report_targeting(
        out,
        pd.concat([s.trials for s in scored], ignore_index=True),
        tlx=pd.DataFrame([row for s in scored for row in s.result.tlx]),
        preferences={s.result.subject: s.result.preference for s in scored},
        washout=[w for s in scored for w in s.washout],
        subject_mappings=mappings,
        individual_fits={s.result.subject: (mappings[s.result.subject][INDIVIDUAL],
                                            s.result.arm_length_m) for s in scored},
        example_log=scored[0].result.session,
    )  # fmt: skip


def report_targeting(
    out: Path,
    trials: pd.DataFrame,
    *,
    tlx: pd.DataFrame | None,
    preferences: dict[str, str | None] | None,
    washout: list[Any] | None,
    subject_mappings: dict[str, dict[str, Any]] | None,
    individual_fits: dict[str, tuple[Any, float]] | None,
    example_log: str | Path | None,
    population_fit: Any = None,
) -> Any:
    """The study's statistics (3.4-3.5) and report from the gathered tables, for the simulated
    study and for recorded logs (:mod:`teleoplab.studies.targeting.logs`) alike.

    ``population_fit`` (default Table 3.1's) is what the individual fits are compared with
    (3.5); ``example_log``: the session log whose sixth trial is drawn as Fig. 3.5."""
    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.mapping import population_mapping
    from teleoplab.mapping.geometry import RobotWorkspace
    from teleoplab.studies.targeting.report import write_targeting_report
    from teleoplab.studies.targeting.statistics import analyze_targeting

    results = analyze_targeting(
        trials,
        tlx=tlx,
        preferences=preferences,
        washout_recordings=washout,
        subject_mappings=subject_mappings,
        individual_fits=individual_fits,
        robot_workspace=RobotWorkspace.from_arm(PR2_RIGHT_ARM),
        population_fit=population_fit if population_fit is not None else population_mapping(),
    )
    example = _example_trial(example_log) if example_log is not None else None
    return write_targeting_report(results, out, example_trial=example)


def _example_trial(log: str | Path) -> Any:
    """A reach from ``log`` for Fig. 3.5 (its sixth trial, or the last one)."""
    from teleoplab.io.sessionlog import read_session
    from teleoplab.studies.targeting.metrics import cut_trials

    trials = cut_trials(read_session(log))
    return trials[min(5, len(trials) - 1)] if trials else None


def _write_summary(out: Path, scored: list[ScoredSubject], timing: dict[str, float]) -> None:
    """study.json: timing, and per subject the order, the chain's counts and the preference."""
    doc = {
        "timing": timing,
        "subjects": [
            {"subject": s.result.subject, "order": list(s.result.order),
             "arm_length_m": s.result.arm_length_m, "preference": s.result.preference,
             "chain_counts": s.result.counts, "mapping_folds": s.result.folds,
             "simulated_s": s.result.simulated_s,
             "wall_s": s.result.wall_s, "session": s.result.session}
            for s in scored
        ],
    }  # fmt: skip
    (out / "study.json").write_text(json.dumps(doc, indent=2))


__all__ = [
    "ScoredSubject",
    "StudyOutcome",
    "report_targeting",
    "run_targeting_study",
    "simulate_and_score",
]
