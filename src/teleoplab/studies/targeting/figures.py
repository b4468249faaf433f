"""The targeting study's figures (matplotlib, Agg, PNG): like Figs. 3.6–3.14.

Every box is one subject's mean under one mapping (after outlier removal); brackets mark the
mapping pairs the Tukey-Kramer test found different (α = 0.05). Each function returns the
figure; :func:`figure_sentence` says in one sentence what a metric figure shows. Figures are
built with matplotlib's object API (``Figure``, no pyplot), so they render with Agg whatever
backend is configured and never open a window.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib as mpl
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from teleoplab.analysis.boxplot_brackets import box_plot_with_brackets, format_p
from teleoplab.analysis.subject_anova import AnovaResult
from teleoplab.errors import InputError
from teleoplab.studies.targeting.statistics import TargetingResults
from teleoplab.studies.targeting.surveys import TLX_SCALES

METRIC_FIGURES: dict[str, tuple[str, ...]] = {
    "fig3_6_final_errors": (
        "final_direction_error_deg",
        "final_extent_error_m",
        "final_distance_error_m",
    ),
    "fig3_7_initial_direction": ("initial_direction_error_deg",),
    "fig3_8_min_jerk": ("min_jerk_error_m",),
    "fig3_9_efficiency": (
        "human_inefficiency",
        "robot_inefficiency",
        "human_linearity_index",
        "robot_linearity_index",
    ),
    "fig3_10_speeds": (
        "human_mean_speed_m_s",
        "human_peak_speed_m_s",
        "robot_mean_speed_m_s",
        "robot_peak_speed_m_s",
    ),
    "fig3_14_direction_correction": ("direction_correction_deg",),
}
LABELS = {
    "final_direction_error_deg": "final direction error (deg)",
    "final_extent_error_m": "final extent error (m)",
    "final_distance_error_m": "final distance error (m)",
    "initial_direction_error_deg": "initial direction error (deg)",
    "min_jerk_error_m": "minimum-jerk error (m)",
    "human_inefficiency": "human movement inefficiency",
    "robot_inefficiency": "robot movement inefficiency",
    "human_linearity_index": "human linearity index",
    "robot_linearity_index": "robot linearity index",
    "human_mean_speed_m_s": "human average speed (m/s)",
    "human_peak_speed_m_s": "human peak speed (m/s)",
    "robot_mean_speed_m_s": "robot average speed (m/s)",
    "robot_peak_speed_m_s": "robot peak speed (m/s)",
    "direction_correction_deg": "direction correction (deg)",
}
COLORS = {
    "cartesian": "#e6a04e",
    "population": "#5fb49c",
    "population_vs": "#5fb49c",
    "individual": "#8a7fc4",
    "individual_vs": "#8a7fc4",
}

# Tick labels short enough that three boxes' names never overlap.
DISPLAY_NAMES = {
    "cartesian": "Cartesian\nscaling",
    "population": "population\nfit VS",
    "population_vs": "population\nfit VS",
    "individual": "individual\nfit VS",
    "individual_vs": "individual\nfit VS",
}


def mapping_colors(mappings: Sequence[str]) -> list[str]:
    cycle = mpl.colormaps["tab10"]
    return [COLORS.get(m, mpl.colors.to_hex(cycle(i % 10))) for i, m in enumerate(mappings)]


def _stat_line(test: AnovaResult | str) -> str:
    if isinstance(test, str):
        return test
    e = test.effects["mapping"]
    return f"F = {e.f:.3g}, {format_p(e.p)}\n{e.correction_text()}"


def metric_figure(results: TargetingResults, metrics: Sequence[str]) -> Figure:
    """One panel per metric: per-subject means by mapping, significant pairs bracketed."""
    fig = Figure(figsize=(3.6 * len(metrics), 3.8), layout="tight")
    axes = fig.subplots(1, len(metrics), squeeze=False)
    colors = mapping_colors(results.mappings)
    for ax, metric in zip(axes[0], metrics, strict=True):
        means = results.subject_means
        groups = {m: means.loc[means["mapping"] == m, metric].to_numpy() for m in results.mappings}
        test = results.metric_tests.get(metric, "not computed")
        pairs = [] if isinstance(test, str) else test.pairs
        box_plot_with_brackets(
            ax,
            groups,
            pairs,
            ylabel=LABELS.get(metric, metric),
            colors=colors,
            display=DISPLAY_NAMES,
        )
        ax.set_title(_stat_line(test), fontsize=9)
    return fig


def figure_sentence(results: TargetingResults, metrics: Sequence[str]) -> str:
    """One sentence on what the metric figure shows, from the tests themselves."""
    parts = []
    for metric in metrics:
        test = results.metric_tests.get(metric, "not computed")
        label = LABELS.get(metric, metric).split(" (")[0]
        if isinstance(test, str):
            parts.append(f"{label}: {test}")
            continue
        e = test.effects["mapping"]
        if not e.significant:
            parts.append(
                f"{label} did not differ between mappings (F = {e.f:.3g}, {format_p(e.p)}; "
                f"{e.correction_text()})"
            )
            continue
        pairs = [
            f"{p.b} {'>' if p.mean_diff > 0 else '<'} {p.a} (d = {abs(p.d):.2f})"
            for p in test.pairs
            if p.significant
        ]
        parts.append(
            f"{label} differed between mappings (F = {e.f:.3g}, {format_p(e.p)}; "
            f"{e.correction_text()})" + (f", Tukey-Kramer: {', '.join(pairs)}" if pairs else "")
        )
    return "; ".join(parts) + "."


def grouped_box_figure(
    frame: pd.DataFrame,
    value: str,
    group: str,
    group_order: Sequence[str],
    hue: str,
    hue_order: Sequence[str],
    *,
    ylabel: str,
    edge_by_group: bool = False,
) -> Figure:
    """Boxes of ``value`` per ``group`` (x) and ``hue`` (fill colour) side by side."""
    fig = Figure(figsize=(max(6.0, 0.65 * len(group_order) * len(hue_order)), 4.0), layout="tight")
    ax = fig.subplots()
    fills, edges = mapping_colors(hue_order), mapping_colors(group_order)
    width = 0.8 / len(hue_order)
    for gi, g in enumerate(group_order):
        for hi, h in enumerate(hue_order):
            values = frame.loc[(frame[group] == g) & (frame[hue] == h), value].dropna()
            if values.empty:
                continue
            pos = gi + (hi - (len(hue_order) - 1) / 2) * width
            box = ax.boxplot(
                [values.to_numpy()],
                positions=[pos],
                widths=width * 0.9,
                patch_artist=True,
                medianprops={"color": "black"},
            )
            box["boxes"][0].set_facecolor(fills[hi])
            if edge_by_group:
                box["boxes"][0].set_edgecolor(edges[gi])
                box["boxes"][0].set_linewidth(2.0)
    ax.set_xticks(range(len(group_order)), [str(g).replace("_", "\n") for g in group_order])
    ax.set_ylabel(ylabel)
    ax.set_xlabel(group.replace("_", " "))
    ax.legend(
        handles=[Patch(facecolor=c, label=str(h)) for c, h in zip(fills, hue_order, strict=True)],
        title=hue.replace("_", " "),
        fontsize=8,
    )
    return fig


def surveys_modelled(results: TargetingResults) -> bool:
    """Whether the survey answers came from simulated people's formula (not measured)."""
    tlx = results.tlx
    return tlx is not None and "answered_by" in tlx and bool(tlx["answered_by"].eq("model").any())


