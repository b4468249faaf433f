"""Sessions against the PR2 twin over a real roscore, as separate processes (issue 18, items 2, 6
and 7): ``teleoplab run --robot ros1 --gripper ros1`` teleoperates the twin and writes a log
that replays; the twin killed mid-session, a malformed message and a missing master each end
in the supervisor's ramp to a stop or a clear error, the log intact."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from teleoplab.arm import pr2_topics as topics
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.replay import replay_log

from .ros1_world import RosWorld, free_port, master_pid, ros_env, start_master

pytestmark = [pytest.mark.ros, pytest.mark.slow]
#: a busy test machine delays ticks by tens of ms: only a silent link may count as stale
PATIENT = ("robot.stale_after_s=5", "gripper.stale_after_s=5")


def _run(
    world: RosWorld,
    log: Path,
    seconds: float,
    namespace: str = "",
    *options: str,
    master_port: int | None = None,
) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "teleoplab", "run", "--robot", "ros1", "--gripper", "ros1"]
    cmd += ["--tracker", "sim", "--duration", str(seconds), "--log", str(log)]
    # SCHED_FIFO (as CI runs, as root): on a busy machine a normal-priority loop stalls past
    # the 50 ms watchdog, which e-stops the session before the fault under test
    cmd += ["--rt-priority", "20"]
    for option in options:
        cmd += ["-o", option]
    return subprocess.Popen(
        cmd,
        env=ros_env(world.tmp, namespace, master_port),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_a_session_teleoperates_the_twin_and_its_log_replays(
    ros1_world: RosWorld, tmp_path: Path
) -> None:
    log = tmp_path / "ros.mcap"
    run = _run(ros1_world, log, 4.0, "", *PATIENT)
    _, err = run.communicate(timeout=600)
    assert run.returncode == 0, err[-3000:]
    session = read_session(log)
    assert session.complete
    hand = session.streams["robot_hand"]
    assert hand.column("valid").all(), "the twin's joint states stayed fresh"
    # the twin's arm went where the session sent it: its measured hand moved with the commands
    cmd = session.streams["robot_command"]
    assert np.ptp(cmd.column("x_m")) > 0.01
    assert np.ptp(hand.column("x_m")) > 0.5 * np.ptp(cmd.column("x_m"))
    assert len(session.streams["gripper_state"]) == len(cmd), "the twin's gripper every tick"
    result = replay_log(log)
    assert result.reproduced, result.comparisons


def test_the_twin_killed_ramps_the_session_to_a_stop(ros1_world: RosWorld, tmp_path: Path) -> None:
    """SIGKILL, no goodbye: joint states go stale, the supervisor stops the robot, the log is
    whole and says so, the command line says what happened; the log still replays."""
    ns = "/killed"
    twin = ros1_world.start_twin(ns)
    log = tmp_path / "killed.mcap"
    run = _run(ros1_world, log, 6.0, ns)
    try:
        ros1_world.wait_for(f"{ns}/{topics.ARM_COMMAND}", "trajectory_msgs/JointTrajectory")
        time.sleep(1.0)
        twin.send_signal(signal.SIGKILL)
        out, err = run.communicate(timeout=600)
    finally:
        ros1_world.stop_process(twin)
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, err[-3000:]
    session = read_session(log)
    assert session.complete
    kinds = [e.kind for e in session.events]
    faults = [e for e in session.events if e.kind == "input" and e.data["input"] == "device_fault"]
    assert faults and faults[0].data["device"] == "robot", kinds
    if "estop" not in kinds:  # a host stall past the 50 ms watchdog e-stops first: also safe
        assert "device_fault_stop" in kinds and "stopped" in kinds, kinds
        stop = next(e for e in session.events if e.kind == "device_fault_stop")
        assert stop.data["to"] == "STOPPING" and stop.t_s == faults[0].t_s
        assert "device_fault_stop" in out and "robot" in out, out
    assert not session.streams["robot_hand"].column("valid")[-1]
    assert replay_log(log).reproduced


def test_roscore_dying_ramps_the_session_to_a_stop(ros1_world: RosWorld, tmp_path: Path) -> None:
    """The master killed mid-session (its own roscore, twin and session): topics would flow on
    peer to peer, but nothing could reconnect, so the session stops the robot and says why."""
    port = free_port()
    master = start_master(port, tmp_path)
    env = ros_env(tmp_path, master_port=port)
    twin = subprocess.Popen(
        [sys.executable, "-m", "teleoplab", "ros", "twin", "--spin-s", "0"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    run = None
    try:
        log = tmp_path / "no-master.mcap"
        run = _run(ros1_world, log, 12.0, "", *PATIENT, master_port=port)
        echo = [sys.executable, "/usr/bin/rostopic", "echo", "-n", "1", topics.ARM_COMMAND]
        # the session is commanding the arm before the master goes
        heard = subprocess.run(echo, env=env, capture_output=True, text=True, timeout=120)
        assert heard.returncode == 0, (heard.stderr, run.poll())
        time.sleep(1.0)
        os.kill(master_pid(port), signal.SIGKILL)  # rosmaster itself, no goodbye
        out, err = run.communicate(timeout=600)
    finally:
        if run is not None and run.poll() is None:
            run.kill()
        ros1_world.stop_process(twin)
        ros1_world.stop_process(master)  # roscore (roslaunch) stops what is left of it
    assert run.returncode == 0, err[-3000:]
    session = read_session(log)
    assert session.complete
    faults = [e for e in session.events if e.kind == "input" and e.data["input"] == "device_fault"]
    assert any("ROS master" in e.data["reason"] for e in faults), (session.events, out)
    assert replay_log(log).reproduced


def test_a_malformed_pressure_frame_makes_the_gripper_reading_invalid(
    ros1_world: RosWorld,
) -> None:
    """10 cells instead of the PR2's 22: the reading says invalid instead of passing it on."""
    import rospy

    from teleoplab.runtime.clock import WallClock
    from teleoplab.runtime.ros1.messages import pr2_messages

    m = pr2_messages()
    topic = "malformed/pressure"
    pub = rospy.Publisher(topic, m.PressureState, queue_size=1)
    stop = threading.Event()

    def publish() -> None:
        while not stop.wait(0.02):
            pub.publish(m.PressureState(l_finger_tip=[0] * 10, r_finger_tip=[0] * 10))

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    gripper = create_device("gripper", "ros1", BackendContext(), pressure_topic=topic)
    try:
        with gripper:
            clock = WallClock(spin_s=0.0)
            clock.start()
            gripper.on_start(clock)
            state = gripper.read(clock.now_s())
            assert not state.valid
            assert state.pressure_left_n.shape == (22,)
    finally:
        stop.set()
        thread.join(timeout=5)
        pub.unregister()


