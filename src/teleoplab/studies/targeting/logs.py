"""The chapter 3 targeting study's analysis of recorded session logs (3.4-3.5).

``teleoplab study targeting`` analyzes the simulated subjects it runs itself; this module does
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
beside the log (the simulated study's ``subjects/SNN/``). Then the study's own statistics run
(:func:`~teleoplab.studies.targeting.statistics.analyze_targeting`): the simulated study is
analyzed by this very function, so N recorded people give the tables, statistics and figures N
simulated ones do. :func:`write_logs_report` writes them with ``logs.json`` and ``index.html``,
which say what was read.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, TypedDict

import pandas as pd

from teleoplab.errors import InputError
from teleoplab.studies.targeting.log_reading import LogRead, read_log

if TYPE_CHECKING:
    from teleoplab.analysis.washout import WashoutRecording
    from teleoplab.mapping import MappingModel
    from teleoplab.studies.targeting.metrics import TargetingTrial
    from teleoplab.studies.targeting.statistics import IndividualFit, TargetingResults

    #: A washout recording found among the logs: its log, and (its viewing, the recording).
    FoundWashout = tuple[Path, tuple[int, WashoutRecording]]

SUBJECT_SOURCES = ("metadata", "folder")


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
    mappings: dict[str, MappingModel] = field(default_factory=dict)
    arm_length_m: float | None = None
    washout: list[WashoutRecording] = field(default_factory=list)
    washout_logs: list[Path] = field(default_factory=list)
    incomplete: list[Path] = field(default_factory=list)

    @property
    def run(self) -> list[str]:
        """The mappings this subject's trials were run under."""
        return list(dict.fromkeys(m for t in self.trials for m in t["mapping"]))


@dataclass
class TargetingAnalysis:
    """The targeting study's results: the statistics of 3.4-3.5, who they came from and what
    was noted on the way, and the trial drawn as Fig. 3.5."""

    statistics: TargetingResults
    subjects: list[SubjectLogs]
    notes: list[str]
    skipped: list[tuple[Path, str]]
    example_trial: TargetingTrial | None = None

    def to_json(self) -> dict[str, object]:
        """results.json (:mod:`teleoplab.studies.targeting.results_json`)."""
        return self.statistics.to_json()

    def describe(self) -> list[str]:
        """Who, from how many logs, what was skipped or noted, and each figure's sentence."""
        n_logs = sum(len(s.logs) for s in self.subjects)
        lines = [f"{len(self.subjects)} subjects from {n_logs} targeting logs "
                 f"({len(self.skipped)} other logs skipped)"]  # fmt: skip
        reasons: dict[str, int] = {}
        for _, why in self.skipped:
            reasons[why] = reasons.get(why, 0) + 1
        lines += [f"  skipped {count} log(s): {why}" for why, count in reasons.items()]
        lines += [f"  note: {note}" for note in self.notes]
        return lines + [f"  {name}: {text}" for name, text in self.figure_sentences().items()]

    def figure_sentences(self) -> dict[str, str]:
        """Each figure the report draws (by file stem) and the sentence on what it shows."""
        from teleoplab.studies.targeting.report import figure_sentences

        return figure_sentences(self.statistics, self.example_trial)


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


def analyze_targeting_logs(
    inputs: Sequence[str | Path],
    *,
    refuse_incomplete: bool = False,
    subject_from: str = "metadata",
    progress: bool = True,
    scheduler: str | None = None,
    workers: int | None = None,
    end_rule: str = "settled",
) -> TargetingAnalysis:
    """Find, read and group the logs in ``inputs``, then run the study's statistics.

    A log whose writer never closed it (``Session.complete`` False: a crash, a killed console)
    is analyzed with what it holds and noted, or refused with ``refuse_incomplete``. Refused
    with :class:`~teleoplab.errors.InputError`: no targeting log at all, unreadable logs, a
    subject who ran one mapping in two logs, subjects who ran different sets of mappings, and
    subjects who drove different population fits. ``subject_from="folder"``: each log's folder
    names its subject instead of metadata ``subject`` (console sessions run under one id).
    The logs are read in parallel: ``scheduler``, ``workers`` and ``progress`` as for
    :func:`~teleoplab.studies.executor.run_subjects`.
    """
    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.mapping import population_mapping
    from teleoplab.mapping.geometry import RobotWorkspace
    from teleoplab.studies.targeting.statistics import analyze_targeting

    if subject_from not in SUBJECT_SOURCES:
        raise InputError(f"subject_from must be one of {SUBJECT_SOURCES}, got {subject_from!r}")
    paths = find_logs(inputs)
    notes: list[str] = []
    by_folder = subject_from == "folder"
    execution = _Execution(scheduler=scheduler, workers=workers, progress=progress)
    subjects, washouts, skipped = _read_all(
        paths, notes, refuse_incomplete, by_folder, execution, end_rule
    )
    if not subjects:
        why = "; ".join(f"{p.name}: {r}" for p, r in skipped[:5])
        raise InputError(f"none of the {len(paths)} logs is a targeting session log ({why})")
    ordered = sorted(subjects.values(), key=_study_order)
    _attach_washouts(ordered, washouts, notes)
    _check_mapping_sets(ordered)
    inputs_ = _report_inputs(ordered, notes)
    population_fit = inputs_["population_fit"]
    statistics = analyze_targeting(
        inputs_["trials"],
        tlx=inputs_["tlx"],
        preferences=inputs_["preferences"],
        subject_mappings=inputs_["subject_mappings"],
        individual_fits=inputs_["individual_fits"],
        washout_recordings=inputs_["washout"],
        robot_workspace=RobotWorkspace.from_arm(PR2_RIGHT_ARM),
        population_fit=population_fit if population_fit is not None else population_mapping(),
    )
    example = _example_trial(inputs_["example_log"])
    return TargetingAnalysis(statistics, ordered, notes, skipped, example)


