"""Mimicry recordings as one CSV file (layout in ``docs/recording.md``).

::

    # teleoplab mimicry recording
    # subject: "s01"
    # protocol: "mimicry-ch2"
    # motion: "ch2/3"
    # trial: 1
    # human_arm_length_m: 0.62
    # marker_units: "mm"
    stream,t_s,shoulder_rad,elbow_rad,hand_x_m,hand_y_m,x_m,y_m,LSHO_x,LSHO_y,LSHO_z,...
    robot,0.0000,1.2,0.8,0.10,0.70,,,,,,...
    mocap,0.0000,,,,,0.05,0.40,-180.2,1220.5,1402.1,...

Comment lines ``# key: value`` carry the metadata (values in JSON). ``robot`` rows hold the
robot stream; ``mocap`` rows hold the 120 Hz capture: the hand in the right-shoulder frame
(``x_m, y_m``), marker columns ``<NAME>_x/_y/_z`` in the lab frame in ``marker_units``
(``mm`` or ``m``), or both. Without ``x_m, y_m`` the hand is derived from the markers. Empty
cells (and ``nan``) are missing values: an occluded marker.

The hand's orientation, when the recording has one: columns ``qw, qx, qy, qz`` next to
``x_m, y_m`` (a unit quaternion, scalar first, in the right-shoulder frame), or, from the
markers, a ``# rigid_body: {"markers": [...], "origin": "..."}`` line naming the hand's rigid
body (5.2.3; :mod:`teleoplab.calibration.rigid_body`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from teleoplab.calibration.importers import metadata_from
from teleoplab.calibration.recording import (
    HAND_FIELDS,
    HAND_QUAT_FIELDS,
    ROBOT_FIELDS,
    Recording,
)
from teleoplab.calibration.streams import HandStream, MarkerStream, RobotStream
from teleoplab.errors import FileFormatError, InputError
from teleoplab.validation import load_json

_SCALE = {"mm": 1e-3, "m": 1.0}


def _read_header(path: Path) -> dict[str, Any]:
    try:
        return _parse_header(path)
    except UnicodeDecodeError:
        raise FileFormatError(f"{path}: not a text CSV file (undecodable bytes)") from None


def _parse_header(path: Path) -> dict[str, Any]:
    meta: dict[str, Any] = {}
    with path.open(encoding="utf-8") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            key, sep, value = line[1:].partition(":")
            if not sep:
                continue
            shown = line.strip() if len(line) < 80 else line[:60].strip() + " ..."
            meta[key.strip()] = load_json(value, f"{path}: metadata line {shown!r}")
    return meta


def _load(path: Path) -> tuple[dict[str, Any], pd.DataFrame, RobotStream]:
    meta = _read_header(path)
    try:
        table = pd.read_csv(path, comment="#", low_memory=False)
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
        raise FileFormatError(f"{path}: not a readable CSV ({exc})") from None
    need = {"stream", "t_s", *ROBOT_FIELDS}
    if not need <= set(table.columns):
        raise FileFormatError(f"{path}: needs columns {sorted(need)}; has {list(table.columns)}")
    rows = table[table["stream"] == "robot"]
    if rows.empty:
        raise FileFormatError(f"{path}: no 'robot' rows")
    robot = RobotStream(_num(rows, ["t_s"])[:, 0], _num(rows, list(ROBOT_FIELDS[:2])),
                        _num(rows, list(ROBOT_FIELDS[2:])))  # fmt: skip
    return meta, table, robot


def read_robot_csv(path: str | Path) -> tuple[RobotStream, dict[str, Any]]:
    """Only the robot stream (and the metadata lines) of a CSV in this layout."""
    meta, _, robot = _load(Path(path))
    return robot, meta


def read_csv(
    path: str | Path,
    *,
    overrides: dict[str, Any] | None = None,
    defaults: dict[str, Any] | None = None,
) -> Recording:
    """Read the CSV layout above."""
    path = Path(path)
    meta, table, robot = _load(path)
    mocap_rows = table[table["stream"] == "mocap"]
    if mocap_rows.empty:
        raise FileFormatError(f"{path}: no 'mocap' rows (the 120 Hz capture)")
    t = _num(mocap_rows, ["t_s"])[:, 0]
    markers = _markers(mocap_rows, t, meta.get("marker_units", "mm"), path)
    metadata = metadata_from(meta, overrides, path, defaults)
    has_hand = set(HAND_FIELDS) <= set(table.columns)
    if has_hand and mocap_rows[list(HAND_FIELDS)].notna().any().all():
        quat = None
        if set(HAND_QUAT_FIELDS) <= set(table.columns):
            quat = _num(mocap_rows, list(HAND_QUAT_FIELDS))
        try:
            hand = HandStream(t, _num(mocap_rows, list(HAND_FIELDS)), quat)
        except InputError as exc:  # an orientation that is not a unit quaternion
            raise FileFormatError(f"{path}: {exc}") from None
        return Recording(metadata, robot, hand, markers)
    if markers is None:
        raise FileFormatError(f"{path}: 'mocap' rows have neither x_m, y_m nor marker columns")
    return Recording.from_markers(metadata, robot, markers)


def _markers(rows: pd.DataFrame, t: np.ndarray, units: str, path: Path) -> MarkerStream | None:
    names = sorted({c[:-2] for c in rows.columns if c.endswith("_x") and c[:-2] + "_z" in rows})
    if not names:
        return None
    if not isinstance(units, str) or units not in _SCALE:
        raise FileFormatError(f"{path}: marker_units must be 'mm' or 'm', got {units!r}")
    scale = _SCALE[units]
    return MarkerStream(t, {n: _num(rows, [f"{n}_x", f"{n}_y", f"{n}_z"]) * scale for n in names})


def _num(rows: pd.DataFrame, cols: list[str]) -> np.ndarray:
    try:
        return rows[cols].apply(pd.to_numeric, errors="raise").to_numpy(dtype=np.float64)
    except (ValueError, TypeError) as exc:
        raise FileFormatError(f"columns {cols} hold something other than numbers ({exc})") from None


def write_csv(
    path: str | Path, rec: Recording, *, marker_units: str = "mm", mocap: bool = True
) -> Path:
    """Write ``rec`` in the CSV layout (markers in ``marker_units``, hand in metres).

    ``mocap=False`` writes only the robot rows: the robot log that goes next to a C3D.
    """
    path = Path(path)
    meta = {k: v for k, v in rec.metadata.to_json().items() if k != "extra"}
    meta["marker_units"] = marker_units
    robot = pd.DataFrame(np.column_stack((rec.robot.t_s, rec.robot.q_rad, rec.robot.hand_xy_m)),
                         columns=["t_s", *ROBOT_FIELDS])  # fmt: skip
    robot.insert(0, "stream", "robot")
    capture = pd.DataFrame({"stream": "mocap", "t_s": rec.hand.t_s, "x_m": rec.hand.xy_m[:, 0],
                          "y_m": rec.hand.xy_m[:, 1]})  # fmt: skip
    if rec.hand.quat_wxyz is not None:
        for k, name in enumerate(HAND_QUAT_FIELDS):
            capture[name] = rec.hand.quat_wxyz[:, k]
    for name, xyz in (rec.markers.positions_m if rec.markers else {}).items():
        for k, axis in enumerate("xyz"):
            capture[f"{name}_{axis}"] = xyz[:, k] / _SCALE[marker_units]
    with path.open("w", encoding="utf-8") as fh:
        fh.write("# teleoplab mimicry recording\n")
        for key, value in meta.items():
            fh.write(f"# {key}: {json.dumps(value)}\n")
        table = pd.concat([robot, capture], ignore_index=True) if mocap else robot
        table.to_csv(fh, index=False, float_format="%.10g")
    return path


__all__ = ["read_csv", "read_robot_csv", "write_csv"]
