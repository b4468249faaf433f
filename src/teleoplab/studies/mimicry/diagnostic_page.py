"""One HTML page per person for the mimicry diagnostic (6.2), with its two figures."""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from teleoplab.studies.mimicry.diagnose import Diagnosis
from teleoplab.studies.mimicry.diagnostic_scores import MAP_EXTENT_M, SCORES

DISCLAIMER = (
    "Research tool, not a medical device. The percentiles say how unusual this mimicry "
    "session is against the reference population named below; they are not a diagnosis and "
    "must not be used to make clinical decisions."
)


def plot_percentiles(d: Diagnosis, path: Path) -> Path:
    """Each score: the reference's values (grey) and this person's (red), with the percentile."""
    fig = Figure(figsize=(8, 0.55 * len(SCORES) + 1.2))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(SCORES), 1)
    for ax, (key, (label, unit)) in zip(axes, SCORES.items(), strict=True):
        ref = [r.values[key] for r in d.reference]
        ax.plot(ref, np.zeros(len(ref)), "o", color="#999", ms=5)
        ax.plot([d.person.values[key]], [0], "D", color="#c0392b", ms=8)
        ax.set_yticks([])
        ax.set_ylabel(
            f"{d.percentiles[key]:.0f}th", rotation=0, ha="right", va="center", fontsize=8
        )
        ax.set_title(f"{label} [{unit}]", fontsize=8, loc="left", pad=2)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"{d.person.subject}: scores (red) against {d.reference_name} (grey)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def plot_unusual_regions(d: Diagnosis, path: Path) -> Path:
    """The workspace map: reference standard deviations from the reference mean, per cell."""
    fig = Figure(figsize=(7, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    x0, y0, x1, y1 = MAP_EXTENT_M
    lim = max(3.0, float(np.nanmax(np.abs(d.cell_z))) if np.isfinite(d.cell_z).any() else 3.0)
    im = ax.imshow(d.cell_z, origin="lower", extent=(x0, x1, y0, y1), cmap="RdBu_r",
                   vmin=-lim, vmax=lim)  # fmt: skip
    for x, y, z in d.most_unusual_cells():
        ax.annotate(f"{z:+.1f}", (x, y), ha="center", va="center", fontsize=7)
    ax.plot([0], [0], "k+")
    ax.set_xlabel("x, to the right of the shoulder [m]")
    ax.set_ylabel("y, forward [m]")
    ax.set_aspect("equal")
    ax.set_title("Where the errors are most unusual (after the reference mapping)", fontsize=9)
    fig.colorbar(im, ax=ax, label="reference SDs from the reference mean")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def write_page(d: Diagnosis, out_dir: Path) -> Path:
    """``OUT/SUBJECT.html`` with ``SUBJECT_scores.png``, ``SUBJECT_map.png`` and a JSON."""
    out_dir.mkdir(parents=True, exist_ok=True)
    name = d.person.subject
    scores_png = plot_percentiles(d, out_dir / f"{name}_scores.png")
    map_png = plot_unusual_regions(d, out_dir / f"{name}_map.png")
    (out_dir / f"{name}.json").write_text(json.dumps(d.to_json(), indent=2), encoding="utf-8")
    rows = "".join(
        f"<tr><td>{html.escape(label)}</td><td>{d.person.values[k]:.3g} {html.escape(unit)}</td>"
        f"<td>{np.median([r.values[k] for r in d.reference]):.3g}</td>"
        f"<td>{d.percentiles[k]:.0f}</td></tr>"
        for k, (label, unit) in SCORES.items()
    )
    cells = "".join(f"<li>x = {x:+.2f} m, y = {y:.2f} m: {z:+.1f} SD</li>"
                    for x, y, z in d.most_unusual_cells())  # fmt: skip
    page = f"""<!doctype html><html><head><meta charset="utf-8">
<title>Mimicry diagnostic: {html.escape(name)}</title>
<style>body {{ font-family: system-ui, sans-serif; max-width: 56rem; margin: 2rem auto; }}
.warn {{ background: #fff3cd; border: 1px solid #e0c36c; padding: 0.6rem; }}
td, th {{ padding: 0.2rem 0.8rem; border-bottom: 1px solid #eee; }}
img {{ max-width: 100%; }}</style></head><body>
<h1>Mimicry diagnostic: {html.escape(name)}</h1>
<p class="warn"><strong>{html.escape(DISCLAIMER)}</strong></p>
<p>Reference: {html.escape(d.reference_name)} ({len(d.reference)} people). Each score is the
percentile of the reference's values (50: typical). Dissertation 6.2; see docs/mapping.md.</p>
<table><tr><th>score</th><th>this person</th><th>reference median</th><th>percentile</th></tr>
{rows}</table>
<figure><img src="{scores_png.name}" alt="scores"><figcaption>Each score: the reference
people (grey) and this person (red); the number at the left is the percentile.</figcaption>
</figure>
<h2>Where the errors are most unusual</h2>
<ul>{cells}</ul>
<figure><img src="{map_png.name}" alt="workspace map"><figcaption>Per 5 cm cell of the
workspace: this person's error after the reference population's mapping, in reference
standard deviations from the reference mean there (red: larger than usual; blank: too few
samples or reference people).</figcaption></figure>
</body></html>
"""
    path = out_dir / f"{name}.html"
    path.write_text(page, encoding="utf-8")
    return path


__all__ = ["DISCLAIMER", "plot_percentiles", "plot_unusual_regions", "write_page"]
