"""The chapter 2 study's files: ``results.json``, CSVs, the figures (Figs. 2.3-2.10) and
``reproduction.csv`` with its page ``report.md``."""

from __future__ import annotations

import json
from pathlib import Path

from teleoplab.studies.mimicry.figures import plot_errors_by_test, plot_model_warps
from teleoplab.studies.mimicry.overlay_figures import plot_overlays
from teleoplab.studies.mimicry.statistics import MimicryResults
from teleoplab.studies.reproduction import (
    markdown_section,
    reproduction_table,
    write_reproduction,
)


def write_report(results: MimicryResults, out_dir: Path) -> dict[str, Path]:
    """Write every file of the study into ``out_dir``; return them by role."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        "results": out_dir / "results.json",
        "per_subject_csv": out_dir / "per_subject_errors.csv",
        "rows_csv": out_dir / "validation_rows.csv",
        "fig_2_3": out_dir / "fig_2_3_errors.png",
        "fig_2_8": out_dir / "fig_2_8_similarity.png",
        "fig_2_9": out_dir / "fig_2_9_affine.png",
        "fig_2_10": out_dir / "fig_2_10_variable_similarity.png",
    }
    doc = results.to_json()
    paths["results"].write_text(json.dumps(doc, indent=2), encoding="utf-8")
    paths["reproduction"] = write_reproduction("mimicry", doc, out_dir)
    paths["report"] = out_dir / "report.md"
    paths["report"].write_text(
        "# Mimicry study (chapter 2), simulated\n\n"
        + markdown_section(reproduction_table("mimicry", doc)),
        encoding="utf-8",
    )
    results.per_subject.to_csv(paths["per_subject_csv"], index=False)
    results.rows.to_csv(paths["rows_csv"], index=False)
    plot_errors_by_test(results, paths["fig_2_3"])
    for role, model in (("fig_2_8", "similarity"), ("fig_2_9", "affine"),
                        ("fig_2_10", "variable-similarity")):  # fmt: skip
        plot_model_warps(results, paths[role], model)
    paths |= plot_overlays(results, out_dir)
    return paths


__all__ = ["write_report"]
