"""A person's whole console session in a real browser: calibrate, targeting, surveys, washout,
results.

One run of the flow (module fixture `study`) feeds several checks: the page as drawn (the
pixels of screenshots and of the view canvas copied in the page), the session logs in --out
(read with the session-log reader and scored with the study's analysis), and the results
page. The protocol is shortened only through the
activities' own `start` options (fewer, shorter motions and trials, short rests), which the
test adds to the page's `start` message (in the page) as an experimenter configures a session.
"""

from __future__ import annotations

import base64
import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.image as mpimg
import numpy as np
import pytest
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import expect

from teleoplab.calibration.trajectories import WASHOUT_MOTION
from teleoplab.console.activities.washout import MIN_VIEWING_S
from teleoplab.io.sessionlog import read_session
from teleoplab.studies.targeting.metrics import score_session

from ._browser import BrowserErrors, fail_on_errors, open_page, prioritise_browser
from ._operator import Snapshot, SyntheticPerson
from ._server import start_server, stop_server

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

# A short session: one calibration motion (the wide figure-eight) seen once, one 10 s loop (the
# fit searches lags of ±3 s and wants 5 s of overlap); then a few targets per mapping.
START_OPTIONS: dict[str, dict[str, Any]] = {
    "calibration": {
        "motions": ["ch3/top-right"],
        "viewings": 1,
        "loops": 1,
        "loop_period_s": 10.0,
        "move_s": 0.5,
        "pause_s": 0.2,
        "trim_start_s": 0.5,
        "trim_end_s": 0.2,
        "min_data_s": 2.0,
    },
    # two sets of one target per mapping, so each mapping has a rest between its sets; after
    # each mapping's TLX the shortest washout 3.4.3's alignment takes (one segment of
    # MIN_VIEWING_S, one loop plus half its ramp; the quickest move to its start, no pause)
    "targeting": {"n_sets": 2, "targets_per_set": 1, "rest_s": 0.5, "trial_timeout_s": 4.0,
                  "washout_viewings": 1, "washout_loops": 1,
                  "washout_loop_period_s": MIN_VIEWING_S - 0.5 * WASHOUT_MOTION.ramp_s,
                  "washout_move_s": 0.2, "washout_pause_s": 0.0},
}  # fmt: skip
TLX_RATINGS = [35, 50, 65]  # one set of ratings per mapping, in the order they were asked
FLOW_TIMEOUT_S = 80.0  # the person's part of the targeting run: targets, surveys, washouts
# then the server scores the log and draws the figures in a worker process: machine time,
# about 8 s on a quiet machine, 30 s at a load of 7 on 2 cores
RESULTS_TIMEOUT_S = 60.0
WASHOUT_TIMEOUT_S = 30.0
REST_TIMEOUT_S = 20.0
MAX_CALIBRATION_REDOS = 2


@dataclass
class StudyRun:
    out_dir: Path
    base_url: str
    calibration_progress: list[dict[str, Any]] = field(default_factory=list)
    calibration_result: dict[str, Any] | None = None
    calibration_restarts: list[str] = field(default_factory=list)
    targeting_restarts: list[str] = field(default_factory=list)
    calibration_figure_px: int = 0
    targets_seen: list[tuple[float, float]] = field(default_factory=list)
    reached: int = 0
    tlx_answers: list[dict[str, Any]] = field(default_factory=list)
    washout_banners: list[dict[str, Any]] = field(default_factory=list)
    preference: str | None = None
    results_url: str | None = None
    results_status: int | None = None
    results_images: list[dict[str, Any]] = field(default_factory=list)
    results_html: str = ""
    idle_screenshot: Path | None = None
    target_shots: list[Path] = field(default_factory=list)
    scene: dict[str, Any] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)


