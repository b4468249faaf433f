"""Pick-and-place study-level analysis (§5.4): from the per-trial table of every log to the
tests of chapter 5.

* :func:`remove_outliers` — a metric value more than 1.5 SD from the mean of its condition
  across all subjects (of its group) is discarded (§5.4).
* :func:`rm_anova_table` — per-subject means per condition, then a repeated-measures ANOVA with
  the three within-subject factors (grip, contact, vibration) per group and metric
  (statsmodels ``AnovaRM``: pingouin's ``rm_anova`` handles at most two within factors).
* :func:`event_table` — Table 5.2: counts summed over subjects with each factor on and off.
* :func:`survey_table`, :func:`gain_scheduling_comparison`.
* :func:`analyze_logs` — all of it over a folder of session logs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from teleoplab.analysis.outliers import OUTLIER_SD, outlier_mask
from teleoplab.errors import InputError
from teleoplab.io.sessionlog import read_session
from teleoplab.studies.base import log_paths
from teleoplab.studies.pick_and_place.metrics import (
    EVENTS,
    FACTORS,
    METRICS,
    survey_rows,
    trial_table,
)


def factorial(trials: pd.DataFrame) -> pd.DataFrame:
    """The eight gain-switching conditions without unstable trials (never silently kept)."""
    keep = (trials["controller"] == "switching") & ~trials["physics_unstable"]
    return trials[keep]


def remove_outliers(trials: pd.DataFrame, n_sd: float = OUTLIER_SD) -> pd.DataFrame:
    """Blank (NaN) each metric value beyond ``n_sd`` SD of its group × condition (§5.4)."""
    out = trials.copy()
    for metric in METRICS:
        mask = outlier_mask(out, [metric], by=("group", "condition"), n_sd=n_sd)
        out.loc[mask, metric] = np.nan
    return out


def subject_means(trials: pd.DataFrame, value: str) -> pd.DataFrame:
    return (
        trials.groupby(["group", "subject", *FACTORS], as_index=False)[value]
        .mean()
        .dropna(subset=[value])
    )


def _anova(df: pd.DataFrame, value: str) -> pd.DataFrame | None:
    from statsmodels.stats.anova import AnovaRM

    complete = df.groupby("subject").filter(lambda s: len(s) == 8)
    if complete["subject"].nunique() < 3 or complete[value].std() == 0:
        return None
    data = complete.assign(**{f: complete[f].map({True: "on", False: "off"}) for f in FACTORS})
    try:
        return AnovaRM(data, value, "subject", within=list(FACTORS)).fit().anova_table
    except (ValueError, np.linalg.LinAlgError):
        return None


def rm_anova_table(trials: pd.DataFrame, values: tuple[str, ...] = METRICS) -> pd.DataFrame:
    """Table 5.1: F and p of each factor's main effect per group and metric, with the change
    (mean on minus mean off of the per-subject means), the Greenhouse-Geisser p beside each p
    (two-level factors: epsilon 1) and partial eta squared."""
    rows = []
    for value in values:
        means = subject_means(trials, value)
        for group, df in means.groupby("group"):
            table = _anova(df, value)
            for factor in FACTORS:
                delta = df[df[factor]][value].mean() - df[~df[factor]][value].mean()
                row = {
                    "metric": value,
                    "group": group,
                    "factor": factor,
                    "change_on_minus_off": float(delta),
                    "F": np.nan,
                    "p": np.nan,
                    "p_gg": np.nan,
                    "epsilon_gg": np.nan,
                    "partial_eta_sq": np.nan,
                    "subjects": int(df["subject"].nunique()),
                }
                if table is not None and factor in table.index:
                    row.update(_effect(table.loc[factor]))
                rows.append(row)
    return pd.DataFrame(rows)


def _effect(line: pd.Series) -> dict[str, float]:
    """F, p, the Greenhouse-Geisser p and partial eta squared of one factor. Every factor has
    two levels (on, off), where sphericity holds by construction (one difference per subject:
    Mauchly's W = 1, epsilon = 1), so the corrected p is the p itself."""
    f, df, df_resid = float(line["F Value"]), float(line["Num DF"]), float(line["Den DF"])
    return {"F": f, "p": float(line["Pr > F"]), "p_gg": float(line["Pr > F"]),
            "epsilon_gg": 1.0, "partial_eta_sq": f * df / (f * df + df_resid)}  # fmt: skip


def event_table(trials: pd.DataFrame) -> pd.DataFrame:
    """Table 5.2: each event summed over subjects with each factor on and off, per group."""
    rows = []
    for group, df in trials.groupby("group"):
        for event in EVENTS:
            row: dict[str, object] = {"group": group, "event": event}
            for factor in FACTORS:
                row[f"{factor}_on"] = int(df[df[factor]][event].sum())
                row[f"{factor}_off"] = int(df[~df[factor]][event].sum())
            rows.append(row)
    return pd.DataFrame(rows)


def survey_table(surveys: pd.DataFrame) -> pd.DataFrame:
    from teleoplab.studies.pick_and_place.survey import SHORT_NAMES

    switching = surveys[surveys["controller"] == "switching"]
    return rm_anova_table(switching, values=SHORT_NAMES)


def gain_scheduling_comparison(trials: pd.DataFrame) -> pd.DataFrame:
    """Grip-force feedback alone: gain scheduling (§6.2) against gain switching, per group."""
    import pingouin as pg

    grip_only = trials[
        trials["grip"] & ~trials["contact"] & ~trials["vibration"] & ~trials["physics_unstable"]
    ]
    rows = []
    for group, df in grip_only.groupby("group"):
        for value in (
            "crush",
            "small_deformation",
            "peak_grip_force_n",
            "average_grip_force_n",
            "drop",
            "unstable_grasp",
        ):
            per = df.groupby(["subject", "controller"])[value].mean().unstack()
            if not {"switching", "scheduling"} <= set(per.columns):
                continue
            per = per.dropna()
            row = {
                "group": group,
                "measure": value,
                "switching_mean": float(per["switching"].mean()),
                "scheduling_mean": float(per["scheduling"].mean()),
                "subjects": len(per),
                "T": np.nan,
                "p": np.nan,
            }
            diff = per["scheduling"] - per["switching"]
            if len(per) >= 3 and diff.std() > 0:
                res = pg.ttest(per["scheduling"], per["switching"], paired=True)
                row["T"], row["p"] = (
                    float(res["T"].iloc[0]),
                    float(res["p_val"].iloc[0] if "p_val" in res else res["p-val"].iloc[0]),
                )
            rows.append(row)
    return pd.DataFrame(rows)


@dataclass
class PickAndPlaceResults:
    """The study's tables (§5.4), computed from the session logs."""

    trials: pd.DataFrame
    anova: pd.DataFrame
    events: pd.DataFrame
    surveys: pd.DataFrame
    survey_anova: pd.DataFrame
    scheduling: pd.DataFrame
    unstable: pd.DataFrame
    figures: dict[str, str] = field(default_factory=dict)

    def to_json(self) -> dict[str, object]:
        """results.json: trial and subject counts, Table 5.1's tests, Table 5.2's events, the
        questionnaire's tests (modelled answers), the §6.2 comparison."""
        from teleoplab.analysis.results_json import clean
        from teleoplab.studies.pick_and_place.survey import SHORT_NAMES

        kept = factorial(self.trials)
        survey_means = (
            self.surveys.groupby(["group", *FACTORS])[list(SHORT_NAMES)].mean().stack()
            if len(self.surveys)
            else pd.Series(dtype=float)
        )
        doc: dict[str, object] = clean({
            "trials": len(self.trials),
            "robot": ",".join(sorted(set(self.trials.get("robot", pd.Series(["slides"]))))),
            "unstable_trials": len(self.unstable),
            "subjects": int(self.trials["subject"].nunique()),
            "anova": self.anova.to_dict(orient="records"),
            "closing_speed_by_group": kept.groupby("group")["closing_speed_m_s"].mean().to_dict(),
            "events": self.events.to_dict(orient="records"),
            "survey_anova": self.survey_anova.to_dict(orient="records"),
            "survey_means": {"modelled": True, "min": survey_means.min(),
                             "max": survey_means.max()},
            "scheduling": self.scheduling.to_dict(orient="records"),
        })  # fmt: skip
        return doc

    def describe(self) -> list[str]:
        """Subjects, trials and the trials left out for unstable physics."""
        return [
            f"{self.trials['subject'].nunique()} subjects, {len(self.trials)} trials; "
            f"{len(self.unstable)} trial(s) with unstable physics marked and excluded"
        ]


def analyze_logs(logs: Path | Sequence[Path]) -> PickAndPlaceResults:
    """Every session log in ``logs`` (``.mcap`` files, or folders holding them) → the tables."""
    paths = _find_logs(log_paths(logs))
    sessions = [read_session(p) for p in paths]
    trials = pd.concat([trial_table(s) for s in sessions], ignore_index=True)
    surveys = pd.concat([survey_rows(s) for s in sessions], ignore_index=True)
    clean = remove_outliers(factorial(trials))
    return PickAndPlaceResults(
        trials=trials,
        anova=rm_anova_table(clean),
        events=event_table(factorial(trials)),
        surveys=surveys,
        survey_anova=survey_table(surveys),
        scheduling=gain_scheduling_comparison(trials),
        unstable=trials[trials["physics_unstable"]],
    )


def _find_logs(given: list[Path]) -> list[Path]:
    """The ``.mcap`` files named, and those in the folders named, in order; none is refused."""
    paths: list[Path] = []
    for path in given:
        if path.is_dir():
            paths += sorted(path.glob("*.mcap"))
        elif path.is_file():
            paths.append(path)
        else:
            raise InputError(f"{path}: no such session log or folder")
    if not paths:
        raise InputError(
            f"no .mcap session logs in {', '.join(map(str, given))}; expected the logs/ "
            "folder written by `teleoplab study pick-and-place`"
        )
    return paths
