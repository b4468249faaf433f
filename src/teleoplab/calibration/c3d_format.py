"""Motion capture in C3D (Vicon Nexus and most systems' exchange format), read with ezc3d.

A C3D holds the markers at the capture rate (``POINT:RATE``, 120 Hz in 2.3) in
``POINT:UNITS`` (usually ``mm``; a file without it is read as mm with a warning in the
recording's ``import_warnings``, which the calibration report prints). Points the cameras lost
are NaN (ezc3d) or flagged by a negative residual; some exporters write them as exact zeros,
which are treated as missing too. A file may list more ``POINT:LABELS`` (and ``LABELS2``, ...)
than ``POINT:USED`` points (real exports do): the first ``USED`` name the points. Labels like
``Subject:RSHO`` (Nexus) are matched without the subject prefix; if two labels become the same
once it is stripped (a file of two people), the file is refused naming them.

The robot's stream is not motion capture; it comes from the robot's own log, by default the
CSV next to the C3D named ``<stem>.robot.csv`` (the CSV layout, ``robot`` rows; metadata lines
in it are used as well). teleoplab's own C3D files carry the recording's metadata as JSON in
the parameter ``TELEOPLAB:METADATA``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.calibration.importers import metadata_from, with_warnings
from teleoplab.calibration.recording import Recording
from teleoplab.calibration.streams import MarkerStream
from teleoplab.errors import FileFormatError
from teleoplab.validation import load_json

_SCALE = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def _param(c3d: Any, group: str, name: str, default: Any = None) -> Any:
    try:
        value = c3d["parameters"][group][name]["value"]
    except KeyError:
        return default
    return value if len(value) else default


def read_c3d_markers(path: str | Path) -> tuple[MarkerStream, dict[str, Any]]:
    """The markers [m, lab frame] and any ``TELEOPLAB:METADATA`` of a C3D file."""
    path = Path(path)
    c3d = _read_isolated(path)
    points = np.asarray(c3d["data"]["points"], dtype=np.float64)
    if points.ndim != 3 or points.shape[1] == 0 or points.shape[2] < 2:
        raise FileFormatError(f"{path}: C3D without marker trajectories (points {points.shape})")
    labels = _labels(c3d, points.shape[1], path)
    units, warnings = _units(c3d, path)
    rate = float(_param(c3d, "POINT", "RATE", [0.0])[0])
    if not rate > 0:
        raise FileFormatError(f"{path}: POINT:RATE missing or not positive")
    xyz = points[:3].transpose(1, 2, 0) * _SCALE[units]  # (markers, frames, 3)
    residual = c3d["data"]["meta_points"]["residuals"][0]
    lost = (residual < 0) | np.all(points[:3] == 0, axis=0)
    xyz[lost] = np.nan
    first = int(c3d["header"]["points"]["first_frame"])
    t = (first + np.arange(points.shape[2])) / rate
    meta_json = _param(c3d, "TELEOPLAB", "METADATA")
    text = "".join(str(part) for part in meta_json) if meta_json else ""
    meta = load_json(text, f"{path}: TELEOPLAB:METADATA") if text else {}
    if not isinstance(meta, dict):
        raise FileFormatError(f"{path}: TELEOPLAB:METADATA is not a JSON object")
    meta = with_warnings(meta, warnings)
    return MarkerStream(t, dict(zip(labels, xyz, strict=True))), meta


def _read_isolated(path: Path) -> dict[str, Any]:
    """What :func:`read_c3d_markers` needs of the file, read by ezc3d in a child process.

    ezc3d is C++ and trusts the file: a damaged header or parameter section can crash the
    interpreter (a segmentation fault) or keep it reading for minutes (both found by fuzzing),
    so it runs where a crash is a refused file and a read past ``20 s + 1 s/MB`` is stopped."""
    from multiprocessing import get_context

    from teleoplab.calibration._c3d_child import extract_to

    if not path.is_file():
        raise FileFormatError(f"{path}: no such C3D file")
    timeout_s = 20.0 + path.stat().st_size / 1e6
    ctx = get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=extract_to, args=(str(path), send), daemon=True)
    child.start()
    send.close()
    try:
        if not receive.poll(timeout_s):
            raise FileFormatError(
                f"{path}: not a readable C3D file (no answer in {timeout_s:.0f} s)"
            )
        found: dict[str, Any] | str = receive.recv()
    except EOFError:
        raise FileFormatError(f"{path}: not a readable C3D file (the reader crashed)") from None
    finally:
        receive.close()
        if child.is_alive():
            child.kill()
        child.join()
    if isinstance(found, str):
        raise FileFormatError(f"{path}: not a readable C3D file ({found})")
    return found


def _labels(c3d: Any, n_points: int, path: Path) -> list[str]:
    """The first ``n_points`` of ``POINT:LABELS, LABELS2, ...``, subject prefixes stripped."""
    raw: list[str] = []
    for key in ["LABELS", *(f"LABELS{k}" for k in range(2, 100))]:
        more = _param(c3d, "POINT", key)
        if more is None:
            break
        raw += [str(lab).strip() for lab in more]
    if len(raw) < n_points:
        raise FileFormatError(
            f"{path}: {n_points} points but only {len(raw)} POINT:LABELS ({raw}); the file is "
            "damaged or its labels are elsewhere"
        )
    raw = raw[:n_points]
    stripped = [lab.split(":")[-1].strip() for lab in raw]
    clashes = {n: [r for r, m in zip(raw, stripped, strict=True) if m == n] for n in stripped}
    clashes = {n: rs for n, rs in clashes.items() if len(rs) > 1}
    if clashes:
        named = "; ".join(f"{' and '.join(rs)} -> {n!r}" for n, rs in clashes.items())
        raise FileFormatError(
            f"{path}: marker labels collide once their subject prefix is stripped ({named}): "
            "a file of several people; export one subject's markers, or rename them"
        )
    return stripped


def _units(c3d: Any, path: Path) -> tuple[str, list[str]]:
    """``POINT:UNITS`` in lower case and, when the file lacks it, the warning that it is mm."""
    given = _param(c3d, "POINT", "UNITS")
    units = str(given[0]).strip().lower() if given else ""
    if units not in _SCALE and units:
        raise FileFormatError(f"{path}: POINT:UNITS {units!r} is not one of {sorted(_SCALE)}")
    if units:
        return units, []
    return "mm", [f"{path.name}: POINT:UNITS missing; the markers were read as mm"]


def read_c3d(
    path: str | Path,
    *,
    robot_csv: str | Path | None = None,
    overrides: dict[str, Any] | None = None,
    defaults: dict[str, Any] | None = None,
) -> Recording:
    """A recording from a C3D (markers) and the robot's CSV log (``<stem>.robot.csv``)."""
    from teleoplab.calibration.csv_format import read_robot_csv

    path = Path(path)
    markers, meta = read_c3d_markers(path)
    robot_path = Path(robot_csv) if robot_csv else path.with_name(path.stem + ".robot.csv")
    if not robot_path.is_file():
        raise FileFormatError(
            f"{path}: the robot's stream is not in a C3D; expected it in {robot_path} "
            "(the CSV layout with 'robot' rows) or pass robot_csv= / --robot"
        )
    robot, robot_meta = read_robot_csv(robot_path)
    metadata = metadata_from({**robot_meta, **meta}, overrides, path, defaults)
    return Recording.from_markers(metadata, robot, markers)