# Installed before the page's own scripts, in the page (not routed through Playwright, so the
# pointer stream keeps its timing): (1) the page's `start` messages get START_OPTIONS (the
# page itself offers only what a person chooses: mapping, tracker, arm length); (2) every
# target the page is sent is noted, as a person sees each 0.25 s flash even when the test's
# polling (a look every few tens of ms, slower on a busy machine) would miss one; (3) the view
# canvas is copied (its PNG) two frames after each new target, in the page.
PAGE_HOOKS_JS = """options => {
  const Native = window.WebSocket;
  const seen = window.__e2e_targets = [];
  const views = window.__e2e_views = [];
  window.WebSocket = class extends Native {
    constructor(...args) {
      super(...args);
      this.addEventListener("message", (ev) => {
        if (typeof ev.data !== "string" || !ev.data.includes('"target_m":[')) return;
        const t = JSON.parse(ev.data).target_m, last = seen[seen.length - 1];
        if (!last || last[0] !== t[0] || last[1] !== t[1]) {
          seen.push(t);
          // (3) the view as drawn two frames later, taken in the page: a screenshot through
          // Playwright can come after the 0.25 s target has gone on a busy machine
          requestAnimationFrame(() => requestAnimationFrame(() => {
            const canvas = document.querySelector('[data-testid="view-canvas"]');
            if (canvas) views.push(canvas.toDataURL("image/png"));
          }));
        }
      });
    }
    send(data) {
      if (typeof data === "string" && data.includes('"start"')) {
        const msg = JSON.parse(data);
        if (msg.type === "start" && options[msg.activity]) {
          msg.options = Object.assign({}, msg.options || {}, options[msg.activity]);
          data = JSON.stringify(msg);
        }
      }
      return super.send(data);
    }
  };
}"""


def add_page_hooks(page: Any) -> None:
    page.add_init_script(f"({PAGE_HOOKS_JS})({json.dumps(START_OPTIONS)})")


def targets_shown(page: Any, since: int) -> list[np.ndarray]:
    """Targets the page was sent after the first `since` (robot frame, m)."""
    seen = page.evaluate("n => window.__e2e_targets.slice(n)", since)
    return [np.array(t, dtype=float) for t in seen]


def green_pixels(path: Path) -> int:
    px = mpimg.imread(path)[..., :3]
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    return int(((g > 0.5) & (g > r + 0.3) & (g > b + 0.3)).sum())


def screenshot_canvas(page: Any, path: Path) -> Path:
    page.get_by_test_id("view-canvas").screenshot(path=str(path))
    return path


def calibration_pass(person: SyntheticPerson, run: StudyRun, *, start: bool) -> Snapshot:
    """(Start a calibration and) mimic the robot until the page shows the pass's result."""
    shown = person.look().screen
    seen: set[str] = {shown["id"]} if shown else set()  # a screen of an earlier pass
    if start:
        person.click("start-calibration")

    def new_screen(snap: Snapshot) -> bool:
        return snap.kind in ("calibration_result", "calibration_progress") and (
            snap.screen["id"] not in seen
        )

    while True:
        snap = person.mimic_until(new_screen, timeout_s=30.0)
        if snap.kind == "calibration_result":
            return snap
        seen.add(snap.screen["id"])
        run.calibration_progress.append(snap.screen["data"])


def calibrate(person: SyntheticPerson, run: StudyRun, tmp: Path) -> None:
    """Calibrate as a person would, redoing a pass that a stopped robot spoilt (at most twice):
    after a dropout stop the page offers Redo (and the person clutches to resume); after an
    e-stop it says "press Stop, then start again" (done in a freshly loaded page, as the old
    result dialog would cover the pad)."""
    page, t0 = person.page, time.monotonic()
    snap = calibration_pass(person, run, start=True)
    for _ in range(MAX_CALIBRATION_REDOS):
        error = snap.screen["data"].get("error")
        if not error:
            break
        safety = (snap.state or {}).get("safety", {})
        run.calibration_restarts.append(f"{error} ({safety})")
        run.calibration_progress.clear()
        if safety.get("estop"):
            person.click("stop")
            wait_until_idle(page)
            page.reload()
            person.wait_until_driver()
            snap = calibration_pass(person, run, start=True)
        else:
            person.click("choice-redo")
            snap = calibration_pass(person, run, start=False)
    run.calibration_result = result = snap.screen["data"]
    safety = (snap.state or {}).get("safety", {})
    assert result.get("error") is None, f"calibration failed: {result['error']} (safety {safety})"
    figure = page.get_by_test_id("calibration-figure")
    figure.wait_for()
    page.wait_for_function("el => el.complete && el.naturalWidth > 0", arg=figure.element_handle())
    run.calibration_figure_px = page.evaluate(
        "el => el.naturalWidth * el.naturalHeight", figure.element_handle()
    )
    page.screenshot(path=str(tmp / "calibration_result.png"))
    person.click("choice-keep")
    wait_until_idle(page)  # keep ends the calibration run; its log is closed
    run.seconds["calibration"] = time.monotonic() - t0


