"""The two views, the sessions index and every screen's accessibility, in Chromium (issue 23).

One short targeting study (two mappings, two targets each, no washout: a `--protocol` file)
is run from the experimenter's console with the participant's view in another window: the
participant's hand drives, the participant answers the surveys there, and sees nothing that
names a condition. axe-core (shipped by axe-playwright-python, injected into the page) checks
each screen on the way (console, participant view, TLX and preference surveys, the results
dialog and page, the sessions index, a folder page): no serious or critical violation.
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

import pytest
from playwright.sync_api import expect

from teleoplab.io.sessionlog import read_session
from teleoplab.studies.targeting.mapping_order import ORDERS

from ._browser import fail_on_errors, open_page, prioritise_browser

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

PROTOCOL = {
    "targeting": {
        "n_sets": 1,
        "targets_per_set": 2,
        "trial_timeout_s": 2.0,
        "rest_s": 0.0,
        "mappings": ["cartesian", "population_vs"],
        "washout": False,
    }
}
CONDITION_NAMES = re.compile(r"cartesian|population|individual", re.IGNORECASE)
SERIOUS = ("serious", "critical")
STUDY_TIMEOUT_S = 240.0


def serious_violations(page) -> list[str]:
    """axe-core's serious and critical violations of what the page shows now."""
    from axe_playwright_python.sync_playwright import Axe

    results = Axe().run(page)
    return [
        f"{v['id']} ({v['impact']}): {v['help']} at {[n['target'] for n in v['nodes']][:3]}"
        for v in results.response["violations"]
        if v["impact"] in SERIOUS
    ]


def assert_accessible(page, what: str) -> None:
    found = serious_violations(page)
    assert not found, f"{what}: " + "; ".join(found)


def move_hand(page, k: int) -> None:
    box = page.get_by_test_id("view-canvas").bounding_box()
    fx = 0.45 + 0.01 * abs(k % 8 - 4)
    page.mouse.move(box["x"] + fx * box["width"], box["y"] + 0.55 * box["height"], steps=4)