def write_c3d(path: str | Path, rec: Recording, *, units: str = "mm") -> Path:
    """Write the recording's markers (and its metadata) to a C3D; the robot goes elsewhere."""
    import ezc3d

    if rec.markers is None or not rec.markers.positions_m:
        raise FileFormatError("the recording has no markers to write to a C3D")
    path = Path(path)
    names = list(rec.markers.positions_m)
    xyz = np.stack([rec.markers.positions_m[n] for n in names]) / _SCALE[units]  # (m, n, 3)
    points = np.ones((4, len(names), len(rec.markers)))
    points[:3] = xyz.transpose(2, 0, 1)
    c3d = ezc3d.c3d()
    rate = 1.0 / float(np.median(np.diff(rec.markers.t_s)))
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = [units]
    c3d["data"]["points"] = points
    c3d.add_parameter("TELEOPLAB", "METADATA", _chunks(json.dumps(rec.metadata.to_json())))
    c3d.write(str(path))
    return path


def _chunks(text: str, width: int = 200) -> list[str]:
    """Split ``text`` into C3D strings (each at most 255 bytes; C3D pads and strips blanks,
    so no piece may end in whitespace)."""
    out, start = [], 0
    while start < len(text):
        stop = min(start + width, len(text))
        while stop < len(text) and text[stop - 1].isspace():
            stop += 1
        out.append(text[start:stop])
        start = stop
    return out


__all__ = ["read_c3d", "read_c3d_markers", "write_c3d"]
