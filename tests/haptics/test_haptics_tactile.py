"""Pressure-array processing, contact/pressure mapping, finger assignment, coil I²t limiter."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplab.errors import ConfigError
from teleoplab.haptics import (
    CHAPTER4_CONTACT,
    CoilThermalLimiter,
    ContactPressureMap,
    PadForceProcessor,
    index_finger_is_left,
)
from teleoplab.haptics.pressure import PAD_CELLS

RATE = 24.4


def _cells(pad_total_n: float, other_n: float = 3.0) -> np.ndarray:
    cells = np.full(22, other_n)
    cells[list(PAD_CELLS)] = pad_total_n / len(PAD_CELLS)
    return cells


def _feed(proc: PadForceProcessor, pad_n: float, t0: float, t1: float) -> float:
    """Feed 24.4 Hz updates from t0 to t1 through a 1 kHz loop; return the last force."""
    force = 0.0
    for k in range(round(t0 * 1000), round(t1 * 1000)):
        t = k / 1000
        stamp = np.floor(t * RATE) / RATE
        force = proc.update(_cells(pad_n), stamp, t)
    return force


def test_pad_sum_tared_by_first_quarter_second() -> None:
    p = PadForceProcessor()
    assert _feed(p, 4.0, 0.0, 0.2) == 0.0 and not p.tared  # taring: no force yet
    _feed(p, 4.0, 0.2, 0.4)
    assert p.tared and p.tare_n == pytest.approx(4.0)  # the drift offset; side cells ignored
    assert _feed(p, 14.0, 0.4, 0.6) == pytest.approx(10.0)
    assert _feed(p, 1.0, 0.6, 0.7) == 0.0  # below the tare: clipped at zero, never negative


def test_stale_stream_detected_after_100_ms() -> None:
    p = PadForceProcessor()
    _feed(p, 0.0, 0.0, 0.5)
    last = np.floor(0.499 * RATE) / RATE
    assert not p.stale(last + 0.09)
    assert p.stale(last + 0.11)
    assert PadForceProcessor().stale(0.0)  # never heard from: stale


@pytest.mark.parametrize(
    "bad", [np.full(22, np.nan), np.full(22, 1e6), np.zeros(21), np.full(22, -500.0)]
)
def test_absurd_readings_rejected_and_last_value_kept(bad: np.ndarray) -> None:
    p = PadForceProcessor()
    _feed(p, 0.0, 0.0, 0.4)
    before = _feed(p, 8.0, 0.4, 0.5)
    assert p.update(bad, 0.55, 0.55) == before
    assert p.rejected == 1


def test_contact_map_5_2_2() -> None:
    m = ContactPressureMap()
    assert m.force_n(1.99) == -m.retract_force_n  # retracted below 2 N
    assert m.force_n(10.0) == pytest.approx(10.0 * 5.4 / 29.1)  # proportional
    assert m.force_n(29.1) == pytest.approx(5.4)
    assert m.force_n(60.0) == 5.4  # clipped
    assert CHAPTER4_CONTACT.in_contact(1.2) and not m.in_contact(1.2)
    with pytest.raises(ConfigError):
        ContactPressureMap(robot_force_at_max_n=1.0)


@settings(max_examples=100, deadline=None)
@given(st.floats(-100, 1e4))
def test_contact_command_bounded(f: float) -> None:
    m = ContactPressureMap()
    assert -m.retract_force_n <= m.force_n(f) <= m.max_force_n


def test_finger_nearer_the_index_is_the_index() -> None:
    assert index_finger_is_left([0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.09, 0.01, 0.0])
    assert not index_finger_is_left([0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.02, 0.0, 0.0])


def test_limiter_allows_short_peaks() -> None:
    lim = CoilThermalLimiter(peak_duration_s=2.0)
    sent = [lim.step(6.7, 1e-3) for _ in range(1500)]
    assert min(sent) == pytest.approx(6.7)  # a cool coil gives 6.7 N for 1.5 s
    assert not lim.limiting and 0 < lim.load < 1


def test_limiter_keeps_sustained_force_at_continuous_rating() -> None:
    lim = CoilThermalLimiter(peak_duration_s=2.0)
    sent = np.array([lim.step(6.7, 1e-3) for _ in range(20_000)])
    assert sent[-1] == pytest.approx(2.7) and lim.limiting and lim.load == pytest.approx(1.0)
    window = sent[-10_000:]
    assert np.sqrt(np.mean(window**2)) <= 2.7 + 1e-9  # sustained RMS within the rating
    cooled = [lim.step(0.0, 1e-3) for _ in range(5000)]
    assert max(cooled) == 0.0 and lim.load < 1.0 and not lim.limiting


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-20, 20), min_size=50, max_size=400), st.floats(0.05, 3.0))
def test_limiter_never_exceeds_budget(demands: list[float], peak_s: float) -> None:
    lim = CoilThermalLimiter(peak_duration_s=peak_s)
    dt = 1e-2
    sent = np.array([lim.step(d, dt) for d in demands])
    assert np.all(np.abs(sent) <= 6.7 + 1e-12)
    assert np.all(np.sign(sent) * np.sign(demands) >= 0)
    # I²t: total heat above the continuous rating never exceeds the budget
    excess = np.cumsum((sent**2 - 2.7**2) * dt)
    running_min = np.minimum.accumulate(np.minimum(excess, 0.0))
    assert np.all(excess - running_min <= lim.budget_n2s + 1e-9)
