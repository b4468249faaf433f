"""A robot on the other side of DDS for the tests: a process that serves the ``ros2`` backends'
topics as a ROS 2 arm driver and mocap bridge would (``python -m tests.runtime.ros2_world Q1
Q2``): ``joint_states`` every 2 ms with the arm where the newest ``JointTrajectory`` point put
it (it starts at planar ``Q1, Q2``), a hand ``PoseStamped`` every 8 ms, and each command it
executes printed (the seven positions) on stdout. ``ROS_DOMAIN_ID`` keeps tests apart."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
ROOT = SRC.parent


def require_dds() -> None:
    """Skip without cyclonedds and rosbags (a failure under CI=true: ``.[test]`` has both)."""
    for module in ("cyclonedds", "rosbags"):
        try:
            __import__(module)
        except ImportError:
            if os.environ.get("CI") == "true":
                pytest.fail(f"CI must run the ROS 2 tests: {module} is missing (.[test])")
            pytest.skip(f"needs {module} (pip install 'teleoplab[test]')")


DOMAIN_ID = 23  # the tests' ROS 2 domain (one participant per process: one domain)
START_Q_RAD = (1.2, 0.9)


class Ros2World:
    """The robot process (in :data:`DOMAIN_ID`, which this process's participant joins too)
    and the commands it executed (``commands``: each the seven positions)."""

    def __init__(self) -> None:
        require_dds()
        os.environ["ROS_DOMAIN_ID"] = str(DOMAIN_ID)  # read when this process's participant is made
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), str(ROOT)]))
        cmd = [sys.executable, "-m", "tests.runtime.ros2_world", *map(repr, START_Q_RAD)]
        self.robot = subprocess.Popen(cmd, env=env, cwd=ROOT, stdout=subprocess.PIPE, text=True)
        self.commands: list[list[float]] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.robot.stdout:  # type: ignore[union-attr]
            self.commands.append([float(v) for v in line.split()])

    def close(self) -> None:
        self.robot.kill()
        self.robot.wait()
        self._reader.join(timeout=5)


def serve(q_rad: tuple[float, float], duration_s: float = 600.0) -> None:
    import numpy as np
    from cyclonedds.internal import InvalidSample

    from teleoplab.arm import pr2_topics as topics
    from teleoplab.arm.pr2 import to_pr2_joints
    from teleoplab.runtime.ros2 import dds
    from teleoplab.runtime.ros2.messages import (
        Header,
        JointState,
        JointTrajectory,
        Point,
        Pose,
        PoseStamped,
        Time,
    )

    joints = dds.writer(topics.JOINT_STATES, JointState)
    hand = dds.writer(topics.HAND_POSE, PoseStamped)
    commands = dds.reader(topics.ARM_COMMAND, JointTrajectory)
    pr2 = to_pr2_joints(np.asarray(q_rad))
    q = [float(pr2.get(n, 0.0)) for n in topics.R_ARM_JOINTS]
    end, k = time.monotonic() + duration_s, 0
    while time.monotonic() < end:
        ns = time.time_ns()
        stamp = Time(ns // 10**9, ns % 10**9)
        joints.write(JointState(Header(stamp), list(topics.R_ARM_JOINTS), q, [], []))
        if k % 4 == 0:
            x = 0.05 + 0.02 * np.sin(k / 100.0)
            hand.write(PoseStamped(Header(stamp, "shoulder"), Pose(Point(x, 0.4, 0.0))))
        for msg in commands.take(64):
            if isinstance(msg, InvalidSample):  # a commanding writer left
                continue
            names, point = list(msg.joint_names), msg.points[-1]
            q = [float(point.positions[names.index(n)]) for n in topics.R_ARM_JOINTS]
            print(" ".join(repr(v) for v in q), flush=True)
        k += 1
        time.sleep(0.002)


if __name__ == "__main__":
    serve((float(sys.argv[1]), float(sys.argv[2])))
