"""The chapter 3 targeting study's analysis of recorded session logs (3.4-3.5).

``teleoplab study targeting`` analyses the simulated subjects it runs itself; this module does
the same for logs recorded anywhere: real people in the operator console (``teleoplab
console``), people streaming over LSL into the runtime, or the simulated study's own logs.
The logs are found (files, or folders searched recursively for ``.mcap``) and sorted by what
they hold: a **targeting session** (the layout of docs/DEVELOPING.md: streams ``hand``,
``robot_command``, ``robot_hand``, ``target_shown`` events, metadata ``subject``) is scored
trial by trial (:func:`~teleoplab.studies.targeting.metrics.score_session`, 3.4.1) and its
``survey_tlx`` / ``survey_preference`` events read (3.3.3, 3.3.5); a **washout** mimicry
recording (protocol ``washout-ch3``, 3.3.4) is aligned as the study aligns it; anything else is
skipped with a note. Logs are grouped per subject (metadata ``subject``).

Each subject's mappings (for the geometry of 3.5, the washout distances of 3.4.3 and the
common-workspace tests of 3.5.3) come, first found first, from the log's ``mapping_switch``
events (the console saves every mapping that drove the robot there), the kept calibration of
a console session folder (``calibration.json``,
:func:`~teleoplab.calibration.kept.load_calibration`), and ``mapping_<name>.json``
beside the log (the simulated study's ``subjects/SNN/``). Then the study's own report runs
(:func:`teleoplab.studies.targeting.study.report_targeting`), so N recorded people give the tables,
statistics and figures N simulated ones do; ``logs.json`` and ``index.html`` say what was read.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import pandas as pd
from tqdm import tqdm

from teleoplab.errors import InputError

TARGETING_STREAMS = ("hand", "robot_command", "robot_hand")
SUBJECT_SOURCES = ("metadata", "folder")
WASHOUT_PROTOCOL = "washout-ch3"  # teleoplab.studies.targeting.protocol.WASHOUT_PROTOCOL


@dataclass
class SubjectLogs:
    """What one subject's logs gave: scored trials, surveys, mappings, washout recordings."""

    subject: str
    index: int | None = None  # metadata ``subject_index`` (the study's order), if any
    logs: list[Path] = field(default_factory=list)
    trials: list[pd.DataFrame] = field(default_factory=list)
    tlx: list[pd.DataFrame] = field(default_factory=list)
    preference: str | None = None
    order: list[str] = field(default_factory=list)  # mappings in the order they were run
    mappings: dict[str, Any] = field(default_factory=dict)
    arm_length_m: float | None = None
    washout: list[Any] = field(default_factory=list)
    washout_logs: list[Path] = field(default_factory=list)
    incomplete: list[Path] = field(default_factory=list)

    @property
    def run(self) -> list[str]:
        """The mappings this subject's trials were run under."""
        return list(dict.fromkeys(m for t in self.trials for m in t["mapping"]))


@dataclass
class LogStudyOutcome:
    """Where the analysis went, who was in it and what was noted on the way."""

    out_dir: Path
    subjects: list[SubjectLogs]
    report: Any
    notes: list[str]
    page: Path
    skipped: list[tuple[Path, str]]


def find_logs(inputs: Sequence[str | Path]) -> list[Path]:
    """The ``.mcap`` files named or under the folders named (recursively), each once, sorted."""
    found: list[Path] = []
    for given in inputs:
        path = Path(given)
        if path.is_dir():
            found += sorted(p for p in path.rglob("*.mcap") if p.is_file())
        elif path.is_file():
            found.append(path)
        else:
            raise InputError(f"{path}: no such file or folder")
    unique = list(dict.fromkeys(p.resolve() for p in found))
    if not unique:
        raise InputError(f"no .mcap session logs in {', '.join(map(str, inputs))}")
    return unique


