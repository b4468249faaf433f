"""Issue 23's numbered cases in Chromium: the robot picks up when the hand arrives (1), an
e-stop pauses with its cause and resumes (2), a reload warns and resumes (4), the second tab
and the idle controls (8). Each drives the real page against a real `teleoplab console`."""

from __future__ import annotations

import re
import time

import pytest
from playwright.sync_api import expect

from teleoplab.io.sessionlog import read_session

from ._browser import prioritise_browser

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

STATE = "(window.teleoplab.state || {})"


def hand_over_view(page, fx: float = 0.5, fy: float = 0.5, steps: int = 8) -> None:
    box = page.get_by_test_id("view-canvas").bounding_box()
    page.mouse.move(box["x"] + fx * box["width"], box["y"] + fy * box["height"], steps=steps)


def wait_state(page, condition: str, timeout_ms: int = 15_000) -> dict:
    check = f"() => {{ const s = {STATE}; return {condition}; }}"
    try:
        page.wait_for_function(check, timeout=timeout_ms)
    except Exception as exc:  # say what the page had instead
        raise AssertionError(f"{condition}: {page.evaluate(f'() => {STATE}')}") from exc
    return page.evaluate(f"() => {STATE}")


def wait_moving(page, condition: str, timeout_s: float = 20.0) -> dict:
    """Wait for ``condition`` while the hand keeps moving over the view, as a person's does
    (a held pointer on a starved machine may drop out: another subject, see test_e2e_study)."""
    check = f"() => {{ const s = {STATE}; return Boolean({condition}); }}"
    deadline, k = time.monotonic() + timeout_s, 0
    while time.monotonic() < deadline:
        hand_over_view(page, 0.45 + 0.01 * abs(k % 8 - 4), 0.5, steps=4)  # small, smooth
        k += 1
        if page.evaluate(check):
            return page.evaluate(f"() => {STATE}")
    raise AssertionError(f"{condition}: {page.evaluate(f'() => {STATE}')}")


def stop_run(page) -> None:
    page.get_by_test_id("stop").click()
    expect(page.get_by_test_id("activity")).to_have_text(re.compile("none"), timeout=15_000)


def log_of(console, name: str):
    logs = sorted(console.out_dir.glob(f"*/{name}-*.mcap"), key=lambda p: p.stat().st_mtime)
    deadline = time.monotonic() + 10
    while not read_session(logs[-1]).complete and time.monotonic() < deadline:
        time.sleep(0.1)
    return logs[-1], read_session(logs[-1])


@pytest.mark.parametrize("activity", ["free", "gripper"])
def test_case1_the_robot_picks_up_when_the_hand_arrives(console_page, console, activity):
    """The pointer reaches the view seconds after the click: no 'hold and release Clutch'."""
    page = console_page
    prioritise_browser()
    page.get_by_test_id(f"start-{activity}").click()  # the pointer is on the button, not the view
    waiting = wait_state(page, "s.activity && s.safety.state === 'STOPPED' && s.waiting_for_hand")
    hint = page.get_by_test_id("safety-hint")
    expect(hint).to_contain_text("Waiting for the hand")
    expect(hint).to_contain_text("No clutch is needed")
    page.wait_for_timeout(1500)  # as in the issue: the hand comes ~1.5 s after the click
    hand_over_view(page, 0.4, steps=20)
    # picked up (the runner saw the supervisor RUNNING on the hand's samples); a later
    # dropout of a starved page may stop it again, which is not this test's subject
    wait_state(page, "s.activity && !s.waiting_for_hand")
    assert waiting["paused"] is None
    stop_run(page)
    _, session = log_of(console, activity)
    kinds = [k for _, k, _ in session.events]
    restart = kinds.index("supervisor_restart")
    inputs = [d.get("input") for _, k, d in session.events[:restart] if k == "input"]
    assert "clutch" not in inputs  # no clutch was needed


