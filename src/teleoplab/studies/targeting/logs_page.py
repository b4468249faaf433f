"""index.html of an analysis of recorded targeting logs: who, from which logs, what was noted,
the study's mapping means and tests (3.4.1), and every figure with its sentence."""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import TYPE_CHECKING

from teleoplab.studies.reproduction import html_section, reproduction_table
from teleoplab.studies.targeting.mapping_order import MAPPING_LABELS

if TYPE_CHECKING:
    from teleoplab.runtime.session_config import JSONObject
    from teleoplab.studies.targeting.logs import SubjectLogs
    from teleoplab.studies.targeting.report import TargetingReport

_STYLE = (
    "body{font:15px/1.45 system-ui,sans-serif;max-width:62em;margin:1em auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:.2em .5em;"
    "text-align:right}th:first-child,td:first-child{text-align:left}img{max-width:100%;"
    "border:1px solid #ddd}figure{margin:1.4em 0}li.note{color:#853}"
)
_SHOWN = (  # metric, heading, factor to the unit shown
    ("initial_direction_error_deg", "initial direction error (deg)", 1.0),
    ("final_distance_error_m", "final distance error (mm)", 1000.0),
    ("min_jerk_error_m", "minimum-jerk error (mm)", 1000.0),
    ("human_peak_speed_m_s", "hand peak speed (m/s)", 1.0),
    ("robot_peak_speed_m_s", "robot peak speed (m/s)", 1.0),
)


def write_page(
    out: Path,
    subjects: list[SubjectLogs],
    report: TargetingReport,
    notes: list[str],
    skipped: list[tuple[Path, str]],
) -> Path:
    """Write ``out/index.html`` from results.json and the report's figures; returns its path."""
    esc = html.escape
    results = json.loads(Path(report.results_json).read_text())
    trials = results["trials"]
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>Targeting study from logs</title><style>{_STYLE}</style></head><body>",
        "<h1>Targeting study (3.4-3.5) from recorded session logs</h1>",
        f"<p>{len(subjects)} subjects, {sum(len(s.logs) for s in subjects)} targeting logs, "
        f"{trials['total']} trials ({trials['unscored']} unscored, {trials['outliers_dropped']} "
        f"outliers dropped by the 1.5 SD rule, {trials['kept']} kept); {len(skipped)} other "
        "logs skipped. The same analysis as <code>teleoplab study targeting</code>.</p>",
        _subjects_table(subjects),
        _unscored(trials),
    ]
    if notes or skipped:
        parts.append("<h2>Notes</h2><ul>")
        parts += [f"<li class='note'>{esc(n)}</li>" for n in notes]
        parts += _skipped_items(skipped)
        parts.append("</ul>")
    parts += ["<h2>Per-subject means and the mapping effect</h2>", _means_table(results)]
    parts.append(html_section(reproduction_table("targeting", results)))
    parts.append("<h2>Figures</h2>")
    for fig in report.figures:
        rel = esc(Path(fig.path).relative_to(out).as_posix())
        parts.append(f"<figure><img src='{rel}' alt='{esc(Path(fig.path).stem)}'>"
                     f"<figcaption>{esc(fig.sentence)}</figcaption></figure>")  # fmt: skip
    parts += [f"<p>Figure {esc(n)} not drawn: {esc(w)}</p>" for n, w in report.failures.items()]
    links = ", ".join(f"<a href='{n}'>{n}</a>" for n in _files(out))
    parts.append(f"<p>Files: {links}.</p></body></html>")
    page = out / "index.html"
    page.write_text("\n".join(parts), encoding="utf-8")
    return page


def _unscored(trials: JSONObject) -> str:
    """The unscored trials counted by reason (3.4.1's segmentation could not cut them)."""
    reasons = trials.get("unscored_by_reason") or {}
    if not reasons:
        return ""
    items = "".join(f"<li>{n} trial(s): {html.escape(str(why))}</li>" for why, n in reasons.items())
    return f"<h2>Unscored trials by reason</h2><ul>{items}</ul>"


def _subjects_table(subjects: list[SubjectLogs]) -> str:
    esc = html.escape
    rows = []
    for s in subjects:
        logs = ", ".join(esc(p.name) for p in s.logs)
        flag = f" ({len(s.incomplete)} incomplete)" if s.incomplete else ""
        rows.append(
            f"<tr><td>{esc(s.subject)}</td><td>{logs}{flag}</td>"
            f"<td>{sum(len(t) for t in s.trials)}</td><td>{esc(', '.join(s.order or s.run))}</td>"
            f"<td>{len(s.washout)}</td><td>{esc(str(s.preference or '-'))}</td></tr>"
        )
    head = ("<tr><th>subject</th><th>logs</th><th>trials</th><th>mapping order</th>"
            "<th>washout recordings</th><th>preferred</th></tr>")  # fmt: skip
    return f"<table>{head}{''.join(rows)}</table>"


def _skipped_items(skipped: list[tuple[Path, str]]) -> list[str]:
    """Skipped logs, grouped by reason (a simulated subject has eight calibration recordings)."""
    by_why: dict[str, list[str]] = {}
    for path, why in skipped:
        by_why.setdefault(why, []).append(path.name)
    return [
        f"<li>skipped {len(names)} log(s), {html.escape(why)}: "
        f"{html.escape(', '.join(names[:4]))}{' ...' if len(names) > 4 else ''}</li>"
        for why, names in by_why.items()
    ]


def _means_table(results: JSONObject) -> str:  # results.json, read back
    means, tests = results["mapping_means"], results["metrics"]
    head = "".join(f"<th>{html.escape(MAPPING_LABELS.get(m, m))}</th>" for m in results["mappings"])
    rows = []
    for metric, title, k in _SHOWN:
        if metric not in tests:
            continue
        cells = "".join(f"<td>{_num(means.get(m, {}).get(metric), k)}</td>"
                        for m in results["mappings"])  # fmt: skip
        rows.append(
            f"<tr><td>{html.escape(title)}</td>{cells}<td>{_effect(tests[metric])}</td></tr>"
        )
    return f"<table><tr><th>metric</th>{head}<th>mapping F, p</th></tr>{''.join(rows)}</table>"


def _effect(test: object) -> str:
    if not isinstance(test, dict):
        return html.escape(str(test))
    e = test["effects"]["mapping"]
    return f"F = {_num(e['f'], 1.0)}, p = {_num(e['p'], 1.0)}"


def _num(value: float | None, factor: float) -> str:
    return "n/a" if value is None else f"{value * factor:.3g}"


def _files(out: Path) -> list[str]:
    names = ("results.json", "logs.json", "trials.csv", "subject_means.csv", "tlx.csv",
             "washout.csv")  # fmt: skip
    return [n for n in names if (out / n).exists()]


__all__ = ["write_page"]
