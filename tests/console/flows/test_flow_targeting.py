"""The console targeting: a person reaches under each mapping; the log scores; results appear."""

from __future__ import annotations

import math

import numpy as np
import pytest
from flows_support import ReachingPointer, Similarity, context, individual_similarity, run_activity

from teleoplab.analysis.targeting_trials import score_session
from teleoplab.console.activities.targeting import TargetingActivity
from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import read_session
from teleoplab.protocols.mapping_order import order_for_subject
from teleoplab.protocols.surveys_targeting import TLX_SCALES

SHORT = {"n_sets": 2, "targets_per_set": 2, "rest_s": 0.5, "trial_timeout_s": 4.0,
         "subject_index": 4, "subject": "p02"}  # fmt: skip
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


def test_short_targeting_run_scores_with_surveys_and_results(tmp_path):
    ctx = context(tmp_path)
    ctx.add_mapping("individual_vs", individual_similarity(PERSON))  # as a kept calibration
    activity = TargetingActivity(SHORT, ctx)
    order = order_for_subject(4)
    assert activity.plan.order == order
    log, shown = run_activity(
        activity,
        tmp_path,
        lambda robot: ReachingPointer(activity, (0.05, 0.40), silent_until_s=0.3),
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


def test_targeting_refuses_a_mapping_that_was_not_calibrated(tmp_path):
    with pytest.raises(ConfigError, match="calibration"):
        TargetingActivity({"mappings": ["individual_vs", "cartesian"]}, context(tmp_path))
    plan = TargetingActivity({}, context(tmp_path)).plan
    assert sorted(plan.order) == ["cartesian", "population_vs"]
