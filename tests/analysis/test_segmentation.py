"""Adaptive-threshold segmentation (3.4.1): the δ it settles on and what it refuses."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.analysis.kinematics import kinematics_of
from teleoplab.analysis.reach_score import score_reach
from teleoplab.analysis.segmentation import SegmentationError, find_segment
from teleoplab.errors import InputError

from . import reaches


def _segment(t: np.ndarray, xy: np.ndarray):
    k = kinematics_of(t, {"xy": xy})["xy"]
    return k, find_segment(k.speed_m_s, k.xy_m)


def test_default_threshold_brackets_a_minimum_jerk_reach() -> None:
    t = reaches.times()
    k, seg = _segment(t, reaches.straight([0, 0.3], [0.1, 0.3], t))
    assert seg.threshold_m_s == pytest.approx(0.002)
    assert k.speed_m_s[seg.onset - 1] <= 0.002 < k.speed_m_s[seg.onset]
    assert k.speed_m_s[seg.end] <= 0.002 < k.speed_m_s[seg.end - 1]
    # Analytically the speed (L/T)·30τ²(1−τ)² crosses δ at τ ≈ ±0.0231 from either end.
    tau = np.sqrt(0.002 * reaches.MOVE_S / 0.1 / 30) * (1 + 0.05)
    onset_s, end_s = reaches.STILL_S + np.array([tau, 1 - tau]) * reaches.MOVE_S
    assert abs(t[seg.onset] - onset_s) < 1.5 / reaches.RATE_HZ
    assert abs(t[seg.end] - end_s) < 1.5 / reaches.RATE_HZ


def test_threshold_rises_until_the_creeping_hand_counts_as_still() -> None:
    # The hand creeps at 2.53 mm/s before and after the reach: δ must reach 0.0026 m/s.
    t = reaches.times()
    creep = 0.00253 * t[:, None] * np.array([[0.0, 1.0]])
    _, seg = _segment(t, reaches.straight([0, 0.3], [0.1, 0.3], t) + creep)
    assert seg.threshold_m_s == pytest.approx(0.0026)


def test_tracker_noise_leaves_the_metrics_nearly_unchanged() -> None:
    t = reaches.times()
    clean = reaches.straight([0.0, 0.3], [0.12, 0.36], t)
    noisy = clean + np.random.default_rng(4).normal(0.0, 2e-5, clean.shape)
    a, b = score_reach(t, clean, clean, clean[-1]), score_reach(t, noisy, noisy, clean[-1])
    assert b.threshold_m_s < 0.003
    assert b.final_distance_error_m < 1e-3
    assert b.human_peak_speed_m_s == pytest.approx(a.human_peak_speed_m_s, rel=0.01)
    assert b.human_inefficiency < 0.01 and b.human_linearity_index < 0.01


def test_hand_that_never_moves_is_refused() -> None:
    t = reaches.times()
    still = np.full((len(t), 2), [0.1, 0.3]) + np.random.default_rng(1).normal(0, 1e-5, (len(t), 2))
    with pytest.raises(SegmentationError, match="never moves"):
        _segment(t, still)


def test_hand_that_never_stops_is_refused() -> None:
    t = reaches.times()[: int(1.0 * reaches.RATE_HZ)]  # cut 0.6 s into a 0.8 s reach
    with pytest.raises(SegmentationError, match="never stops"):
        _segment(t, reaches.straight([0, 0.3], [0.1, 0.3], t))


def test_hand_already_moving_at_the_start_is_refused() -> None:
    t = reaches.times()
    xy = reaches.straight([0, 0.3], [0.1, 0.3], t)[int(0.6 * reaches.RATE_HZ) :]
    with pytest.raises(SegmentationError, match="already moving"):
        _segment(t[: len(xy)], xy)


@pytest.mark.parametrize(("n", "deriv"), [(13, 0), (13, 1), (7, 1), (25, 0)])
def test_cached_savgol_equals_scipy_interp_mode(n: int, deriv: int) -> None:
    from scipy.signal import savgol_filter

    from teleoplab.analysis.kinematics import POLYORDER, savgol

    values = np.random.default_rng(n).normal(size=(80, 4)).cumsum(axis=0)
    expected = savgol_filter(
        values, n, POLYORDER, deriv=deriv, delta=1 / 120, axis=0, mode="interp"
    )
    np.testing.assert_allclose(savgol(values, n, deriv, 1 / 120), expected, rtol=1e-9, atol=1e-9)


def test_the_literal_end_rule_ends_at_the_primary_movement_not_the_correction() -> None:
    # a primary reach, a still pause, then a corrective sub-movement of 2 cm
    t = np.arange(0.0, 3.0, 1.0 / reaches.RATE_HZ)
    primary = reaches.min_jerk_progress(t, 0.8, 0.4)
    correction = reaches.min_jerk_progress(t, 0.5, 1.6)
    xy = np.column_stack([0.1 * primary + 0.02 * correction, np.full_like(t, 0.3)])
    k = kinematics_of(t, {"xy": xy})["xy"]
    settled = find_segment(k.speed_m_s, k.xy_m)
    literal = find_segment(k.speed_m_s, k.xy_m, end_rule="first_below")
    assert literal.onset == settled.onset
    assert t[literal.end] < 1.6 < 2.0 < t[settled.end]  # before the correction / at its end
    assert k.speed_m_s[literal.end] <= literal.threshold_m_s < k.speed_m_s[literal.end - 1]
    with pytest.raises(InputError, match="end_rule"):
        find_segment(k.speed_m_s, k.xy_m, end_rule="last")
