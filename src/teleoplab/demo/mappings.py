"""Demo section 10: the motion mappings of chapters 2–3.

Analyses the population-fit preset (Table 3.1) as 3.5 does, then fits every model to a
synthetic mimicry recording whose robot motion is a known variable similarity plus noise, and
compares them on a recording they were not fitted to (the 2.5 error). Last, 6.2's comparison
(``teleoplab mapping compare``) on a small simulated mimicry study: every model under the four
validation tests of 2.5.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from teleoplab.demo import DemoSection, Figure

ORDER = 10

#: adult arm lengths, shoulder to hand (literature.md: typically 0.55–0.75 m)
ARM_LENGTHS_M = (0.55, 0.6, 0.65, 0.7, 0.75)
HUMAN_ARM_M = 0.65
NOISE_M = 0.005


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    from teleoplab.calibration.report import front_workspace
    from teleoplab.mapping import population_mapping
    from teleoplab.mapping.geometry import analyze
    from teleoplab.mapping.geometry_plot import plot_warped_workspace

    robot = front_workspace()  # the PR2 right arm's reachable area in front of its shoulder
    pop = population_mapping()
    geo = [analyze(pop, L, robot=robot if L == HUMAN_ARM_M else None) for L in ARM_LENGTHS_M]
    numbers: dict[str, Any] = {
        "population area_scale (mean ± sd; 3.5: 1.38 ± 0.12)": _mean_sd(
            [g.area_scale for g in geo]
        ),
        "population inversion_point_m left (3.5: 0.0512)": round(geo[0].inversion_point_m or 0, 4),
        "population overall_rotation_deg (3.5: 1.17 ± 0.24)": _mean_sd(
            [g.overall_rotation_deg for g in geo]
        ),
        "population bijective on every arm length": all(g.bijective for g in geo),
        "population robot_workspace_covered, 0.65 m arm": round(
            geo[2].robot_workspace_covered or 0.0, 3
        ),
        "population human_workspace_used, 0.65 m arm": round(geo[2].human_workspace_used or 0.0, 3),
    }
    figures = [
        Figure(
            str(
                plot_warped_workspace(
                    pop,
                    HUMAN_ARM_M,
                    out_dir / "population_workspace.png",
                    robot=robot,
                    title="Population-fit variable similarity (Table 3.1), arm 0.65 m",
                )
            ),
            "The population mapping (Table 3.1) sends a 0.65 m arm's semicircle (tan) forward "
            "onto the PR2's workspace (brown), stretched about twice laterally and more on the "
            "left than on the right (local area scale 0.9-2.1 over the workspace).",
        )
    ]
    figures.append(_figure_3_1(out_dir, pop, robot))
    fits, fit_figures = _fit_models(out_dir, quick=quick, seed=seed, robot=robot)
    numbers.update(fits)
    figures += fit_figures
    bias_numbers, bias_figure = _bias(out_dir, quick=quick, seed=seed)
    numbers.update(bias_numbers)
    figures.append(bias_figure)
    compare_numbers, compare_figure = _compare(out_dir, quick=quick, seed=seed)
    numbers.update(compare_numbers)
    figures.append(compare_figure)
    return DemoSection(
        title="Motion mappings (chapters 2.4-2.5, 3.1, 3.5)",
        summary=(
            "The Table 3.1 population mapping, converted exactly to the shoulder frame, "
            "reproduces 3.5's inversion point (0.0512 m left of the shoulder) and, for a "
            "0.66 m arm, its area scale (1.38) and overall rotation (1.17 deg). Fitted to a "
            "synthetic recording of a known variable similarity with 5 mm noise, "
            f"{_best(numbers, 'held-out mapping_error_m')} predicts an unseen recording best; "
            "Cartesian scaling, similarity and affine maps only approximate the field locally. "
            "The dissertation's segment-plane fit is biased in proportion to how much the field "
            "varies; the refined fit is not. On a small simulated mimicry study (6.2's "
            f"comparison) {_best(numbers, 'compare test 3')} is best within a person and "
            f"{_best(numbers, 'compare test 4')} across people."
        ),
        figures=figures,
        numbers=numbers,
    )


def _figure_3_1(out_dir: Path, pop: Any, robot: Any) -> Figure:
    from teleoplab.mapping import CartesianScaling, CartesianScalingParams
    from teleoplab.mapping.geometry_plot import plot_mapping_panels

    # Cartesian scaling (3.1): robot/human arm length; offset zero (no recording to centre on)
    scale = robot.reach_m / HUMAN_ARM_M
    cartesian = CartesianScaling.from_params(
        CartesianScalingParams(scale, 0.0, 0.0, HUMAN_ARM_M, robot.reach_m)
    )
    path = plot_mapping_panels(
        {"Cartesian scaling": cartesian, "population-fit variable similarity": pop},
        HUMAN_ARM_M,
        out_dir / "figure_3_1.png",
        robot=robot,
    )
    return Figure(
        str(path),
        "Like Fig. 3.1: a 0.65 m arm's workspace (top), scaled by robot/human arm length "
        "(middle), and warped by the population-fit variable similarity (bottom).",
    )


def _best(numbers: dict[str, Any], marker: str) -> str:
    """The model with the smallest of the numbers whose key holds ``marker``."""
    found = {k: v for k, v in numbers.items() if marker in k}
    key = min(found, key=found.get)  # type: ignore[arg-type]
    return key.replace(marker, "").replace("(2.5)", "").replace("held-out error mm", "").strip()


def _mean_sd(values: list[float]) -> str:
    import numpy as np

    return f"{np.mean(values):.3f} ± {np.std(values, ddof=1):.3f}"


def _fit_models(
    out_dir: Path, *, quick: bool, seed: int, robot: Any
) -> tuple[dict[str, Any], list[Figure]]:
    from teleoplab.mapping import mapping_error_m, population_mapping
    from teleoplab.mapping.fit_report import fit_with_report
    from teleoplab.mapping.geometry_plot import plot_warped_workspace
    from teleoplab.mapping.registry import MODELS
    from teleoplab.mapping.synthetic import synthetic_recordings

    n_rec = 3 if quick else 8
    rec = synthetic_recordings(
        population_mapping(), n_recordings=n_rec, duration_s=60, noise_m=NOISE_M, seed=seed
    )
    train = rec.recording_ids < n_rec - 1  # the last recording is held out
    test = ~train
    numbers: dict[str, Any] = {}
    errors: dict[str, float] = {}
    fitted = {}
    for name in MODELS:
        kwargs: dict[str, Any] = {}
        if name == "cartesian":
            kwargs["arm_lengths_m"] = (HUMAN_ARM_M, robot.reach_m)
        if "recording_ids" in MODELS[name].fit_keywords:
            kwargs["recording_ids"] = rec.recording_ids[train]
        model, report = fit_with_report(
            name, rec.human_xy_m[train], rec.robot_xy_m[train], **kwargs
        )
        fitted[name] = model
        errors[name] = mapping_error_m(model, rec.human_xy_m[test], rec.robot_xy_m[test])
        numbers[f"{name} held-out mapping_error_m (2.5)"] = round(errors[name], 5)
        if report.methods:
            for method, summary in report.methods.items():
                numbers[f"variable-similarity {method} training rms_m"] = round(summary.rms_m, 5)
    figures = [
        Figure(
            str(_plot_errors(errors, out_dir / "model_errors.png")),
            "Median distance (centres aligned, 2.5) on a held-out recording: the variable "
            f"similarity reaches the {NOISE_M * 1000:.0f} mm noise floor, the others cannot.",
        ),
        Figure(
            str(
                plot_warped_workspace(
                    fitted["variable-similarity"],
                    HUMAN_ARM_M,
                    out_dir / "fitted_workspace.png",
                    robot=robot,
                    title="Variable similarity fitted to the synthetic recording",
                )
            ),
            "The variable similarity fitted to synthetic data warps the workspace like the "
            "field that generated it (compare with the population figure).",
        ),
    ]
    return numbers, figures


def _bias(out_dir: Path, *, quick: bool, seed: int) -> tuple[dict[str, Any], Figure]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    from teleoplab.mapping.bias import bias_study

    variations = (0.0, 0.5, 1.0, 2.0) if quick else (0.0, 0.25, 0.5, 1.0, 1.5, 2.0)
    points = bias_study(variations, n_recordings=1 if quick else 4, seed=seed)
    fig = MplFigure(figsize=(6, 3.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for method, style in (("segments", "o-"), ("refined", "s--")):
        pts = [p for p in points if p.method == method]
        ax.plot(
            [p.variation for p in pts],
            [1000 * p.workspace_rms_error_m for p in pts],
            style,
            label=method,
        )
    ax.set_xlabel("field variation (slopes relative to Table 3.1)")
    ax.set_ylabel("RMS error over the workspace [mm]")
    ax.set_title("Bias of the segment-plane fit (noise-free data)")
    ax.legend()
    fig.tight_layout()
    path = out_dir / "segment_bias.png"
    fig.savefig(path, dpi=120)
    at_one = {p.method: p for p in points if p.variation == 1.0}
    numbers = {
        f"{m} fit, Table 3.1 field: workspace RMS error mm": round(
            1000 * at_one[m].workspace_rms_error_m, 3
        )
        for m in ("segments", "refined")
    }
    caption = (
        "On noise-free data the per-segment similarities absorb the field's derivatives, so the "
        "segment-plane fit's error grows with the field's variation; the refined fit stays exact."
    )
    return numbers, Figure(str(path), caption)


def _compare(out_dir: Path, *, quick: bool, seed: int) -> tuple[dict[str, Any], Figure]:
    """6.2's comparison on a small simulated mimicry study (two motions, three loops each)."""
    from teleoplab.studies.mimicry.compare import (
        compare_recordings,
        simulate_default_study,
        write_comparison,
    )

    recordings = simulate_default_study(out_dir / "compare", subjects=3 if quick else 4,
                                        seed=seed, loops=3, motions=("ch2/1", "ch2/5"))  # fmt: skip
    comparison = compare_recordings(recordings)
    paths = write_comparison(comparison, out_dir)  # the figure beside the section's others
    means = comparison.results.mean_errors_m() * 1000
    numbers: dict[str, Any] = {
        f"compare test {t} held-out error mm {m}": round(float(means.loc[t, m]), 1)
        for t in (3, 4)
        for m in means.columns
    }
    best = comparison.best_per_test()
    caption = (
        f"6.2's comparison on {len(comparison.results.subjects)} simulated people (two "
        f"motions each, twice): every model under the four tests of 2.5. Best within a person "
        f"(test 3): {best[3]}; across people (test 4): {best[4]}; brackets mark Tukey-Kramer "
        "pairs. The warp fits each recording best (test 1) with hundreds of numbers; the held-"
        "out tests say how much of that generalises."
    )
    return numbers, Figure(str(paths["figure"]), caption)


def _plot_errors(errors: dict[str, float], path: Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6, 3.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.bar(list(errors), [1000 * v for v in errors.values()], color="#2b6cb0")
    ax.axhline(1000 * NOISE_M * 1.1774, color="k", ls="--", lw=1, label="noise floor (median)")
    ax.set_ylabel("held-out error [mm]")
    ax.set_title("Every mapping on an unseen synthetic recording")
    ax.tick_params(axis="x", labelrotation=30, labelsize=7)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
