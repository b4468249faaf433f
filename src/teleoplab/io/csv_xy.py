"""Hand or robot positions as CSV with the header ``t,x,y`` or ``t,x,y,z`` (s, m, shoulder
frame).

The exchange format of ``teleoplab mapping fit|apply``: one row per sample, time in seconds on
one clock, positions in metres in the shoulder frame (x to the right, y forward; z up for the
3-D mappings of 6.2). Reading refuses anything else with a
:class:`~teleoplab.errors.FileFormatError` naming the line.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplab.errors import FileFormatError
from teleoplab.validation import FloatArray

HEADER = ("t", "x", "y")
HEADER_3D = ("t", "x", "y", "z")


@dataclass(frozen=True)
class XYSeries:
    t_s: FloatArray
    xy_m: FloatArray  # (n, 2), or (n, 3) from a t,x,y,z file


def read_xy_csv(path: str | Path) -> XYSeries:
    """Read a ``t,x,y`` (or ``t,x,y,z``) CSV; times must increase strictly; values must be
    finite numbers."""
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            rows = list(reader)
    except FileNotFoundError:
        raise FileFormatError(f"{path}: no such file") from None
    except csv.Error as exc:  # a field over the csv module's limit, a NUL byte, ...
        raise FileFormatError(f"{path}, line {reader.line_num}: not a t,x,y CSV ({exc})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{path}: cannot read ({exc})") from None
    header = tuple(c.strip() for c in rows[0]) if rows else ()
    if header not in (HEADER, HEADER_3D):
        got = ",".join(rows[0])[:60] if rows else "an empty file"
        raise FileFormatError(
            f"{path}: expected the header 't,x,y' or 't,x,y,z' (s, m), got {got!r}"
        )
    values = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:]):
        values[i] = _parse_row(path, i + 2, row, header)
    t, xy = values[:, 0], values[:, 1:]
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        line = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 3
        raise FileFormatError(f"{path}: time does not increase at line {line}; sort the samples")
    return XYSeries(t, xy)


def _parse_row(
    path: Path, line: int, row: list[str], header: tuple[str, ...] = HEADER
) -> tuple[float, ...]:
    if len(row) != len(header):
        raise FileFormatError(
            f"{path}, line {line}: expected {len(header)} values {','.join(header)}, got {len(row)}"
        )
    try:
        values = tuple(float(v) for v in row)
    except ValueError:
        raise FileFormatError(f"{path}, line {line}: not numbers: {','.join(row)[:60]!r}") from None
    if not all(np.isfinite(values)):
        raise FileFormatError(
            f"{path}, line {line}: non-finite value ({','.join(row)}); fill or drop gaps first"
        )
    return values


def write_xy_csv(path: str | Path, t_s: FloatArray, xy_m: FloatArray) -> Path:
    """Write ``t,x,y`` rows (``t,x,y,z`` for ``(n, 3)`` points) with full float precision
    (``repr``), atomically."""
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with tmp.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(HEADER_3D if np.shape(xy_m)[1] == 3 else HEADER)
        for t, point in zip(t_s, xy_m, strict=True):
            writer.writerow((repr(float(t)), *(repr(float(v)) for v in point)))
    tmp.replace(path)
    return path


__all__ = ["HEADER", "HEADER_3D", "XYSeries", "read_xy_csv", "write_xy_csv"]
