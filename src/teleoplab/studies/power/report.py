"""A power run's files: power.csv, the power curves, power.json and the page with its section.

The page's section (:func:`html_section`, written like the reproduction section of the study
pages, :func:`teleoplab.studies.reproduction.html_section`) puts beside the figure what the
numbers do not say: which effects the simulated people produce no more often than chance
(:func:`~teleoplab.studies.power.summary.chance_level_effects`: the model has no mechanism for
them, or one too weak for these subject counts, so more simulated subjects will not reveal
them, while real people may), which tests could not be computed, and that a simulated
population is a model of people, not a promise about the ones a lab will book.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import pandas as pd

from teleoplab.io.outputs import writing
from teleoplab.studies.power.plan import PowerPlan, design_settings
from teleoplab.studies.power.summary import (
    CI_METHOD,
    TARGET_POWER,
    chance_level_effects,
    power_table,
    subjects_for_power,
)

#: An interval whose upper end is above this is too wide to call an effect absent.
WIDE_UPPER = 0.5

_STYLE = (
    "body{font:15px/1.45 system-ui,sans-serif;max-width:62em;margin:1em auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:.6em 0;font-size:13px}td,th{border:1px solid #ccc;"
    "padding:.2em .5em;text-align:right}td:first-child,td:nth-child(2){text-align:left}"
    "img{max-width:100%;border:1px solid #ddd}p.caveat{background:#fff7e6;padding:.5em}"
)


def write_power_report(
    plan: PowerPlan, effects: pd.DataFrame, out_dir: Path, failures: pd.DataFrame | None = None
) -> list[Path]:
    """power.csv, power_curves.png, power.json and index.html into ``out_dir``; the files
    written, the page first. ``failures``: the studies the study's own code refused."""
    out = Path(out_dir)
    failures = failures if failures is not None else pd.DataFrame(
        columns=["subjects", "seed", "failed"])  # fmt: skip
    table = power_table(effects, plan.alpha, failures)
    files = {"csv": out / "power.csv", "figure": out / "power_curves.png",
             "json": out / "power.json", "page": out / "index.html"}  # fmt: skip
    from teleoplab.studies.power.figures import plot_power_curves

    with writing(files["csv"]):
        table.to_csv(files["csv"], index=False)
    plot_power_curves(table, plan.study.name, plan.alpha, files["figure"])
    chance = chance_level_effects(table, plan.alpha)
    doc = {
        "study": plan.study.name, "design": design_settings(plan.base), "key": plan.key,
        "base_seed": plan.base.seed, "subjects": list(plan.subject_counts),
        "studies_per_count": plan.studies, "alpha": plan.alpha, "ci": f"95 % {CI_METHOD}",
        "chance_level_effects": list(chance["effect"]),
        "cpu_s_per_study": float(effects.groupby("seed")["cpu_s"].first().mean()),
        "refused_studies": failures.to_dict(orient="records"),
    }  # fmt: skip
    page = _page(plan, table, files["figure"].name, failures)
    with writing(out):
        files["json"].write_text(json.dumps(doc, indent=2), encoding="utf-8")
        files["page"].write_text(page, encoding="utf-8")
    return [files["page"], files["csv"], files["figure"], files["json"]]


def _page(plan: PowerPlan, table: pd.DataFrame, figure: str, failures: pd.DataFrame) -> str:
    name = html.escape(plan.study.name)
    return (
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>Power of the {name} study</title><style>{_STYLE}</style></head><body>"
        f"<h1>Power of the {name} study, from simulated studies</h1>"
        + html_section(plan, table, figure, failures)
        + "</body></html>"
    )


