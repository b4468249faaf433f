"""Figures of the chapter 2 study: Fig. 2.3 (errors per test and model) and Figs. 2.8-2.10
(each subject's similarity, affine and variable-similarity mapping as the warp it applies to
their workspace; Figs. 2.4-2.7 are in :mod:`~teleoplab.studies.mimicry.overlay_figures`).
Drawn on matplotlib's Agg canvas (no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from teleoplab.studies.mimicry.metrics import rotation_slope_rad_per_m
from teleoplab.studies.mimicry.statistics import MimicryResults

MODEL_LABELS = {"cartesian": "Cartesian", "similarity": "similarity", "affine": "affine",
                "variable-similarity": "variable similarity", "warp": "thin-plate warp",
                "distance-underestimation": "distance under-est.",
                "inertia-anisotropy": "inertia anisotropy"}  # fmt: skip
MODEL_COLOURS = {"cartesian": "#7f7f7f", "similarity": "#1f77b4", "affine": "#2ca02c",
                 "variable-similarity": "#d62728", "warp": "#9467bd",
                 "distance-underestimation": "#ff7f0e",
                 "inertia-anisotropy": "#8c564b"}  # fmt: skip


def plot_errors_by_test(results: MimicryResults, path: Path, *, title: str | None = None) -> Path:
    """Fig. 2.3: mean error (± SE over subjects) per test and model; brackets join the pairs
    Tukey-Kramer found different (alpha = 0.05)."""
    fig = Figure(figsize=(9 if len(set(results.per_subject.model)) <= 4 else 12, 4.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ps = results.per_subject
    models = [m for m in MODEL_LABELS if m in set(ps.model)]
    tests = sorted(ps.test.unique())
    width = 0.8 / len(models)
    for j, model in enumerate(models):
        stats = ps[ps.model == model].groupby("test").error_m.agg(["mean", "sem"])
        stats = stats.reindex(tests)
        x = np.arange(len(tests)) + (j - (len(models) - 1) / 2) * width
        ax.bar(x, 1000 * stats["mean"], width, yerr=1000 * stats["sem"].fillna(0), capsize=3,
               color=MODEL_COLOURS[model], label=MODEL_LABELS[model])  # fmt: skip
    for i, test in enumerate(tests):
        _mark_pairs(ax, results, int(test), i, models, width)
    ax.set_xticks(np.arange(len(tests)), [f"test {t}" for t in tests])
    ax.set_ylabel("median distance, centres aligned [mm]")
    ax.set_title(title or "Mapping error per validation test (2.5): mean over subjects ± SE")
    ax.legend(fontsize=8, ncols=2)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def _mark_pairs(
    ax: Axes, results: MimicryResults, test: int, i: int, models: list[str], width: float
) -> None:
    anova = results.anovas.get(test)
    if anova is None:
        return
    ps = results.per_subject[results.per_subject.test == test]
    top = 1000 * float(ps.groupby("model").error_m.agg(lambda v: v.mean() + v.sem()).max())
    step = 0.06 * top
    significant = [p for p in anova.pairs if p.significant]
    for k, pair in enumerate(significant):
        xa, xb = (i + (models.index(m) - (len(models) - 1) / 2) * width for m in (pair.a, pair.b))
        y = top + step * (k + 1)
        ax.plot([xa, xa, xb, xb], [y - step / 3, y, y, y - step / 3], color="k", lw=0.8)
        ax.text((xa + xb) / 2, y, "*", ha="center", va="bottom", fontsize=9)


#: the figure of each model's per-subject mappings (2.5)
WARP_FIGURES = {"similarity": "2.8", "affine": "2.9", "variable-similarity": "2.10"}


def plot_vs_warps(results: MimicryResults, path: Path) -> Path:
    """Fig. 2.10: :func:`plot_model_warps` of the variable similarity."""
    return plot_model_warps(results, path, "variable-similarity")


def plot_model_warps(results: MimicryResults, path: Path, model: str) -> Path:
    """Figs. 2.8-2.10: each subject's ``model`` (fitted on all their recordings) as the warp
    it applies to their workspace; the variable similarity's panels give its rotation slope
    ``a_theta``."""
    from teleoplab.calibration.validation import fit_mapping
    from teleoplab.mapping.geometry_plot import HUMAN_COLOUR, MAPPED_COLOUR, draw_workspace

    subjects = results.subjects
    cols = int(np.ceil(np.sqrt(len(subjects))))
    rows = int(np.ceil(len(subjects) / cols))
    fig = Figure(figsize=(3.6 * cols, 2.3 * rows + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    for k, s in enumerate(subjects):
        ax = fig.add_subplot(rows, cols, k + 1)
        draw_workspace(ax, None, s.arm_length_m, colour=HUMAN_COLOUR, label="human")
        if model == "variable-similarity":
            mapping = s.vs_mapping
            slope = rotation_slope_rad_per_m(mapping)
            title = f"{s.subject}: a_theta = {np.rad2deg(slope) / 10:+.1f} deg/10 cm"
        else:
            mapping = fit_mapping(model, s.recordings, validation_arm_length_m=s.arm_length_m)
            title = s.subject
        draw_workspace(ax, mapping, s.arm_length_m, colour=MAPPED_COLOUR, label="to robot")
        ax.set_title(title, fontsize=9)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        ax.plot([0], [0], "k+")
    fig.suptitle(f"Fig. {WARP_FIGURES.get(model, '')}: each subject's {MODEL_LABELS[model]} "
                 "mapping (human workspace -> robot), 2.5")  # fmt: skip
    fig.savefig(path, dpi=110)
    return path


__all__ = ["WARP_FIGURES", "plot_errors_by_test", "plot_model_warps", "plot_vs_warps"]