def wait_until_idle(page: Any) -> None:
    expect(page.get_by_test_id("activity")).to_have_text(re.compile("none"), timeout=15_000)


def answer_screen(person: SyntheticPerson, screen: dict[str, Any], run: StudyRun) -> bool:
    """Answer what the page asks; True once the results screen is shown. A screen that goes
    while the person answers it (the run ended: an e-stop replaces it with its message) is
    left: the person looks again at what the page shows now."""
    try:
        return respond(person, screen, run)
    except PlaywrightError:
        if (person.look().screen or {}).get("id") == screen["id"]:
            raise
        return False


def respond(person: SyntheticPerson, screen: dict[str, Any], run: StudyRun) -> bool:
    page, kind = person.page, screen["kind"]
    if kind == "rest":  # Continue once enabled; a robot stopped meanwhile is resumed first
        button = page.get_by_test_id("rest-continue")
        deadline = time.monotonic() + REST_TIMEOUT_S
        while button.is_disabled(timeout=2_000) and time.monotonic() < deadline:
            person.follow_safety_hint(person.look())
            time.sleep(0.05)
        person.follow_safety_hint(person.look())
        person.press(button)
    elif kind == "tlx":
        value = TLX_RATINGS[len(run.tlx_answers) % len(TLX_RATINGS)]
        ratings = {}
        for scale in screen["data"]["scales"]:
            page.get_by_test_id(f"tlx-{scale['name']}").fill(str(value))
            ratings[scale["name"]] = value
        person.click("tlx-submit")
        run.tlx_answers.append({"mapping_label": screen["data"]["mapping_label"], **ratings})
    elif kind == "washout_progress":  # 3.3.4: mimic the robot until the banner goes
        run.washout_banners.append(screen["data"])
        t0 = time.monotonic()
        person.mimic_until(
            lambda snap: snap.screen is None or snap.screen["id"] != screen["id"],
            timeout_s=WASHOUT_TIMEOUT_S,
        )
        run.seconds["washout"] = run.seconds.get("washout", 0.0) + time.monotonic() - t0
    elif kind == "preference":
        option = page.get_by_test_id("preference-option-0")
        preference = option.get_attribute("value")
        person.press(option, check=True)
        person.click("preference-submit")
        run.preference = preference
    elif kind == "results":
        run.results_url = screen["data"]["url"]
        return True
    elif kind == "message":  # the activity tells the person something, e.g. why it ended
        text = screen["data"].get("text", "")
        person.click("screen-close")
        state = person.look().state or {}
        if state.get("activity") != "targeting":
            raise RunEndedError(f"targeting ended early: {text} ({safety_events(run)})")
    else:
        raise AssertionError(f"unexpected screen during targeting: {screen}")
    page.wait_for_function(
        "id => !window.teleoplab.screen || window.teleoplab.screen.id !== id", arg=screen["id"]
    )
    return False


class RunEndedError(AssertionError):
    """The activity ended before its results (the page said why)."""


