"""Safety supervisor: every path proven by injecting its fault into the tick sequence."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import ConfigError
from teleoplab.runtime.arm_control import ArmController
from teleoplab.runtime.devices import HandSample
from teleoplab.runtime.safety import SafetyLimits, SafetyState, SafetySupervisor

DT = 1e-3
START = (0.15, 0.60)


def supervisor(**limits: float) -> SafetySupervisor:
    sup = SafetySupervisor(SafetyLimits(**limits), clamp=ArmController(PR2_RIGHT_ARM).clamp)
    sup.reset(START, 0.0)
    return sup


def drive(sup, t0, t1, hand=lambda t: START, every=8, make=None):
    """Ticks from t0 to t1 (s) with a sample every ``every`` ticks; returns the outputs."""
    outs = []
    for k in range(round(t0 / DT), round(t1 / DT)):
        t = k * DT
        sample = None
        if k % every == 0:
            x, y = hand(t)
            sample = make(t, x, y) if make else HandSample(t, x, y, True)
        mapped = (sample.x_m, sample.y_m) if sample is not None else None
        outs.append(sup.step(t, sample, mapped))
    return outs


def kinds(sup):
    return [k for _, k, _ in sup.events]


def test_nan_and_invalid_samples_are_rejected_and_the_command_holds():
    sup = supervisor()
    drive(sup, 0.0, 0.05)
    outs = drive(sup, 0.05, 0.08, make=lambda t, x, y: HandSample(t, math.nan, y, True))
    outs += drive(sup, 0.08, 0.09, make=lambda t, x, y: HandSample(t, 0.5, 0.5, False))
    assert {o.rejected for o in outs} == {"", "nan", "invalid"}
    assert all((o.x_m, o.y_m) == START for o in outs)
    assert kinds(sup).count("rejected_sample") == sum(1 for o in outs if o.rejected)


def test_a_jump_is_rejected_but_steady_motion_is_followed():
    sup = supervisor()
    drive(sup, 0.0, 0.05)
    out = drive(sup, 0.05, 0.06, hand=lambda t: (START[0] + 0.2, START[1]))
    assert [o.rejected for o in out if o.rejected] == ["jump"]  # the one sample, at 56 ms
    assert out[-1].x_m == START[0]
    # 0.5 m/s is 4 mm between 120 Hz samples: far below the jump threshold, followed.
    moving = drive(sup, 0.06, 0.4, hand=lambda t: (START[0] + 0.5 * (t - 0.06), START[1]))
    assert not any(o.rejected for o in moving)
    assert moving[-1].x_m == pytest.approx(START[0] + 0.5 * (0.392 - 0.06), abs=0.01)


def test_speed_and_step_caps_bound_every_tick():
    sup = supervisor(max_speed_m_s=0.5, max_step_m=0.002, jump_reject_m=1.0)
    far = (START[0] - 0.3, START[1] + 0.1)
    outs = drive(sup, 0.0, 1.5, hand=lambda t: far)
    xy = np.array([(o.x_m, o.y_m) for o in outs])
    steps = np.hypot(*np.diff(np.vstack([START, xy]), axis=0).T)
    assert steps.max() <= 0.5 * DT + 1e-12  # the speed cap binds below the step cap
    assert np.allclose(xy[-1], far)  # and the command gets there
    sup2 = supervisor(max_speed_m_s=10.0, max_step_m=0.002, jump_reject_m=1.0)
    xy2 = np.array([(o.x_m, o.y_m) for o in drive(sup2, 0.0, 0.2, hand=lambda t: far)])
    assert np.hypot(*np.diff(xy2, axis=0).T).max() <= 0.002 + 1e-12


def test_targets_outside_the_workspace_are_clamped_onto_it():
    sup = supervisor(jump_reject_m=5.0, max_step_m=0.05, max_speed_m_s=50.0)
    outs = drive(sup, 0.0, 0.5, hand=lambda t: (1.5, 1.5))  # beyond the 1.0 m reach
    assert outs[-1].clamped
    assert PR2_RIGHT_ARM.reachable((outs[-1].x_m, outs[-1].y_m))
    assert math.hypot(outs[-1].x_m, outs[-1].y_m) == pytest.approx(PR2_RIGHT_ARM.max_radius_m)


def test_dropout_holds_then_ramps_to_a_stop_with_the_device_safe():
    sup = supervisor(max_speed_m_s=0.5)
    drive(sup, 0.0, 0.2, hand=lambda t: (START[0] - 0.2, START[1]))  # moving at the cap
    outs = drive(sup, 0.2, 0.8, every=10**9)  # no samples at all from 0.2 s on
    states = [o.state for o in outs]
    t = 0.2 + np.arange(len(outs)) * DT
    hold = t[np.array(states) == SafetyState.HOLD]
    stopping = t[np.array(states) == SafetyState.STOPPING]
    assert hold[0] == pytest.approx(0.192 + 0.030, abs=2e-3)  # late after 30 ms
    assert stopping[0] == pytest.approx(0.192 + 0.100, abs=2e-3)  # timeout 100 ms
    assert all(o.haptics_safe for o in outs if o.state >= SafetyState.STOPPING)
    assert not any(o.haptics_safe for o in outs if o.state <= SafetyState.HOLD)
    xy = np.array([(o.x_m, o.y_m) for o in outs])
    speed = np.hypot(*np.diff(xy, axis=0).T) / DT
    i0 = int(np.flatnonzero(np.array(states) == SafetyState.STOPPING)[0])
    ramp = speed[i0 : i0 + 200]
    assert ramp[0] == pytest.approx(0.5, rel=0.02) and np.all(np.diff(ramp) <= 1e-9)
    assert ramp[100] == pytest.approx(0.25, rel=0.05)  # linear over the 200 ms ramp
    assert states[-1] == SafetyState.STOPPED and speed[-50:].max() == 0.0
    # Samples come back, but the robot stays stopped until the operator clutches.
    back = drive(sup, 0.8, 0.9)
    assert all(o.state == SafetyState.STOPPED for o in back)


def test_clutch_holds_the_robot_and_relatches_the_origin():
    sup = supervisor(jump_reject_m=1.0)
    drive(sup, 0.0, 0.1)
    sup.set_clutch(True)
    held = drive(sup, 0.1, 0.3, hand=lambda t: (START[0] - 0.1, START[1] + 0.05))
    assert all(o.state == SafetyState.CLUTCHED and (o.x_m, o.y_m) == START for o in held)
    sup.set_clutch(False)
    after = drive(sup, 0.3, 0.31, hand=lambda t: (START[0] - 0.1, START[1] + 0.05))
    assert after[-1].state == SafetyState.RUNNING and (after[-1].x_m, after[-1].y_m) == START
    assert sup.offset == pytest.approx((0.1, -0.05))
    moved = drive(sup, 0.31, 0.6, hand=lambda t: (START[0] - 0.05, START[1] + 0.05))
    assert (moved[-1].x_m, moved[-1].y_m) == pytest.approx((START[0] + 0.05, START[1]))


def test_estop_from_another_thread_freezes_until_reset_and_clutch():
    sup = supervisor()
    drive(sup, 0.0, 0.1, hand=lambda t: (START[0] - 0.1, START[1]))
    worker = threading.Thread(target=sup.estop, args=("watchdog",))
    worker.start()
    worker.join()
    outs = drive(sup, 0.1, 0.3, hand=lambda t: (START[0] - 0.1, START[1]))
    assert all(o.state == SafetyState.ESTOP and o.haptics_safe for o in outs)
    assert len({(o.x_m, o.y_m) for o in outs}) == 1
    assert any(k == "estop" and d["reason"] == "watchdog" for _, k, d in sup.events)
    sup.reset_estop()
    assert drive(sup, 0.3, 0.32)[-1].state == SafetyState.STOPPED
    sup.set_clutch(True)
    drive(sup, 0.32, 0.33)
    sup.set_clutch(False)
    assert drive(sup, 0.33, 0.35)[-1].state == SafetyState.RUNNING


@pytest.mark.parametrize(
    "bad",
    [
        {"max_speed_m_s": 0.0},
        {"dropout_timeout_s": -1.0},
        {"late_after_s": 0.5},
        {"max_step_m": float("nan")},
    ],
)
def test_limits_are_validated(bad):
    with pytest.raises(ConfigError):
        SafetyLimits(**bad)


@pytest.mark.parametrize("jump_m", [0.3, 0.5])
@pytest.mark.parametrize("every", [1, 8, 9])  # a 1 kHz tracker, 125 Hz, 111 Hz
def test_a_long_glitch_is_never_followed_and_only_a_clutch_resumes(jump_m, every):
    """Issue 15: a jump held 2 s used to be taken as the new hand once the jump filter's
    reference was 100 ms old, and followed at the speed cap (0.30 m off for 0.3 m)."""
    sup = supervisor()
    drive(sup, 0.0, 0.1)
    glitch = drive(sup, 0.1, 2.1, hand=lambda t: (START[0] + jump_m, START[1]), every=every)
    off_m = max(math.dist((o.x_m, o.y_m), START) for o in glitch)
    assert off_m == 0.0
    assert "resume" not in kinds(sup)
    assert glitch[-1].state == SafetyState.STOPPED
    # The glitch ends where the hand was: the robot stays stopped until the operator clutches.
    back = drive(sup, 2.1, 2.3)
    assert all(o.state == SafetyState.STOPPED for o in back)
    sup.set_clutch(True)
    drive(sup, 2.3, 2.35, hand=lambda t: (START[0] - 0.05, START[1]))
    sup.set_clutch(False)
    after = drive(sup, 2.35, 2.5, hand=lambda t: (START[0] - 0.05, START[1]))
    assert after[-1].state == SafetyState.RUNNING
    assert (after[-1].x_m, after[-1].y_m) == START  # re-latched: no jump


def test_after_a_short_hold_a_sample_near_where_it_stopped_resumes():
    sup = supervisor()
    drive(sup, 0.0, 0.1)
    drive(sup, 0.1, 0.16, hand=lambda t: (START[0] + 0.3, START[1]))  # HOLD from 30 ms on
    assert sup.state is SafetyState.HOLD
    near = (START[0] + 0.5 * sup.limits.jump_reject_m, START[1])
    outs = drive(sup, 0.16, 0.3, hand=lambda t: near)
    assert outs[-1].state == SafetyState.RUNNING and "resume" in kinds(sup)
    assert (outs[-1].x_m, outs[-1].y_m) == pytest.approx(near)


def drive_at_rate(sup, t0, t1, hand, rate_hz, phase_s):
    """Ticks from t0 to t1 (s) with a tracker of ``rate_hz`` whose samples land on the ticks
    after each of its own instants (``phase_s`` its offset), as a real tracker's do."""
    outs = []
    for k in range(round(t0 / DT), round(t1 / DT)):
        t = k * DT
        new = math.floor((t + phase_s) * rate_hz) > math.floor((t - DT + phase_s) * rate_hz)
        sample = HandSample(t, *hand(t), True) if new else None
        mapped = (sample.x_m, sample.y_m) if sample is not None else None
        outs.append(sup.step(t, sample, mapped))
    return outs


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    jump_m=st.floats(0.11, 1.0),
    angle_rad=st.floats(0.0, 2 * math.pi),
    glitch_s=st.floats(0.005, 0.6),
    rate_hz=st.floats(60.0, 1000.0),
    phase_s=st.floats(0.0, 0.02),
)
def test_no_glitch_of_any_size_length_or_tracker_rate_moves_a_still_robot(
    jump_m, angle_rad, glitch_s, rate_hz, phase_s
):
    """The property behind issue 15's first case: with the hand still, a glitch beyond the
    jump threshold, however long and at whatever tracker rate, never moves the command, and
    when it ends the robot either runs on (a short glitch) or is stopped (a long one)."""
    sup = supervisor()
    still = lambda t: START  # noqa: E731
    drive_at_rate(sup, 0.0, 0.1, still, rate_hz, phase_s)
    far = (START[0] + jump_m * math.cos(angle_rad), START[1] + jump_m * math.sin(angle_rad))
    t1 = 0.1 + round(glitch_s, 3)
    outs = drive_at_rate(sup, 0.1, t1, lambda t: far, rate_hz, phase_s)
    outs += drive_at_rate(sup, t1, t1 + 0.4, still, rate_hz, phase_s)
    assert all((o.x_m, o.y_m) == START for o in outs)
    assert outs[-1].state in (SafetyState.RUNNING, SafetyState.STOPPED)
