"""Mimicry recordings in XDF, the file Lab Streaming Layer's recorder writes (read with pyxdf).

A lab that streams its motion capture (Vicon, OptiTrack, Qualisys) and its robot over LSL
records both on one clock in one XDF file. teleoplab expects:

- a **mocap** stream (type ``MoCap``, or a name containing ``mocap``) at a regular rate whose
  channels are markers, named as the XDF meta-data conventions for MoCap say (each channel's
  ``<marker>`` and ``<type>`` ``PositionX``/``PositionY``/``PositionZ``) or by labels
  ``<MARKER>_x``, ``<MARKER>_y``, ``<MARKER>_z`` (either case), units from the channels'
  ``<unit>`` (``mm``/``millimeters`` or ``m``/``meters``; ``mm`` if absent), or ``x_m``,
  ``y_m`` for a hand already in the right-shoulder frame (with ``qw, qx, qy, qz``: its
  orientation in that frame, a unit quaternion scalar first);
- a **robot** stream (type ``Robot``, or named ``robot``), irregular rate, with the channels
  ``shoulder_rad, elbow_rad, hand_x_m, hand_y_m``;
- optionally the recording's metadata as JSON in the file header's ``<info><teleoplab>``; its
  ``rigid_body`` names the hand's markers whose fit gives the hand's orientation (5.2.3,
  :mod:`teleoplab.calibration.rigid_body`).

pyxdf synchronises the clocks and de-jitters the regular mocap stream; the robot keeps its own
irregular timestamps, as it was recorded.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.calibration.importers import metadata_from, with_warnings
from teleoplab.calibration.recording import (
    HAND_FIELDS,
    HAND_QUAT_FIELDS,
    ROBOT_FIELDS,
    Recording,
)
from teleoplab.calibration.streams import HandStream, MarkerStream, RobotStream
from teleoplab.errors import FileFormatError, InputError
from teleoplab.validation import load_json

_SCALE = {"mm": 1e-3, "millimeters": 1e-3, "millimetres": 1e-3, "m": 1.0, "meters": 1.0,
          "metres": 1.0}  # fmt: skip


def _info(stream: dict[str, Any], key: str) -> str:
    value = stream["info"].get(key, [""])
    return str(value[0] if isinstance(value, list) and value else value or "")


def _channels(stream: dict[str, Any]) -> list[dict[str, str]]:
    """Each channel's ``label``, ``unit``, ``marker`` and ``type``, from ``desc/channels``."""
    try:
        chans = stream["info"]["desc"][0]["channels"][0]["channel"]
    except (KeyError, IndexError, TypeError):
        return []
    keys = ("label", "unit", "marker", "type")
    return [{k: _text(c, k) for k in keys} for c in chans if isinstance(c, dict)]


def _text(element: dict[str, Any], key: str) -> str:
    value = element.get(key) or [""]
    first = value[0] if isinstance(value, list) and value else value
    return first.strip() if isinstance(first, str) else ""


def _axis_of(channel: dict[str, str]) -> tuple[str, str] | None:
    """(marker, axis) of a marker channel: the MoCap convention's ``<marker>`` and
    ``<type>PositionX``, else a label ``NAME_x`` (any case)."""
    kind = channel["type"].lower()
    if channel["marker"] and kind in ("positionx", "positiony", "positionz"):
        return channel["marker"], kind[-1]
    label = channel["label"]
    if len(label) > 2 and label[-2] == "_" and label[-1].lower() in "xyz":
        return label[:-2], label[-1].lower()
    return None


def _find(streams: list[dict[str, Any]], kind: str, path: Path) -> dict[str, Any]:
    for s in streams:
        if _info(s, "type").lower() == kind or kind in _info(s, "name").lower():
            return s
    found = [f"{_info(s, 'name')} ({_info(s, 'type')})" for s in streams]
    raise FileFormatError(f"{path}: no {kind} stream in the XDF file; found {found}")


def _labels(stream: dict[str, Any]) -> list[str]:
    return [c["label"] for c in _channels(stream)]


def _data(stream: dict[str, Any], path: Path) -> np.ndarray:
    try:
        data = np.asarray(stream["time_series"], dtype=np.float64)
    except (TypeError, ValueError):
        raise FileFormatError(
            f"{path}: stream {_info(stream, 'name')!r} does not hold numbers"
        ) from None
    if data.ndim != 2 or data.shape[1] == 0:
        raise FileFormatError(
            f"{path}: stream {_info(stream, 'name')!r} has no channels (samples {data.shape})"
        )
    return data


def _columns(stream: dict[str, Any], labels: list[str], path: Path) -> np.ndarray:
    have = _labels(stream)
    missing = [lab for lab in labels if lab not in have]
    if missing:
        raise FileFormatError(f"{path}: stream {_info(stream, 'name')!r} lacks channels {missing}; "
                              f"it has {have}")  # fmt: skip
    return _by_index(stream, [have.index(lab) for lab in labels], path)


