"""The reproduction table: every number the dissertation reports for a study, beside the
simulated one (issue 16).

The dissertation's values live in one data file, ``dissertation_values.csv`` next to this
module, one row per reported number with its section, so a reader can check each against
the text. A row also says where the simulated value is in the study's ``results.json``
(``simulated_from``) and how the two are compared (``rule``):

``p``
    a p-value; the two agree when both are on the same side of alpha = 0.05.
``sign``
    a direction the text states (``<0``, ``>0``) or a signed number; agree when the simulated
    value has that sign.
``change10``
    a relative change (on - off) / max(on, off) of Table 5.2; a change of at most 10 % counts
    as none (the table highlights more than 10 %); agree when both fall in the same class.
``bool``
    a yes/no (a Tukey-Kramer pair significant: 1, not: 0); agree when equal.
``range``
    a check against a reported mean and SD (``90.4±8.4``); agree when within one SD.
``value``
    a magnitude with no direction to compare (F, eta squared, counts); no verdict.

``simulated_from`` is a path of keys through ``results.json`` separated by ``/``; a segment
``k=v&k2=v2`` picks the first item of a list whose fields match; ``A - B`` is a difference
and ``A ~ B`` the relative change (A - B) / max(A, B); ``A or B`` is A, or B where A is
absent (a Tukey-Kramer pair is computed only after a significant ANOVA, so "not there"
means "not significant": ``... or metrics/M/effects/mapping/significant``).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import pandas as pd

from teleoplab.errors import InputError

ALPHA = 0.05
CHANGE_DEAD_ZONE = 0.10
COLUMNS = ("study", "robot", "quantity", "section", "dissertation", "simulated",
           "direction_agrees", "note")  # fmt: skip
RULES = ("p", "sign", "change10", "bool", "range", "value")


@dataclass(frozen=True)
class DissertationValue:
    """One reported number: its study, name, section, value as printed, and how to compare."""

    study: str
    quantity: str
    section: str
    dissertation: str
    rule: str
    simulated_from: str
    note: str


def load_values(study: str | None = None) -> list[DissertationValue]:
    """The rows of ``dissertation_values.csv`` (of one study, when given)."""
    text = resources.files(__package__).joinpath("dissertation_values.csv").read_text("utf-8")
    rows = [DissertationValue(**r) for r in csv.DictReader(text.splitlines())]
    bad = [r.quantity for r in rows if r.rule not in RULES]
    if bad:
        raise InputError(f"dissertation_values.csv: unknown rule in {bad[:3]}; use {RULES}")
    return [r for r in rows if study is None or r.study == study]


def resolve(doc: object, path: str) -> float | None:
    """The number at ``path`` in ``doc`` (see the module docstring), or None if absent."""
    if not path:
        return None
    if " or " in path:  # the first that is there
        first, rest = path.split(" or ", 1)
        value = resolve(doc, first)
        return value if value is not None else resolve(doc, rest)
    for op in (" ~ ", " - "):
        if op in path:
            a, b = (resolve(doc, p) for p in path.split(op, 1))
            if a is None or b is None:
                return None
            if op == " - ":
                return a - b
            top = max(abs(a), abs(b))
            return 0.0 if top == 0 else (a - b) / top
    node: object = doc
    for segment in path.split("/"):
        node = _step(node, segment)
        if node is None:
            return None
    if isinstance(node, bool):
        return float(node)
    if isinstance(node, int | float) and math.isfinite(node):
        return float(node)
    return None


def _step(node: object, segment: str) -> object:
    if isinstance(node, Mapping):
        return node.get(segment)
    if isinstance(node, Sequence) and not isinstance(node, str) and "=" in segment:
        wanted = dict(part.split("=", 1) for part in segment.split("&"))
        tries = [wanted]
        if set(wanted) == {"a", "b"}:  # a pair is the same pair either way round
            tries.append({"a": wanted["b"], "b": wanted["a"]})
        for fields in tries:
            for item in node:
                if isinstance(item, Mapping) and all(
                    str(item.get(k)) == v for k, v in fields.items()
                ):
                    return item
    return None


def _number(printed: str) -> float:
    return float(printed.lstrip("<>=~").split("±")[0])


def agrees(rule: str, printed: str, simulated: float | None) -> bool | None:
    """Whether ``simulated`` agrees in direction with the printed value (None: no verdict)."""
    if simulated is None or rule == "value" or printed in ("", "NA"):
        return None
    if rule == "p":
        return (_number(printed) < ALPHA) == (simulated < ALPHA)
    if rule == "sign":
        want = -1 if printed.startswith("<") else 1 if printed.startswith(">") else _sign(printed)
        return _sign(simulated) == want
    if rule == "change10":
        return _change_class(_number(printed)) == _change_class(simulated)
    if rule == "bool":
        return bool(_number(printed)) == bool(simulated)
    mean, sd = (float(x) for x in printed.split("±"))
    return abs(simulated - mean) <= sd


def _sign(value: float | str) -> int:
    v = float(value)
    return (v > 0) - (v < 0)


def _change_class(change: float) -> int:
    return 0 if abs(change) <= CHANGE_DEAD_ZONE else _sign(change)


def reproduction_table(study: str, results: Mapping[str, object]) -> pd.DataFrame:
    """One row per reported number of ``study``, with the value from ``results`` (the
    study's results.json as a dict) and whether their directions agree. ``robot``: what
    carried the gripper, where the results say (``results["robot"]``: the pick-and-place
    study's ``slides`` or ``pr2-arm``), else blank; tables of runs on both robots concatenate
    into one (docs/reproduction.md)."""
    robot = str(results.get("robot", ""))
    rows = []
    for v in load_values(study):
        simulated = resolve(results, v.simulated_from)
        verdict = agrees(v.rule, v.dissertation, simulated)
        note = v.note if simulated is not None or not v.simulated_from else (
            f"{v.note}; not in this run's results".lstrip("; "))  # fmt: skip
        rows.append({"study": v.study, "robot": robot, "quantity": v.quantity, "section": v.section,
                     "dissertation": v.dissertation, "simulated": simulated,
                     "direction_agrees": verdict, "note": note})  # fmt: skip
    return pd.DataFrame(rows, columns=list(COLUMNS))


def agreement(table: pd.DataFrame) -> tuple[int, int]:
    """(rows whose direction agrees, rows with a verdict)."""
    judged = table["direction_agrees"].dropna()
    return int(judged.astype(bool).sum()), len(judged)


def write_reproduction(study: str, results: Mapping[str, object], out_dir: Path) -> Path:
    """``reproduction.csv`` of ``study`` into ``out_dir``; returns its path."""
    path = Path(out_dir) / "reproduction.csv"
    reproduction_table(study, results).to_csv(path, index=False)
    return path


def markdown_section(table: pd.DataFrame) -> str:
    """The report's section: the agreement count, then every disagreement, then the table."""
    agree, judged = agreement(table)
    worse = table[table["direction_agrees"].eq(False)]
    lines = [
        "## Reproduction of the dissertation",
        "",
        f"{agree} of {judged} directional comparisons agree with the dissertation "
        f"({len(table)} reported numbers in all; `reproduction.csv` has every row, with its "
        "section). Rows marked *modelled answers* compare survey answers that the simulated "
        "people give from a formula, not measured ones. Which mechanisms drive the "
        "disagreements that remain: docs/reproduction.md, 'What drives what remains'.",
        "",
    ]
    if len(worse):
        lines += ["Disagreements:", "", _md(worse), ""]
    lines += ["All rows:", "", _md(table), ""]
    return "\n".join(lines)


def html_section(table: pd.DataFrame) -> str:
    """The same section as HTML, for a study's page."""
    import html

    agree, judged = agreement(table)
    rows = str(_shown(table).to_html(index=False, escape=True, na_rep=""))
    return (
        "<h2>Reproduction of the dissertation</h2>"
        f"<p>{agree} of {judged} directional comparisons agree with the dissertation "
        f"({len(table)} reported numbers; every row, with its section, is in "
        "<a href='reproduction.csv'>reproduction.csv</a>). Rows marked <em>modelled "
        "answers</em> compare survey answers the simulated people give from a formula. Which "
        "mechanisms drive the disagreements that remain: docs/reproduction.md, 'What drives "
        "what remains'.</p>" + rows.replace("<td>NO</td>", f"<td><b>{html.escape('NO')}</b></td>")
    )


def _md(table: pd.DataFrame) -> str:
    return str(_shown(table).to_markdown(index=False))


def _shown(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=["study"]).assign(
        simulated=table["simulated"].map(lambda x: "" if pd.isna(x) else f"{x:.4g}"),
        direction_agrees=table["direction_agrees"].map(
            lambda x: "" if x is None or pd.isna(x) else "yes" if x else "NO"
        ),
    )


__all__ = [
    "COLUMNS",
    "DissertationValue",
    "agreement",
    "agrees",
    "html_section",
    "load_values",
    "markdown_section",
    "reproduction_table",
    "resolve",
    "write_reproduction",
]
