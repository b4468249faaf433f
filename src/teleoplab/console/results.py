"""One person's targeting results: the study's analysis and figures, and a page to open them.

The same chain as ``teleoplab study targeting`` (:mod:`teleoplab.studies.targeting.study`): the log
is cut into trials and scored (:func:`~teleoplab.studies.targeting.metrics.score_session`,
3.4.1), the statistics run (:func:`~teleoplab.studies.targeting.statistics.analyze_targeting`:
outliers, per-subject means, TLX, preference, geometry of the individual fit) and the report is
written (:func:`~teleoplab.studies.targeting.report.write_report`: results.json,
CSVs, figures). With one person the study's between-subject ANOVAs cannot be computed; they
say so in results.json. What one person's data do support is added beside them: per metric an
additive ANOVA over this person's kept trials with the factors mapping and set (the set
number within each mapping, as the TLX's factor in 3.4.2), with Tukey-Kramer between mappings
when the mapping matters (:func:`~teleoplab.analysis.subject_anova.anova_with_posthoc`, the
study's own functions), in ``person_tests.json``. The washout recordings (3.3.4), aligned as the
study aligns them (:func:`~teleoplab.analysis.washout.washout_recording`), are each transformed
by each of the person's mappings and compared with the robot's motion (3.4.3, Fig. 3.12).
``index.html`` shows it all.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from teleoplab.errors import InputError
from teleoplab.studies.targeting.mapping_order import (
    INDIVIDUAL,
    MAPPING_LABELS,
    MAPPINGS,
    POPULATION,
)
from teleoplab.studies.targeting.survey_stats import survey_tables
from teleoplab.studies.targeting.surveys import TLX_SCALES


@dataclass
class PersonResults:
    """Where the page and its parts went."""

    index: Path
    results_json: Path
    person_tests_json: Path
    figures: list[Any] = field(default_factory=list)
    failures: dict[str, str] = field(default_factory=dict)
    n_trials: int = 0
    n_washout: int = 0  # washout recordings analysed
    washout_notes: list[str] = field(default_factory=list)  # recordings that could not be


def write_person_results(
    log_path: str | Path,
    out_dir: str | Path,
    *,
    mappings: dict[str, Any],
    arm_length_m: float,
    after_event: str | None = None,
    wait_s: float = 30.0,
    washout: Sequence[str | Path] = (),
    washout_notes: Sequence[str] = (),
) -> PersonResults:
    """Score the targeting log at ``log_path`` and write the person's results into ``out_dir``.

    ``mappings``: the mappings the person used, by name (``individual_vs`` adds Fig. 3.4 and
    the geometry of 3.5; all three add the common-workspace tests of 3.5.3). ``after_event``:
    a log still being written is read again (for up to ``wait_s``) until this event is in
    it, so everything before it is too (the writer flushes on its own clock). ``washout``: the
    person's washout recordings (mimicry recordings, protocol ``washout-ch3``);
    ``washout_notes``: what else the page should say about the washout (a segment not saved)."""
    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.mapping import population_mapping
    from teleoplab.mapping.geometry import RobotWorkspace
    from teleoplab.studies.targeting.metrics import cut_trials, score_trials
    from teleoplab.studies.targeting.report import write_report
    from teleoplab.studies.targeting.statistics import analyze_targeting

    session = _read_through(Path(log_path), after_event, wait_s)
    subject = str(session.metadata.get("subject", "console"))
    trials = cut_trials(session)
    if not trials:
        raise InputError("the targeting log has no trials to score")
    table = score_trials(trials)
    tlx, preferred = survey_tables(session)
    individual = mappings.get(INDIVIDUAL)
    fits = {subject: (individual, arm_length_m)} if individual is not None else None
    aligned, not_aligned = _washout_recordings(washout, subject)
    washout_notes = [*washout_notes, *not_aligned]
    results = analyze_targeting(
        table,
        tlx=tlx,
        preferences={subject: preferred} if preferred is not None else None,
        washout_recordings=aligned or None,
        subject_mappings={subject: mappings} if set(MAPPINGS) <= set(mappings) or aligned else None,
        individual_fits=fits,
        robot_workspace=RobotWorkspace.from_arm(PR2_RIGHT_ARM),
        population_fit=mappings.get(POPULATION, population_mapping()) if fits else None,
    )
    out = Path(out_dir)
    report = write_report(results, out, example_trial=trials[min(5, len(trials) - 1)])
    tests = person_tests(results.kept_trials, results.mappings)
    tests_path = out / "person_tests.json"
    tests_path.write_text(json.dumps(_tests_json(tests, results.kept_trials), indent=2))
    person = _person_figures(results, tests, out)
    index = out / "index.html"
    page = _page(
        subject,
        session,
        results,
        report,
        person,
        _tests_json(tests, results.kept_trials),
        tlx,
        preferred,
        washout_notes,
        table,
    )
    index.write_text(page)
    return PersonResults(
        index,
        report.results_json,
        tests_path,
        [*person, *report.figures],
        report.failures,
        len(table),
        len(aligned),
        washout_notes,
    )


def _washout_recordings(paths: Sequence[str | Path], subject: str) -> tuple[list[Any], list[str]]:
    """Each washout recording read and aligned (3.4.3); why any could not be, as notes."""
    from teleoplab.analysis.washout import washout_recording
    from teleoplab.calibration.recording import read_recording

    aligned, notes = [], []
    for path in paths:
        try:
            recording = read_recording(Path(path))
            if recording.metadata.subject != subject:
                raise InputError(
                    f"it is subject {recording.metadata.subject!r}'s, not {subject!r}'s"
                )
            aligned.append(washout_recording(recording))
        except (InputError, ValueError, OSError) as exc:
            notes.append(f"{Path(path).name}: not analysed: {exc}")
    return aligned, notes


def _read_through(path: Path, event: str | None, wait_s: float) -> Any:
    import time

    from teleoplab.io.sessionlog import read_session

    deadline = time.monotonic() + wait_s
    while True:
        session = read_session(path)
        if event is None or any(e.kind == event for e in session.events):
            return session
        if time.monotonic() > deadline:
            raise InputError(f"{path}: no {event!r} event after {wait_s:g} s; is it written?")
        time.sleep(0.2)


def person_tests(kept: pd.DataFrame, levels: list[str]) -> dict[str, Any]:
    """Per metric: additive ANOVA over one person's kept trials (mapping, set), Tukey-Kramer
    between mappings when the mapping matters (see the module docstring); the reason as a
    string where a test cannot be computed."""
    from teleoplab.analysis.reach_score import METRIC_NAMES
    from teleoplab.analysis.subject_anova import anova_with_posthoc

    factors = ("mapping", "set") if kept["set"].nunique() > 1 else ("mapping",)
    out: dict[str, Any] = {}
    for metric in METRIC_NAMES:
        try:
            out[metric] = anova_with_posthoc(kept, metric, factors, "mapping", levels)
        except (InputError, ValueError, ZeroDivisionError) as exc:
            out[metric] = f"not computed: {exc}"
    return out


def _tests_json(tests: dict[str, Any], kept: pd.DataFrame) -> dict[str, Any]:
    from teleoplab.analysis.results_json import anova_json, clean

    factors = ["mapping", "set"] if kept["set"].nunique() > 1 else ["mapping"]
    head = {"unit": "trial", "factors": factors, "n_trials": len(kept)}
    return clean({**head, **{m: anova_json(t) for m, t in tests.items()}})


def _person_figures(results: Any, tests: dict[str, Any], out: Path) -> list[Any]:
    """The study's metric figures (Figs. 3.6-3.10, 3.14) drawn over this person's trials
    instead of subjects' means, bracketed by the person's own tests."""
    from dataclasses import replace

    from teleoplab.studies.targeting import figures as figs
    from teleoplab.studies.targeting.report import ReportFigure

    view = replace(results, subject_means=results.kept_trials, metric_tests=tests)
    drawn = []
    for name, metrics in figs.METRIC_FIGURES.items():
        path = out / "figures" / f"person_{name}.png"
        try:
            figs.metric_figure(view, metrics).savefig(path, dpi=110)
        except (ValueError, RuntimeError, InputError):
            continue
        sentence = "Over this person's trials: " + figs.figure_sentence(view, metrics)
        drawn.append(ReportFigure(path, sentence))
    return drawn


def _page(
    subject: str,
    session: Any,
    results: Any,
    report: Any,
    person: list[Any],
    tests: dict[str, Any],
    tlx: pd.DataFrame | None,
    preferred: str | None,
    washout_notes: list[str],
    table: pd.DataFrame,
) -> str:
    """index.html: the numbers first (tables), then every figure with its sentence."""
    esc = html.escape
    order = list(session.metadata.get("mapping_order", results.mappings))
    labels = {m: f"mapping {i + 1} ({MAPPING_LABELS.get(m, m)})" for i, m in enumerate(order)}
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>Targeting results: {esc(subject)}</title>",
        "<style>body{font:15px/1.45 system-ui,sans-serif;max-width:62em;margin:1em auto;"
        "padding:0 1em}table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid "
        "#ccc;padding:.2em .5em;text-align:right}th:first-child,td:first-child{text-align:left}"
        "img{max-width:100%;border:1px solid #ddd}figure{margin:1.4em 0}"
        ".caveat{border-left:4px solid #b45309;padding:.3em .8em;background:#fff7ed}"
        "</style></head><body><main>",
        f"<h1>Targeting results: {esc(subject)}</h1>",
        f"<p>Mappings in the order used: {esc(', '.join(labels[m] for m in order))}.</p>",
        _counts(table, results),
        _small_n_caveat(results),
        "<h2>Means per mapping (kept trials)</h2>",
        _means_table(results, labels),
    ]
    if tlx is not None:
        parts += ["<h2>NASA-TLX (0-100, lower is less demanding)</h2>", _tlx_table(tlx, labels)]
    if preferred is not None:
        parts.append(f"<p>Preferred: <strong>{esc(labels.get(preferred, preferred))}</strong></p>")
    if results.washout is not None:
        parts += ["<h2>Washout (3.3.4, 3.4.3)</h2>", _washout_table(results, labels)]
    parts += [f"<p>Washout {esc(note)}</p>" for note in washout_notes]
    parts += ["<h2>Tests over this person's trials</h2>", _tests_table(tests)]
    parts.append("<h2>Figures over this person's trials</h2>")
    parts += [_figure(f, report.out_dir) for f in person]
    parts.append(
        "<h2>The study's figures</h2><p>As <code>teleoplab study targeting</code> draws them: "
        "per-subject means, so one value per mapping here; their between-subject tests need "
        "more than one person.</p>"
    )
    parts += [_figure(f, report.out_dir) for f in report.figures]
    for name, why in report.failures.items():
        parts.append(f"<p>Figure {esc(name)} not drawn: {esc(why)}</p>")
    parts.append(
        "<p>Files: <a href='results.json'>results.json</a> (the study's statistics; the "
        "between-subject tests need more than one person), <a href='person_tests.json'>"
        "person_tests.json</a>, <a href='trials.csv'>trials.csv</a>.</p></main></body></html>"
    )
    return "\n".join(parts)


SMALL_N_TRIALS = 5  # fewer kept trials per mapping than this: the tests are only descriptive


def _counts(table: pd.DataFrame, results: Any) -> str:
    """How many trials were scored, dropped by the outlier rule and unscorable, and why."""
    n = len(table)
    errors = table["error"].fillna("")
    unscorable = errors[errors != ""]
    scored = n - len(unscorable)
    kept = len(results.kept_trials)
    reasons = unscorable.str.split(":").str[0].value_counts()
    why = "".join(f"<li>{count}: {html.escape(reason)}</li>" for reason, count in reasons.items())
    return (
        f"<p data-testid='trial-counts'>{n} trials: {scored} scored, of which {kept} kept and "
        f"{scored - kept} dropped by the 1.5 SD outlier rule (3.4.1); {len(unscorable)} "
        "could not be scored.</p>" + (f"<p>Why not scored:</p><ul>{why}</ul>" if why else "")
    )


def _small_n_caveat(results: Any) -> str:
    kept = results.kept_trials
    per = kept.groupby("mapping").size() if len(kept) else pd.Series(dtype=int)
    fewest = int(per.min()) if len(per) else 0
    if fewest >= SMALL_N_TRIALS and len(per) == len(results.mappings):
        return ""
    return (
        f"<p class='caveat' data-testid='small-n'>Few trials: as few as {fewest} kept per "
        "mapping. The tests and box plots below describe these trials; with so few they "
        "cannot show a difference between mappings reliably. The study's between-subject "
        "tests need more than one person.</p>"
    )


def metric_label(name: str) -> str:
    """A readable label with its unit: ``human_mean_speed_m_s`` -> "hand mean speed (m/s)"."""
    known = {c: t for c, t, _ in _SHOWN}
    if name in known:
        return known[name]
    for suffix, unit in (("_m_s", "m/s"), ("_deg", "deg"), ("_m", "m"), ("_s", "s")):
        if name.endswith(suffix):
            words = name.removesuffix(suffix).replace("human_", "hand_").replace("_", " ")
            return f"{words} ({unit})"
    return name.replace("human_", "hand_").replace("_", " ")


def _figure(fig: Any, root: Path) -> str:
    rel = html.escape(fig.path.relative_to(root).as_posix())
    alt = html.escape(fig.sentence or fig.path.stem.replace("_", " "))
    return (
        f"<figure><img src='{rel}' alt='{alt}'>"
        f"<figcaption>{html.escape(fig.sentence)}</figcaption></figure>"
    )


_SHOWN = (
    ("final_distance_error_m", "final distance error (mm)", 1000.0),
    ("initial_direction_error_deg", "initial direction error (deg)", 1.0),
    ("robot_inefficiency", "robot path inefficiency", 1.0),
    ("robot_peak_speed_m_s", "robot peak speed (m/s)", 1.0),
    ("human_peak_speed_m_s", "hand peak speed (m/s)", 1.0),
)


def _means_table(results: Any, labels: dict[str, str]) -> str:
    means = results.kept_trials.groupby("mapping")
    cols = [(c, t, k) for c, t, k in _SHOWN if c in results.kept_trials]
    head = "".join(f"<th scope='col'>{html.escape(t)}</th>" for _, t, k in cols)
    rows = []
    for mapping in results.mappings:
        if mapping not in means.groups:
            continue
        g = means.get_group(mapping)
        cells = "".join(f"<td>{g[c].mean() * k:.3g}</td>" for c, _, k in cols)
        rows.append(
            f"<tr><td>{html.escape(labels.get(mapping, mapping))}</td><td>{len(g)}</td>{cells}</tr>"
        )
    return (
        "<table><tr><th scope='col'>mapping</th><th scope='col'>kept trials</th>"
        f"{head}</tr>{''.join(rows)}</table>"
    )


def _washout_table(results: Any, labels: dict[str, str]) -> str:
    """Fig. 3.12's numbers: rows the mapping tested before the washout, columns the mapping
    that transformed the washout's hand motion, cells the mean distance to the robot (mm)."""
    table = results.washout.pivot_table(
        index="tested_before", columns="transformed_by", values="mean_distance_m", sort=False
    )
    cols = [m for m in results.mappings if m in table.columns]
    head = "".join(f"<th>transformed by {html.escape(labels.get(m, m))}</th>" for m in cols)
    rows = [
        f"<tr><td>after {html.escape(labels.get(tested, tested))}</td>"
        + "".join(f"<td>{1000 * float(table.loc[tested, m]):.1f}</td>" for m in cols)
        + "</tr>"
        for tested in table.index
    ]
    return (
        "<p>After each mapping's sets you mimicked the robot (the washout). Each washout "
        "recording, aligned in time, transformed by each of your mappings: the mean distance "
        "between the transformed hand and the robot's hand (mm; lower: that mapping maps your "
        "natural motion closer to the robot's).</p>"
        f"<table data-testid='washout-table'><tr><th>washout</th>{head}</tr>{''.join(rows)}"
        "</table>"
    )


