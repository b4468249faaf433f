"""Write a pick-and-place study's results: CSV tables like 5.1 and 5.2, figures, a Markdown
report and a JSON summary, all computed from the session logs in ``logs/``."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from teleoplab.studies.pick_and_place.figures import event_figure, metric_figure, survey_figure
from teleoplab.studies.pick_and_place.metrics import EVENTS, METRICS
from teleoplab.studies.pick_and_place.statistics import (
    PickAndPlaceResults,
    factorial,
    remove_outliers,
)


def _table_5_1(anova: pd.DataFrame) -> pd.DataFrame:
    wide = anova.pivot_table(index="metric", columns=["group", "factor"], values="p")
    return wide.reindex([m for m in METRICS if m in wide.index])


def write_report(results: PickAndPlaceResults, out_dir: Path) -> Path:
    """CSV tables, figures and ``report.md`` into ``out_dir``; returns the report's path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    fig_dir = out_dir / "figures"
    fig_dir.mkdir(exist_ok=True)
    results.trials.to_csv(out_dir / "trials.csv", index=False)
    results.anova.to_csv(out_dir / "anova_metrics.csv", index=False)
    t51 = _table_5_1(results.anova)
    t51.to_csv(out_dir / "table_5_1_p_values.csv")
    results.events.to_csv(out_dir / "table_5_2_events.csv", index=False)
    results.surveys.to_csv(out_dir / "surveys.csv", index=False)
    results.survey_anova.to_csv(out_dir / "anova_surveys.csv", index=False)
    results.scheduling.to_csv(out_dir / "gain_scheduling.csv", index=False)
    clean = remove_outliers(factorial(results.trials))
    for metric in METRICS:
        results.figures[metric] = str(
            metric_figure(clean, results.anova, metric, fig_dir / f"{metric}.png")
        )
    for event in EVENTS:
        results.figures[event] = str(event_figure(results.trials, event, fig_dir / f"{event}.png"))
    results.figures["survey"] = str(survey_figure(results.surveys, fig_dir / "survey.png"))
    path = out_dir / "report.md"
    path.write_text(_markdown(results, t51), encoding="utf-8")
    summary = {
        "trials": len(results.trials),
        "unstable_trials": len(results.unstable),
        "subjects": int(results.trials["subject"].nunique()),
        "events": results.events.to_dict(orient="records"),
        "scheduling": results.scheduling.to_dict(orient="records"),
    }
    (out_dir / "results.json").write_text(json.dumps(summary, indent=1, default=str))
    return path


def _markdown(r: PickAndPlaceResults, t51: pd.DataFrame) -> str:
    n_sub = r.trials["subject"].nunique()
    lines = [
        "# Pick-and-place study (chapter 5), simulated",
        "",
        f"{n_sub} subjects, {len(r.trials)} trials; {len(r.unstable)} trial(s) with unstable "
        "physics were marked and left out of every table.",
        "",
        "## Table 5.1: p-values of the repeated-measures ANOVA (within: grip, contact, vibration)",
        "",
        t51.round(4).to_markdown() if len(t51) else "(too few complete subjects for rANOVA)",
        "",
        "Direction of each effect (mean of per-subject means, on minus off) is in "
        "`anova_metrics.csv`.",
        "",
        "## Table 5.2: counted events with each feedback on / off",
        "",
        r.events.to_markdown(index=False),
        "",
        "## Presence questionnaire (rANOVA p-values)",
        "",
        r.survey_anova.pivot_table(index="metric", columns=["group", "factor"], values="p")
        .round(4)
        .to_markdown()
        if len(r.survey_anova)
        else "(none)",
        "",
        "## Gain scheduling against gain switching (grip-force feedback alone, §6.2)",
        "",
        r.scheduling.round(4).to_markdown(index=False)
        if len(r.scheduling)
        else "(not run: pass --gain-scheduling)",
        "",
    ]
    if len(r.unstable):
        lines += [
            "## Trials with unstable physics",
            "",
            r.unstable[["subject", "block", "trial", "condition"]].to_markdown(index=False),
        ]
    return "\n".join(lines) + "\n"
