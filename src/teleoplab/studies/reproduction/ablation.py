"""Ablation tables: the headline effects of a study across runs with mechanisms switched off.

Run a study once as it is and once per ablation (``teleoplab study NAME --ablate MECHANISM``,
each into its own OUT); each OUT then holds ``reproduction.csv`` and ``ablation.json`` (the
mechanisms that were off). :func:`ablation_table` lines up the headline rows of those tables,
one column per run, so a reader sees which mechanisms produce each effect: an effect that
vanishes when a mechanism is off is produced by it.

``python -m teleoplab.studies.reproduction.ablation OUT ...`` prints the table as Markdown.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from teleoplab.errors import InputError

ABLATION_FILE = "ablation.json"

#: The headline effects of each study (issue 16): quantities of ``dissertation_values.csv``.
HEADLINES: dict[str, tuple[str, ...]] = {
    "mimicry": (
        "test 1: eta squared (mapping)",
        "test 2: eta squared (mapping)",
        "test 3: eta squared (mapping)",
        "test 4: similarity - cartesian error [m]",
        "test 4: variable-similarity - cartesian error [m]",
    ),
    "targeting": (
        "initial_direction_error_deg: ANOVA p (mapping)",
        "initial_direction_error_deg: population_vs - cartesian",
        "initial_direction_error_deg: individual_vs - cartesian",
        "min_jerk_error_m: population_vs - cartesian",
        "final_distance_error_m: ANOVA p (mapping)",
        "direction_correction_deg: individual_vs - cartesian",
    ),
    "pick-and-place": (
        "cup crush: (grip on - off) / max",
        "cup crush: (contact on - off) / max",
        "block unstable_grasp: (grip on - off) / max",
        "block drop: (grip on - off) / max",
        "block drop: (vibration on - off) / max",
        "cup knocked_over: count, grip off",
        "block failed_pickup: count, grip off",
    ),
}


def write_ablation(out_dir: Path, mechanisms: Sequence[str]) -> Path:
    """Record in OUT which mechanisms the run switched off (an empty list: none)."""
    path = Path(out_dir) / ABLATION_FILE
    path.write_text(json.dumps({"ablated": list(mechanisms)}), encoding="utf-8")
    return path


def run_label(out_dir: Path) -> str:
    """``as is`` or ``without A, B`` from the run's ablation.json."""
    path = Path(out_dir) / ABLATION_FILE
    ablated = json.loads(path.read_text())["ablated"] if path.is_file() else []
    return "without " + ", ".join(ablated) if ablated else "as is"


def ablation_table(out_dirs: Sequence[Path]) -> pd.DataFrame:
    """Rows: the headline quantities of the runs' study (with the dissertation's value);
    columns: one per run, its simulated value (and ``*`` where its direction disagrees)."""
    tables = []
    for out in map(Path, out_dirs):
        path = out / "reproduction.csv"
        if not path.is_file():
            raise InputError(f"{out} has no reproduction.csv; run the study into it first")
        tables.append((run_label(out), pd.read_csv(path, keep_default_na=False)))
    studies = {str(s) for _, t in tables for s in t["study"].unique()}
    if len(studies) != 1:
        raise InputError(f"the runs are of different studies ({', '.join(sorted(studies))})")
    study = studies.pop()
    headline = list(HEADLINES.get(study, ()))
    first = tables[0][1].set_index("quantity")
    out = pd.DataFrame({"section": first["section"], "dissertation": first["dissertation"]})
    out = out.loc[[q for q in headline if q in out.index]]
    for label, table in tables:
        t = table.set_index("quantity").reindex(out.index)
        out[label] = [_cell(v, a) for v, a in zip(t["simulated"], t["direction_agrees"],
                                                 strict=True)]  # fmt: skip
    return out


def _cell(value: object, agrees: object) -> str:
    if value in ("", None) or (isinstance(value, float) and pd.isna(value)):
        return ""
    text = f"{float(str(value)):.3g}"
    return text + (" *" if str(agrees) == "False" else "")


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args:
        print("usage: python -m teleoplab.studies.reproduction.ablation OUT [OUT ...]")
        return 2
    try:
        print(ablation_table([Path(a) for a in args]).to_markdown())
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print("\n* the direction disagrees with the dissertation's")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["ABLATION_FILE", "HEADLINES", "ablation_table", "run_label", "write_ablation"]
