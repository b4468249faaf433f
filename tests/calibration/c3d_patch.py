"""C3D files that ezc3d's writer refuses to make but real exporters do, made by patching bytes.

ezc3d writes a file with as many ``POINT:LABELS`` as points; real exports (Vicon Nexus, Qualisys)
often list more labels than ``POINT:USED``. :func:`with_unused_labels` writes ``2 n`` points
over ``frames / 2`` frames, then patches the header and ``POINT:USED``/``POINT:FRAMES`` to say
``n`` points over ``frames`` frames: the same bytes read as the wanted ``n`` points, and the
other ``n`` labels are left over. :func:`without_parameter` renames a parameter away.
Parameter records (C3D User Guide, ch. 3): ``[nchars i8][group i8][name][next i16][type i8]
[ndims u8][dims][data]...``.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np


def _value_offset(data: bytes, name: bytes) -> int:
    i = data.find(name, 512)
    assert i > 0, name
    ndims = data[i + len(name) + 3]
    assert ndims == 0  # a scalar
    return i + len(name) + 4


def with_unused_labels(path: Path, labels: list[str], positions_mm: np.ndarray,
                       rate_hz: float, extra: list[str]) -> Path:  # fmt: skip
    """A C3D of ``positions_mm`` ``(3, n, frames)`` labelled ``labels`` plus ``extra``
    unused labels (``len(extra) == n``, ``frames`` even)."""
    import ezc3d

    n, frames = positions_mm.shape[1:]
    assert len(extra) == n and frames % 2 == 0
    packed = np.ones((4, 2 * n, frames // 2))
    packed[:3, :n] = positions_mm[:, :, 0::2]
    packed[:3, n:] = positions_mm[:, :, 1::2]
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate_hz]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels + extra)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c3d["data"]["points"] = packed
    c3d.write(str(path))
    data = bytearray(path.read_bytes())
    struct.pack_into("<H", data, 2, n)  # header: points per frame
    first = struct.unpack_from("<H", data, 6)[0]
    struct.pack_into("<H", data, 8, first + frames - 1)  # header: last frame
    struct.pack_into("<h", data, _value_offset(data, b"USED"), n)
    struct.pack_into("<h", data, _value_offset(data, b"FRAMES"), frames)
    path.write_bytes(bytes(data))
    return path


def without_parameter(path: Path, name: bytes, instead: bytes) -> Path:
    """Rename the parameter ``name`` to ``instead`` (same length): as if it were absent."""
    assert len(name) == len(instead)
    data = path.read_bytes()
    i = data.find(name, 512)
    assert i > 0
    path.write_bytes(data[:i] + instead + data[i + len(name) :])
    return path