def tlx_figure(results: TargetingResults) -> Figure:
    """Fig. 3.11: the six TLX ratings (0 best, 100 worst) under each mapping."""
    if results.tlx is None:
        raise InputError("no TLX ratings in these results")
    long = results.tlx.melt(
        id_vars=["subject", "mapping", "set"],
        value_vars=list(TLX_SCALES),
        var_name="question",
        value_name="rating",
    )
    return grouped_box_figure(
        long,
        "rating",
        "question",
        TLX_SCALES,
        "mapping",
        results.mappings,
        ylabel="TLX rating (0 = very low, 100 = very high)"
        + (" - MODELLED answers" if surveys_modelled(results) else ""),
    )


def washout_figure(results: TargetingResults) -> Figure:
    """Fig. 3.12: washout error by the mapping that transformed it (x, outline) and the one
    tested before (fill)."""
    if results.washout is None:
        raise InputError("no washout recordings in these results")
    return grouped_box_figure(
        results.washout,
        "mean_distance_m",
        "transformed_by",
        results.mappings,
        "tested_before",
        results.mappings,
        ylabel="mean distance to the robot (m)",
        edge_by_group=True,
    )


def preference_figure(results: TargetingResults) -> Figure:
    """Fig. 3.13: how many subjects preferred each mapping."""
    if results.preferences is None:
        raise InputError("no preferences in these results")
    fig = Figure(figsize=(5.0, 3.5), layout="tight")
    ax = fig.subplots()
    names = list(results.mappings)
    counts = [results.preferences.get(m, 0) for m in names]
    ax.bar(names, counts, color=mapping_colors(names))
    ax.set_ylabel("subjects preferring it")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    asked = int(np.sum(counts))
    modelled = " - MODELLED answers" if surveys_modelled(results) else ""
    ax.set_title(f"Which motion mapping did you prefer? ({asked} asked){modelled}", fontsize=9)
    return fig