def log_kind(session: Any, path: str | Path = "a session log") -> str:
    """``targeting``, ``washout``, or why the log at ``path`` is neither (the skip's note)."""
    meta = session.metadata
    if meta.get("recording") == "mimicry":
        protocol = meta.get("protocol")
        return "washout" if protocol == WASHOUT_PROTOCOL else f"a {protocol} mimicry recording"
    targets = any(e.kind == "target_shown" for e in session.events)
    missing = [s for s in TARGETING_STREAMS if s not in session.streams]
    if not targets:
        return f"no target_shown events (protocol {meta.get('protocol', 'unknown')!r})"
    if missing:
        return f"target_shown events but no {', '.join(missing)} stream"
    if "subject" not in meta:
        raise InputError(f"{path}: a targeting log without metadata 'subject': whose is it?")
    return "targeting"


def analyse_targeting_logs(
    inputs: Sequence[str | Path],
    out_dir: str | Path,
    *,
    refuse_incomplete: bool = False,
    subject_from: str = "metadata",
    progress: bool = True,
) -> LogStudyOutcome:
    """Find, read and group the logs in ``inputs``, then write the study's report to ``out_dir``.

    A log whose writer never closed it (``Session.complete`` False: a crash, a killed console)
    is analysed with what it holds and noted, or refused with ``refuse_incomplete``. Refused
    with :class:`~teleoplab.errors.InputError`: no targeting log at all, unreadable logs, a
    subject who ran one mapping in two logs, subjects who ran different sets of mappings, and
    subjects who drove different population fits. ``subject_from="folder"``: each log's folder
    names its subject instead of metadata ``subject`` (console sessions run under one id).
    """
    from teleoplab.studies.targeting.logs_page import write_page
    from teleoplab.studies.targeting.study import report_targeting

    if subject_from not in SUBJECT_SOURCES:
        raise InputError(f"subject_from must be one of {SUBJECT_SOURCES}, got {subject_from!r}")
    paths = find_logs(inputs)
    notes: list[str] = []
    by_folder = subject_from == "folder"
    subjects, washouts, skipped = _read_all(paths, notes, refuse_incomplete, by_folder, progress)
    if not subjects:
        why = "; ".join(f"{p.name}: {r}" for p, r in skipped[:5])
        raise InputError(f"none of the {len(paths)} logs is a targeting session log ({why})")
    ordered = sorted(subjects.values(), key=_study_order)
    _attach_washouts(ordered, washouts, notes)
    _check_mapping_sets(ordered)
    inputs_ = _report_inputs(ordered, notes)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _write_summary(out, ordered, skipped, notes)  # first, so a failing report loses nothing
    report = report_targeting(out, **inputs_)
    page = write_page(out, ordered, report, notes, skipped)
    return LogStudyOutcome(out, ordered, report, notes, page, skipped)


def _read_all(
    paths: list[Path], notes: list[str], refuse_incomplete: bool, by_folder: bool, progress: bool
) -> tuple[dict[str, SubjectLogs], list[tuple[Path, Any]], list[tuple[Path, str]]]:
    """Every log once: targeting logs scored into their subject, washouts aligned."""
    from teleoplab.io.sessionlog import read_session

    subjects: dict[str, SubjectLogs] = {}
    washouts: list[tuple[Path, Any]] = []
    skipped: list[tuple[Path, str]] = []
    for path in tqdm(paths, desc="session logs", unit="log", disable=not progress):
        session = read_session(path)  # FileFormatError names the file
        kind = log_kind(session, path)
        if kind not in ("targeting", "washout"):
            skipped.append((path, kind))
            continue
        if not session.complete:
            if refuse_incomplete:
                raise InputError(
                    f"{path}: incomplete (its writer never closed it); without "
                    "--refuse-incomplete it is analysed with what it holds"
                )
            notes.append(f"{path}: incomplete (writer never closed it); analysed as far as it goes")
        if kind == "washout":
            washouts.append((path, _washout(path, by_folder)))
        else:
            _take_targeting(subjects, session, path, by_folder)
    return subjects, washouts, skipped


def _washout(path: Path, by_folder: bool) -> Any:
    from teleoplab.analysis.washout import washout_recording
    from teleoplab.calibration.recording import read_recording

    recording = read_recording(path)
    aligned = washout_recording(recording)
    return recording, replace(aligned, subject=path.parent.name) if by_folder else aligned


