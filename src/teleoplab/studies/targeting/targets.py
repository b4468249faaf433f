"""Targets of the teleoperation targeting task (§3.3.2).

"The location of successive targets was chosen randomly from a set of possible targets at five
distances (5, 10, 15, 20, or 25 cm) and sixteen directions (0, π/8, ..., 15π/8 rad) from the
ending location of the robot's hand. [...] if it lay outside of the reachable workspace, another
target location was randomly chosen."
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teleoplab.arm import PlanarArm
from teleoplab.errors import InputError

FloatArray = NDArray[np.float64]

#: §3.3.2 target distances from the robot hand's end point [m].
TARGET_DISTANCES_M: tuple[float, ...] = (0.05, 0.10, 0.15, 0.20, 0.25)
#: §3.3.2 target directions [rad], 0 = +x (to the robot's right), counter-clockwise.
TARGET_DIRECTIONS_RAD: tuple[float, ...] = tuple(k * np.pi / 8 for k in range(16))


@dataclass(frozen=True)
class Target:
    """One drawn target: where (robot shoulder frame, m), its polar draw from the start, and
    how many of the 80 candidates were reachable from there."""

    xy_m: FloatArray
    distance_m: float
    direction_rad: float
    n_reachable: int

    def shown_event(self, *, index: int, set_number: int, mapping: str) -> dict[str, object]:
        """The data of the ``target_shown`` event (the "Targeting session" contract)."""
        return {
            "index": index,
            "set": set_number,
            "mapping": mapping,
            "x_m": float(self.xy_m[0]),
            "y_m": float(self.xy_m[1]),
            "distance_m": self.distance_m,
            "direction_rad": self.direction_rad,
            "n_reachable": self.n_reachable,
        }


_GRID = np.array([(d, a) for d in TARGET_DISTANCES_M for a in TARGET_DIRECTIONS_RAD])
_OFFSETS = _GRID[:, :1] * np.column_stack((np.cos(_GRID[:, 1]), np.sin(_GRID[:, 1])))


@dataclass
class TargetGenerator:
    """Draws targets around the robot hand's end point, only reachable ones.

    Redrawing uniformly from the 80 candidates until one is reachable (§3.3.2) picks uniformly
    among the reachable candidates; that is what this does, in one step, and it can say so when
    none is reachable (a hand pushed into a corner of the workspace).

    arm: the robot (its elbow-out workspace decides reachability);
    margin_m: how far inside the workspace a target must lie on every side (0 reproduces the
    dissertation's point test).
    """

    arm: PlanarArm
    rng: np.random.Generator
    margin_m: float = 0.0

    def next(self, from_xy_m: FloatArray) -> Target:
        """A reachable target drawn from the 5 × 16 set around ``from_xy_m``."""
        start = np.asarray(from_xy_m, dtype=np.float64).reshape(2)
        ok = np.flatnonzero(self.reachable_mask(start + _OFFSETS))
        if ok.size == 0:
            raise InputError(
                f"none of the 80 targets around ({start[0]:.3f}, {start[1]:.3f}) m is inside the "
                f"{self.arm.name} workspace; move the hand away from the workspace's corner"
            )
        i = int(ok[self.rng.integers(ok.size)])
        return Target(start + _OFFSETS[i], float(_GRID[i, 0]), float(_GRID[i, 1]), int(ok.size))

    def reachable_mask(self, xy_m: FloatArray) -> np.ndarray:
        """Inside the elbow-out workspace, ``margin_m`` from its boundary on every side."""
        xy = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        ok = np.asarray(self.arm.reachable(xy))
        if self.margin_m > 0:
            for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
                ring = self.margin_m * np.array([np.cos(a), np.sin(a)])
                ok &= np.asarray(self.arm.reachable(xy + ring))
        return ok