def test_two_views_run_a_participant_and_every_screen_passes_axe(
    start_console, page, chromium, browser_errors, tmp_path: Path
):
    protocol = tmp_path / "protocol.json"
    protocol.write_text(json.dumps(PROTOCOL))
    server = start_console("--protocol", str(protocol))
    console = page
    console.goto(server.url("/"))
    console.wait_for_function("() => window.teleoplab && window.teleoplab.role === 'driver'")
    assert_accessible(console, "the console, idle")

    context, person = open_page(chromium, browser_errors)
    try:
        person.goto(server.url("/participant"))
        person.wait_for_function(
            "() => window.teleoplab && window.teleoplab.role === 'participant'"
        )
        prioritise_browser()
        expect(person.get_by_test_id("instruction")).to_contain_text("experimenter will start")
        assert_accessible(person, "the participant view, idle")
        console.reload()
        console.wait_for_function("() => window.teleoplab && window.teleoplab.role === 'driver'")
        expect(console.get_by_test_id("participant-view")).to_have_text("open")

        console.get_by_test_id("participant-id").fill("P01")
        console.get_by_test_id("start-targeting").click()
        seen: dict[str, str] = {}
        deadline, k = time.monotonic() + STUDY_TIMEOUT_S, 0
        while time.monotonic() < deadline:
            move_hand(person, k)
            k += 1
            text = person.locator("body").inner_text()
            assert not CONDITION_NAMES.search(text), text  # blind: no condition's name
            state = person.evaluate("() => window.teleoplab.state || {}")
            phase = state.get("phase")
            stopped = (state.get("safety") or {}).get("state") == "STOPPED"
            if stopped and not state.get("waiting_for_hand") and not state.get("paused"):
                person.keyboard.down("c")  # a starved page dropped out: clutch, as it says
                person.wait_for_timeout(60)
                person.keyboard.up("c")
            if phase == "targeting":
                seen["instruction"] = person.get_by_test_id("instruction").inner_text()
            screen = person.evaluate("() => window.teleoplab.screen")
            kind = (screen or {}).get("kind")
            if kind == "tlx" and screen["id"] not in seen:
                seen[screen["id"]] = kind
                if len(seen) == 2:
                    assert_accessible(person, "the TLX survey")
                for slider in person.locator("[data-testid^=tlx-][type=range]").all():
                    slider.fill("40")
                person.get_by_test_id("tlx-submit").click()
                console.wait_for_function(  # answered there: the console's copy closes
                    "id => !window.teleoplab.screen || window.teleoplab.screen.id !== id",
                    arg=screen["id"],
                    timeout=30_000,
                )
            elif kind == "preference":
                assert_accessible(person, "the preference survey")
                person.get_by_test_id("preference-option-1").check()
                person.get_by_test_id("preference-submit").click()
                break
        else:
            raise AssertionError(f"the study did not reach the preference question: {seen}")
        assert "green disc" in seen["instruction"]
        console.wait_for_function(
            "() => window.teleoplab.screen && window.teleoplab.screen.kind === 'results'",
            timeout=120_000,
        )
        expect(person.get_by_test_id("instruction")).to_contain_text("Thank you")
        assert person.evaluate("() => window.teleoplab.screen") is None  # no results for them
        assert not CONDITION_NAMES.search(person.locator("body").inner_text())
    finally:
        context.close()
    fail_on_errors(browser_errors)

    assert_accessible(console, "the results dialog")
    results_url = console.get_by_test_id("results-link").get_attribute("href")
    console.get_by_test_id("screen-close").click()
    console.goto(results_url)
    assert_accessible(console, "the results page")

    console.goto(server.url("/sessions"))
    expect(console.get_by_role("heading", name="P01")).to_be_visible()
    assert console.get_by_role("link", name="targeting-1.mcap").count() == 1
    assert console.locator("a[href$='/targeting-1/results/index.html']").count() == 1
    assert console.locator("a[href$='.png']").count() >= 1
    assert console.locator("a[href$='.csv']").count() >= 1
    assert_accessible(console, "the sessions index")
    answer = console.goto(server.url("/files/P01/"))
    assert answer is not None and answer.status == 200
    expect(console.get_by_role("link", name="targeting-1.mcap")).to_be_visible()
    assert_accessible(console, "a folder page")

    (log,) = server.out_dir.glob("P01/targeting-*.mcap")
    meta = read_session(log).metadata
    assert meta["subject"] == "P01" and meta["subject_index"] == 0
    two = PROTOCOL["targeting"]["mappings"]
    assert meta["mapping_order"] == [m for m in ORDERS[0] if m in two]


@pytest.mark.parametrize("size", [(800, 600), (390, 844)], ids=["800x600", "phone"])
def test_small_screens_keep_estop_in_sight_and_pass_axe(console_page, size):
    """Case 8: at 800x600 the panel stays beside the view; at phone width the E-STOP is in
    the top bar, on screen, and the idle text does not point at a panel that is elsewhere."""
    page = console_page
    page.set_viewport_size({"width": size[0], "height": size[1]})
    page.wait_for_timeout(200)
    estops = [page.get_by_test_id("estop"), page.get_by_test_id("estop-compact")]
    visible = [b for b in estops if b.is_visible()]
    assert visible, "no E-STOP is shown"
    box = visible[0].bounding_box()
    assert box is not None and box["y"] + box["height"] <= size[1], box
    if size[0] >= 800:
        view = page.get_by_test_id("view-canvas").bounding_box()
        panel = page.locator("aside.panel").bounding_box()
        assert view is not None and panel is not None and panel["x"] >= view["x"] + view["width"]
    assert_accessible(page, f"the console at {size[0]}x{size[1]}")
