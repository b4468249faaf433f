"""Pick-and-place trials as dataset episodes (docs/datasets.md): one per trial, from its
``trial_start`` to its ``trial_end`` event, with the protocol's task (§5.3: the object moved
from one target to the other) and the block's feedback condition (the ``block_start``
event: grip, contact, vibration and the grip controller; §5.3.2's eight conditions)."""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.errors import FileFormatError
from teleoplab.io.lerobot_export import DEFAULT_FPS, ExportSummary, aggregate, export_lerobot
from teleoplab.io.lerobot_frames import Episode
from teleoplab.io.sessionlog import Session, read_session
from teleoplab.studies.executor import run_subjects


def task(object_name: str, start: str, goal: str) -> str:
    """The protocol's instruction for one trial."""
    return f"pick up the {object_name} on the {start} target and place it on the {goal} target"


def condition_name(grip: bool, contact: bool, vibration: bool) -> str:
    """``grip+contact+vibration`` ... ``none``: the feedback a block gave."""
    flags = (("grip", grip), ("contact", contact), ("vibration", vibration))
    on = [name for name, flag in flags if flag]
    return "+".join(on) or "none"


def trial_episodes(session: Session) -> list[Episode]:
    """Every completed-or-not trial of the session (a trial cut by the end of the log, with
    no ``trial_end``, is left out)."""
    object_name = str(session.metadata.get("object", "object"))
    subject = str(session.metadata.get("subject", ""))
    block: dict[str, object] = {}
    starts: dict[tuple[object, object], tuple[float, dict[str, object]]] = {}
    episodes = []
    for event in session.events:
        if event.kind == "block_start":
            block = event.data
        elif event.kind == "trial_start":
            starts[(event.data["block"], event.data["trial"])] = (event.t_s, event.data)
        elif event.kind == "trial_end":
            key = (event.data["block"], event.data["trial"])
            if key not in starts:
                raise FileFormatError(f"trial_end without trial_start for block/trial {key}")
            t0, start = starts.pop(key)
            grip, contact, vib = (bool(block.get(k)) for k in ("grip", "contact", "vibration"))
            meta = {
                "subject": subject,
                "block": int(key[0]),  # type: ignore[call-overload]
                "trial": int(key[1]),  # type: ignore[call-overload]
                "condition": condition_name(grip, contact, vib),
                "grip": grip,
                "contact": contact,
                "vibration": vib,
                "controller": str(block.get("controller", "")),
                "completed": bool(event.data.get("completed", False)),
            }
            text = task(object_name, str(start["from"]), str(start["to"]))
            episodes.append(Episode(t0, event.t_s, text, meta))
    return episodes


@dataclass(frozen=True)
class DatasetPart:
    """One subject's log and the dataset its trials become (a part of the study's)."""

    log: str
    out_dir: str
    fps: int = DEFAULT_FPS


def export_part(part: DatasetPart) -> str:
    """One subject's trials as a dataset (module-level: it runs on the study's workers)."""
    session = read_session(part.log)
    name = Path(part.log).name
    export_lerobot([(session, name, trial_episodes(session))], part.out_dir, fps=part.fps)
    return part.out_dir


def export_study(
    logs: list[Path],
    out_dir: Path,
    *,
    fps: int = DEFAULT_FPS,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> ExportSummary:
    """Every subject's trials in one LeRobot dataset at ``out_dir``: each subject's part made
    on the study's executor (local processes or the Dask scheduler; it reads the log and
    resamples it), then joined by LeRobot's own aggregation, in the order of ``logs``."""
    if not logs:
        raise FileFormatError("no session logs to export")
    parts_dir = out_dir.with_name(out_dir.name + "-parts")
    parts = [DatasetPart(str(log), str(parts_dir / log.stem), fps) for log in logs]
    roots = run_subjects(
        export_part,
        parts,
        scheduler=scheduler,
        workers=workers,
        progress=progress,
        desc="dataset parts",
    )
    summary = aggregate([Path(r) for r in roots], out_dir)
    shutil.rmtree(parts_dir)
    return summary


class LoggedSceneCamera:
    """The overhead camera of :mod:`teleoplab.sim.scene_camera` for pick-and-place logs:
    each frame's image is the scene posed from the log (the robot hand, the aperture, the
    object's position from the study's ``gripper`` stream), at ``width_px`` x ``height_px``."""

    def __init__(self, width_px: int = 96, height_px: int = 96) -> None:
        self.shape = (height_px, width_px, 3)
        self._cameras: dict[str, Any] = {}

    def images(self, session: Session, times_s: np.ndarray) -> np.ndarray:
        from teleoplab.sim.scene_camera import OverheadCamera

        name = str(session.metadata.get("object", "block"))
        if name not in self._cameras:
            h, w, _ = self.shape
            self._cameras[name] = OverheadCamera(name, width_px=w, height_px=h)
        camera = self._cameras[name]
        hand = _held(session, "robot_hand", ("x_m", "y_m", "z_m"), times_s)
        aperture = _held(session, "gripper_state", ("aperture_m",), times_s)[:, 0]
        obj = _held(session, "gripper", ("object_x_m", "object_y_m", "object_z_m"), times_s)
        return np.stack(
            [camera.render(h, a, o) for h, a, o in zip(hand, aperture, obj, strict=True)]
        )


def _held(session: Session, stream: str, fields: tuple[str, ...], t_s: np.ndarray) -> np.ndarray:
    """The stream's latest sample at or before each time (the frames' zero-order hold)."""
    if stream not in session.streams:
        raise FileFormatError(
            f"the overhead camera needs the {stream} stream of a pick-and-place log"
        )
    s = session.streams[stream]
    rows = np.maximum(np.searchsorted(s.t_s, t_s, "right") - 1, 0)
    return np.column_stack([s.column(f)[rows] for f in fields])


__all__ = [
    "DatasetPart",
    "LoggedSceneCamera",
    "condition_name",
    "export_part",
    "export_study",
    "task",
    "trial_episodes",
]