def _by_index(stream: dict[str, Any], index: list[int], path: Path) -> np.ndarray:
    data = _data(stream, path)
    if data.shape[1] < len(_channels(stream)):
        raise FileFormatError(
            f"{path}: stream {_info(stream, 'name')!r} describes {len(_channels(stream))} "
            f"channels but its samples have {data.shape[1]}"
        )
    return data[:, index]


def _markers(stream: dict[str, Any], t: np.ndarray, path: Path) -> MarkerStream | None:
    chans = _channels(stream)
    axes: dict[str, dict[str, int]] = {}
    for i, channel in enumerate(chans):
        found = _axis_of(channel)
        if found is not None:
            axes.setdefault(found[0], {})[found[1]] = i
    names = [n for n, got in axes.items() if set(got) == {"x", "y", "z"}]
    if not names:
        return None
    unit = (next((chans[axes[n]["x"]]["unit"] for n in names if chans[axes[n]["x"]]["unit"]),
                 "mm")).lower()  # fmt: skip
    if unit not in _SCALE:
        raise FileFormatError(f"{path}: mocap unit {unit!r} is not one of {sorted(_SCALE)}")
    return MarkerStream(t, {n: _by_index(stream, [axes[n][a] for a in "xyz"], path)
                            * _SCALE[unit] for n in names})  # fmt: skip


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage().splitlines()[0][:200])


@contextmanager
def _pyxdf_messages() -> Iterator[list[str]]:
    """pyxdf's warnings about a damaged file, collected instead of printed (it logs whole
    tracebacks to the terminal while it skips a corrupt chunk)."""
    logger = logging.getLogger("pyxdf")
    handler, propagate = _Collect(), logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield handler.messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


def _header_metadata(header: object, path: Path) -> dict[str, Any]:
    """The recording's metadata from the file header's ``<info><teleoplab>`` (JSON object)."""
    info = header.get("info") if isinstance(header, dict) else None
    value = info.get("teleoplab") if isinstance(info, dict) else None
    text = value[0] if isinstance(value, list) and value else value
    if not text:
        return {}
    if not isinstance(text, str):
        raise FileFormatError(f"{path}: header <teleoplab> holds elements, not JSON text")
    meta = load_json(text, f"{path}: header <teleoplab> metadata")
    if not isinstance(meta, dict):
        raise FileFormatError(
            f"{path}: header <teleoplab> metadata is a JSON {type(meta).__name__}, not an object"
        )
    return meta


def read_xdf(
    path: str | Path,
    *,
    overrides: dict[str, Any] | None = None,
    defaults: dict[str, Any] | None = None,
) -> Recording:
    """A recording from an XDF file with a mocap stream and a robot stream (layout above)."""
    import pyxdf

    path = Path(path)
    with _pyxdf_messages() as complaints:
        try:
            streams, header = pyxdf.load_xdf(str(path))
        except Exception as exc:  # pyxdf raises bare Exception/struct.error/XML errors
            raise FileFormatError(
                f"{path}: not a readable XDF file ({type(exc).__name__}: {exc})"
            ) from None
    if not isinstance(streams, list) or not all(isinstance(s, dict) for s in streams):
        raise FileFormatError(f"{path}: not a readable XDF file (no streams)")
    mocap, robot_s = _find(streams, "mocap", path), _find(streams, "robot", path)
    q_hand = _columns(robot_s, list(ROBOT_FIELDS), path)
    robot = RobotStream(np.asarray(robot_s["time_stamps"], dtype=np.float64), q_hand[:, :2],
                        q_hand[:, 2:])  # fmt: skip
    t = np.asarray(mocap["time_stamps"], dtype=np.float64)
    markers = _markers(mocap, t, path)
    meta = _header_metadata(header, path)
    skipped = [f"{path.name}: damaged XDF, the reader skipped parts ({c})" for c in complaints]
    meta = with_warnings(meta, skipped[:1])
    metadata = metadata_from(meta, overrides, path, defaults)
    if all(lab in _labels(mocap) for lab in HAND_FIELDS):
        oriented = all(lab in _labels(mocap) for lab in HAND_QUAT_FIELDS)
        quat = _columns(mocap, list(HAND_QUAT_FIELDS), path) if oriented else None
        try:
            hand = HandStream(t, _columns(mocap, list(HAND_FIELDS), path), quat)
        except InputError as exc:  # an orientation that is not a unit quaternion
            raise FileFormatError(f"{path}: {exc}") from None
        return Recording(metadata, robot, hand, markers)
    if markers is None:
        raise FileFormatError(
            f"{path}: the mocap stream {_info(mocap, 'name')!r} has neither marker channels "
            "(<marker> with <type>PositionX/Y/Z, or labels NAME_x, NAME_y, NAME_z) nor x_m, y_m; "
            f"its channel labels are {_labels(mocap)}"
        )
    return Recording.from_markers(metadata, robot, markers)


__all__ = ["read_xdf"]
