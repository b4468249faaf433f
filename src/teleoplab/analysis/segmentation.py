"""Find the active part of a reaching trial from the hand's speed (3.4.1).

The dissertation sets the onset where the hand's speed rises above δ = 0.002 m/s and the end
where it falls below δ; when a trial's hand never got that still (small initial or final
velocities), δ was raised by 0.0001 m/s until a segment was found, and the δ used was kept
(mean 0.00205 m/s, SD 0.00024 m/s).

Here a *segment* needs the hand still (speed ≤ δ) at some sample before its peak speed and
again after its last sample above δ. The onset is the first sample above δ of the run holding
the peak; the end is the first still sample after the last fast one, so corrective
sub-movements after the primary one stay inside the segment. δ is raised until both still
periods exist, but never beyond ``max_threshold_m_s``: past that, a trial whose hand keeps
moving is refused instead of being cut at some arbitrary dip.

``end_rule="first_below"`` is 3.4.1 read literally: the completion is "the point when the
speed of the user's hand fell below the threshold δ", the first still sample after the peak,
so a corrective sub-movement after the primary one falls outside the segment. The default,
``"settled"``, ends at the first still sample after the last fast one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplab.errors import InputError
from teleoplab.validation import FloatArray

START_THRESHOLD_M_S = 0.002
"""δ (m/s), 3.4.1: just above the noise of the measured hand speed."""
THRESHOLD_STEP_M_S = 0.0001
"""Increment of δ (m/s) when no segment is found, 3.4.1."""
MAX_THRESHOLD_M_S = 0.02
"""Give up at ten times the default δ (the dissertation's δ were 0.00205 ± 0.00024 m/s)."""
END_RULES = ("settled", "first_below")
"""Where a segment ends: after the last fast sample, or where the speed first falls below δ."""
MIN_TRAVEL_M = 0.005
"""A hand that never gets this far (m) from where it was at the trial's start never moved."""


class SegmentationError(InputError):
    """No period of active motion could be found in a trial."""


@dataclass(frozen=True)
class Segment:
    """The active period ``[onset, end]`` (sample indices, inclusive) and the δ that found it."""

    onset: int
    end: int
    threshold_m_s: float

    def slice(self) -> slice:
        return slice(self.onset, self.end + 1)


def find_segment(
    speed_m_s: FloatArray,
    xy_m: FloatArray,
    *,
    start_m_s: float = START_THRESHOLD_M_S,
    step_m_s: float = THRESHOLD_STEP_M_S,
    max_m_s: float = MAX_THRESHOLD_M_S,
    edge: int = 0,
    end_rule: str = "settled",
) -> Segment:
    """Segment one trial by the adaptive speed threshold of 3.4.1.

    ``speed_m_s`` is the hand's speed per sample and ``xy_m`` its (smoothed) positions, used to
    tell a hand that never moved (never ``MIN_TRAVEL_M`` from its first position) from one
    that never stopped. ``edge`` samples at either end are not searched: a differentiator's
    estimate there extrapolates and is far noisier (half the smoothing window). Raises
    :class:`SegmentationError` saying what is wrong. ``end_rule``: one of :data:`END_RULES`.
    """
    if end_rule not in END_RULES:
        raise InputError(f"unknown end_rule {end_rule!r}; choose one of {END_RULES}")
    travel_m = float(np.max(np.hypot(*(xy_m - xy_m[0]).T)))
    if len(speed_m_s) <= 2 * edge + 2:
        raise SegmentationError(f"a trial of {len(speed_m_s)} samples is too short to segment")
    segment = _search(
        speed_m_s[edge : len(speed_m_s) - edge], travel_m, start_m_s, step_m_s, max_m_s, end_rule
    )
    return Segment(segment.onset + edge, segment.end + edge, segment.threshold_m_s)


def _search(
    speed_m_s: FloatArray,
    travel_m: float,
    start_m_s: float,
    step_m_s: float,
    max_m_s: float,
    end_rule: str = "settled",
) -> Segment:
    peak = int(np.argmax(speed_m_s))
    if travel_m < MIN_TRAVEL_M or speed_m_s[peak] <= start_m_s:
        raise SegmentationError(
            f"the hand never moves: it travels at most {travel_m * 1000:.1f} mm from where it "
            f"started and peaks at {speed_m_s[peak]:.4f} m/s (δ starts at {start_m_s} m/s)"
        )
    n_steps = int(np.floor((max_m_s - start_m_s) / step_m_s + 1e-9))
    for k in range(n_steps + 1):
        threshold = start_m_s + k * step_m_s
        segment = _segment_at(speed_m_s, peak, threshold, end_rule)
        if segment is not None:
            return segment
    return _refuse(speed_m_s, peak, max_m_s)


def _segment_at(
    speed_m_s: FloatArray, peak: int, threshold: float, end_rule: str = "settled"
) -> Segment | None:
    still = speed_m_s <= threshold
    before = np.flatnonzero(still[:peak])
    fast_after = np.flatnonzero(~still[peak:]) + peak
    last_fast = int(fast_after[-1])
    if before.size == 0 or last_fast == len(speed_m_s) - 1:
        return None
    end = last_fast + 1
    if end_rule == "first_below":  # the first still sample after the peak (there is one)
        end = int(np.flatnonzero(still[peak:])[0]) + peak
    return Segment(onset=int(before[-1]) + 1, end=end, threshold_m_s=round(threshold, 7))


def _refuse(speed_m_s: FloatArray, peak: int, max_m_s: float) -> Segment:
    start_still = bool(np.any(speed_m_s[:peak] <= max_m_s))
    if not start_still:
        raise SegmentationError(
            f"the hand is already moving when the trial starts: its speed stays above "
            f"{max_m_s} m/s before the peak; the trial must begin with the hand still"
        )
    raise SegmentationError(
        f"the hand never stops: its speed is still {speed_m_s[-1]:.4f} m/s at the end of the "
        f"trial (above δ = {max_m_s} m/s); the trial must end with the hand held still"
    )
