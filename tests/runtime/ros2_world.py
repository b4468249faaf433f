"""A robot on the other side of DDS for the tests: a process that serves the ``ros2`` backends'
topics as a ROS 2 PR2 driver and mocap bridge would (``python -m tests.runtime.ros2_world Q1
Q2``), every 2 ms: ``joint_states`` with the arm where the newest ``JointTrajectory`` point put
it (it starts at planar ``Q1, Q2``), the gripper's ``JointControllerState`` (its gap going to the
newest ``Pr2GripperCommand``'s position) and an ``AccelerometerState`` of three samples, the JT
Cartesian controller's ``state`` (its ``x`` the hand where the newest ``command_pose`` put it,
in :data:`CART_FRAME`); a hand ``PoseStamped`` every 8 ms and a ``PressureState`` (22 cells a
finger) every 40 ms. Each command it executes is printed on stdout, tagged (``arm`` and the
seven positions, ``gripper`` position max_effort, ``pose`` x y z qx qy qz qw, ``posture`` and
the seven angles). ``ROS_DOMAIN_ID`` keeps tests apart."""

from __future__ import annotations

import collections
import math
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


#: this test run's ROS 2 domain (one participant per process: one domain), from the pid: test
#: runs side by side on one machine (CI jobs, worktrees) must not talk to each other's robot
DOMAIN_ID = 100 + os.getpid() % 100
START_Q_RAD = (1.2, 0.9)
START_GAP_M = 0.05
CART_FRAME = "torso_lift_link"
CART_START_M = (0.6, -0.2, 0.9)  # the hand in CART_FRAME
CART_BOX_M = "0.4,0.8,-0.5,0.1,0.7,1.1"  # x0,x1,y0,y1,z0,z1 around it (robot.ros2_cartesian)
ACCEL_M_S2 = (0.1, -0.2, 9.81)  # the samples the accelerometer sends (then + k * 1e-3 on x)
PRESSURE_COUNTS = 100  # the left fingertip's cells; the right's are twice as many


class Ros2World:
    """The robot process (in :data:`DOMAIN_ID`, which this process's participant joins too)
    and the commands it executed: ``commands[tag]`` (``"arm"``: each the seven positions)."""

    def __init__(self) -> None:
        require_dds()
        os.environ["ROS_DOMAIN_ID"] = str(DOMAIN_ID)  # read when this process's participant is made
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), str(ROOT)]))
        cmd = [sys.executable, "-m", "tests.runtime.ros2_world", *map(repr, START_Q_RAD)]
        self.robot = subprocess.Popen(cmd, env=env, cwd=ROOT, stdout=subprocess.PIPE, text=True)
        self.commands: dict[str, list[list[float]]] = collections.defaultdict(list)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.robot.stdout:  # type: ignore[union-attr]
            tag, *values = line.split()
            self.commands[tag].append([float(v) for v in values])

    def cartesian(self) -> dict[str, str]:
        """``robot.ros2_cartesian``'s options for this robot (its box)."""
        return {"workspace_m": CART_BOX_M}

    def close(self) -> None:
        self.robot.kill()
        self.robot.wait()
        self._reader.join(timeout=5)


def _say(tag: str, values: list[float]) -> None:
    print(tag, " ".join(repr(float(v)) for v in values), flush=True)


