"""Write the targeting study's results: results.json, CSV tables and the figures (3.4–3.5).

Numbers are written before figures, so a figure that fails to draw never loses the results.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from matplotlib.figure import Figure

from teleoplab.analysis.boxplot_brackets import format_p
from teleoplab.analysis.subject_anova import AnovaResult
from teleoplab.analysis.trial_figure import trial_figure
from teleoplab.analysis.warp_figure import warp_figure
from teleoplab.errors import TeleoplabError
from teleoplab.studies.reproduction import write_reproduction
from teleoplab.studies.targeting import figures as figs
from teleoplab.studies.targeting.metrics import TargetingTrial
from teleoplab.studies.targeting.statistics import TargetingResults


@dataclass(frozen=True)
class ReportFigure:
    """A written figure and one sentence on what it shows."""

    path: Path
    sentence: str


@dataclass
class TargetingReport:
    """Where everything went."""

    out_dir: Path
    results_json: Path
    tables: dict[str, Path] = field(default_factory=dict)
    figures: list[ReportFigure] = field(default_factory=list)
    failures: dict[str, str] = field(default_factory=dict)
    """Figures that could not be drawn, with the reason."""


def write_report(
    results: TargetingResults,
    out_dir: str | Path,
    *,
    dpi: int = 120,
    example_trial: TargetingTrial | None = None,
) -> TargetingReport:
    """Write results.json, trials.csv, subject_means.csv (+ tlx/washout CSVs) and the PNGs.

    ``example_trial`` adds a drawing of one trial with the geometry of its metrics (like
    Fig. 3.5). A figure that fails to draw is listed in ``failures`` and the rest still are.
    """
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    report = TargetingReport(out, out / "results.json")
    doc = results.to_json()
    report.results_json.write_text(json.dumps(doc, indent=2, allow_nan=False))
    report.tables["reproduction"] = write_reproduction("targeting", doc, out)
    trials = results.trials.assign(kept=results.trials.index.isin(results.kept_trials.index))
    tables = {
        "trials": trials,
        "subject_means": results.subject_means,
        "tlx": results.tlx,
        "washout": results.washout,
    }
    for name, table in tables.items():
        if table is not None:
            report.tables[name] = out / f"{name}.csv"
            table.to_csv(report.tables[name], index=False)
    for name, draw, say in _figures(results, example_trial):
        path = out / "figures" / f"{name}.png"
        try:
            draw().savefig(path, dpi=dpi)
            sentence = say()
        except (TeleoplabError, ValueError, RuntimeError) as exc:
            report.failures[name] = f"{type(exc).__name__}: {exc}"
            continue
        report.figures.append(ReportFigure(path, sentence))
    return report


def figure_sentences(
    results: TargetingResults, example_trial: TargetingTrial | None = None
) -> dict[str, str]:
    """Each figure's name and its sentence, without drawing it."""
    return {name: say() for name, _, say in _figures(results, example_trial)}


Draw = Callable[[], Figure]
Say = Callable[[], str]

WARPS_SENTENCE = (
    "Each subject's workspace (a semicircle of their arm length, with a grid) carried through "
    "their individually-fit variable similarity, over the robot's workspace."
)


def _figures(
    results: TargetingResults, example: TargetingTrial | None
) -> list[tuple[str, Draw, Say]]:
    """(name, drawing, sentence) for every figure the results can support."""
    r = results
    figures: list[tuple[str, Draw, Say]] = []
    if r.individual_fits:
        figures.append(("fig3_4_individual_warps", lambda: _warps(r), lambda: WARPS_SENTENCE))
    if example is not None:
        figures.append(("fig3_5_example_trial", lambda: _example(example),
                        lambda: _example_sentence(example)))  # fmt: skip
    for name, metrics in figs.METRIC_FIGURES.items():
        figures.append((name, _metric_draw(r, metrics), _metric_say(r, metrics)))
    if r.tlx is not None:
        figures.append(("fig3_11_tlx", lambda: figs.tlx_figure(r), lambda: _tlx_sentence(r)))
    if r.washout is not None:
        figures.append(
            ("fig3_12_washout", lambda: figs.washout_figure(r), lambda: _washout_sentence(r))
        )
    if r.preferences is not None:
        figures.append(("fig3_13_preference", lambda: figs.preference_figure(r),
                        lambda: _preference_sentence(r)))  # fmt: skip
    return figures


def _warps(results: TargetingResults) -> Figure:
    return warp_figure(results.individual_fits, results.robot_workspace)


def _example(trial: TargetingTrial) -> Figure:
    return trial_figure(trial.t_s, trial.human_xy_m, trial.robot_xy_m, trial.target_xy_m)


def _example_sentence(trial: TargetingTrial) -> str:
    return (
        f"One trial of subject {trial.subject} under {trial.mapping}: the robot's path, the "
        "1 cm circle that gives the initial direction, and the speeds that segment it."
    )


def _metric_draw(results: TargetingResults, metrics: tuple[str, ...]) -> Draw:
    return lambda: figs.metric_figure(results, metrics)


def _metric_say(results: TargetingResults, metrics: tuple[str, ...]) -> Say:
    return lambda: figs.figure_sentence(results, metrics)


def _tlx_sentence(results: TargetingResults) -> str:
    tests = [t for t in results.tlx_tests.values() if isinstance(t, AnovaResult)]
    hits = [t.dv for t in tests if t.effects["mapping"].significant]
    if not tests:
        return "NASA-TLX ratings per mapping (no ANOVA could be computed)."
    who = " (modelled answers of simulated people)" if figs.surveys_modelled(results) else ""
    return (
        f"NASA-TLX ratings per mapping{who} (lower is less demanding); the three-way ANOVA found "
        + (
            f"a mapping effect on {', '.join(hits)}."
            if hits
            else "no mapping effect on any of the six questions."
        )
    )


def _washout_sentence(results: TargetingResults) -> str:
    if results.washout is None:
        return ""
    best = results.washout.groupby("transformed_by")["mean_distance_m"].mean().idxmin()
    test = results.washout_test
    extra = ""
    if isinstance(test, AnovaResult):
        e = test.effects["tested_before"]
        verdict = "an" if e.significant else "no significant"
        extra = (
            f"; {verdict} after-effect of the mapping tested before (F = {e.f:.3g}, "
            f"{format_p(e.p)}; {e.correction_text()})"
        )
    return (
        f"Washout mimicry error by the mapping applied (outline) and the mapping tested "
        f"before (fill): {best} brings the human's motion closest to the robot's{extra}."
    )


def _preference_sentence(results: TargetingResults) -> str:
    if results.preferences is None:
        return ""
    counts = {m: results.preferences.get(m, 0) for m in results.mappings}
    listing = ", ".join(f"{n} {m}" for m, n in counts.items())
    who = "; modelled answers of simulated people" if figs.surveys_modelled(results) else ""
    return f"Final preference ({listing}{who})."
