"""The efferent chain of a Cartesian arm: its servo box, its controller, the table mapping.

A Cartesian arm (the pick-and-place scene's hand on its three slide servos, §5.2;
:mod:`teleoplab.runtime.backends.sim_cartesian`) is commanded a hand position in the table
frame (x forward, y left, z up, m) inside a box, one (lo, hi) range per axis. The pieces here
need no physics, so a replay (:mod:`teleoplab.runtime.backends.replay`) rebuilds them from a
log's metadata without MuJoCo: :class:`CartesianController` (``to_dict``/``from_dict``, the
log's ``arm`` metadata) and :class:`TableMapping` (the log's ``mapping``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from teleoplab.errors import ConfigError, FileFormatError
from teleoplab.runtime.devices import CartesianCommand

Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
FRAME = "table"


def clip_to_box(box: Box, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]:
    """The point moved onto the box, axis by axis (what the servos' control range does)."""
    (x0, x1), (y0, y1), (z0, z1) = box
    return (min(max(x_m, x0), x1), min(max(y_m, y0), y1), min(max(z_m, z0), z1))


class CartesianController:
    """Hand target -> servo target for a Cartesian arm whose reachable set is the box
    ``workspace`` ((lo, hi) per axis, m): the supervisor clamps to it, the command is the
    target."""

    dims = 3

    def __init__(self, workspace: Sequence[Sequence[float]]) -> None:
        if len(workspace) != 3 or any(len(axis) != 2 for axis in workspace):
            raise ConfigError(f"workspace must be three (lo, hi) ranges, got {workspace}")
        for lo, hi in workspace:
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ConfigError(
                    f"workspace ranges must be finite (lo, hi) with lo < hi, got {workspace}"
                )
        (x0, x1), (y0, y1), (z0, z1) = workspace
        self.workspace: Box = (
            (float(x0), float(x1)),
            (float(y0), float(y1)),
            (float(z0), float(z1)),
        )

    def clamp(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]:
        return clip_to_box(self.workspace, x_m, y_m, z_m)

    def step(self, x_m: float, y_m: float, z_m: float) -> CartesianCommand:
        return CartesianCommand(x_m, y_m, z_m)

    def to_dict(self) -> dict[str, object]:
        """The log's ``arm`` metadata: what a replay needs to limit commands the same way."""
        return {"controller": "cartesian", "frame": FRAME, "workspace_m": self.workspace}

    @classmethod
    def from_dict(cls, doc: object) -> CartesianController:
        """The controller a log's ``arm`` metadata describes."""
        if not isinstance(doc, dict) or doc.get("controller") != "cartesian":
            raise FileFormatError(
                f"not a Cartesian arm description (expected controller 'cartesian'): {doc!r}"
            )
        try:
            box = tuple((float(lo), float(hi)) for lo, hi in doc["workspace_m"])
        except (KeyError, TypeError, ValueError):
            raise FileFormatError(
                f"the Cartesian arm description has no valid workspace_m: {doc!r}"
            ) from None
        try:
            return cls(box)
        except ConfigError as exc:
            raise FileFormatError(f"bad Cartesian workspace in the log: {exc}") from None


class TableMapping:
    """The identity from a table-frame hand to a table-frame robot hand (a person who moves
    the robot's hand directly, as the simulated grasping operator does)."""

    dims = 3

    def transform_point(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]:
        if not (math.isfinite(x_m) and math.isfinite(y_m) and math.isfinite(z_m)):
            return (math.nan, math.nan, math.nan)  # the supervisor rejects it
        return (x_m, y_m, z_m)

    def to_dict(self) -> dict[str, object]:
        return {"model": "identity", "frame": FRAME}

    @classmethod
    def from_dict(cls, doc: object) -> TableMapping:
        """The mapping a log's ``mapping`` metadata names (only the table identity is 3-D)."""
        if doc != cls().to_dict():
            raise FileFormatError(
                f"not a 3-D mapping this teleoplab knows (expected {cls().to_dict()}): {doc!r}"
            )
        return cls()


__all__ = ["Box", "CartesianController", "TableMapping", "clip_to_box"]