class _Robot:
    """The served state and what each command does to it."""

    def __init__(self, q_rad: tuple[float, float]) -> None:
        import numpy as np

        from teleoplab.arm import pr2_topics as topics
        from teleoplab.arm.pr2 import to_pr2_joints

        pr2 = to_pr2_joints(np.asarray(q_rad))
        self.q = [float(pr2.get(n, 0.0)) for n in topics.R_ARM_JOINTS]
        self.gap_m, self.gap_rate_m_s, self.grip_target = START_GAP_M, 0.0, (START_GAP_M, 0.0)
        self.hand = (*CART_START_M, 0.0, 0.0, 0.0, 1.0)

    def arm(self, msg: object) -> None:
        from teleoplab.arm import pr2_topics as topics

        names, point = list(msg.joint_names), msg.points[-1]  # type: ignore[attr-defined]
        self.q = [float(point.positions[names.index(n)]) for n in topics.R_ARM_JOINTS]
        _say("arm", self.q)

    def gripper(self, msg: object) -> None:
        self.grip_target = (float(msg.position), float(msg.max_effort))  # type: ignore[attr-defined]
        _say("gripper", list(self.grip_target))

    def pose(self, msg: object) -> None:
        p, o = msg.pose.position, msg.pose.orientation  # type: ignore[attr-defined]
        self.hand = (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
        _say("pose", list(self.hand))

    def posture(self, msg: object) -> None:
        _say("posture", list(msg.data))  # type: ignore[attr-defined]

    def step(self, dt_s: float) -> None:
        """The gap goes a tenth of the way to its target each step."""
        before = self.gap_m
        self.gap_m += 0.1 * (self.grip_target[0] - self.gap_m)
        self.gap_rate_m_s = (self.gap_m - before) / dt_s


def serve(q_rad: tuple[float, float], duration_s: float = 600.0) -> None:
    from cyclonedds.internal import InvalidSample

    from teleoplab.arm import pr2_topics as topics
    from teleoplab.runtime.ros2 import dds
    from teleoplab.runtime.ros2 import messages as m

    out = {
        "joints": dds.writer(topics.JOINT_STATES, m.JointState),
        "hand": dds.writer(topics.HAND_POSE, m.PoseStamped),
        "gripper": dds.writer(topics.GRIPPER_STATE, m.JointControllerState),
        "accel": dds.writer(topics.ACCELEROMETER, m.AccelerometerState),
        "pressure": dds.writer(topics.PRESSURE, m.PressureState),
        "cart": dds.writer(topics.CART_STATE, m.JTCartesianControllerState),
    }
    robot = _Robot(q_rad)
    commands = [
        (dds.reader(topics.ARM_COMMAND, m.JointTrajectory), robot.arm),
        (dds.reader(topics.GRIPPER_COMMAND, m.Pr2GripperCommand), robot.gripper),
        (dds.reader(topics.CART_COMMAND_POSE, m.PoseStamped), robot.pose),
        (dds.reader(topics.CART_COMMAND_POSTURE, m.Float64MultiArray), robot.posture),
    ]
    end, k, dt_s = time.monotonic() + duration_s, 0, 0.002
    left = [PRESSURE_COUNTS] * 22
    while time.monotonic() < end:
        ns = time.time_ns()
        header = m.Header(m.Time(ns // 10**9, ns % 10**9))
        out["joints"].write(m.JointState(header, list(topics.R_ARM_JOINTS), robot.q, [], []))
        robot.step(dt_s)
        target, max_effort = robot.grip_target
        out["gripper"].write(m.JointControllerState(header, target, robot.gap_m,
                                                    robot.gap_rate_m_s, robot.gap_m - target,
                                                    dt_s, max_effort))  # fmt: skip
        x, y, z = ACCEL_M_S2
        samples = [m.Vector3(x + (3 * k + i) * 1e-3, y, z) for i in range(3)]
        out["accel"].write(m.AccelerometerState(header, samples))
        h = robot.hand
        pose = m.Pose(m.Point(*h[:3]), m.Quaternion(*h[3:]))
        x = m.PoseStamped(m.Header(header.stamp, CART_FRAME), pose)
        out["cart"].write(m.JTCartesianControllerState(m.Header(header.stamp, CART_FRAME), x))
        if k % 4 == 0:
            hand_x = 0.05 + 0.02 * math.sin(k / 100.0)
            out["hand"].write(m.PoseStamped(m.Header(header.stamp, "shoulder"),
                                            m.Pose(m.Point(hand_x, 0.4, 0.0))))  # fmt: skip
        if k % 20 == 0:
            out["pressure"].write(m.PressureState(header, left, [2 * c for c in left]))
        for reader, execute in commands:
            for msg in reader.take(64):
                if not isinstance(msg, InvalidSample):  # (a commanding writer left)
                    execute(msg)
        k += 1
        time.sleep(dt_s)


if __name__ == "__main__":
    serve((float(sys.argv[1]), float(sys.argv[2])))
