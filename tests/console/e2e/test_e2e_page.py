"""The page itself in a real browser: it connects, draws the view, and gripper mode's traces."""

from __future__ import annotations

import importlib.util
import math
import re
import time
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from playwright.sync_api import expect

from teleoplab.io.sessionlog import read_session

pytestmark = [pytest.mark.e2e, pytest.mark.slow]


def stop_activity(page) -> None:
    page.get_by_test_id("stop").click()
    expect(page.get_by_test_id("activity")).to_have_text(re.compile("none"), timeout=10_000)


def running_activities() -> set[str]:
    """The activities whose modules exist (the server leaves the others out of welcome)."""
    from teleoplab.console.activities.base import ACTIVITIES

    return {
        name
        for name, target in ACTIVITIES.items()
        if importlib.util.find_spec(target.split(":")[0])
    }


def canvas_rgb(page, test_id: str, path: Path) -> np.ndarray:
    page.get_by_test_id(test_id).screenshot(path=str(path))
    return mpimg.imread(path)[..., :3]


def test_page_connects_as_driver_and_draws_at_frame_rate(console_page, tmp_path):
    page = console_page
    assert page.get_by_test_id("conn-status").get_attribute("data-state") == "open"
    assert page.get_by_test_id("role").inner_text().strip() == "driver"
    welcome = page.evaluate("() => window.teleoplab.welcome")
    assert set(welcome["activities"]) == running_activities()
    assert "free" in welcome["activities"]
    assert welcome["scene"]["frame"] == "shoulder"
    frames0 = page.evaluate("() => window.teleoplab.frames")
    page.wait_for_timeout(1000)
    frames1 = page.evaluate("() => window.teleoplab.frames")
    # requestAnimationFrame: 60 Hz headless; a third of it even on a starved shared machine
    assert frames1 - frames0 >= 20, f"the view is not redrawn live ({frames1 - frames0} frames/s)"
    page.wait_for_function("() => window.teleoplab.rtt_ms.length >= 3")  # pings answered
    assert max(page.evaluate("() => window.teleoplab.rtt_ms")) < 500
    px = canvas_rgb(page, "view-canvas", tmp_path / "view.png")
    assert (px.max(axis=2) < 0.08).mean() > 0.6, "the view's background is not black"


def test_free_teleoperation_follows_the_pointer(console_page):
    page = console_page
    page.get_by_test_id("start-free").click()
    page.wait_for_function("() => window.teleoplab.state && window.teleoplab.state.activity")
    box = page.get_by_test_id("view-canvas").bounding_box()
    hands = []
    for fx in (0.35, 0.65):
        page.mouse.move(box["x"] + fx * box["width"], box["y"] + 0.5 * box["height"], steps=5)
        page.wait_for_function(
            "() => window.teleoplab.state && window.teleoplab.state.ack_seq >= window.teleoplab.seq"
        )
        hands.append(page.evaluate("() => window.teleoplab.state.hand_m"))
    assert hands[1][0] > hands[0][0] + 0.05, f"pointer moved right, hand did not: {hands}"
    rtts = page.evaluate("() => window.teleoplab.pointer_rtt_ms")
    assert rtts and min(rtts) < 200
    stop_activity(page)


def test_the_wheel_turns_the_hand_the_server_reads(console_page):
    """The page's yaw reaches the tracker: the state's hand orientation is the wheel's turn."""
    page = console_page
    page.get_by_test_id("start-free").click()
    page.wait_for_function("() => window.teleoplab.state && window.teleoplab.state.activity")
    box = page.get_by_test_id("view-canvas").bounding_box()
    page.mouse.move(box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"], steps=3)
    page.mouse.wheel(0, -100)  # one notch away: 5 degrees counterclockwise
    page.wait_for_function(
        "() => { const q = window.teleoplab.state.hand_quat_wxyz; return q && q[3] > 0.01; }"
    )
    w, x, y, z = page.evaluate("() => window.teleoplab.state.hand_quat_wxyz")
    assert (x, y) == (0.0, 0.0) and math.degrees(2 * math.atan2(z, w)) == pytest.approx(5.0)
    stop_activity(page)


def test_gripper_mode_renders_traces(console_page, console, tmp_path):
    page = console_page
    page.get_by_test_id("start-gripper").click()
    page.get_by_test_id("gripper-panel").wait_for(state="visible")
    page.wait_for_function("() => window.teleoplab.haptics !== null")
    slider = page.get_by_test_id("aperture-slider")
    slider.fill("20")
    page.wait_for_function("() => Math.abs(window.teleoplab.aperture - 0.2) < 1e-6")
    box = page.get_by_test_id("view-canvas").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.wheel(0, -300)  # scroll up: open by three notches
    page.wait_for_function("() => window.teleoplab.aperture > 0.25")
    assert int(page.get_by_test_id("aperture-value").inner_text()) > 25
    time.sleep(1.0)  # a second of traces
    traces = page.locator("[data-testid^=trace-]")
    assert traces.count() >= 3
    haptics = page.evaluate("() => window.teleoplab.haptics")
    assert haptics["type"] == "haptics" and len(haptics) > 3
    drawn = 0
    for i in range(traces.count()):
        trace = traces.nth(i)
        path = tmp_path / f"trace{i}.png"
        trace.screenshot(path=str(path))
        px = mpimg.imread(path)[..., :3]
        drawn += px.reshape(-1, 3).std(axis=0).max() > 0.02  # something other than background
    assert drawn >= 3, "the trace canvases are blank"
    stop_activity(page)
    deadline = time.monotonic() + 5
    while not list(console.out_dir.glob("*/gripper-*.mcap")) and time.monotonic() < deadline:
        time.sleep(0.1)
    (log,) = console.out_dir.glob("*/gripper-*.mcap")
    deadline = time.monotonic() + 5
    while not read_session(log).complete and time.monotonic() < deadline:
        time.sleep(0.1)
    assert read_session(log).complete