def test_case2_an_estop_says_why_and_the_run_resumes(console_page, console):
    """E-STOP pauses the run (never 'done'): the cause and what to do are on the page, and
    Resume goes on in the same run and log."""
    page = console_page
    prioritise_browser()
    page.get_by_test_id("start-free").click()
    wait_moving(page, "s.activity && !s.waiting_for_hand")  # the hand has the robot
    page.get_by_test_id("estop").click()
    paused = wait_state(page, "s.paused !== null && s.paused !== undefined")
    assert paused["paused"]["reason"] == "operator"
    hint = page.get_by_test_id("safety-hint")
    expect(hint).to_contain_text("E-STOP button")
    expect(hint).to_contain_text("Press Resume the run")
    assert "done" not in hint.inner_text()
    assert page.get_by_test_id("activity").inner_text() == "free"  # still running, paused
    resume = page.get_by_test_id("resume")
    expect(resume).to_be_enabled()
    resume.click()
    wait_moving(page, "s.activity && !s.paused && !s.waiting_for_hand")
    expect(resume).to_be_disabled()
    stop_run(page)
    path, session = log_of(console, "free")
    kinds = [k for _, k, _ in session.events]
    assert kinds.index("paused") < kinds.index("run_resumed")
    ended = page.get_by_test_id("activity-ended").inner_text()
    assert "stopped with the Stop button" in ended and path.name in page.evaluate(
        "() => window.teleoplab.ended.log_url"
    )


def test_case4_a_reload_warns_then_the_run_resumes_in_the_same_log(console_page, console):
    """Reload mid-run: 'leave page?' first; the run pauses (the robot stopped), the reloaded
    page sees it paused, Resume goes on, and it is one log: nothing renumbered."""
    page = console_page
    prioritise_browser()
    before = {p.name for p in console.out_dir.glob("*/free-*.mcap")}
    page.get_by_test_id("start-free").click()
    wait_moving(page, "s.activity && !s.waiting_for_hand")  # the hand has the robot
    dialogs = []

    def on_dialog(dialog) -> None:
        dialogs.append(dialog.type)
        dialog.accept()  # "leave": the experimenter reloads anyway

    page.on("dialog", on_dialog)
    page.reload()
    assert dialogs == ["beforeunload"]
    page.wait_for_function("() => window.teleoplab && window.teleoplab.role === 'driver'")
    paused = wait_state(page, "s.paused && s.paused.reason === 'client_lost'")
    assert paused["activity"] == "free"
    expect(page.get_by_test_id("safety-hint")).to_contain_text("closed or reloaded")
    page.get_by_test_id("resume").click()
    wait_moving(page, "s.activity && !s.paused && !s.waiting_for_hand")
    page.remove_listener("dialog", on_dialog)
    stop_run(page)
    after = {p.name for p in console.out_dir.glob("*/free-*.mcap")}
    assert len(after - before) == 1  # one run, one log
    _, session = log_of(console, "free")
    kinds = [k for _, k, _ in session.events]
    assert kinds.index("client_lost") < kinds.index("client_returned") < kinds.index("run_resumed")


def test_case8_a_second_tab_views_quietly_and_takes_over(console_page, console, chromium):
    """The second tab is a viewer with no red error, and drives once the first closes; Stop
    cannot be pressed with nothing running."""
    page = console_page
    expect(page.get_by_test_id("stop")).to_be_disabled()
    second = page.context.new_page()
    second.goto(console.url("/"))
    second.wait_for_function("() => window.teleoplab && window.teleoplab.connected")
    assert second.evaluate("() => window.teleoplab.role") == "viewer"
    expect(second.get_by_test_id("error-banner")).to_be_hidden()
    expect(second.get_by_test_id("role")).to_contain_text("viewer")
    page.close()
    second.wait_for_function("() => window.teleoplab.role === 'driver'")
    expect(second.get_by_test_id("start-free")).to_be_enabled()
    expect(second.get_by_test_id("stop")).to_be_disabled()
    second.close()