def write_logs_report(analysis: TargetingAnalysis, out_dir: str | Path) -> list[Path]:
    """logs.json (first, so a failing report loses nothing), then the study's report
    (:func:`~teleoplab.studies.targeting.report.write_report`) and index.html; returns the
    files written."""
    from teleoplab.studies.targeting.logs_page import write_page
    from teleoplab.studies.targeting.report import write_report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    a = analysis
    summary = _write_summary(out, a.subjects, a.skipped, a.notes)
    report = write_report(a.statistics, out, example_trial=a.example_trial)
    page = write_page(out, a.subjects, report, a.notes, a.skipped)
    return [page, report.results_json, summary, *report.tables.values(),
            *(f.path for f in report.figures)]  # fmt: skip


def _example_trial(log: Path) -> TargetingTrial | None:
    """A reach from ``log`` for Fig. 3.5 (its sixth trial, or the last one)."""
    from teleoplab.io.sessionlog import read_session
    from teleoplab.studies.targeting.metrics import cut_trials

    trials = cut_trials(read_session(log))
    return trials[min(5, len(trials) - 1)] if trials else None


def _read_all(
    paths: list[Path],
    notes: list[str],
    refuse_incomplete: bool,
    by_folder: bool,
    execution: _Execution,
    end_rule: str = "settled",
) -> tuple[dict[str, SubjectLogs], list[FoundWashout], list[tuple[Path, str]]]:
    """Every log once, in parallel (:func:`~.log_reading.read_log`), then joined in the logs'
    order: targeting logs into their subject, washouts kept, the rest skipped with the reason."""
    from teleoplab.studies.executor import run_subjects

    reads = run_subjects(read_log, [(p, by_folder, end_rule) for p in paths], desc="session logs",
                         **execution)  # fmt: skip
    subjects: dict[str, SubjectLogs] = {}
    washouts: list[FoundWashout] = []
    skipped: list[tuple[Path, str]] = []
    for read in reads:
        if read.error is not None:
            raise read.error
        if read.kind not in ("targeting", "washout"):
            skipped.append((read.path, read.kind))
            continue
        if not read.complete:
            if refuse_incomplete:
                raise InputError(
                    f"{read.path}: incomplete (its writer never closed it); without "
                    "--refuse-incomplete it is analyzed with what it holds"
                )
            notes.append(
                f"{read.path}: incomplete (writer never closed it); analyzed as far as it goes"
            )
        if read.kind == "washout":
            assert read.washout is not None  # a washout read carries its recording
            washouts.append((read.path, (read.washout_trial, read.washout)))
        else:
            _take_targeting(subjects, read)
    return subjects, washouts, skipped


def _take_targeting(subjects: dict[str, SubjectLogs], read: LogRead) -> None:
    """One targeting log into its subject's entry (refusing a mapping run twice)."""
    subject, path = read.subject, read.path
    entry = subjects.setdefault(subject, SubjectLogs(subject))
    assert read.trials is not None
    again = sorted(set(read.trials["mapping"]) & set(entry.run))
    if again:
        raise InputError(
            f"subject {subject!r} ran {', '.join(again)} in two logs ({entry.logs[0]} and "
            f"{path}): pass only the one to analyze, or give different people different "
            "subject ids (the console's subject option), or name subjects by folder "
            "(--subject-from folder)"
        )
    entry.logs.append(path)
    entry.trials.append(read.trials)
    if not read.complete:
        entry.incomplete.append(path)
    if read.tlx is not None:
        entry.tlx.append(read.tlx)
    entry.preference = read.preference if read.preference is not None else entry.preference
    if read.subject_index is not None and entry.index is None:
        entry.index = read.subject_index
    if entry.arm_length_m is None and read.arm_length_m is not None:
        entry.arm_length_m = read.arm_length_m
    entry.order += [m for m in read.mapping_order if m not in entry.order]
    if read.kept_calibration:
        entry.arm_length_m = entry.arm_length_m or read.kept_arm_length_m
    for name, mapping in read.mappings.items():
        entry.mappings.setdefault(name, mapping)