def _tlx_table(tlx: pd.DataFrame, labels: dict[str, str]) -> str:
    head = "".join(f"<th scope='col'>{s.replace('_', ' ')}</th>" for s in TLX_SCALES)
    rows = [
        f"<tr><td>{html.escape(labels.get(r['mapping'], r['mapping']))}</td>"
        + "".join(f"<td>{float(r[s]):.0f}</td>" for s in TLX_SCALES)
        + "</tr>"
        for _, r in tlx.iterrows()
    ]
    return f"<table><tr><th scope='col'>mapping</th>{head}</tr>{''.join(rows)}</table>"


def _tests_table(tests: dict[str, Any]) -> str:
    rows = []
    for metric, result in tests.items():
        if metric in ("unit", "factors", "n_trials"):
            continue
        if not isinstance(result, dict):
            why = html.escape(str(result))
            label = html.escape(metric_label(metric))
            rows.append(f"<tr><td>{label}</td><td colspan=3>{why}</td></tr>")
            continue
        e = result["effects"]["mapping"]
        pairs = "; ".join(
            f"{p['a']} vs {p['b']}: p = {p['p']:.3g}"
            for p in result["tukey_kramer"]
            if p["p"] is not None
        )
        f_text = "n/a" if e["f"] is None else f"{e['f']:.3g}"
        p_text = "n/a" if e["p"] is None else f"{e['p']:.3g}"
        rows.append(
            f"<tr><td>{html.escape(metric_label(metric))}</td><td>F = {f_text}</td>"
            f"<td>p = {p_text}</td>"
            f"<td>{html.escape(pairs)}</td></tr>"
        )
    return (
        "<table><tr><th scope='col'>metric</th><th scope='col'>mapping effect (F)</th>"
        "<th scope='col'>p value</th><th scope='col'>Tukey-Kramer between mappings</th></tr>"
        + "".join(rows)
        + "</table>"
    )


__all__ = [
    "PersonResults",
    "metric_label",
    "person_tests",
    "survey_tables",
    "write_person_results",
]
