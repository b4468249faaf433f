"""A real ROS 1 world for the tests: ``roscore`` on a free loopback port, the PR2 twin
(``teleoplab ros twin``) as its own process, and a mocap hand publishing ``PoseStamped`` at
120 Hz from this process's node. Without ROS the tests that need it skip, saying why; with
``CI=true`` that skip is a failure (CI installs ROS: .ci/run)."""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import xmlrpc.client
from pathlib import Path
from typing import Any

import pytest

from teleoplab.arm import pr2_topics as topics
from teleoplab.runtime.ros1.messages import ros_missing

SRC = Path(__file__).resolve().parents[2] / "src"
TWIN_READY_S = 180.0  # a cold twin compiles its sensor kernels (numba) first


def require_ros() -> None:
    """Skip (a failure under CI=true) unless rospy, genpy and roscore are here."""
    reason = ros_missing()
    if reason is None and subprocess.run(["which", "roscore"], capture_output=True).returncode:
        reason = "roscore is not on PATH (Debian: apt-get install ros-core)"
    if reason is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI must run the ROS tests: {reason}")
        pytest.skip(reason)


MASTER_READY_S = 60.0  # roslaunch starts rosmaster in a few seconds, more on a loaded CI box


def start_master(port: int, log_dir: Path) -> subprocess.Popen[bytes]:
    """``roscore -p port`` in its own process group (stop it with :func:`os.killpg`), returned
    once its master answers: a client started earlier (``rostopic``) would exit 1 at once."""
    master = subprocess.Popen(
        ["roscore", "-p", str(port)],
        env=ros_env(log_dir, master_port=port),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + MASTER_READY_S
    while True:
        try:
            master_pid(port)
            return master
        except OSError:
            if master.poll() is not None:
                raise RuntimeError(f"roscore -p {port} exited {master.returncode}") from None
            if time.monotonic() > deadline:
                os.killpg(master.pid, signal.SIGKILL)
                raise RuntimeError(f"roscore -p {port} silent for {MASTER_READY_S} s") from None
            time.sleep(0.1)


def master_pid(port: int) -> int:
    """The pid of the rosmaster on ``port`` (roslaunch runs it in its own process group)."""
    code, _, pid = xmlrpc.client.ServerProxy(f"http://127.0.0.1:{port}").getPid("/tests")
    assert code == 1
    return int(pid)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def ros_env(log_dir: Path, namespace: str = "", master_port: int | None = None) -> dict[str, str]:
    """The environment of a process of this world (the twin, a session); ``master_port``:
    another master's."""
    env = dict(os.environ)
    if master_port is not None:
        env["ROS_MASTER_URI"] = f"http://127.0.0.1:{master_port}"
    env.update(
        ROS_IP="127.0.0.1",
        ROS_HOSTNAME="127.0.0.1",
        ROS_LOG_DIR=str(log_dir),
        PYTHONPATH=os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")]),
        MPLBACKEND="Agg",
    )
    if namespace:
        env["ROS_NAMESPACE"] = namespace
    return env


class RosWorld:
    """roscore and the twin; :meth:`start_twin` starts another twin in a namespace."""

    def __init__(self, tmp: Path) -> None:
        require_ros()
        self.tmp = tmp
        self.port = free_port()
        os.environ["ROS_MASTER_URI"] = f"http://127.0.0.1:{self.port}"
        os.environ.update(ROS_IP="127.0.0.1", ROS_HOSTNAME="127.0.0.1", ROS_LOG_DIR=str(tmp))
        self.env = ros_env(tmp)
        self.master = start_master(self.port, tmp)
        from teleoplab.runtime.ros1.node import ensure_node

        ensure_node("teleoplab_tests", timeout_s=30.0)
        self.twin = self.start_twin()
        self._cartesian: subprocess.Popen[bytes] | None = None
        self._hand_stop = threading.Event()
        self._hand = threading.Thread(target=self._publish_hand, daemon=True)
        self._hand.start()

    def start_twin(self, namespace: str = "", *extra: str) -> subprocess.Popen[bytes]:
        """A twin process (``namespace``: its topics under it), running once it publishes."""
        twin = subprocess.Popen(
            [sys.executable, "-m", "teleoplab", "ros", "twin", "--spin-s", "0", *extra],
            env=ros_env(self.tmp, namespace),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        self.wait_for(f"{namespace}/{topics.JOINT_STATES}", "sensor_msgs/JointState", twin)
        return twin

    def cartesian(self, namespace: str = "cart") -> dict[str, str]:
        """A twin of the PR2's 7-DOF arm under the JT Cartesian topics (started once, in
        ``namespace``, its scene served live to Foxglove on :attr:`foxglove_port`) and the
        options of ``robot.ros1_cartesian`` for its topics."""
        if self._cartesian is None:
            self.foxglove_port = free_port()
            self._cartesian = self.start_twin(
                namespace, "--robot", "pr2-arm", "--foxglove", str(self.foxglove_port)
            )
        names = {"command_topic": topics.CART_COMMAND_POSE,
                 "posture_topic": topics.CART_COMMAND_POSTURE,
                 "state_topic": topics.CART_STATE,
                 "workspace_param": topics.CART_WORKSPACE_PARAM}  # fmt: skip
        return {k: f"{namespace}/{v}" for k, v in names.items()}

    def wait_for(self, topic: str, type_name: str, process: Any = None) -> Any:
        import roslib.message
        import rospy

        cls = roslib.message.get_message_class(type_name)
        deadline = time.monotonic() + TWIN_READY_S
        while time.monotonic() < deadline:
            if process is not None and process.poll() is not None:
                raise RuntimeError(f"the twin exited: {process.stderr.read().decode()[-2000:]}")
            try:
                return rospy.wait_for_message(topic, cls, timeout=1.0)
            except rospy.ROSException:
                continue
        raise RuntimeError(f"nothing on {topic} within {TWIN_READY_S} s")

    def _publish_hand(self) -> None:
        import rospy
        from geometry_msgs.msg import PoseStamped

        pub = rospy.Publisher(topics.HAND_POSE, PoseStamped, queue_size=1, tcp_nodelay=True)
        n = 0
        while not self._hand_stop.wait(1 / 120):
            msg = PoseStamped()
            msg.header.stamp = rospy.Time.now()
            msg.pose.position.x = 0.05 + 0.02 * math.sin(n / 60.0)
            msg.pose.position.y = 0.40
            msg.pose.orientation.w = 1.0
            pub.publish(msg)
            n += 1
        pub.unregister()

    @staticmethod
    def stop_process(process: subprocess.Popen[bytes], sig: int = signal.SIGINT) -> None:
        if process.poll() is None:
            process.send_signal(sig)
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()

    def close(self) -> None:
        self._hand_stop.set()
        self._hand.join(timeout=5)
        self.stop_process(self.twin)
        if self._cartesian is not None:
            self.stop_process(self._cartesian)
        self.stop_process(self.master)  # roslaunch stops rosmaster and rosout on SIGINT