def _study_order(s: SubjectLogs) -> tuple[float, str]:
    """The simulated study's order (metadata ``subject_index``), else by subject id."""
    return (float("inf") if s.index is None else s.index, s.subject)


def _attach_washouts(
    subjects: list[SubjectLogs], washouts: list[FoundWashout], notes: list[str]
) -> None:
    """Each washout to its subject, in the order the mappings were run, then by viewing."""
    by_id = {s.subject: s for s in subjects}
    found: dict[str, list[tuple[int, WashoutRecording]]] = {}
    for path, (trial, aligned) in washouts:
        entry = by_id.get(aligned.subject)
        if entry is None:
            notes.append(
                f"{path}: washout of subject {aligned.subject!r}, who has no targeting log"
            )
            continue
        found.setdefault(entry.subject, []).append((trial, aligned))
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
            f"({text}); analyze each set separately, or complete the missing mappings"
        )


class _Execution(TypedDict):
    """Where the logs are read (:func:`~teleoplab.studies.executor.run_subjects`)."""

    scheduler: str | None
    workers: int | None
    progress: bool


class _StatisticsInputs(TypedDict):
    """What the statistics take from the subjects' logs, the population fit they drove
    (None: unknown) and the log of Fig. 3.5."""

    trials: pd.DataFrame
    tlx: pd.DataFrame | None
    preferences: dict[str, str | None]
    washout: list[WashoutRecording] | None
    subject_mappings: dict[str, dict[str, MappingModel]] | None
    individual_fits: dict[str, IndividualFit] | None
    example_log: Path
    population_fit: MappingModel | None


def _report_inputs(subjects: list[SubjectLogs], notes: list[str]) -> _StatisticsInputs:
    """The inputs of the statistics (3.4-3.5), the population fit and the log of Fig. 3.5."""
    from teleoplab.studies.targeting.mapping_order import INDIVIDUAL, MAPPINGS

    run = subjects[0].run
    names = [m for m in MAPPINGS if m in run] + [m for m in run if m not in MAPPINGS]
    lacking = {s.subject: [m for m in names if m not in s.mappings] for s in subjects}
    lacking = {s: m for s, m in lacking.items() if m}
    fits: dict[str, IndividualFit] = {
        s.subject: (s.mappings[INDIVIDUAL], s.arm_length_m) for s in subjects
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
    return _StatisticsInputs(
        trials=pd.concat([t for s in subjects for t in s.trials], ignore_index=True),
        tlx=pd.concat(tlx, ignore_index=True) if tlx else None,
        preferences={s.subject: s.preference for s in subjects},
        washout=washout if complete and washout else None,
        subject_mappings=mappings,
        individual_fits=fits or None,
        example_log=subjects[0].logs[0],
        population_fit=_population_fit(subjects),
    )


def _population_fit(subjects: Iterable[SubjectLogs]) -> MappingModel | None:
    """The population fit the subjects drove (3.5 compares the individual fits with it), or
    ``None`` (Table 3.1's) if none is known; refused if the subjects drove different ones."""
    from teleoplab.mapping.serialization import mapping_to_dict
    from teleoplab.studies.targeting.mapping_order import POPULATION

    used = {s.subject: s.mappings[POPULATION] for s in subjects if POPULATION in s.mappings}
    docs = {json.dumps(mapping_to_dict(m), sort_keys=True) for m in used.values()}
    if len(docs) > 1:
        raise InputError(
            f"the subjects drove different {POPULATION} mappings ({', '.join(used)}), so they "
            "are not one study; analyze each group separately"
        )
    return next(iter(used.values()), None)


def _write_summary(
    out: Path, subjects: list[SubjectLogs], skipped: list[tuple[Path, str]], notes: list[str]
) -> Path:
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
    path = out / "logs.json"
    path.write_text(json.dumps(doc, indent=2))
    return path


__all__ = [
    "SubjectLogs",
    "TargetingAnalysis",
    "analyze_targeting_logs",
    "find_logs",
    "write_logs_report",
]
