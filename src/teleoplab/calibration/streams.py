"""The three streams of a mimicry recording, as plain arrays (2.3, 3.3.1).

- :class:`RobotStream`: the robot's joint angles and hand position with their own timestamps,
  recorded "at an irregular rate of approximately 1000 Hz" (2.3).
- :class:`MarkerStream`: motion-capture markers, 3-D in the lab frame [m], "at a constant rate
  of 120 Hz" (2.3), NaN while a marker is occluded.
- :class:`HandStream`: the human's hand in the right-shoulder frame [m] (2.3), derived from the
  markers (:func:`teleoplab.calibration.frames.hand_in_shoulder_frame`) or imported directly;
  with a rigid body (5.2.3, :mod:`teleoplab.calibration.rigid_body`) also its orientation in
  that frame, a unit quaternion scalar first ``(w, x, y, z)``.

The containers check shapes only; time order, gaps and rates are preprocessing's business
(:mod:`teleoplab.calibration.preprocess`), which repairs or refuses them with a report.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from teleoplab.errors import InputError
from teleoplab.validation import FloatArray


def _vector(values: object, name: str) -> FloatArray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 1:
        raise InputError(f"{name}: expected shape (n,), got {arr.shape}")
    return arr


def _columns(values: object, name: str, k: int, n: int) -> FloatArray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.shape != (n, k):
        raise InputError(
            f"{name}: expected shape ({n}, {k}) to match the timestamps, got {arr.shape}"
        )
    return arr


@dataclass(frozen=True, eq=False)
class RobotStream:
    """Robot samples: ``t_s (n,)`` [s], ``q_rad (n, 2)`` (shoulder, elbow), ``hand_xy_m (n, 2)``.

    Angles and hand position follow :mod:`teleoplab.arm` (robot shoulder frame, elbow-out).
    """

    t_s: FloatArray
    q_rad: FloatArray
    hand_xy_m: FloatArray

    def __post_init__(self) -> None:
        t = _vector(self.t_s, "robot t_s")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "q_rad", _columns(self.q_rad, "robot q_rad", 2, len(t)))
        object.__setattr__(
            self, "hand_xy_m", _columns(self.hand_xy_m, "robot hand_xy_m", 2, len(t))
        )

    def __len__(self) -> int:
        return len(self.t_s)


@dataclass(frozen=True, eq=False)
class MarkerStream:
    """Markers in the lab frame [m]: ``positions_m[name]`` is ``(n, 3)``, NaN = occluded."""

    t_s: FloatArray
    positions_m: dict[str, FloatArray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = _vector(self.t_s, "marker t_s")
        object.__setattr__(self, "t_s", t)
        clean = {
            str(k): _columns(v, f"marker {k!r}", 3, len(t)) for k, v in self.positions_m.items()
        }
        object.__setattr__(self, "positions_m", clean)

    def __len__(self) -> int:
        return len(self.t_s)

    def require(self, *names: str) -> None:
        """Raise naming the markers found when any of ``names`` is missing."""
        missing = [n for n in names if n not in self.positions_m]
        if missing:
            raise InputError(
                f"markers {missing} not in the recording; found {sorted(self.positions_m)}; "
                "name the recording's markers with marker_names={'left_shoulder': ..., "
                "'right_shoulder': ..., 'hand': ...}"
            )


@dataclass(frozen=True, eq=False)
class HandStream:
    """The human hand in the right-shoulder frame: ``t_s (n,)`` [s], ``xy_m (n, 2)``, NaN = gap;
    ``quat_wxyz (n, 4)``: its orientation in the same frame (unit quaternion, scalar first;
    NaN rows where unknown), None for a position-only recording."""

    t_s: FloatArray
    xy_m: FloatArray
    quat_wxyz: FloatArray | None = None

    def __post_init__(self) -> None:
        t = _vector(self.t_s, "hand t_s")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "xy_m", _columns(self.xy_m, "hand xy_m", 2, len(t)))
        if self.quat_wxyz is not None:
            q = _columns(self.quat_wxyz, "hand quat_wxyz", 4, len(t))
            norm = np.linalg.norm(q, axis=1)
            seen = np.isfinite(norm)
            if not np.all(np.abs(norm[seen] - 1.0) < 1e-3):
                raise InputError(
                    "hand quat_wxyz: every orientation must be a unit quaternion (w, x, y, z); "
                    f"found norms from {norm[seen].min():.6g} to {norm[seen].max():.6g}"
                )
            # rounding in a file (a few digits) is renormalised; a row with a NaN is all NaN
            q = np.where(seen[:, None], q / np.where(seen, norm, 1.0)[:, None], np.nan)
            object.__setattr__(self, "quat_wxyz", q)

    def __len__(self) -> int:
        return len(self.t_s)


__all__ = ["HandStream", "MarkerStream", "RobotStream"]
