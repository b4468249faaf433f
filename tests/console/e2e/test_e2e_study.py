"""A person's whole console session in a real browser: calibrate, targeting, surveys, results.

One run of the flow (module fixture `study`) feeds several checks: the page as drawn (a
screenshot's pixels), the session logs in --out (read with the session-log reader and scored
with the study's analysis), and the results page. The protocol is shortened only through the
activities' own `start` options (fewer, shorter motions and trials, short rests), which the
test adds to the page's `start` message the way an experimenter would configure a session.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.image as mpimg
import numpy as np
import pytest

from teleoplab.analysis.targeting_trials import score_session
from teleoplab.io.sessionlog import read_session

from ._browser import BrowserErrors, fail_on_errors, open_page
from ._operator import Snapshot, SyntheticPerson
from ._server import start_server, stop_server

pytestmark = pytest.mark.e2e
# TEMPORARY until the console server lands on main (then this line goes).
pytest.importorskip("teleoplab.console.server", reason="the console server is not on main yet")

# A short session: two calibration motions seen once, one loop of 4 s each; then a few targets.
START_OPTIONS: dict[str, dict[str, Any]] = {
    "calibration": {
        "motions": ["ch3/top-right", "ch3/bottom-left"],
        "viewings": 1,
        "loops": 1,
        "loop_period_s": 4.0,
        "move_s": 0.5,
        "pause_s": 0.2,
        "trim_start_s": 0.5,
        "trim_end_s": 0.2,
        "min_data_s": 2.0,
    },
    "targeting": {"n_sets": 1, "targets_per_set": 2, "rest_s": 1.0, "trial_timeout_s": 4.0},
}
TLX_RATINGS = [35, 50, 65]  # one set of ratings per mapping, in the order they were asked
FLOW_TIMEOUT_S = 40.0


@dataclass
class StudyRun:
    out_dir: Path
    base_url: str
    calibration_progress: list[dict[str, Any]] = field(default_factory=list)
    calibration_result: dict[str, Any] | None = None
    calibration_figure_px: int = 0
    targets_seen: list[tuple[float, float]] = field(default_factory=list)
    reached: int = 0
    tlx_answers: list[dict[str, Any]] = field(default_factory=list)
    preference: str | None = None
    results_url: str | None = None
    results_status: int | None = None
    results_images: list[dict[str, Any]] = field(default_factory=list)
    idle_screenshot: Path | None = None
    target_screenshot: Path | None = None
    errors: list[str] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)


def add_start_options(page: Any) -> None:
    """Route the page's WebSocket through Playwright, adding START_OPTIONS to `start`."""

    def handler(route: Any) -> None:
        server = route.connect_to_server()

        def from_page(message: str | bytes) -> None:
            if isinstance(message, str):
                msg = json.loads(message)
                if msg.get("type") == "start" and msg.get("activity") in START_OPTIONS:
                    msg["options"] = {**msg.get("options", {}), **START_OPTIONS[msg["activity"]]}
                    message = json.dumps(msg)
            server.send(message)

        route.on_message(from_page)

    page.route_web_socket("**/ws*", handler)


def visible_target(state: dict[str, Any] | None) -> np.ndarray | None:
    """The target the page shows now (robot frame, m), or None while none is shown."""
    target = (state or {}).get("target_m")  # what the page draws (static/view.js)
    if not target:
        return None
    return np.array(target, dtype=float)


def screenshot_canvas(page: Any, path: Path) -> Path:
    page.get_by_test_id("view-canvas").screenshot(path=str(path))
    return path


def calibrate(person: SyntheticPerson, run: StudyRun) -> None:
    page = person.page
    person.click("start-calibration")
    t0, seen = time.monotonic(), set()

    def new_screen(snap: Snapshot) -> bool:
        return snap.kind == "calibration_result" or (
            snap.kind == "calibration_progress" and snap.screen["id"] not in seen
        )

    while True:
        snap = person.mimic_until(new_screen, timeout_s=30.0)
        if snap.kind == "calibration_result":
            break
        seen.add(snap.screen["id"])
        run.calibration_progress.append(snap.screen["data"])
    run.calibration_result = snap.screen["data"]
    figure = page.get_by_test_id("calibration-figure")
    figure.wait_for()
    run.calibration_figure_px = page.evaluate(
        "el => el.complete ? el.naturalWidth * el.naturalHeight : 0", figure.element_handle()
    )
    run.seconds["calibration"] = time.monotonic() - t0
    person.click("choice-keep")