def safety_events(run: StudyRun) -> list[tuple[float, str, Any]]:
    """The supervisor's e-stops and stops in the run's targeting log (why a run ended)."""
    kinds = ("estop", "dropout_stop", "input", "client_lost", "stop")
    events = []
    for log in sorted(run.out_dir.glob("*/targeting-*.mcap")):
        events += [(round(t, 3), k, d) for t, k, d in read_session(log).events if k in kinds]
    return events


def do_targeting(person: SyntheticPerson, run: StudyRun, tmp: Path) -> None:
    """The targeting study; an e-stopped run is started again once ("press Stop, then start
    again"), from the beginning, in a freshly loaded page."""
    try:
        targeting_run(person, run, tmp)
    except RunEndedError as exc:
        run.targeting_restarts.append(str(exc))
        wait_until_idle(person.page)
        person.page.reload()
        person.wait_until_driver()
        run.targets_seen.clear()
        run.tlx_answers.clear()
        run.washout_banners.clear()
        run.preference = None
        run.reached = 0
        run.seconds.pop("washout", None)  # the washouts of the run that counts
        targeting_run(person, run, tmp)


def targeting_run(person: SyntheticPerson, run: StudyRun, tmp: Path) -> None:
    page = person.page
    person.click("start-targeting")
    page.wait_for_function("() => (window.teleoplab.state || {}).activity === 'targeting'")
    radius_m = float(person.scene["target_radius_m"])
    deadline = time.monotonic() + FLOW_TIMEOUT_S
    t0 = time.monotonic()
    while time.monotonic() < deadline:
        snap = person.look()
        failed = [e for e in snap.errors if e.get("code") == "activity_failed"]
        assert not failed, f"the targeting activity failed on the server: {failed}"
        person.follow_safety_hint(snap)
        if snap.screen is not None:
            if answer_screen(person, snap.screen, run):
                break
            if snap.kind == "preference" and run.preference is not None:  # the person is done
                run.seconds["targeting"] = time.monotonic() - t0
                deadline = time.monotonic() + RESULTS_TIMEOUT_S
            continue
        if (snap.state or {}).get("activity") is None:  # ended, its message already closed
            ended = page.evaluate("() => window.teleoplab.ended")
            raise RunEndedError(f"targeting ended early: {ended} ({safety_events(run)})")
        new = targets_shown(page, len(run.targets_seen))
        if not new:
            time.sleep(0.03)  # holding still: the pointer's last position keeps being measured
            continue
        # a few views of a shown target: the target shows for 0.25 s, and on a busy machine a
        # shot can come after it has gone, so shots go on (at most 10) until three show it
        shown = sum(green_pixels(shot) > 0 for shot in run.target_shots)
        if shown < 3 and len(run.target_shots) < 10:
            shot = tmp / f"target{len(run.target_shots)}.png"
            run.target_shots.append(screenshot_canvas(page, shot))
        run.targets_seen += [(float(t[0]), float(t[1])) for t in new]
        person.wait_to_reach(new[-1])  # 3.3.2: hand still until the target has gone
        run.reached += person.reach(new[-1], radius_m)
    else:
        raise AssertionError(f"targeting did not reach the results in time: {run.seconds}")
    for i, url in enumerate(page.evaluate("() => window.__e2e_views")):
        shot = tmp / f"target_view{i}.png"
        shot.write_bytes(base64.b64decode(url.split(",", 1)[1]))
        run.target_shots.append(shot)
    run.seconds["results"] = time.monotonic() - t0 - run.seconds["targeting"]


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
        run.results_html = page.content()
    finally:
        context.close()
    run.errors += errors.unexpected()


