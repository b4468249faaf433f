"""Session logs as a LeRobot dataset (format ``v3.0``, written by LeRobot's own writer).

``export_lerobot`` turns the episodes of one or more session logs
(:mod:`teleoplab.io.lerobot_frames`) into one dataset: LeRobot's ``LeRobotDataset.create``
with the features of the first log, one ``save_episode`` per episode (all of its frames at
once), ``finalize``; then each episode's teleoplab metadata (subject, block, trial, feedback
condition, the log it came from, its start on the session clock) is added to LeRobot's
episode table (``meta/episodes/...parquet``) as ``teleoplab/<key>`` columns, where LeRobot's
loader reads it back (``dataset.meta.episodes``). LeRobot comes in the optional extra
``teleoplab[lerobot]`` (the ``lerobot`` package, or the standalone ``lerobot-dataset``).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from teleoplab.errors import InputError
from teleoplab.io.lerobot_frames import (
    Columns,
    Episode,
    feature_names,
    features_for,
    frames,
    session_dims,
)
from teleoplab.io.sessionlog import Session

DEFAULT_FPS = 100  # the simulated person's decision rate (10 ms), the study's gripper rows
META_PREFIX = "teleoplab/"
CAMERA_FEATURE = "observation.images.overhead"


class EpisodeCamera(Protocol):
    """Images of an episode's frames: ``shape`` ``(height, width, 3)``; ``images(session,
    times_s)`` -> uint8 ``(n, height, width, 3)``."""

    shape: tuple[int, int, int]

    def images(self, session: Session, times_s: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class ExportSummary:
    root: Path
    episodes: int
    frames: int
    codebase_version: str
    features: tuple[str, ...]


def lerobot_dataset_class() -> tuple[Any, str]:
    """LeRobot's ``LeRobotDataset`` and its format version, from whichever LeRobot is
    installed; a clear error when none is."""
    try:
        from lerobot.datasets.lerobot_dataset import CODEBASE_VERSION, LeRobotDataset
    except ImportError:
        try:
            from ledataset.datasets.lerobot_dataset import CODEBASE_VERSION, LeRobotDataset
        except ImportError as exc:
            raise InputError(
                f"LeRobot datasets need LeRobot ({exc}): pip install 'teleoplab[lerobot]'"
            ) from None
    import datasets

    datasets.disable_progress_bars()  # one line per export, not a bar per episode
    return LeRobotDataset, str(CODEBASE_VERSION)


def aggregate(
    parts: list[Path], out_dir: str | Path, repo_id: str = "teleoplab/study"
) -> ExportSummary:
    """Join datasets made by :func:`export_lerobot` into one at ``out_dir``, with LeRobot's
    own ``aggregate_datasets`` (episodes renumbered in the order of ``parts``; the
    ``teleoplab/...`` columns of their episode tables kept)."""
    out = Path(out_dir)
    if out.exists():
        raise InputError(f"{out} exists; LeRobot writes a new dataset into a new folder")
    try:
        from lerobot.datasets.aggregate import aggregate_datasets
    except ImportError:
        from ledataset.datasets.aggregate import aggregate_datasets
    LeRobotDataset, version = lerobot_dataset_class()
    ids = [f"teleoplab/part-{i}" for i in range(len(parts))]
    aggregate_datasets(ids, repo_id, roots=list(parts), aggr_root=out)
    dataset = LeRobotDataset(repo_id, root=out)
    features = tuple(k for k in dataset.meta.features if k.startswith(("observation", "action")))
    return ExportSummary(out, dataset.num_episodes, dataset.num_frames, version, features)


def _lerobot_features(features: dict[str, Columns]) -> dict[str, dict[str, Any]]:
    return {
        name: {"dtype": "float32", "shape": (len(cols),), "names": feature_names(cols)}
        for name, cols in features.items()
    }


def export_lerobot(
    sources: Iterable[tuple[Session, str, list[Episode]]],
    out_dir: str | Path,
    *,
    fps: int = DEFAULT_FPS,
    repo_id: str = "teleoplab/sessions",
    camera: EpisodeCamera | None = None,
) -> ExportSummary:
    """Write every episode of ``sources`` (``(session, log name, episodes)``) to a new
    dataset at ``out_dir`` (which must not exist yet); with ``camera``, each frame also has
    its image as the ``observation.images.overhead`` feature (PNG, LeRobot's ``image``)."""
    out = Path(out_dir)
    if out.exists():
        raise InputError(f"{out} exists; LeRobot writes a new dataset into a new folder")
    if not isinstance(fps, int) or fps < 1:
        raise InputError(f"fps must be a positive whole number of frames per second, got {fps}")
    LeRobotDataset, version = lerobot_dataset_class()
    dataset = None
    features: dict[str, Columns] = {}
    rows: list[dict[str, Any]] = []
    for session, log_name, episodes in sources:
        if dataset is None:
            features = features_for(session)
            dims = session_dims(session)
            specs = _lerobot_features(features)
            if camera is not None:
                names = ["height", "width", "channels"]
                specs[CAMERA_FEATURE] = {"dtype": "image", "shape": camera.shape, "names": names}
            dataset = LeRobotDataset.create(
                repo_id=repo_id,
                fps=fps,
                features=specs,
                root=out,
                robot_type="teleoplab_pr2_planar" if dims == 2 else "teleoplab_pr2_cartesian",
                use_videos=False,
            )
        elif set(features_for(session)) < set(features):
            raise InputError(f"{log_name} lacks features the dataset has: {sorted(features)}")
        for episode in episodes:
            values = frames(session, episode, features, fps)
            n = len(episode.times_s(fps))
            if camera is not None:  # frame by frame: LeRobot writes each image as it comes
                images = camera.images(session, episode.times_s(fps))
                for k in range(n):
                    row = {name: v[k] for name, v in values.items()}
                    dataset.add_frame({**row, CAMERA_FEATURE: images[k], "task": episode.task})
                dataset.save_episode()
                rows.append({"log": log_name, "t0_s": episode.t0_s, **episode.metadata})
                continue
            buffer = dataset.create_episode_buffer()
            buffer.update(values)
            buffer["size"], buffer["task"] = n, [episode.task] * n
            buffer["frame_index"] = np.arange(n)
            buffer["timestamp"] = (np.arange(n) / fps).astype(np.float32)
            dataset.save_episode(episode_data=buffer)
            rows.append({"log": log_name, "t0_s": episode.t0_s, **episode.metadata})
    if dataset is None or not rows:
        raise InputError("no episodes to export (no logs, or no trial in them)")
    dataset.finalize()
    _add_episode_metadata(out, rows)
    keys = (*features, *((CAMERA_FEATURE,) if camera is not None else ()))
    return ExportSummary(out, len(rows), int(dataset.meta.total_frames), version, keys)


def _add_episode_metadata(root: Path, rows: list[dict[str, Any]]) -> None:
    """The teleoplab metadata of each episode as columns of LeRobot's episode table."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    keys = sorted({k for row in rows for k in row})
    for path in sorted((root / "meta" / "episodes").rglob("*.parquet")):
        table = pq.read_table(path)
        index = table.column("episode_index").to_pylist()
        for key in keys:
            column = [_scalar(rows[i].get(key)) for i in index]
            table = table.append_column(META_PREFIX + key, pa.array(column))
        pq.write_table(table, path)


def _scalar(value: object) -> object:
    """bool, int, float and str as they are; anything else as its JSON text."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return json.dumps(value)


__all__ = [
    "CAMERA_FEATURE",
    "DEFAULT_FPS",
    "EpisodeCamera",
    "ExportSummary",
    "aggregate",
    "export_lerobot",
    "lerobot_dataset_class",
]