def answer_screen(person: SyntheticPerson, screen: dict[str, Any], run: StudyRun) -> bool:
    """Answer what the page asks; True once the results screen is shown."""
    page, kind = person.page, screen["kind"]
    if kind == "rest":
        button = page.get_by_test_id("rest-continue")
        page.wait_for_function(
            "el => !el.disabled", arg=button.element_handle(), timeout=20_000, polling=50
        )
        button.click()
    elif kind == "tlx":
        value = TLX_RATINGS[len(run.tlx_answers) % len(TLX_RATINGS)]
        ratings = {}
        for scale in screen["data"]["scales"]:
            page.get_by_test_id(f"tlx-{scale['name']}").fill(str(value))
            ratings[scale["name"]] = value
        run.tlx_answers.append({"mapping_label": screen["data"]["mapping_label"], **ratings})
        person.click("tlx-submit")
    elif kind == "preference":
        option = page.get_by_test_id("preference-option-0")
        run.preference = option.get_attribute("value")
        option.check()
        person.click("preference-submit")
    elif kind == "results":
        run.results_url = screen["data"]["url"]
        return True
    elif kind == "message":
        person.click("screen-close")
    else:
        raise AssertionError(f"unexpected screen during targeting: {screen}")
    page.wait_for_function(
        "id => !window.teleoplab.screen || window.teleoplab.screen.id !== id", arg=screen["id"]
    )
    return False


def do_targeting(person: SyntheticPerson, run: StudyRun, tmp: Path) -> None:
    page = person.page
    person.click("start-targeting")
    radius_m = float(person.scene["target_radius_m"])
    deadline = time.monotonic() + FLOW_TIMEOUT_S
    t0, last = time.monotonic(), None
    while time.monotonic() < deadline:
        snap = person.look()
        if snap.screen is not None:
            if answer_screen(person, snap.screen, run):
                break
            continue
        target = visible_target(snap.state)
        if target is None or (last is not None and np.allclose(target, last)):
            time.sleep(0.01)  # holding still: the pointer's last position keeps being measured
            continue
        last = target
        run.targets_seen.append((float(target[0]), float(target[1])))
        if run.target_screenshot is None:
            run.target_screenshot = screenshot_canvas(page, tmp / "target.png")
        run.reached += person.reach(target, radius_m)
    else:
        raise AssertionError(f"targeting did not reach the results within {FLOW_TIMEOUT_S} s")
    run.seconds["targeting"] = time.monotonic() - t0


def check_results_page(browser: Any, run: StudyRun) -> None:
    errors = BrowserErrors()
    context, page = open_page(browser, errors)
    try:
        response = page.goto(run.base_url + run.results_url)
        run.results_status = response.status if response else None
        page.wait_for_load_state("load")
        run.results_images = page.evaluate(
            "() => [...document.images].map(i => ({src: i.src, w: i.naturalWidth}))"
        )
    finally:
        context.close()
    run.errors += errors.unexpected()


@pytest.fixture(scope="module")
def study(chromium: Any, tmp_path_factory: pytest.TempPathFactory) -> StudyRun:
    tmp = tmp_path_factory.mktemp("console_study")
    server = start_server(tmp / "out", [])
    errors = BrowserErrors()
    context, page = open_page(chromium, errors)
    run = StudyRun(out_dir=tmp / "out", base_url=server.base)
    try:
        add_start_options(page)
        page.goto(server.url("/"))
        person = SyntheticPerson(page)
        page.wait_for_timeout(300)  # a few frames drawn
        run.idle_screenshot = screenshot_canvas(page, tmp / "idle.png")
        calibrate(person, run)
        do_targeting(person, run, tmp)
        check_results_page(chromium, run)
    finally:
        context.close()
        stop_server(server.proc)
    run.errors += errors.unexpected()
    return run