def _take_targeting(
    subjects: dict[str, SubjectLogs], session: Any, path: Path, by_folder: bool
) -> None:
    """Score one targeting log into its subject's entry (refusing a mapping run twice)."""
    from teleoplab.studies.targeting.metrics import score_session
    from teleoplab.studies.targeting.survey_stats import survey_tables

    meta = session.metadata
    subject = path.parent.name if by_folder else str(meta["subject"])
    entry = subjects.setdefault(subject, SubjectLogs(subject))
    trials = score_session(session).assign(subject=subject)
    again = sorted(set(trials["mapping"]) & set(entry.run))
    if again:
        raise InputError(
            f"subject {subject!r} ran {', '.join(again)} in two logs ({entry.logs[0]} and "
            f"{path}): pass only the one to analyse, or give different people different "
            "subject ids (the console's subject option), or name subjects by folder "
            "(--subject-from folder)"
        )
    entry.logs.append(path)
    entry.trials.append(trials)
    if not session.complete:
        entry.incomplete.append(path)
    tlx, preferred = survey_tables(session)
    if tlx is not None:
        entry.tlx.append(tlx.assign(subject=subject))
    entry.preference = preferred if preferred is not None else entry.preference
    if isinstance(meta.get("subject_index"), int) and entry.index is None:
        entry.index = int(meta["subject_index"])
    if entry.arm_length_m is None and meta.get("human_arm_length_m") is not None:
        entry.arm_length_m = float(meta["human_arm_length_m"])
    entry.order += [m for m in meta.get("mapping_order", []) if m not in entry.order]
    _take_mappings(entry, session, path.parent)


def _take_mappings(entry: SubjectLogs, session: Any, folder: Path) -> None:
    """The subject's mappings: the log's ``mapping_switch`` events, the kept calibration of the
    log's folder, ``mapping_<name>.json`` beside the log; the first found of each name wins."""
    from teleoplab.calibration.kept import load_calibration
    from teleoplab.mapping import load_mapping
    from teleoplab.mapping.serialization import mapping_from_dict

    found: dict[str, Any] = {}
    for event in session.events:
        if event.kind == "mapping_switch" and isinstance(event.data.get("saved"), dict):
            found[str(event.data["mapping"])] = mapping_from_dict(event.data["saved"])
    kept = load_calibration(folder)
    if kept is not None:
        found.setdefault("individual_vs", kept.individual_vs)
        found.setdefault("cartesian", kept.cartesian)
        entry.arm_length_m = entry.arm_length_m or kept.arm_length_m
    for file in sorted(folder.glob("mapping_*.json")):
        name = file.stem.removeprefix("mapping_")
        if name not in found:
            found[name] = load_mapping(file)
    for name, mapping in found.items():
        entry.mappings.setdefault(name, mapping)


def _study_order(s: SubjectLogs) -> tuple[float, str]:
    """The simulated study's order (metadata ``subject_index``), else by subject id."""
    return (float("inf") if s.index is None else s.index, s.subject)


def _attach_washouts(
    subjects: list[SubjectLogs], washouts: list[tuple[Path, Any]], notes: list[str]
) -> None:
    """Each washout to its subject, in the order the mappings were run, then by viewing."""
    by_id = {s.subject: s for s in subjects}
    found: dict[str, list[tuple[int, Any]]] = {}
    for path, (recording, aligned) in washouts:
        entry = by_id.get(aligned.subject)
        if entry is None:
            notes.append(
                f"{path}: washout of subject {aligned.subject!r}, who has no targeting log"
            )
            continue
        found.setdefault(entry.subject, []).append((recording.metadata.trial, aligned))
        entry.washout_logs.append(path)
    for s in subjects:
        rank = {m: i for i, m in enumerate(s.order or s.run)}
        ranked = sorted(
            found.get(s.subject, []),
            key=lambda tw: (rank.get(tw[1].tested_before, len(rank)), tw[0]),
        )
        s.washout = [w for _, w in ranked]


def _check_mapping_sets(subjects: list[SubjectLogs]) -> None:
    """The ANOVAs (subject x mapping) need every subject under the same mappings."""
    sets = {s.subject: tuple(sorted(s.run)) for s in subjects}
    if len(set(sets.values())) > 1:
        groups: dict[tuple[str, ...], list[str]] = {}
        for subject, names in sets.items():
            groups.setdefault(names, []).append(subject)
        text = "; ".join(f"{', '.join(names)}: {', '.join(who)}" for names, who in groups.items())
        raise InputError(
            "the subjects ran different sets of mappings, so their logs are not one study "
            f"({text}); analyse each set separately, or complete the missing mappings"
        )


