"""One recorded log read on its own, so the logs of a study are read in parallel (workers or
Dask, :func:`~teleoplab.studies.executor.run_subjects`): what kind of log it is and what it
gives (3.4-3.5). :mod:`teleoplab.studies.targeting.logs` then joins them, in the logs' order.

A **targeting session** gives its scored trials (3.4.1), TLX and preference (3.3.3, 3.3.5), the
metadata the study needs and the subject's mappings found with it (its ``mapping_switch``
events, the kept calibration of its folder, ``mapping_<name>.json`` beside it, first found
first); a **washout** recording (3.3.4) is aligned as the study aligns it; anything else gives
the reason it is skipped. A teleoplab error is carried back, not raised, so the first one in
the logs' order is the one reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from teleoplab.errors import InputError, TeleoplabError

if TYPE_CHECKING:
    from teleoplab.analysis.washout import WashoutRecording
    from teleoplab.calibration.kept import KeptCalibration
    from teleoplab.io.sessionlog import Session
    from teleoplab.mapping import MappingModel

TARGETING_STREAMS = ("hand", "robot_command", "robot_hand")
WASHOUT_PROTOCOL = "washout-ch3"  # teleoplab.studies.targeting.protocol.WASHOUT_PROTOCOL


@dataclass(frozen=True)
class LogRead:
    """What one log gave; ``kind`` is ``targeting``, ``washout`` or why it is neither."""

    path: Path
    kind: str
    complete: bool = True
    subject: str = ""
    trials: pd.DataFrame | None = None
    tlx: pd.DataFrame | None = None
    preference: str | None = None
    subject_index: int | None = None
    arm_length_m: float | None = None
    mapping_order: tuple[str, ...] = ()
    mappings: dict[str, MappingModel] = field(default_factory=dict)
    kept_calibration: bool = False
    kept_arm_length_m: float | None = None
    washout_trial: int = 0
    washout: WashoutRecording | None = None
    error: TeleoplabError | None = None


def log_kind(session: Session, path: str | Path = "a session log") -> str:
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


def read_log(task: tuple[Path, bool, str]) -> LogRead:
    """Read, classify and score the log ``task[0]``; ``task[1]``: its folder names the subject;
    ``task[2]``: the end-of-motion rule of the scoring (``analysis.segmentation.END_RULES``)."""
    from teleoplab.io.sessionlog import read_session

    path, by_folder, end_rule = task
    try:
        session = read_session(path)  # FileFormatError names the file
        kind = log_kind(session, path)
        if kind == "washout":
            return _washout(path, by_folder, session.complete)
        if kind == "targeting":
            return _targeting(path, by_folder, session, end_rule)
        return LogRead(path, kind, session.complete)
    except TeleoplabError as exc:
        return LogRead(path, "error", error=exc)


def _washout(path: Path, by_folder: bool, complete: bool) -> LogRead:
    from teleoplab.analysis.washout import washout_recording
    from teleoplab.calibration.recording import read_recording

    recording = read_recording(path)
    aligned = washout_recording(recording)
    aligned = replace(aligned, subject=path.parent.name) if by_folder else aligned
    return LogRead(path, "washout", complete, subject=aligned.subject,
                   washout_trial=recording.metadata.trial, washout=aligned)  # fmt: skip


def _targeting(path: Path, by_folder: bool, session: Session, end_rule: str) -> LogRead:
    """Score one targeting log; its surveys, metadata and the mappings found with it."""
    from teleoplab.calibration.kept import load_calibration
    from teleoplab.studies.targeting.metrics import score_session
    from teleoplab.studies.targeting.survey_stats import survey_tables

    meta = session.metadata
    subject = path.parent.name if by_folder else str(meta["subject"])
    tlx, preferred = survey_tables(session)
    index = meta.get("subject_index")
    arm = meta.get("human_arm_length_m")
    kept = load_calibration(path.parent)
    return LogRead(
        path, "targeting", session.complete, subject,
        trials=score_session(session, end_rule=end_rule).assign(subject=subject),
        tlx=None if tlx is None else tlx.assign(subject=subject),
        preference=preferred,
        subject_index=int(index) if isinstance(index, int) else None,
        arm_length_m=None if arm is None else float(arm),
        mapping_order=tuple(meta.get("mapping_order", [])),
        mappings=_mappings(session, path.parent, kept),
        kept_calibration=kept is not None,
        kept_arm_length_m=None if kept is None else kept.arm_length_m,
    )  # fmt: skip


def _mappings(
    session: Session, folder: Path, kept: KeptCalibration | None
) -> dict[str, MappingModel]:
    """The log's ``mapping_switch`` events, the kept calibration of its folder,
    ``mapping_<name>.json`` beside it; the first found of each name wins."""
    from teleoplab.mapping import load_mapping
    from teleoplab.mapping.serialization import mapping_from_dict

    found: dict[str, MappingModel] = {}
    for event in session.events:
        if event.kind == "mapping_switch" and isinstance(event.data.get("saved"), dict):
            found[str(event.data["mapping"])] = mapping_from_dict(event.data["saved"])
    if kept is not None:
        found.setdefault("individual_vs", kept.individual_vs)
        found.setdefault("cartesian", kept.cartesian)
    for file in sorted(folder.glob("mapping_*.json")):
        name = file.stem.removeprefix("mapping_")
        if name not in found:
            found[name] = load_mapping(file)
    return found


__all__ = ["LogRead", "log_kind", "read_log"]