# -- the flow as the person saw it -----------------------------------------------------------
def test_flow_ran_without_browser_errors(study: StudyRun) -> None:
    fail_on_errors(BrowserErrors(messages=study.errors))
    assert study.seconds["calibration"] < 30 and study.seconds["targeting"] < FLOW_TIMEOUT_S


def test_calibration_showed_progress_and_a_fit(study: StudyRun) -> None:
    fractions = [p["fraction"] for p in study.calibration_progress]
    assert fractions == sorted(fractions) and len(fractions) >= 2
    result = study.calibration_result
    assert result is not None and result["error"] is None, result
    assert result["choices"] == ["keep", "redo"]
    assert study.calibration_figure_px > 10_000  # the warped-workspace figure loaded


def test_targeting_trials_were_reached(study: StudyRun) -> None:
    n_expected = 3 * START_OPTIONS["targeting"]["targets_per_set"]  # three mappings
    assert len(study.targets_seen) == n_expected
    assert study.reached >= n_expected - 1
    assert len(study.tlx_answers) == 3 and study.preference


# -- the logs --------------------------------------------------------------------------------
def session_logs(study: StudyRun, activity: str) -> list[Path]:
    return sorted(study.out_dir.glob(f"*/{activity}-*.mcap"))


def test_targeting_log_has_the_targeting_layout_and_scores(study: StudyRun) -> None:
    (log,) = session_logs(study, "targeting")
    session = read_session(log)
    assert session.complete
    for name in ("hand", "robot_command", "robot_hand", "robot_desired"):
        assert name in session.streams and len(session.streams[name].t_s) > 100, name
    assert session.streams["hand"].frame == "shoulder"
    kinds = [kind for _, kind, _ in session.events]
    shown = [data for _, kind, data in session.events if kind == "target_shown"]
    assert len(shown) == len(study.targets_seen)
    for data, seen in zip(shown, study.targets_seen, strict=True):
        assert np.allclose([data["x_m"], data["y_m"]], seen, atol=1e-6)
    for kind in ("trial_end", "set_end", "mapping_start", "mapping_end", "survey_tlx"):
        assert kind in kinds, kind
    assert kinds.count("survey_tlx") == 3 and kinds.count("survey_preference") == 1
    order = session.metadata["mapping_order"]
    assert sorted(order) == ["cartesian", "individual_vs", "population_vs"]
    assert [d["mapping"] for d in shown] == [m for m in order for _ in range(len(shown) // 3)]

    trials = score_session(session)
    assert len(trials) == len(shown)
    scored = trials[trials["error"].isna()] if "error" in trials else trials
    assert len(scored) >= len(shown) - 1
    assert float(np.nanmedian(scored["final_distance_error_m"])) < 0.05


def test_calibration_log_is_complete(study: StudyRun) -> None:
    (log,) = session_logs(study, "calibration")
    session = read_session(log)
    assert session.complete
    kinds = [kind for _, kind, _ in session.events]
    assert "calibration_fit" in kinds and "calibration_kept" in kinds


# -- the results page and the view -----------------------------------------------------------
def test_results_page_has_figures(study: StudyRun) -> None:
    assert study.results_status == 200
    loaded = [img for img in study.results_images if img["w"] > 0]
    assert len(loaded) >= 2, study.results_images


def rgb(path: Path) -> np.ndarray:
    image = mpimg.imread(path)  # PNG: floats in 0..1
    return image[..., :3]


def test_view_is_black_with_green_target(study: StudyRun) -> None:
    assert study.target_screenshot is not None
    px = rgb(study.target_screenshot)
    dark = (px.max(axis=2) < 0.08).mean()
    green = (px[..., 1] > 0.5) & (px[..., 0] < 0.35) & (px[..., 2] < 0.35)
    assert dark > 0.6, f"only {dark:.0%} of the view is black"
    assert green.sum() > 30, "no green target pixels"
    idle = rgb(study.idle_screenshot)
    assert (idle.max(axis=2) < 0.08).mean() > 0.6
    assert (idle.max(axis=2) > 0.3).sum() > 100, "the arm is not drawn"
