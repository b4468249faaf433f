"""The comparison the dissertation could not make (6.2): every mapping under 2.5's four tests.

2.5 compared four models; 6.2 asks for better ones. This runs the same analysis
(:func:`~teleoplab.studies.mimicry.statistics.analyze_study`: the four validation tests, per
subject means, a two-way ANOVA per test with mapping fixed and subject random, Tukey-Kramer
pairs at α = 0.05, as in Fig. 2.3) over all seven models of :mod:`teleoplab.mapping`, and
adds the number of numbers each fit chose. Tests 3 and 4 are the held-out errors: a flexible
model that wins test 1 and loses test 4 over-fits, and the table shows it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.analysis.results_json import anova_json, clean
from teleoplab.studies.mimicry.statistics import MimicryResults, analyze_study

if TYPE_CHECKING:
    from teleoplab.calibration.recording import Recording

TEST_COLUMNS = {1: "same data", 2: "half -> half", 3: "leave recording out",
                4: "leave subject out"}  # fmt: skip


@dataclass
class Comparison:
    """The analysis of every model, and how many numbers each fitted."""

    results: MimicryResults
    n_params: dict[str, int]  # on one subject's combined recordings
    n_params_subject: str
    #: nonparametric models' effective numbers (the warp: 2 tr(smoother) + 1), same fit
    effective_params: dict[str, float] = field(default_factory=dict)

    def table(self) -> pd.DataFrame:
        """One row per model: fitted numbers, then mean ± SE over subjects per test [mm]."""
        ps = self.results.per_subject
        rows = []
        for model in self.results.models:
            row: dict[str, object] = {
                "model": model,
                "fitted_params": self.n_params.get(model),
                "effective_params": self.effective_params.get(model),
            }
            for test, label in TEST_COLUMNS.items():
                vals = ps[(ps.model == model) & (ps.test == test)].error_m * 1000
                row[f"test {test} ({label}) mm"] = (
                    round(float(vals.mean()), 2) if len(vals) else None
                )
                row[f"test {test} se mm"] = round(float(vals.sem()), 2) if len(vals) > 1 else None
            rows.append(row)
        table = pd.DataFrame(rows).set_index("model")
        table["fitted_params"] = table["fitted_params"].astype("Int64")
        return table

    def best_per_test(self) -> dict[int, str]:
        means = self.results.mean_errors_m()
        return {int(t): str(means.loc[t].idxmin()) for t in means.index}

    def markdown(self) -> str:
        """The table, the ANOVA per test and the Tukey pairs involving the best model."""
        lines = ["| model | fitted numbers | " + " | ".join(
            f"test {t}: {label} [mm]" for t, label in TEST_COLUMNS.items()) + " |",
            "|---|---|" + "---|" * len(TEST_COLUMNS)]  # fmt: skip
        table = self.table()
        for model, row in table.iterrows():
            cells = []
            for t in TEST_COLUMNS:
                mean, se = row[f"test {t} ({TEST_COLUMNS[t]}) mm"], row[f"test {t} se mm"]
                cells.append("-" if pd.isna(mean) else f"{mean:.1f} ± {se:.1f}")
            lines.append(f"| {model} | {row['fitted_params']} | " + " | ".join(cells) + " |")
        lines.append("")
        lines.append(f"Fitted numbers counted on subject {self.n_params_subject}'s recordings "
                     "(the warp: λ plus two smoothed targets per centre).")  # fmt: skip
        for model, edf in self.effective_params.items():
            lines.append(f"Effective fitted numbers of {model} on the same fit (twice the trace "
                         f"of the smoother matrix, plus λ): {edf:.1f}.")  # fmt: skip
        lines.append("")
        best = self.best_per_test()
        for test, anova in self.results.anovas.items():
            e = anova.effects["model"]
            pairs = [p for p in anova.pairs if p.significant and best[test] in (p.a, p.b)]
            worse = ", ".join(p.b if p.a == best[test] else p.a for p in pairs) or "none"
            lines.append(
                f"- test {test}: F({e.df:.0f},{e.df_resid:.0f}) = {e.f:.2f}, p = {e.p:.3g}; "
                f"best {best[test]}; Tukey-Kramer finds it better than: {worse}"
            )
        return "\n".join(lines) + "\n"

    def to_json(self) -> dict[str, object]:
        doc: dict[str, object] = clean({
            "models": list(self.results.models),
            "fitted_params": self.n_params,
            "fitted_params_subject": self.n_params_subject,
            "effective_params": self.effective_params,
            "mean_error_m": {str(int(t)): {m: float(v) for m, v in row.items()}
                             for t, row in self.results.mean_errors_m().iterrows()},
            "best_per_test": {str(k): v for k, v in self.best_per_test().items()},
            "anova": {str(t): anova_json(a) for t, a in self.results.anovas.items()},
            "eta_squared": {str(t): v for t, v in self.results.eta_squared.items()},
            "n_subjects": len(self.results.subjects),
        })  # fmt: skip
        return doc


def compare_recordings(
    recordings: Path | Sequence[Path],
    *,
    models: Sequence[str] | None = None,
    workers: int | None = None,
    progress: bool = False,
) -> Comparison:
    """Every model (default: all of :data:`~teleoplab.calibration.validation.ALL_MODEL_NAMES`)
    under the four tests of 2.5 on the mimicry recordings in ``recordings``."""
    from teleoplab.calibration.validation import ALL_MODEL_NAMES, TrainingSet

    names = tuple(models or ALL_MODEL_NAMES)
    results = analyze_study(recordings, workers=workers, progress=progress, models=names)
    first = results.subjects[0]
    stacked = TrainingSet.stack(first.recordings)
    fits = {m: stacked.fit(m, first.arm_length_m) for m in names}
    counts = {m: f.n_fitted_params() for m, f in fits.items()}
    effective = {m: float(f.effective_params()) for m, f in fits.items()
                 if hasattr(f, "effective_params")}  # fmt: skip
    return Comparison(results, counts, first.subject, effective)


def write_comparison(comparison: Comparison, out_dir: Path) -> dict[str, Path]:
    """comparison.md, .csv, .json, comparison_rows.csv (every held-out row) and the figure."""
    from teleoplab.studies.mimicry.figures import plot_errors_by_test

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        "markdown": out_dir / "comparison.md",
        "csv": out_dir / "comparison.csv",
        "json": out_dir / "comparison.json",
        "rows_csv": out_dir / "comparison_rows.csv",
        "figure": out_dir / "fig_comparison.png",
    }
    paths["markdown"].write_text(comparison.markdown(), encoding="utf-8")
    comparison.table().to_csv(paths["csv"])
    paths["json"].write_text(json.dumps(comparison.to_json(), indent=2), encoding="utf-8")
    comparison.results.rows.to_csv(paths["rows_csv"], index=False)
    plot_errors_by_test(
        comparison.results,
        paths["figure"],
        title="Every mapping under the four tests of 2.5: mean over subjects ± SE",
    )
    return paths


def simulate_default_study(
    out_dir: Path, *, subjects: int = 9, seed: int = 0, loops: int | None = None,
    motions: tuple[str, ...] | None = None, workers: int | None = None, progress: bool = False,
) -> Path:  # fmt: skip
    """Run the simulated mimicry study (2.3's design by default) into ``out_dir/recordings``."""
    from teleoplab.studies.mimicry.protocol import NUMBERED, plan_study, run_study

    plans = plan_study(out_dir, subjects=subjects, seed=seed, loops=loops,
                       motions=motions or NUMBERED)  # fmt: skip
    run_study(plans, workers=workers, progress=progress)
    return Path(out_dir) / "recordings"


def import_recordings(recs: Sequence[Recording], out_dir: Path) -> Path:
    """Write imported recordings (:func:`~teleoplab.calibration.importers.load_recording`:
    CSV, C3D, XDF, session logs) as ``out_dir/SUBJECT/NN_MOTION.mcap``, the study's layout."""
    from teleoplab.calibration.recording import write_recording

    out_dir = Path(out_dir)
    for k, rec in enumerate(recs, start=1):
        folder = out_dir / rec.metadata.subject
        folder.mkdir(parents=True, exist_ok=True)
        write_recording(folder / f"{k:02d}_{rec.metadata.motion.replace('/', '-')}.mcap", rec)
    return out_dir


__all__ = [
    "Comparison",
    "compare_recordings",
    "import_recordings",
    "simulate_default_study",
    "write_comparison",
]
