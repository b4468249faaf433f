"""The console targeting: a person reaches under each mapping; the log scores; results appear."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from flows_support import (
    ReachingPointer,
    Similarity,
    TargetingPerson,
    context,
    individual_similarity,
    run_activity,
)
from typer.testing import CliRunner

from teleoplab.calibration.preprocess import TRIM_WASHOUT, preprocess
from teleoplab.calibration.recording import read_recording
from teleoplab.cli import app
from teleoplab.console.activities.targeting import TargetingActivity
from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import read_session
from teleoplab.studies.targeting.mapping_order import order_for_subject
from teleoplab.studies.targeting.metrics import score_session
from teleoplab.studies.targeting.surveys import TLX_SCALES

SHORT = {"n_sets": 2, "targets_per_set": 2, "rest_s": 0.5, "trial_timeout_s": 4.0,
         "subject_index": 4, "subject": "p02"}  # fmt: skip
# the shortest washout 3.4.3's alignment takes: one 8 s segment (3.3.4: two of a minute)
SHORT_WASHOUT = {"washout_viewings": 1, "washout_loops": 1, "washout_loop_period_s": 7.6,
                 "washout_move_s": 0.3, "washout_pause_s": 0.2}  # fmt: skip
LAG_S = 0.25  # how late the person mimics the robot in the washout
PERSON = Similarity(scale=1.45, theta_rad=math.radians(12.0), offset_m=(0.03, 0.08))


def _answer(screen):
    kind = screen["kind"]
    if kind == "rest":
        return {"continue": True}
    if kind == "tlx":
        return {"ratings": {s: 10.0 * (i + 1) for i, s in enumerate(TLX_SCALES)}}
    if kind == "preference":
        return {"choice": screen["data"]["labels"][1]}
    return None


def _wait_for_results(activity, runtime, t_s):
    """The person waits for the results page while the loop goes on (its log writer only
    puts what it has on disk as the loop keeps writing): a millisecond a tick."""
    thread = activity._results_thread
    if thread is not None:
        thread.join(1e-3)


@pytest.mark.slow
def test_short_targeting_run_scores_with_surveys_washout_and_results(tmp_path):
    ctx = context(tmp_path)
    ctx.add_mapping("individual_vs", individual_similarity(PERSON))  # as a kept calibration
    activity = TargetingActivity({**SHORT, **SHORT_WASHOUT}, ctx)
    order = order_for_subject(4)
    assert activity.plan.order == order
    log, shown = run_activity(
        activity,
        tmp_path,
        lambda robot: TargetingPerson(
            activity, robot, (0.05, 0.40), PERSON, lag_s=LAG_S, silent_until_s=0.3
        ),
        answer=_answer,
        each_tick=_wait_for_results,
        log_process=True,  # the log written by a child process, as in the console
    )
    kinds = [s["kind"] for s in shown]
    assert kinds.count("rest") == 3 and kinds.count("tlx") == 3
    assert kinds.count("preference") == 1 and kinds[-1] == "results", shown[-1]
    tlx = [s["data"] for s in shown if s["kind"] == "tlx"]
    assert [d["mapping_label"] for d in tlx] == ["mapping 1", "mapping 2", "mapping 3"]
    assert len(tlx[0]["scales"]) == 6 and tlx[0]["scales"][3]["low"] == "Perfect"

    session = read_session(log)
    assert session.complete and session.metadata["mapping_order"] == list(order)
    trials = score_session(session)
    assert len(trials) == 3 * 2 * 2
    assert list(dict.fromkeys(trials["mapping"])) == list(order)
    assert (trials["error"] == "").sum() >= 11
    scored = trials[trials["error"] == ""]
    assert float(np.median(scored["final_distance_error_m"])) < 0.01
    events = [e for e in session.events]
    tlx_events = [e.data for e in events if e.kind == "survey_tlx"]
    assert [e["mapping"] for e in tlx_events] == list(order)
    assert [e["set"] for e in tlx_events] == [1, 2, 3] and tlx_events[0]["effort"] == 50.0
    (pref,) = [e.data for e in events if e.kind == "survey_preference"]
    assert pref == {"preferred": order[1], "label": "mapping 2"}
    assert "robot_desired" in session.streams
    kinds = [e.kind for e in events]  # the late page: a fresh start, then the first target
    assert kinds.index("supervisor_restart") < kinds.index("target_shown")

    results = shown[-1]["data"]
    index = tmp_path / "targeting-1" / "results" / "index.html"
    assert results["url"] == f"/files/{tmp_path.name}/targeting-1/results/index.html"
    assert index.exists() and "Tests over this person" in index.read_text()
    assert len(results["figures"]) >= 9
    assert any("Over this person's trials" in f["sentence"] for f in results["figures"])
    assert (
        tmp_path / "targeting-1" / "results" / "figures" / "fig3_4_individual_warps.png"
    ).exists()
    _check_washout(tmp_path, session, shown, order)


def _check_washout(out_dir, session, shown, order):
    """3.3.4 after each mapping's TLX; recorded as the calibration is; 3.4.3 on the results
    page and in `teleoplab study targeting --logs`: the person mimicked with exactly their
    individual fit, so it maps the washout closest to the robot, and the lag is recovered."""
    kinds = [e.kind for e in session.events]
    assert kinds.count("washout_start") == 3 and kinds.count("washout_end") == 3
    assert kinds.count("washout_saved") == 3 and "washout_spoilt" not in kinds
    tlx_at = [i for i, k in enumerate(kinds) if k == "survey_tlx"]
    starts = [i for i, k in enumerate(kinds) if k == "washout_start"]
    shown_at = [i for i, k in enumerate(kinds) if k == "target_shown"]
    assert all(t < w for t, w in zip(tlx_at, starts, strict=True))  # TLX, then the washout
    assert starts[0] < shown_at[4] and starts[1] < shown_at[8]  # before the next mapping
    assert session.metadata["washout"]["viewings"] == 1
    banners = [s for s in shown if s["kind"] == "washout_progress"]
    assert [b["data"]["mapping_label"] for b in banners] == ["mapping 1", "mapping 2", "mapping 3"]
    files = [out_dir / f"washout-1-{m}-1.mcap" for m in (1, 2, 3)]
    for path, tested in zip(files, order, strict=True):
        rec = read_recording(path)
        assert rec.metadata.protocol == "washout-ch3" and rec.metadata.subject == "p02"
        assert rec.metadata.extra["tested_before"] == tested
        lag = preprocess(rec, trim=TRIM_WASHOUT).report.lag_s
        assert abs(lag - LAG_S) < 0.03, lag  # the alignment of 3.4.3 finds the person's lag

    results = json.loads((out_dir / "targeting-1" / "results" / "results.json").read_text())
    distances = results["washout"]["mean_distance_m"]
    for tested in order:
        by = distances[tested]  # transformed_by -> mean distance (m)
        assert min(by, key=by.get) == "individual_vs", by
        assert by["individual_vs"] < 0.005 < by["cartesian"], by
    page = (out_dir / "targeting-1" / "results" / "index.html").read_text()
    assert "Washout (3.3.4, 3.4.3)" in page and "washout-table" in page
    assert any("fig3_12_washout" in s["data"]["figures"][i]["url"]
               for s in shown if s["kind"] == "results"
               for i in range(len(s["data"]["figures"])))  # fmt: skip

    out = out_dir.parent / "logs-analysis"
    cli = CliRunner().invoke(app, ["study", "targeting", "--logs", str(out_dir), "--out", str(out)])
    assert cli.exit_code == 0, cli.output
    logs = json.loads((out / "logs.json").read_text())
    assert sorted(Path(p).name for p in logs["subjects"][0]["washout_logs"]) == [
        f.name for f in files
    ]
    assert "fig3_12_washout" in cli.output and (out / "washout.csv").exists()


TWO = {"mappings": ["cartesian", "population_vs"], "order": ["population_vs", "cartesian"],
       "n_sets": 1, "targets_per_set": 1, "trial_timeout_s": 3.0, "tlx": False,
       "preference": False, "subject": "p03"}  # fmt: skip


@pytest.mark.slow
def test_a_washout_the_robot_stopped_in_starts_again_and_still_analyses(tmp_path):
    """The fault injected: the page goes silent 2 s into the first washout's segment, so the
    robot stops (dropout); the person clutches to resume, and that washout starts again from
    the beginning. Both washouts are saved and analysed (with two mappings, too)."""
    activity = TargetingActivity({**TWO, **SHORT_WASHOUT}, context(tmp_path))
    people: list[TargetingPerson] = []
    clutch: dict[str, float] = {}

    def make(robot):
        people.append(TargetingPerson(activity, robot, (0.05, 0.40), PERSON, lag_s=LAG_S))
        return people[0]

    def each_tick(activity, runtime, t_s):
        _wait_for_results(activity, runtime, t_s)
        block = activity.washout
        if block is None or block.schedule is None or block.tested != "population_vs":
            return
        if block.attempt == 1 and people[0].silent_s[0] == math.inf:
            start = block.schedule.viewings[0].start_s + 2.0
            people[0].silent_s = (start, start + 0.4)
        if runtime.safety.state.name == "STOPPED" and "press" not in clutch:
            clutch["press"] = t_s
            runtime.clutch(True)
        elif "press" in clutch and "release" not in clutch and t_s > clutch["press"] + 0.1:
            clutch["release"] = t_s
            runtime.clutch(False)

    log, shown = run_activity(activity, tmp_path, make, answer=_answer, each_tick=each_tick)
    session = read_session(log)
    kinds = [e.kind for e in session.events]
    assert kinds.count("washout_spoilt") == 1 and kinds.count("washout_start") == 3
    assert kinds.count("washout_saved") == 2 and "release" in clutch
    (spoilt,) = [e.data for e in session.events if e.kind == "washout_spoilt"]
    assert spoilt["mapping"] == "population_vs" and spoilt["viewing"] == 0
    notes = [s["data"]["note"] for s in shown if s["kind"] == "washout_progress"]
    assert notes[0] is None and "starts again" in notes[1] and notes[2:] == [None, None]
    first = read_recording(tmp_path / "washout-1-1-1.mcap")
    assert first.metadata.extra["attempt"] == 2  # the spoilt attempt left no recording
    assert abs(preprocess(first, trim=TRIM_WASHOUT).report.lag_s - LAG_S) < 0.03
    assert shown[-1]["kind"] == "results", shown[-1]
    results = json.loads((tmp_path / "targeting-1" / "results" / "results.json").read_text())
    assert set(results["washout"]["mean_distance_m"]) == {"population_vs", "cartesian"}


def test_without_washout_the_next_mapping_follows_the_surveys(tmp_path):
    activity = TargetingActivity({**TWO, "washout": False}, context(tmp_path))

    def until_results(activity, runtime, t_s):  # the results page is the first test's
        if activity.phase == "results":
            runtime.stop()

    log, shown = run_activity(
        activity,
        tmp_path,
        lambda robot: ReachingPointer(activity, (0.05, 0.40)),
        answer=_answer,
        each_tick=until_results,
    )
    session = read_session(log)
    assert not [e for e in session.events if e.kind.startswith("washout")]
    assert session.metadata["washout"] is None and not list(tmp_path.glob("washout-*"))
    shown_at = [e.t_s for e in session.events if e.kind == "target_shown"]
    (switch,) = [e.t_s for e in session.events if e.kind == "mapping_switch"][1:]
    assert shown_at[0] < switch < shown_at[1] < switch + 3.0  # the next mapping right away
    assert "washout_progress" not in {s["kind"] for s in shown}


class _Log:
    def __init__(self):
        self.events = []

    def event(self, t_s, kind, data):
        self.events.append((t_s, kind, data))


@pytest.mark.slow
def test_a_washout_that_cannot_be_saved_says_why(tmp_path):
    """The fault injected: a washout with no samples (nothing to record). It is logged
    as washout_failed with the reason, and the results page will name it; nothing is written."""
    from teleoplab.console.activities.washout import WashoutBlock

    activity = TargetingActivity({**TWO, **SHORT_WASHOUT}, context(tmp_path))
    activity.log_path(tmp_path)
    block = WashoutBlock(activity.plan.washout, activity.washout_motion, tested="cartesian",
                         label="mapping 2", subject="p03", arm_length_m=0.6,
                         show=activity.show)  # fmt: skip
    log = _Log()
    block.start(log, 0.0, (0.3, 0.5))
    assert [k for _, k, _ in log.events] == ["washout_start"]
    activity._write_washout(block, [tmp_path / "washout-1-2-1.mcap"])
    (kind, data), *_ = activity._washout_events
    assert kind == "washout_failed" and "no robot samples" in data["error"], data
    assert activity.washout_failures == [f"after mapping 2: not saved: {data['error']}"]
    assert not activity.washout_files and not list(tmp_path.glob("washout-*"))


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"washout": "yes"}, "washout must be true or false"),
        ({"washout_viewings": 0}, r"washout_viewings must be an integer in \[1, 4\]"),
        ({"washout_loops": 1, "washout_loop_period_s": 5.0}, "at least 8 s"),
        ({"washout_move_s": 0.0}, "washout_move_s must be a number"),
    ],
)
def test_bad_washout_options_are_refused_with_the_reason(tmp_path, options, words):
    with pytest.raises(ConfigError, match=words):
        TargetingActivity(options, context(tmp_path))
    off = {**options, "washout": False} if "washout" not in options else None
    if off is not None and "loop_period" in str(options):  # a short segment is fine when off
        assert not TargetingActivity(off, context(tmp_path)).plan.washout.enabled


def test_targeting_refuses_a_mapping_that_was_not_calibrated(tmp_path):
    with pytest.raises(ConfigError, match="calibration"):
        TargetingActivity({"mappings": ["individual_vs", "cartesian"]}, context(tmp_path))
    plan = TargetingActivity({}, context(tmp_path)).plan
    assert sorted(plan.order) == ["cartesian", "population_vs"]


@pytest.mark.slow
def test_an_estop_pauses_targeting_and_resume_goes_on_at_the_current_trial(tmp_path):
    """Case 2 of issue 23 on the activity: a watchdog e-stop in the second trial pauses the
    block (that trial kept as interrupted), the experimenter's resume goes on with the next
    trial of the same set and mapping, and the run ends with its results: nothing renumbered."""
    from teleoplab.console.activities._flow import start_when_the_person_arrives
    from teleoplab.console.runner import estop_cause

    options = {"n_sets": 1, "targets_per_set": 4, "rest_s": 0.5, "trial_timeout_s": 4.0,
               "mappings": ["population_vs"], "tlx": False, "preference": False,
               "washout": False, "subject": "p03"}  # fmt: skip
    activity = TargetingActivity(options, context(tmp_path))
    stop = {"paused_at": None, "resumed": False}

    def each_tick(act, runtime, t_s):
        log = runtime.recorder.log
        protocol = act.protocol
        in_second = protocol is not None and protocol.index == 1 and protocol.trial is not None
        if stop["paused_at"] is None and in_second and runtime.safety.state.name == "RUNNING":
            runtime.estop("watchdog")
        if stop["paused_at"] is None and runtime.safety.state.name == "ESTOP":
            stop["paused_at"] = t_s
            act.pause(log, t_s, estop_cause("watchdog"))
        waited = stop["paused_at"] is not None and t_s > stop["paused_at"] + 0.5
        if waited and not stop["resumed"]:  # the experimenter presses Resume
            stop["resumed"] = True
            runtime.reset_estop()
            act.resume(runtime, t_s)
        if stop["resumed"]:  # the runner's pick-up of the hand
            start_when_the_person_arrives(runtime, log, t_s, True)
        _wait_for_results(act, runtime, t_s)

    log, shown = run_activity(
        activity,
        tmp_path,
        lambda robot: TargetingPerson(activity, robot, (0.05, 0.40), PERSON, lag_s=LAG_S),
        answer=_answer,
        each_tick=each_tick,
    )
    session = read_session(log)
    kinds = [e.kind for e in session.events]
    (interrupted,) = [e.data for e in session.events if e.kind == "trial_interrupted"]
    assert interrupted["index"] == 1 and "computer fell behind" in interrupted["cause"]
    assert kinds.index("trial_interrupted") < kinds.index("targeting_resumed")
    shown_idx = [e.data["index"] for e in session.events if e.kind == "target_shown"]
    assert shown_idx == [0, 1, 2, 3]  # the run went on with the next trial, numbers kept
    assert kinds.count("mapping_start") == 1  # the same mapping, not a new block
    assert shown[-1]["kind"] == "results"
    trials = score_session(session)
    assert len(trials) == 4 and (trials["error"] == "").sum() >= 2