def test_no_master_is_a_clear_error(tmp_path: Path) -> None:
    from .ros1_world import require_ros

    require_ros()
    env = ros_env(tmp_path) | {"ROS_MASTER_URI": f"http://127.0.0.1:{free_port()}"}
    cmd = [sys.executable, "-m", "teleoplab", "run", "--robot", "ros1", "--gripper", "none"]
    cmd += ["--haptic", "none", "--duration", "1", "--log", str(tmp_path / "x.mcap")]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "no ROS master answers" in done.stderr and "roscore" in done.stderr
    assert "Traceback" not in done.stderr
    assert os.environ.get("ROS_MASTER_URI") != env["ROS_MASTER_URI"]


TARGETING = """
import sys
from teleoplab.studies.targeting.live import run_targeting
from teleoplab.studies.targeting.trial import TargetingConfig
from tests.runtime.test_targeting_runtime_protocol import _own_mapping, _person

person = _person()
run_targeting(person, _own_mapping(person), sys.argv[1], mapping_name="own", seed=1, robot="ros1",
              robot_options={"stale_after_s": 5.0}, rt_priority=20, max_duration_s=60.0,
              config=TargetingConfig(n_sets=1, targets_per_set=2, rest_s=0.5))
"""


def test_a_targeting_session_runs_through_ros_against_the_twin(
    ros1_world: RosWorld, tmp_path: Path
) -> None:
    """The chapter 3 task (3.3.2) with the study's simulated person, its robot the twin over
    ROS: the targets are shown, the twin's arm follows the commands, the study's analysis
    reads the log. (How well the trials score depends on the twin keeping 1 kHz: a late
    twin's repeated joint states look like a still hand to the stillness rule.)"""
    from teleoplab.studies.targeting.metrics import score_session

    log = tmp_path / "targeting.mcap"
    run = subprocess.run([sys.executable, "-c", TARGETING, str(log)], env=ros_env(ros1_world.tmp),
                         capture_output=True, text=True, timeout=600)  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    session = read_session(log)
    assert session.complete and session.metadata["configuration"]["robot"] == "ros1"
    kinds = [e.kind for e in session.events]
    assert kinds.count("target_shown") == 2 and kinds.count("set_end") == 1
    hand, cmd = session.streams["robot_hand"], session.streams["robot_command"]
    assert hand.column("valid").all(), "the twin's joint states stayed fresh"
    assert np.ptp(cmd.column("x_m")) > 0.01
    assert np.ptp(hand.column("x_m")) > 0.5 * np.ptp(cmd.column("x_m"))
    scores = score_session(session)
    assert list(scores["index"]) == [0, 1]
