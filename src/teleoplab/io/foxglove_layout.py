"""The Foxglove layout shipped for teleoplab sessions (3-D panel, haptic plots, events).

``python -m teleoplab.io.foxglove_layout [FILE]`` writes it to FILE (default:
``teleoplab-layout.json``); import it in Foxglove with Layouts -> Import layout
(docs/foxglove.md). Its panels name the topics of :mod:`teleoplab.io.foxglove_view`.
"""

from __future__ import annotations

import sys
from importlib.resources import files
from pathlib import Path

LAYOUT = "foxglove_layout.json"


def layout_text() -> str:
    """The layout document (JSON)."""
    return files("teleoplab.io").joinpath(LAYOUT).read_text()


def write_layout(path: str | Path = "teleoplab-layout.json") -> Path:
    path = Path(path)
    path.write_text(layout_text())
    return path


if __name__ == "__main__":
    print(f"wrote {write_layout(*sys.argv[1:2])}")


__all__ = ["layout_text", "write_layout"]