def html_section(
    plan: PowerPlan, table: pd.DataFrame, figure: str, failures: pd.DataFrame | None = None
) -> str:
    """The power section: the grid, the curves with what they do not say, the table."""
    esc = html.escape
    alpha = plan.alpha
    counts = ", ".join(map(str, plan.subject_counts))
    chance = chance_level_effects(table, alpha)
    needed = subjects_for_power(table)
    reached = needed.dropna()
    missing = table.groupby("effect", sort=False)["not_computed"].sum()
    never = [e for e, n in missing.items() if n >= table[table["effect"] == e]["studies"].sum()]
    parts = [
        "<h2>Power: how many subjects to find each effect</h2>",
        f"<p>{plan.studies} simulated studies at each of {counts} subjects, each on its own "
        f"freshly drawn population, each run through the whole protocol and the study's own "
        f"analysis (its outlier rule, per-subject means, its tests and their corrections). The "
        f"power of an effect is the share of those studies whose test gave p &lt; {alpha:g}, "
        f"with a 95 % Wilson interval; <a href='power.csv'>power.csv</a> has every effect, "
        f"with the share under the corrected p and the median effect size.</p>",
        f"<figure><img src='{esc(figure)}' alt='power curves'><figcaption>Power against "
        f"subjects, one line per effect; the dashed line is {TARGET_POWER}, the dotted one "
        f"alpha, the share of studies that find an effect that is not there.</figcaption>"
        "</figure>",
        f"<p>{len(reached)} of {len(needed)} effects reach power {TARGET_POWER} within the "
        "simulated subject counts.</p>",
        "<p class='caveat'><b>What these numbers do not say.</b> "
        + esc(_chance_sentence(chance, alpha))
        + " A simulated population is a model of people (docs/power.md), not "
        "a promise about the people a lab will book: an effect strong here may be weaker in "
        "people, and one the model lacks may be there. Plan with a margin, and only on the "
        "effects whose mechanism the model has.</p>",
    ]
    if failures is not None and len(failures):
        reasons = failures["failed"].str.split(":").str[0].value_counts()
        why = ", ".join(f"{n} x {r}" for r, n in reasons.items())
        parts.append(
            f"<p class='caveat'>{len(failures)} of {len(plan.tasks())} simulated studies were "
            f"refused by the study's own code ({esc(why)}; each reason is in power.json): "
            "a lab's analysis would stop there too. The power above is among the studies "
            "that could be analyzed (<code>studies</code>); <code>refused_studies</code> in "
            "power.csv counts the others per subject count.</p>"
        )
    if never:
        parts.append(f"<p>Never computed (too few subjects for the test, or no spread): "
                     f"{esc(', '.join(never))}.</p>")  # fmt: skip
    parts.append(_table_html(table))
    return "".join(parts)


def _chance_sentence(chance: pd.DataFrame, alpha: float) -> str:
    if chance.empty:
        return (f"Every effect is found more often than the {alpha:g} of studies chance alone "
                "gives at the largest subject count.")  # fmt: skip
    n = int(chance["subjects"].iloc[0])
    names = ", ".join(chance["effect"])
    text = (
        f"At {n} subjects, {len(chance)} effect(s) are found no more often than chance could "
        f"explain (the 95 % interval of their power reaches down to alpha = {alpha:g}): "
        f"{names}. Either the simulated people do not produce these effects, or produce them "
        "too weakly for these subject counts: low power here is the honest answer, and more "
        "subjects of this model are not the way to find them."
    )
    wide = int((chance["ci_high"] > WIDE_UPPER).sum())
    if wide:
        text += (f" For {wide} of them the interval is still wide (its upper end above "
                 f"{WIDE_UPPER:g}): more --studies would tell chance from a weak "
                 "effect.")  # fmt: skip
    return text


def _table_html(table: pd.DataFrame) -> str:
    bounds = zip(table["ci_low"], table["ci_high"], strict=True)
    shown = table.assign(
        power=table["power"].map("{:.2f}".format),
        interval=[f"{a:.2f}-{b:.2f}" for a, b in bounds],
        median_effect_size=table["median_effect_size"].map("{:.3g}".format),
    )
    columns = ["family", "effect", "subjects", "studies", "power", "interval",
               "median_effect_size", "effect_size_name"]  # fmt: skip
    shown = shown[columns]
    return str(shown.to_html(index=False, escape=True, na_rep=""))


__all__ = ["html_section", "write_power_report"]
