"""The child-process half of the C3D importer: ezc3d reads the file, plain data comes back.

Kept to numpy and ezc3d so the child starts fast; see ``c3d_format._read_isolated``.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def extract(path: str) -> dict[str, Any] | str:
    """The POINT and TELEOPLAB parameters, the points, residuals and first frame (child)."""
    import ezc3d

    try:
        c3d = ezc3d.c3d(path, extract_forceplat_data=False)
        params = {
            group: {k: {"value": _plain(v["value"])} for k, v in c3d["parameters"][group].items()
                    if isinstance(v, dict) and "value" in v}
            for group in ("POINT", "TELEOPLAB") if group in c3d["parameters"]
        }  # fmt: skip
        return {
            "parameters": params,
            "data": {"points": np.asarray(c3d["data"]["points"]),
                     "meta_points": {"residuals": np.asarray(
                         c3d["data"]["meta_points"]["residuals"])}},
            "header": {"points": {"first_frame": int(c3d["header"]["points"]["first_frame"])}},
        }  # fmt: skip
    except Exception as exc:  # any failure of the reader is a refused file
        return f"{type(exc).__name__}: {exc}"


def extract_to(path: str, connection: Any) -> None:
    """:func:`extract` in the child process, its result sent back on ``connection``."""
    connection.send(extract(path))
    connection.close()


def _plain(value: Any) -> Any:
    return value.tolist() if isinstance(value, np.ndarray) else list(value)


__all__ = ["extract", "extract_to"]