@pytest.fixture(scope="module")
def study(chromium: Any, tmp_path_factory: pytest.TempPathFactory) -> StudyRun:
    tmp = tmp_path_factory.mktemp("console_study")
    # SCHED_FIFO when granted (root, as CI runs): a lab's advice for a busy machine (--help);
    # without it a starved 1 kHz loop trips its 50 ms watchdog and e-stops the robot.
    server = start_server(tmp / "out", ["--rt-priority", "50"])
    errors = BrowserErrors()
    context, page = open_page(chromium, errors)
    run = StudyRun(out_dir=tmp / "out", base_url=server.base)
    person: SyntheticPerson | None = None
    try:
        add_page_hooks(page)
        page.goto(server.url("/"))
        prioritise_browser()  # after the page's renderer exists
        person = SyntheticPerson(page)
        run.scene = person.scene
        page.wait_for_timeout(300)  # a few frames drawn
        run.idle_screenshot = screenshot_canvas(page, tmp / "idle.png")
        page.get_by_test_id("participant-id").fill("S01")  # the study needs the person's ID
        calibrate(person, run, tmp)
        do_targeting(person, run, tmp)
        check_results_page(chromium, run)
    finally:
        context.close()
        stop_server(server.proc)
        # shown with a failing test's output: what the machine made the person do
        print(f"study: {run.seconds}; calibration restarts {run.calibration_restarts}; "
              f"targeting restarts {run.targeting_restarts}; "
              f"clutches {person.clutches if person else None}")  # fmt: skip
    run.errors += errors.unexpected()
    return run


# -- the flow as the person saw it -----------------------------------------------------------
def test_flow_ran_without_browser_errors(study: StudyRun) -> None:
    fail_on_errors(BrowserErrors(messages=study.errors))
    assert study.seconds["calibration"] < 60 and study.seconds["targeting"] < FLOW_TIMEOUT_S
    assert study.seconds["results"] < RESULTS_TIMEOUT_S
    # (the washouts' length: their recordings, in the washout test below; a restarted washout
    # makes the wall clock's washout time longer than three segments on a busy machine)


def test_calibration_showed_progress_and_a_fit(study: StudyRun) -> None:
    fractions = [p["fraction"] for p in study.calibration_progress]
    assert fractions == sorted(fractions) and len(fractions) >= 1
    result = study.calibration_result
    assert result is not None and result["error"] is None, result
    assert "keep" in result["choices"]
    assert study.calibration_figure_px > 10_000  # the warped-workspace figure loaded


def test_targeting_trials_were_reached(study: StudyRun) -> None:
    opts = START_OPTIONS["targeting"]
    n_expected = 3 * opts["n_sets"] * opts["targets_per_set"]  # three mappings
    assert len(study.targets_seen) == n_expected
    assert study.reached >= n_expected - 1
    assert len(study.tlx_answers) == 3 and study.preference


def test_calibration_fit_recovers_how_the_person_mimicked(study: StudyRun) -> None:
    """The person mimicked with a similarity (_operator.MIMIC_SCALE, MIMIC_ROTATION_RAD): the
    similarity model's held-out error is within the pointer's jitter."""
    (kept,) = study.out_dir.glob("*/calibration.json")
    doc = json.loads(kept.read_text())
    report = json.loads((kept.parent / doc["report"]).read_text())
    errors_m = report["heldout_error_m"]
    # a similarity fits it to within the pointer's jitter, and far better than Cartesian scaling
    assert errors_m["similarity"] < min(0.02, 0.5 * errors_m["cartesian"]), errors_m
    (prep,) = report["preprocessing"]
    assert 0.0 <= prep["lag_s"] < 0.5  # the person lags the robot by a look and a move
    assert (kept.parent / doc["individual_vs"]).exists()


# -- the logs --------------------------------------------------------------------------------
def session_logs(study: StudyRun, activity: str) -> list[Path]:
    return sorted(study.out_dir.glob(f"*/{activity}-*.mcap"))