def _report_inputs(subjects: list[SubjectLogs], notes: list[str]) -> dict[str, Any]:
    """The keywords of :func:`~teleoplab.studies.targeting.study.report_targeting`."""
    from teleoplab.studies.targeting.mapping_order import INDIVIDUAL, MAPPINGS

    run = subjects[0].run
    names = [m for m in MAPPINGS if m in run] + [m for m in run if m not in MAPPINGS]
    lacking = {s.subject: [m for m in names if m not in s.mappings] for s in subjects}
    lacking = {s: m for s, m in lacking.items() if m}
    fits = {s.subject: (s.mappings[INDIVIDUAL], s.arm_length_m) for s in subjects
            if INDIVIDUAL in s.mappings and s.arm_length_m is not None}  # fmt: skip
    complete = not lacking and len(fits) == len(subjects)
    if lacking:
        text = "; ".join(f"{s}: {', '.join(m)}" for s, m in lacking.items())
        notes.append(f"mappings not found ({text}): no washout or common-workspace tests")
    elif not complete:
        notes.append("no individual fit with an arm length for every subject: no washout or "
                     "common-workspace tests")  # fmt: skip
    missing_fits = [s.subject for s in subjects if s.subject not in fits]
    if missing_fits and fits:
        notes.append(f"no kept calibration for {', '.join(missing_fits)}: 3.5's geometry "
                     "compares the others' individual fits")  # fmt: skip
    mappings = (
        {s.subject: {m: s.mappings[m] for m in names} for s in subjects} if complete else None
    )
    washout = [w for s in subjects for w in s.washout]
    if complete and not washout:
        notes.append("no washout recordings (3.3.4): no washout analysis")
    tlx = [t for s in subjects for t in s.tlx]
    return {
        "trials": pd.concat([t for s in subjects for t in s.trials], ignore_index=True),
        "tlx": pd.concat(tlx, ignore_index=True) if tlx else None,
        "preferences": {s.subject: s.preference for s in subjects},
        "washout": washout if complete and washout else None,
        "subject_mappings": mappings,
        "individual_fits": fits or None,
        "example_log": subjects[0].logs[0],
        "population_fit": _population_fit(subjects),
    }


def _population_fit(subjects: Iterable[SubjectLogs]) -> Any:
    """The population fit the subjects drove (3.5 compares the individual fits with it), or
    ``None`` (Table 3.1's) if none is known; refused if the subjects drove different ones."""
    from teleoplab.mapping.serialization import mapping_to_dict
    from teleoplab.studies.targeting.mapping_order import POPULATION

    used = {s.subject: s.mappings[POPULATION] for s in subjects if POPULATION in s.mappings}
    docs = {json.dumps(mapping_to_dict(m), sort_keys=True) for m in used.values()}
    if len(docs) > 1:
        raise InputError(
            f"the subjects drove different {POPULATION} mappings ({', '.join(used)}), so they "
            "are not one study; analyse each group separately"
        )
    return next(iter(used.values()), None)


def _write_summary(
    out: Path, subjects: list[SubjectLogs], skipped: list[tuple[Path, str]], notes: list[str]
) -> None:
    """logs.json: which logs made each subject, which were skipped and why, the notes."""
    doc = {
        "subjects": [
            {"subject": s.subject, "logs": [str(p) for p in s.logs], "mappings_run": s.run,
             "order": s.order, "trials": int(sum(len(t) for t in s.trials)),
             "incomplete_logs": [str(p) for p in s.incomplete],
             "washout_logs": [str(p) for p in s.washout_logs], "preference": s.preference,
             "arm_length_m": s.arm_length_m, "mappings_found": sorted(s.mappings)}
            for s in subjects
        ],
        "skipped": [{"log": str(p), "why": why} for p, why in skipped],
        "notes": notes,
    }  # fmt: skip
    (out / "logs.json").write_text(json.dumps(doc, indent=2))


__all__ = [
    "LogStudyOutcome",
    "SubjectLogs",
    "analyse_targeting_logs",
    "find_logs",
    "log_kind",
]
