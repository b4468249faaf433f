"""A robot that stops answering (its state invalid: a ROS link, driver or robot gone) ramps the
session to a stop as a tracker dropout's timeout does; the fault is an input, so a replay
re-delivers it and reproduces the session (issue 18, item 7; the ROS version of these faults,
with real processes, is tests/runtime/test_ros1_session.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.backends.sim import SimRobotArm
from teleoplab.runtime.devices import ArmState
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.replay import replay_log
from teleoplab.runtime.safety import SafetyState
from teleoplab.runtime.session import SessionConfig, build_devices, run_session

from .test_safety import DT, START, drive, kinds, supervisor


def test_a_device_fault_ramps_to_a_stop_like_a_dropout_timeout() -> None:
    sup = supervisor(max_speed_m_s=0.1)  # the hand is faster: the command moves every tick
    moving = drive(sup, 0.0, 0.3, hand=lambda t: (START[0] + 0.2 * t, START[1]))
    assert moving[-1].state is SafetyState.RUNNING
    sup.device_fault("robot", "no joint_states")
    outs = drive(sup, 0.3, 0.8, hand=lambda t: (START[0] + 0.2 * t, START[1]))
    assert outs[0].state is SafetyState.STOPPING and outs[0].haptics_safe
    data = sup.events[kinds(sup).index("device_fault_stop")][2]
    assert data == {
        "from": "RUNNING",
        "to": "STOPPING",
        "device": "robot",
        "reason": "no joint_states",
    }
    stopped = [o.state for o in outs].index(SafetyState.STOPPED)
    assert stopped * DT <= sup.limits.stop_ramp_s + 2 * DT  # the dropout's ramp, not longer
    # the ramp decelerates: the command's steps shrink to zero
    x = np.array([o.x_m for o in outs[: stopped + 1]])
    steps = np.abs(np.diff(x))
    assert steps[0] > 0 and steps[-1] < 1e-9 and np.all(np.diff(steps) <= 1e-12)
    sup.device_fault("robot", "again")  # stopped already: recorded, nothing changes
    drive(sup, 0.8, 0.81, every=10**6)  # no samples
    assert kinds(sup)[-1] == "device_fault" and sup.state is SafetyState.STOPPED


class _RobotThatGoesSilent(SimRobotArm):
    """The sim arm whose readings turn invalid from ``silent_from_s`` on."""

    silent_from_s = 0.6

    def read(self, now_s: float) -> ArmState:
        state = super().read(now_s)
        return dataclasses.replace(state, valid=now_s < self.silent_from_s)

    @property
    def fault(self) -> str:
        return "joint states stopped" if self.silent_from_s <= self._t else ""


def test_a_silent_robot_stops_the_session_and_the_log_replays(tmp_path: Path) -> None:
    config = SessionConfig(duration_s=1.5, gripper="none", haptic="none")
    devices = build_devices(config)
    devices.robot = _RobotThatGoesSilent(BackendContext())
    log = tmp_path / "silent.mcap"
    run_session(config, log, devices=devices)
    s = read_session(log)
    events = [(e.t_s, e.kind, e.data) for e in s.events]
    fault = [e for e in events if e[1] == "input" and e[2]["input"] == "device_fault"]
    assert len(fault) == 1 and fault[0][2]["reason"] == "joint states stopped"
    assert fault[0][0] > _RobotThatGoesSilent.silent_from_s  # applied at the next tick
    assert "device_fault_stop" in [e[1] for e in events] and "stopped" in [e[1] for e in events]
    state = s.streams["robot_command"].column("state")
    assert state[-1] == SafetyState.STOPPED
    report = replay_log(log)  # the replay's sim arm never goes silent: the input is re-delivered
    assert report.reproduced, report.comparisons