def test_targeting_log_has_the_targeting_layout_and_scores(study: StudyRun) -> None:
    log = session_logs(study, "targeting")[-1]  # the run that reached the results
    session = read_session(log)
    assert session.complete
    for name in ("hand", "robot_command", "robot_hand", "robot_desired"):
        assert name in session.streams and len(session.streams[name].t_s) > 100, name
    assert session.streams["hand"].frame == "shoulder"
    kinds = [kind for _, kind, _ in session.events]
    shown = [data for _, kind, data in session.events if kind == "target_shown"]
    assert len(shown) == len(study.targets_seen)
    for data, seen in zip(shown, study.targets_seen, strict=True):
        assert np.allclose([data["x_m"], data["y_m"]], seen, atol=1e-5)  # state rounds to 10 µm
    for kind in ("trial_end", "set_end", "mapping_start", "mapping_end", "survey_tlx"):
        assert kind in kinds, kind
    assert kinds.count("survey_tlx") == 3 and kinds.count("survey_preference") == 1
    order = session.metadata["mapping_order"]
    assert sorted(order) == ["cartesian", "individual_vs", "population_vs"]
    assert [d["mapping"] for d in shown] == [m for m in order for _ in range(len(shown) // 3)]

    trials = score_session(session)
    assert len(trials) == len(shown)
    scored = trials[trials["error"].fillna("") == ""]  # "" when a trial was scored
    reasons = trials.loc[trials["error"].fillna("") != "", "error"].tolist()
    assert len(scored) >= 1, reasons  # the layout is the study's: its analysis scores it
    assert all(isinstance(r, str) and len(r) > 10 for r in reasons)  # refusals say why
    # Frames agree (target, robot and hand streams): a reach ends on its target. The synthetic
    # person may stop short on a clutch at the pad's edge, which ends its trial (stillness).
    assert float(np.nanmin(scored["final_distance_error_m"])) < 0.05


def dropped_trials(session: Any) -> set[int]:
    """Trials in which the supervisor logged the page's samples late or missing (a dropout:
    the page went silent on a busy machine), so their hand stream may have a gap."""
    shown = {d["index"]: t for t, k, d in session.events if k == "target_shown"}
    ended = {d["index"]: t for t, k, d in session.events if k == "trial_end"}
    drops = [t for t, k, _ in session.events if k in ("dropout_hold", "dropout_stop")]
    return {i for i, t0 in shown.items() if any(t0 <= t <= ended.get(i, np.inf) for t in drops)}


def test_most_targeting_trials_score(study: StudyRun) -> None:
    """The person holds still until each target has gone, then reaches and holds (3.3.2), so
    the study's analysis scores its trials (3.4.1: a still hand before and after the reach).
    All but one must score; a trial whose hand stream has a gap where the page went silent
    (a logged dropout: the machine, not the person) is refused for that gap, rightly, and
    is not counted against the person."""
    log = session_logs(study, "targeting")[-1]
    session = read_session(log)
    trials = score_session(session)
    refused = trials[trials["error"].fillna("") != ""]
    reasons = [f"trial {r.index} ({r.mapping}): {r.error}" for r in refused.itertuples()]
    dropped = dropped_trials(session)
    machine = [i for i, e in zip(refused["index"], refused["error"], strict=True)
               if i in dropped and "gap" in e]  # fmt: skip
    assert len(refused) - len(machine) <= 1, (
        "\n".join(reasons) + f"\nsafety events: {safety_events(study)}"
    )
    assert len(trials) - len(refused) >= len(trials) // 2, reasons  # a run, not a wreck


def test_calibration_log_is_complete(study: StudyRun) -> None:
    logs = session_logs(study, "calibration")  # one per run; an e-stop restarts the run
    assert all(read_session(log).complete for log in logs)
    kinds = [kind for _, kind, _ in read_session(logs[-1]).events]
    assert "calibration_fit" in kinds and "calibration_kept" in kinds


def washout_logs(study: StudyRun) -> tuple[Path, list[Path]]:
    """The targeting log that reached the results and its washout recordings (3.3.4)."""
    log = session_logs(study, "targeting")[-1]
    run = log.stem.removeprefix("targeting-")
    return log, sorted(log.parent.glob(f"washout-{run}-*.mcap"))


def test_a_washout_followed_each_mappings_surveys_and_was_recorded(study: StudyRun) -> None:
    from teleoplab.analysis.washout import washout_recording
    from teleoplab.calibration.preprocess import TRIM_WASHOUT, preprocess
    from teleoplab.calibration.recording import read_recording

    # a washout the robot stopped in (a dropout: the page went silent on a busy machine)
    # starts again, with its banner shown again: one label per washout, once restarts are
    # folded, and one restart per washout_spoilt in the log
    starts = [b["mapping_label"] for b in study.washout_banners if b.get("note") is None]
    labels = [label for i, label in enumerate(starts) if i == 0 or starts[i - 1] != label]
    assert labels == ["mapping 1", "mapping 2", "mapping 3"], study.washout_banners
    log, files = washout_logs(study)
    session = read_session(log)
    kinds = [kind for _, kind, _ in session.events]
    assert kinds.count("washout_end") == 3 and kinds.count("washout_saved") == 3
    assert len(starts) - len(labels) == kinds.count("washout_spoilt"), study.washout_banners
    order = session.metadata["mapping_order"]
    assert [f.name for f in files] == [f"{log.stem.replace('targeting', 'washout')}-{m}-1.mcap"
                                       for m in (1, 2, 3)]  # fmt: skip
    for path, tested in zip(files, order, strict=True):
        rec = read_recording(path)
        assert rec.metadata.protocol == "washout-ch3"
        assert rec.metadata.extra["tested_before"] == tested
        assert 0.0 <= preprocess(rec, trim=TRIM_WASHOUT).report.lag_s < 0.5  # a look, a move
        assert len(washout_recording(rec).human_xy_m) > 500  # 3.4.3's alignment takes it
        span_s = float(rec.robot.t_s[-1] - rec.robot.t_s[0])  # START_OPTIONS' one 8 s segment
        assert span_s < 2 * MIN_VIEWING_S, span_s  # (the protocol's own: a minute each)


def test_the_results_page_shows_the_washout(study: StudyRun) -> None:
    """3.4.3 / Fig. 3.12 for this person: the person mimicked as they did to calibrate, so
    their individual fit maps the washout closest to the robot (3.5.5). (`teleoplab study
    targeting --logs` on a console session's logs: tests/console/flows/test_flow_targeting.py.)"""
    assert "data-testid='washout-table'" in study.results_html.replace('"', "'")
    assert any("fig3_12_washout" in img["src"] and img["w"] > 0 for img in study.results_images)
    results = json.loads(
        (study.out_dir.joinpath(*Path(study.results_url).parts[2:-1]) / "results.json").read_text()
    )
    for tested, by in results["washout"]["mean_distance_m"].items():
        assert min(by, key=by.get) == "individual_vs", (tested, by)


# -- the results page and the view -----------------------------------------------------------
def test_results_page_has_figures(study: StudyRun) -> None:
    assert study.results_status == 200
    loaded = [img for img in study.results_images if img["w"] > 0]
    assert len(loaded) >= 2, study.results_images


def rgb(path: Path) -> np.ndarray:
    image = mpimg.imread(path)  # PNG: floats in 0..1
    return image[..., :3]


def test_view_is_black_with_green_target(study: StudyRun) -> None:
    assert study.target_shots
    best = max(study.target_shots, key=green_pixels)
    px = rgb(best)
    dark = (px.max(axis=2) < 0.08).mean()
    assert dark > 0.6, f"only {dark:.0%} of the view is black"
    # one disc of the target's radius at the view's scale (scene.view_m fitted in the canvas)
    x0, x1, y0, y1 = study.scene["view_m"]
    px_per_m = min(px.shape[1] / (x1 - x0), px.shape[0] / (y1 - y0))
    radius_px = study.scene["target_radius_m"] * px_per_m
    disc_px = np.pi * radius_px**2
    assert 0.5 * disc_px < green_pixels(best) < 2 * disc_px, (green_pixels(best), disc_px)
    idle = rgb(study.idle_screenshot)
    assert (idle.max(axis=2) < 0.08).mean() > 0.6
    assert (idle.max(axis=2) > 0.3).sum() > 100, "the arm is not drawn"
