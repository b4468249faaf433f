"""Occlusion gaps in the hand stream: short ones interpolated, long ones cut out (2.3).

Motion capture loses a marker when it is hidden from the cameras; the hand position is then
NaN. A gap no longer than ``max_fill_s`` is bridged by linear interpolation between the frames
around it (a hand moving at 0.2 m/s travels 2 cm in 0.1 s, so the chord error stays at the
millimetre level); longer gaps are removed, and gaps at either end are always removed (nothing
to interpolate from).

A *hole* is time with no usable samples longer than ``max_fill_s``: a stretch a stream skipped
(a robot log that stopped, a tracker that delivered nothing, a clock that jumped) or a cut
occlusion. :func:`time_holes` finds the first kind; :mod:`teleoplab.calibration.preprocess`
cuts the recording at every hole of either stream and reports each with its length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplab.errors import InputError
from teleoplab.validation import FloatArray


@dataclass(frozen=True)
class Hole:
    """Time without usable samples in one stream: from ``start_s`` for ``length_s`` [s]."""

    stream: str
    start_s: float
    length_s: float


@dataclass(frozen=True)
class GapReport:
    """Counts of occlusion gaps and the frames they covered, and every hole with its length."""

    filled_gaps: int
    filled_frames: int
    cut_gaps: int
    cut_frames: int
    holes: tuple[Hole, ...] = ()

    @property
    def hole_s(self) -> float:
        """Total length of the holes [s] (they may overlap across streams)."""
        return float(sum(h.length_s for h in self.holes))


def time_holes(t_s: FloatArray, max_gap_s: float, stream: str) -> tuple[Hole, ...]:
    """Intervals between consecutive samples longer than ``max_gap_s`` (no samples there)."""
    dt = np.diff(t_s)
    idx = np.flatnonzero(dt > max_gap_s + 1e-9)
    return tuple(Hole(stream, float(t_s[i]), float(dt[i])) for i in idx)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[start, stop)`` of each run of True."""
    padded = np.concatenate(([False], mask, [False]))
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def fill_or_cut_gaps(
    t_s: FloatArray, xy_m: FloatArray, *, max_fill_s: float = 0.1, stream: str = "hand"
) -> tuple[FloatArray, np.ndarray, GapReport]:
    """Interpolated positions, the mask of frames to keep, and the gap counts."""
    missing = np.asarray(~np.isfinite(xy_m).all(axis=1), dtype=bool)
    if missing.all():
        raise InputError(
            f"{stream}: every frame is missing (all NaN); the marker was never seen - check "
            "the marker names and that the file holds the capture"
        )
    xy = xy_m.copy()
    keep = ~missing
    filled = cut = filled_frames = cut_frames = 0
    holes: list[Hole] = []
    for start, stop in _runs(missing):
        inner = start > 0 and stop < len(t_s)
        if inner and t_s[stop] - t_s[start - 1] <= max_fill_s + 1e-9:
            for k in range(2):
                xy[start:stop, k] = np.interp(
                    t_s[start:stop], t_s[[start - 1, stop]], xy_m[[start - 1, stop], k]
                )
            keep[start:stop] = True
            filled, filled_frames = filled + 1, filled_frames + stop - start
        else:
            cut, cut_frames = cut + 1, cut_frames + stop - start
            if inner:
                t0 = float(t_s[start - 1])
                holes.append(Hole(stream, t0, float(t_s[stop]) - t0))
    return xy, keep, GapReport(filled, filled_frames, cut, cut_frames, tuple(holes))


__all__ = ["GapReport", "Hole", "fill_or_cut_gaps", "time_holes"]
