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
from teleoplab.studies.reproduction import (
    markdown_section,
    reproduction_table,
    write_reproduction,
)

STUDY = "pick-and-place"


def _table_5_1(anova: pd.DataFrame) -> pd.DataFrame:
    wide = anova.pivot_table(index="metric", columns=["group", "factor"], values="p")
    return wide.reindex([m for m in METRICS if m in wide.index])


def write_report(results: PickAndPlaceResults, out_dir: Path) -> list[Path]:
    """``report.md``, results.json, the CSV tables and the figures into ``out_dir``; returns
    the files written, the report first."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fig_dir = out_dir / "figures"
    fig_dir.mkdir(exist_ok=True)
    t51 = _table_5_1(results.anova)
    tables = {
        "trials.csv": results.trials,
        "anova_metrics.csv": results.anova,
        "table_5_1_p_values.csv": t51,
        "table_5_2_events.csv": results.events,
        "surveys.csv": results.surveys,
        "anova_surveys.csv": results.survey_anova,
        "gain_scheduling.csv": results.scheduling,
    }
    for name, table in tables.items():
        table.to_csv(out_dir / name, index=table is t51)
    clean = remove_outliers(factorial(results.trials))
    for metric in METRICS:
        results.figures[metric] = str(
            metric_figure(clean, results.anova, metric, fig_dir / f"{metric}.png")
        )
    for event in EVENTS:
        results.figures[event] = str(event_figure(results.trials, event, fig_dir / f"{event}.png"))
    results.figures["survey"] = str(survey_figure(results.surveys, fig_dir / "survey.png"))
    doc = results.to_json()
    (out_dir / "results.json").write_text(json.dumps(doc, indent=1, default=str))
    reproduction = write_reproduction(STUDY, doc, out_dir)
    path = out_dir / "report.md"
    text = _markdown(results, t51) + "\n" + markdown_section(reproduction_table(STUDY, doc))
    path.write_text(text, encoding="utf-8")
    return [path, out_dir / "results.json", reproduction, *(out_dir / name for name in tables),
            *map(Path, results.figures.values())]  # fmt: skip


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
        "## Presence questionnaire (rANOVA p-values; modelled answers)",
        "",
        "The simulated people's slider answers are a model's, not measured: each rating is a "
        "weighted sum of what the person experienced in the block, with weights the project "
        "chose (`studies/pick_and_place/survey.py`).",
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
