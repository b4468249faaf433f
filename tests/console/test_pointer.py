"""PointerPad (px -> m), PointerFeed (clock), PointerTracker (delivery, held-pointer repeat)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from teleoplab.console.pointer import PointerFeed, PointerPad, PointerTracker
from teleoplab.errors import ConfigError, DeviceError
from teleoplab.runtime.clock import SimClock
from teleoplab.runtime.registry import BackendContext, create_device

PAD = PointerPad((-0.30, 0.40, 0.10, 0.70))


@given(st.floats(0, 1000), st.floats(0, 1000), st.integers(50, 4000), st.integers(50, 4000))
def test_to_px_inverts_to_m(x_px, y_px, w, h):
    x_m, y_m = PAD.to_m(x_px, y_px, (w, h))
    back = PAD.to_px(x_m, y_m, (w, h))
    assert back == pytest.approx((x_px, y_px), abs=1e-6)


@pytest.mark.parametrize("canvas", [(700, 600), (1400, 600), (700, 1200)])
def test_the_region_fits_the_canvas_with_one_scale_y_up(canvas):
    w, h = canvas
    centre = PAD.to_m(w / 2, h / 2, canvas)
    assert centre == pytest.approx((0.05, 0.40))
    x0, _ = PAD.to_m(0, h / 2, canvas)
    _, y1 = PAD.to_m(w / 2, 0, canvas)
    assert x0 <= -0.30 + 1e-12 and y1 >= 0.70 - 1e-12  # the whole region is on the canvas
    assert (x0 == pytest.approx(-0.30)) or (y1 == pytest.approx(0.70))  # and fills one axis
    # one scale: a px right and a px up are the same distance; up the screen is forward
    a, b, c = PAD.to_m(10, 10, canvas), PAD.to_m(11, 10, canvas), PAD.to_m(10, 9, canvas)
    assert b[0] - a[0] == pytest.approx(c[1] - a[1]) and c[1] > a[1]


def test_a_bad_region_is_refused():
    with pytest.raises(ConfigError):
        PointerPad((0.4, -0.3, 0.1, 0.7))
    with pytest.raises(ConfigError, match="metres"):
        PointerPad((-300, 400, 100, 700))


class FakeWallClock:
    realtime = True

    def __init__(self, origin: float) -> None:
        self.origin = origin


def _msg(seq, t_ms, x_px=350.0, y_px=300.0, **more):
    return {
        "type": "pointer",
        "seq": seq,
        "canvas_px": [700, 600],
        "samples": [[t_ms, x_px, y_px, 0]],
        **more,
    }


def _tracker(feed, origin=100.0, **kw):
    tracker = create_device("tracker", "console", BackendContext(), feed=feed, **kw)
    assert isinstance(tracker, PointerTracker)
    tracker.connect()
    tracker.on_start(FakeWallClock(origin))
    return tracker


def test_new_samples_are_delivered_once_and_stamped_on_the_session_clock():
    feed = PointerFeed(PAD)
    tr = _tracker(feed, origin=100.0)
    # page clock 5000 s ahead of perf_counter; delivery takes 2 ms, then 1 ms (the fastest)
    feed.push(_msg(1, (5100.0 + 0.010) * 1e3), now_perf_s=100.012)
    s1 = tr.read(0.0125)
    assert s1 is not None and s1.t_s == pytest.approx(0.012)  # bounded by its arrival
    assert tr.consumed_seq == 1
    assert tr.read(0.0126) is None  # no new sample and not yet a repeat period
    feed.push(_msg(2, (5100.0 + 0.020) * 1e3, x_px=360.0), now_perf_s=100.021)
    s2 = tr.read(0.0215)
    assert s2.t_s == pytest.approx(0.021)  # offset now 1 ms: 20 ms page time + 1 ms
    assert s2.x_m - s1.x_m == pytest.approx(10 / 1000)  # 10 px at 1000 px/m
    assert tr.consumed_seq == 2 and tr.received == 2


def test_only_the_newest_sample_of_a_burst_is_delivered():
    feed = PointerFeed(PAD)
    tr = _tracker(feed)
    for seq in (1, 2, 3):
        feed.push(_msg(seq, 1e6 + seq, x_px=300.0 + seq), now_perf_s=100.001 * seq)
    s = tr.read(0.5)
    assert tr.consumed_seq == 3 and s.x_m == pytest.approx(PAD.to_m(303.0, 300.0, (700, 600))[0])


def test_a_held_pointer_repeats_at_rate_while_the_driver_is_heard():
    feed = PointerFeed(PAD)
    tr = _tracker(feed, origin=0.0, rate_hz=120.0, hold_s=0.075)
    feed.push(_msg(1, 1e6), now_perf_s=0.0)
    first = tr.read(0.0)
    ticks = [k * 1e-3 for k in range(1, 70)]
    repeats = [t for t in ticks if tr.read(t) is not None]
    # on the 120 Hz grid (8.33 ms), each at the first 1 ms tick at or after it
    assert repeats == pytest.approx([0.009, 0.017, 0.025, 0.034, 0.042, 0.050, 0.059, 0.067])
    assert tr.read(0.080) is None  # 80 ms after the last message: silence, no repeat
    feed.heartbeat(now_perf_s=0.081)  # a ping: the driver is still there
    held = tr.read(0.082)
    assert held is not None and (held.x_m, held.y_m) == (first.x_m, first.y_m)
    assert held.t_s == 0.082 and tr.consumed_seq == 1  # repeats do not advance ack_seq


def test_a_forgotten_driver_is_never_repeated():
    feed = PointerFeed(PAD)
    tr = _tracker(feed, origin=0.0)
    feed.push(_msg(1, 1e6), now_perf_s=0.0)
    tr.read(0.0)
    feed.forget()
    assert all(tr.read(k * 1e-3) is None for k in range(1, 50))


def test_a_sample_from_before_the_run_is_only_repeated_while_the_page_is_alive():
    feed = PointerFeed(PAD)
    feed.push(_msg(1, 1e6, x_px=300.0), now_perf_s=50.0)
    tr = _tracker(feed, origin=100.0)
    assert tr.read(0.0) is None and tr.consumed_seq == -1  # 50 s old, page silent since
    feed.heartbeat(now_perf_s=100.001)  # the page pings: the pointer is held where it was
    held = tr.read(0.002)
    assert held is not None and held.x_m == pytest.approx(PAD.to_m(300.0, 300.0, (700, 600))[0])
    assert held.t_s == 0.002 and tr.consumed_seq == -1  # measured now; nothing new to ack


def test_the_backend_needs_its_feed_and_the_wall_clock():
    with pytest.raises(ConfigError, match="feed"):
        create_device("tracker", "console", BackendContext())
    tr = create_device("tracker", "console", BackendContext(), feed=PointerFeed())
    with pytest.raises(DeviceError, match="wall clock"):
        tr.on_start(SimClock())


def test_the_pages_yaw_is_the_samples_orientation_about_the_vertical():
    feed = PointerFeed(PAD)
    tr = _tracker(feed, origin=0.0)
    feed.push(_msg(1, 1e6, yaw_rad=0.7), now_perf_s=0.0)
    turned = tr.read(0.0)
    expected = Rotation.from_rotvec([0.0, 0.0, 0.7]).as_quat(scalar_first=True)
    assert np.allclose(turned.quat_wxyz, expected, atol=1e-15)
    held = next(s for k in range(1, 20) if (s := tr.read(k * 1e-3)) is not None)
    assert held.quat_wxyz == turned.quat_wxyz  # a held pointer keeps its turn
    feed.push(_msg(2, 1e6 + 30), now_perf_s=0.03)  # a page that sends no yaw: not turned
    assert tr.read(0.03).quat_wxyz == (1.0, 0.0, 0.0, 0.0)


def test_an_unoriented_console_tracker_gives_position_only():
    feed = PointerFeed(PAD)
    tr = _tracker(feed, origin=0.0, oriented=False)
    feed.push(_msg(1, 1e6, yaw_rad=0.7), now_perf_s=0.0)
    assert not tr.oriented and tr.read(0.0).quat_wxyz is None
