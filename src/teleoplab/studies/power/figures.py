"""The power curves: power against subjects, one line per effect, one panel per family.

Each line is an effect's share of significant studies at each simulated subject count, its
95 % interval shaded; the dashed line is the 0.8 a study is planned for, the dotted one
``alpha`` (the share a non-existent effect is found in). A panel names its
:data:`LABELLED` most powerful effects at the largest count; the others are drawn thin and grey,
counted in the legend, and all of them are in power.csv.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from teleoplab.io.outputs import writing
from teleoplab.studies.power.summary import TARGET_POWER

LABELLED = 8


def plot_power_curves(table: pd.DataFrame, study: str, alpha: float, path: Path) -> Path:
    """Draw ``table`` (:func:`~teleoplab.studies.power.summary.power_table`) into ``path``."""
    families = list(dict.fromkeys(table["family"]))
    fig, axes = plt.subplots(len(families), 1, figsize=(8.5, 3.4 * len(families)), squeeze=False)
    for ax, family in zip(axes[:, 0], families, strict=True):
        _panel(ax, table[table["family"] == family], family, alpha)
    counts = sorted(table["subjects"].unique())
    studies = int(table["studies"].max())
    fig.suptitle(
        f"{study}: power against subjects ({studies} simulated studies per count)"
        if studies != 1
        else f"{study}: power against subjects (1 simulated study)"
    )
    axes[-1, 0].set_xlabel("subjects")
    for ax in axes[:, 0]:
        ax.set_xticks(counts)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _panel(ax: plt.Axes, rows: pd.DataFrame, family: str, alpha: float) -> None:
    top_n = rows["subjects"].max()
    ranked = rows[rows["subjects"] == top_n].sort_values("power", ascending=False)["effect"]
    named = list(ranked[:LABELLED])
    others = 0
    for effect, line in rows.groupby("effect", sort=False):
        line = line.sort_values("subjects")
        if effect in named:
            ax.plot(line["subjects"], line["power"], marker="o", lw=1.6, label=str(effect))
            ax.fill_between(line["subjects"], line["ci_low"], line["ci_high"], alpha=0.12)
        else:
            others += 1
            ax.plot(line["subjects"], line["power"], color="0.7", lw=0.8, zorder=0)
    if others:
        ax.plot([], [], color="0.7", lw=0.8, label=f"{others} other effects")
    ax.axhline(TARGET_POWER, color="k", ls="--", lw=1, label=f"power {TARGET_POWER}")
    ax.axhline(alpha, color="k", ls=":", lw=1, label=f"alpha {alpha:g} (chance)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("power")
    ax.set_title(family, loc="left", fontsize=10)
    ax.legend(fontsize=6.5, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)


__all__ = ["LABELLED", "plot_power_curves"]
