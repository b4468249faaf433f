"""Gripper mode: the person's aperture closes the simulated jaw; the renderer streams back."""

from __future__ import annotations

import numpy as np
from flows_support import StillPointer, context, run_activity

from teleoplab.console.activities.gripper import TRACE_FIELDS, GripperActivity
from teleoplab.console.haptic_device import APERTURE_SPAN_M
from teleoplab.io.sessionlog import read_session

CLOSE_FROM_S, CLOSE_TO_S, ESTOP_S, END_S = 0.6, 1.4, 2.2, 2.6


def _aperture(t_s: float) -> float:
    """Open, then close onto the block (squeezing it), as on a scroll wheel."""
    s = min(max((t_s - CLOSE_FROM_S) / (CLOSE_TO_S - CLOSE_FROM_S), 0.0), 1.0)
    return 0.9 + (0.15 - 0.9) * s


def _times(msg: dict) -> np.ndarray:
    """A haptics message's sample times: it ends at t_s, samples at rate_hz."""
    n = len(msg["grip_force_n"])
    return msg["t_s"] - (n - 1 - np.arange(n)) / msg["rate_hz"]


def test_gripper_mode_streams_the_renderer_and_the_vibration(tmp_path):
    activity = GripperActivity({"haptics_hz": 30}, context(tmp_path))
    seq = iter(range(10**6))

    def person(t_s: float) -> None:
        activity.handle({"type": "aperture", "seq": next(seq), "value": _aperture(t_s)})

    def script(act, runtime, t_s):
        if abs(t_s - ESTOP_S) < 5e-4:  # the fault, injected
            runtime.estop("test")
        if t_s >= END_S - 1e-9:
            runtime.stop()

    sent: list[dict] = []
    log, _ = run_activity(
        activity,
        tmp_path,
        lambda robot: StillPointer((0.05, 0.40), person),
        answer=lambda s: None,
        each_tick=script,
        messages=sent,
        max_s=END_S + 1,
    )
    haptics = [m for m in sent if m["type"] == "haptics"]
    vibration = [m for m in sent if m["type"] == "vibration"]
    assert 0.9 * 30 * END_S <= len(haptics) <= 1.1 * 30 * END_S + 1
    for m in haptics[1:-1]:
        assert m["rate_hz"] == 200 and all(5 <= len(m[f]) <= 8 for f in TRACE_FIELDS)
    n = sum(len(m["samples"]) for m in vibration)
    assert (
        0 <= 3 * END_S * 1000 - n <= 3 * 34 and vibration[0]["rate_hz"] == 3000
    )  # all but the last
    assert [len(m["samples"]) for m in vibration[1:-1]] == [3 * 34] * (len(vibration) - 2)

    def series(name):
        return np.concatenate([m[name] for m in haptics])

    t = np.concatenate([_times(m) for m in haptics])
    aperture = series("device_aperture_m")
    assert np.isclose(aperture[t < CLOSE_FROM_S].max(), 0.9 * APERTURE_SPAN_M, atol=1e-4)
    held = (t > CLOSE_TO_S + 0.3) & (t < ESTOP_S)
    assert series("grip_force_n")[held].min() > 0.5  # squeezing the block: grip force
    assert series("pressure_index_n")[held].max() > 0.1
    assert np.abs(series("motor_torque_nm")[held]).max() > 1e-4  # grip force fed back
    vib = np.concatenate([m["samples"] for m in vibration])
    t_vib = np.arange(len(vib)) / 3000.0
    assert np.abs(vib[(t_vib > CLOSE_FROM_S) & (t_vib < ESTOP_S)]).max() > 0.01  # contact
    after = t_vib > ESTOP_S + 0.01
    assert np.all(vib[after] == 0.0)  # e-stop: the device is held safe
    assert np.all(series("motor_torque_nm")[t > ESTOP_S + 0.01] == 0.0)
    assert all(m["safe"] for m in haptics if m["t_s"] > ESTOP_S + 0.05)

    session = read_session(log)
    assert session.complete and "renderer" in session.streams
    assert session.metadata["object"] == "block"
