"""Figures like Figs. 5.4-5.21: each metric as box plots split on/off by each feedback mode
(filled when that mode's effect is significant at α = 0.05), each counted event as bars per
condition in the dissertation's colours, and the survey ratings."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from teleoplab.io.sessionlog import Session
from teleoplab.studies.pick_and_place.metrics import EVENT_TITLES, FACTORS, METRIC_TITLES
from teleoplab.studies.pick_and_place.statistics import subject_means

FACTOR_TITLES = {"grip": "Grip force", "contact": "Contact", "vibration": "Acceleration"}
#: §5.4: grey none, red G, green C, blue A, yellow G+C, purple G+A, teal C+A, black all
CONDITION_COLOURS = {
    "none": "lightgray",
    "G": "red",
    "C": "green",
    "A": "blue",
    "G+C": "gold",
    "G+A": "purple",
    "C+A": "teal",
    "G+C+A": "black",
}


def metric_figure(trials: pd.DataFrame, anova: pd.DataFrame, metric: str, path: Path) -> Path:
    """Per-subject means, on/off for each factor, cup and block side by side."""
    groups = [g for g in ("cup", "block") if g in set(trials["group"])]
    fig, axes = plt.subplots(1, len(groups), figsize=(4.2 * len(groups), 3.4), squeeze=False)
    means = subject_means(trials, metric)
    for ax, group in zip(axes[0], groups, strict=True):
        df = means[means["group"] == group]
        data, labels, filled = [], [], []
        for factor in FACTORS:
            row = anova[
                (anova.metric == metric) & (anova.group == group) & (anova.factor == factor)
            ]
            sig = bool(len(row)) and float(row["p"].iloc[0]) < 0.05
            for state in (True, False):
                data.append(df[df[factor] == state][metric].to_numpy())
                labels.append(f"{FACTOR_TITLES[factor]}\n{'on' if state else 'off'}")
                filled.append(sig)
        box = ax.boxplot(data, patch_artist=True)
        for patch, fill in zip(box["boxes"], filled, strict=True):
            patch.set_facecolor("0.6" if fill else "white")
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7)
        ax.set_title(f"{group}")
        ax.set_ylabel(METRIC_TITLES.get(metric, metric))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def event_figure(trials: pd.DataFrame, event: str, path: Path) -> Path:
    groups = [g for g in ("cup", "block") if g in set(trials["group"])]
    fig, axes = plt.subplots(1, len(groups), figsize=(4.2 * len(groups), 3.0), squeeze=False)
    for ax, group in zip(axes[0], groups, strict=True):
        df = trials[(trials["group"] == group) & (trials["controller"] == "switching")]
        counts = df.groupby("condition")[event].sum()
        names = [c for c in CONDITION_COLOURS if c in counts.index]
        ax.bar(
            range(len(names)),
            [counts[c] for c in names],
            color=[CONDITION_COLOURS[c] for c in names],
            edgecolor="k",
        )
        ax.set_xticks(range(len(names)), names, fontsize=7, rotation=45)
        ax.set_title(group)
        ax.set_ylabel(f"{EVENT_TITLES[event]} (count)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def survey_figure(surveys: pd.DataFrame, path: Path) -> Path:
    from teleoplab.studies.pick_and_place.survey import SHORT_NAMES

    groups = [g for g in ("cup", "block") if g in set(surveys["group"])]
    fig, axes = plt.subplots(1, len(groups), figsize=(5.0 * len(groups), 3.2), squeeze=False)
    for ax, group in zip(axes[0], groups, strict=True):
        df = surveys[(surveys["group"] == group) & (surveys["controller"] == "switching")]
        ax.boxplot([df[q].to_numpy() for q in SHORT_NAMES])
        ax.set_xticks(range(1, len(SHORT_NAMES) + 1), SHORT_NAMES, fontsize=8)
        ax.set_ylim(0, 100)
        modelled = "answered_by" in surveys and surveys["answered_by"].eq("model").any()
        ax.set_title(f"{group}: presence ratings (0-100)" + (", MODELLED" if modelled else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def trial_figure(session: Session, block: int, trial: int, path: Path) -> Path:
    """One trial's signals, like Fig. 4.6: hand height, apertures, pad forces, coil forces,
    the device's motor torque and the platform's load cell."""
    start = next(
        e
        for e in session.events_of("trial_start")
        if e.data["block"] == block and e.data["trial"] == trial
    )
    end = next(
        e
        for e in session.events_of("trial_end")
        if e.data["block"] == block and e.data["trial"] == trial
    )
    g, p = session.streams["gripper"], session.streams["platform"]
    gm = (g.t_s >= start.t_s) & (g.t_s <= end.t_s)
    pm = (p.t_s >= start.t_s) & (p.t_s <= end.t_s)
    t, tp = g.t_s[gm] - start.t_s, p.t_s[pm] - start.t_s
    col = {f: g.values[gm, i] for i, f in enumerate(g.fields)}
    fig, axes = plt.subplots(5, 1, figsize=(7, 8), sharex=True)
    axes[0].plot(t, col["hand_z_m"], label="hand height")
    axes[0].plot(t, col["object_z_m"], label="object base")
    axes[1].plot(t, col["human_aperture_m"], label="human (device)")
    axes[1].plot(t, col["robot_aperture_m"], "--", label="robot")
    axes[2].plot(t, col["pressure_index_n"], label="index pad")
    axes[2].plot(t, col["pressure_thumb_n"], label="thumb pad")
    axes[3].plot(t, col["coil_index_n"], label="index coil")
    axes[3].plot(t, col["coil_thumb_n"], label="thumb coil")
    axes[3].plot(t, col["motor_torque_nm"] / 0.056, label="motor force at fingers")
    axes[4].plot(tp, p.values[pm, 0], label="platform load cell")
    for ax, unit in zip(axes, ("m", "m", "N", "N", "N"), strict=True):
        ax.legend(fontsize=7, loc="upper right")
        ax.set_ylabel(unit)
    axes[-1].set_xlabel("time in trial (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
