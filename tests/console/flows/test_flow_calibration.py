"""The console calibration: the robot traces, a person mimics, the fit recovers their mapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from flows_support import MimickingPointer, Similarity, context, run_activity

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.calibration.kept import load_calibration
from teleoplab.console.activities.calibration import CalibrationActivity
from teleoplab.io.sessionlog import read_session

SHORT = {
    "motions": ["ch3/top-right", "ch3/bottom-left"],
    "viewings": 1,
    "loops": 2,
    "loop_period_s": 4.0,
    "move_s": 1.0,
    "pause_s": 0.5,
    "trim_start_s": 1.0,
    "trim_end_s": 0.5,
    "max_lag_s": 0.8,  # below a quarter loop: a symmetric shape has no aliased lag
    "min_data_s": 5.0,
    "arm_length_m": 0.6,
    "subject": "p01",
}
PERSON = Similarity(scale=1.45, theta_rad=math.radians(12.0), offset_m=(0.03, 0.08))


def _wait_for_fit(activity, runtime, t_s):
    thread = activity._fit_thread
    if activity.phase == "fitting" and thread is not None:
        thread.join()


@pytest.mark.slow
def test_short_calibration_recovers_the_persons_mapping(tmp_path):
    """A first pass spoilt by a dropout (the page silent for 0.4 s, then a clutch to resume),
    redone, kept: the fit recovers the person's own similarity, the clutch offset
    notwithstanding."""
    ctx = context(tmp_path)
    activity = CalibrationActivity(SHORT, ctx)
    answers = iter(["redo", "keep"])

    def answer(screen):
        return {"choice": next(answers)} if screen["kind"] == "calibration_result" else None

    def script(act, runtime, t_s):
        _wait_for_fit(act, runtime, t_s)
        if abs(t_s - 3.0) < 5e-4 or abs(t_s - 3.1) < 5e-4:  # clutch press, release: resume
            runtime.clutch(t_s < 3.05)

    log, shown = run_activity(
        activity,
        tmp_path,
        lambda robot: MimickingPointer(robot, PERSON, lag_s=0.3, silent_s=(2.2, 2.6)),
        answer=answer,
        each_tick=script,
    )
    kinds = [s["kind"] for s in shown]
    # a pass cut short in its first viewing, then 2 motions x 1 viewing and the fitting
    assert kinds.count("calibration_progress") == 1 + (2 + 1)
    assert kinds.count("calibration_result") == 2
    spoilt = next(s for s in shown if s["kind"] == "calibration_result")["data"]
    assert "STOPPING" in spoilt["error"] and spoilt["choices"] == ["redo"]
    result = [s for s in shown if s["kind"] == "calibration_result"][-1]["data"]
    assert result["error"] is None and result["choices"] == ["keep", "redo"]
    assert result["figure_url"].startswith(f"/files/{tmp_path.name}/calibration-1/attempt-2/")
    assert (tmp_path / "calibration-1" / "attempt-2" / "warped_workspace.png").stat().st_size > 0
    assert result["report"]["bijective"]

    assert {"individual_vs", "cartesian", "population"} <= set(ctx.mappings)
    kept = load_calibration(tmp_path)
    assert kept is not None and kept.arm_length_m == 0.6
    # the fitted variable similarity is the person's similarity where they moved
    hands = PERSON.hand_of(np.array([[0.05, 0.70], [0.25, 0.60], [-0.15, 0.75], [0.1, 0.5]]))
    err = np.hypot(*(kept.individual_vs.transform(hands) - PERSON.robot_of(hands)).T)
    assert err.max() < 1e-3, err
    assert math.isclose(result["report"]["overall_rotation_deg"], 12.0, abs_tol=0.1)
    assert math.isclose(result["report"]["area_scale"], PERSON.scale**2, rel_tol=0.01)
    assert any("lag: +30" in line for line in result["report"]["lines"])  # the 0.3 s lag found
    # Cartesian scaling: robot/human arm length (2.4.1)
    assert math.isclose(kept.cartesian.params_.scale, PR2_RIGHT_ARM.reach_m / 0.6)

    session = read_session(log)
    assert session.complete
    events = [e.kind for e in session.events]
    assert events.count("viewing_start") == 3 and events.count("calibration_fit") == 1
    assert events.count("calibration_aborted") == 1
    assert events.count("calibration_redo") == 1 and events.count("calibration_kept") == 1
    assert len(list((tmp_path / "calibration-1" / "attempt-2").glob("*.mcap"))) == 2
    assert not (tmp_path / "calibration-1" / "attempt-1").exists()  # nothing fitted


def test_an_estop_mid_pass_spoils_it_and_says_why(tmp_path):
    """The fault injected: an e-stop while the robot traces; Redo is offered with what to do
    first (the run is paused until the experimenter resumes it), nothing is fitted from the
    spoilt pass, and the log says so. The page also starts late (a STOPPED robot before the
    person had it)."""
    activity = CalibrationActivity(SHORT, context(tmp_path))

    def script(act, runtime, t_s):
        if abs(t_s - 2.5) < 5e-4:  # 1 s into the first viewing
            runtime.estop("test")
        if t_s >= 3.0:
            runtime.stop()

    log, shown = run_activity(
        activity,
        tmp_path,
        lambda robot: MimickingPointer(robot, PERSON, silent_s=(0.0, 0.4)),  # a late page
        answer=lambda s: None,
        each_tick=script,
    )
    result = shown[-1]
    assert result["kind"] == "calibration_result" and result["data"]["choices"] == ["redo"]
    assert "ESTOP" in result["data"]["error"] and "viewing 1" in result["data"]["error"]
    assert "press Resume the run" in result["data"]["error"]
    events = [e.kind for e in read_session(log).events]
    assert "calibration_aborted" in events and "calibration_fit" not in events
    # the first samples came after the dropout timeout: the robot was STOPPED before anyone
    # had it, so the supervisor started afresh when they came, and then the pass
    assert events.index("stopped") < events.index("supervisor_restart")
    assert events.index("supervisor_restart") < events.index("calibration_pass_start")
