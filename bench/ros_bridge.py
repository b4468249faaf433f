"""ROS 1: a session driving the PR2 twin, its tracker on a 1 kHz mocap topic (issue 18, item 8).

Processes, as in a lab: ``roscore`` (a free loopback port), the twin (``teleoplab ros twin``:
joint states, gripper state and accelerometer at 1 kHz, pressure at 24.4 Hz), a mocap
publisher (``PoseStamped`` at ``--rate`` Hz, each stamped as it is sent and numbered in
``header.seq``), and this process: a ``teleoplab run`` session (``tracker ros1``, ``robot
ros1``, ``gripper ros1``, the haptic chain on, the loop under ``SCHED_FIFO``) for
``--seconds``. Reported:

- ``e2e_p50_ms``/``e2e_p99_ms``: tracker message (its header stamp) to the robot command that
  used it, sent (the loop's end-to-end figure: the message's trip through ROS, the wait for
  the next tick, mapping, supervisor, IK and the JointTrajectory's publish);
- ``dropped``: mocap messages lost on the way to the session's tracker from the loop's first
  tick on (gaps in the ``header.seq`` rospy numbers each publisher's messages with);
  ``dropped_before_tick0``: those lost while the session started (the stream runs from the
  tracker's connection, as a lab's does; the start-up between the first pose and tick 0 held
  the tracker's receiving thread back for ~0.4 s in one run and lost 332);
- the twin's rates as a counting process (``SCHED_FIFO`` below the twin's priority, as the
  session's own subscribers run under the session's) received them during the session (``*_hz``; its
  subscribers pass every message to the count), the twin's own ticks per second
  (``twin_hz``, over its whole run), the share of the twin's ticks that started
  over a period late (it runs with ``--spin-s 0`` here: sleeping, not spinning, on a shared
  machine) and the session's deadline misses;
- then the twin alone, once per arm with the accelerometer and pressure on (``--robot planar``,
  ``cartesian``, ``pr2-arm``), for ``--twin-seconds``: ``twin_<robot>_hz`` its ticks per
  second (each tick publishes ``joint_states``, the gripper state and the accelerometer),
  ``twin_<robot>_accel_hz`` and ``twin_<robot>_pressure_hz`` as the counting process received
  them.

The twin runs under ``SCHED_FIFO`` at ``--twin-rt-priority`` (0: normal priority), as the
PR2 runs its controllers, and the mocap publisher at ``--mocap-rt-priority`` (it stands for a
mocap PC's bridge: its stamp is taken just before it sends, so a publisher preempted between
the two would count against the session), the counting process 5 below the twin; the session
as ``teleoplab run --rt-priority 20`` does: its ROS node is started inside the real-time
context, so rospy's threads (its receiving ones among them) inherit the policy.

Run it in a loopback-only namespace (``unshare -n sh -c 'ip link set lo up && python
bench/ros_bridge.py'``), with Debian's Python (a venv with ``--system-site-packages``).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from _harness import emit, parse_args

SRC = Path(__file__).parents[1] / "src"
sys.path.insert(0, str(SRC))

PUBLISHER = """
import os, sys, rospy
from geometry_msgs.msg import PoseStamped
rate_hz, seconds, priority = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[4])
if priority:  # the mocap PC's bridge: here a process among the machine's others
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
rospy.init_node("mocap", anonymous=True, disable_rosout=True)
import warnings; warnings.simplefilter("ignore")
pub = rospy.Publisher("vrpn_client_node/hand/pose", PoseStamped, queue_size=None, tcp_nodelay=True)
while pub.get_num_connections() == 0:
    rospy.sleep(0.01)
rospy.sleep(float(sys.argv[3]))
msg, n, period = PoseStamped(), 0, 1.0 / rate_hz
msg.pose.position.y, msg.pose.orientation.w = 0.40, 1.0
t0 = rospy.get_time()
while n < rate_hz * seconds and not rospy.is_shutdown():
    next_t = t0 + n * period
    rospy.sleep(max(0.0, next_t - rospy.get_time()))
    msg.header.seq = n
    msg.header.stamp = rospy.Time.now()
    msg.pose.position.x = 0.05 + 0.05 * ((n % 2000) / 2000.0)
    pub.publish(msg)
    n += 1
print(n, flush=True)
"""


COUNTER = """
import json, os, sys, time, rospy
if int(sys.argv[2]):  # as the session's own subscribers, which run under its SCHED_FIFO
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(sys.argv[2])))
from sensor_msgs.msg import JointState
from teleoplab.runtime.ros1.messages import pr2_messages
from teleoplab.runtime.ros1.node import ensure_node, subscriber
ensure_node("bench_counter", timeout_s=30.0)
m = pr2_messages()
types = {"joint_states": JointState, "accelerometer/r_gripper_motor": m.AccelerometerState,
         "pressure/r_gripper_motor": m.PressureState}
counts = dict.fromkeys(types, 0)
def counter(topic):
    def count(_):
        counts[topic] += 1
    return count
rospy.wait_for_message("joint_states", JointState, timeout=600)
# every message to the callback: what the twin sent, not what a reader of the newest keeps
subs = [subscriber(t, cls, counter(t), queue_size=10_000) for t, cls in types.items()]
seconds = float(sys.argv[1])
time.sleep(2.0)
if seconds <= 0:
    print("ready", flush=True)
    sys.stdin.readline()
before, t0 = dict(counts), time.monotonic()
if seconds > 0:
    time.sleep(seconds)
else:
    sys.stdin.readline()
window = time.monotonic() - t0
print(json.dumps({t.split("/")[0]: (counts[t] - before[t]) / window for t in counts}), flush=True)
"""
TWIN_ROBOTS = ("planar", "cartesian", "pr2-arm")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def main() -> None:
    extra = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    extra.add_argument("--seconds", type=float, default=60.0, help="session length [s]")
    extra.add_argument("--rate", type=float, default=1000.0, help="mocap rate [Hz]")
    extra.add_argument(
        "--twin-seconds", type=float, default=20.0, help="each arm's twin alone [s] (0: none)"
    )
    extra.add_argument(
        "--twin-rt-priority", type=int, default=10, help="the twin's SCHED_FIFO (0: normal)"
    )
    extra.add_argument(
        "--mocap-rt-priority", type=int, default=10, help="the mocap's SCHED_FIFO (0: normal)"
    )
    args = parse_args(__doc__.splitlines()[0], extra)
    tmp = Path(tempfile.mkdtemp())
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1")
    env.update(ROS_HOSTNAME="127.0.0.1", ROS_LOG_DIR=str(tmp), PYTHONPATH=str(SRC))
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")})
    os.environ["ROS_LOG_DIR"] = str(tmp)
    quiet = subprocess.DEVNULL
    master = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=quiet, stderr=quiet)
    priority = ["--rt-priority", str(args.twin_rt_priority)] if args.twin_rt_priority else []
    try:
        twin = _twin("planar", env, priority)
        try:
            mocap = str(args.mocap_rt_priority)
            figures = _measure(env, tmp, args.seconds, args.rate, mocap, priority)
        finally:
            summary = _stop(twin)
        figures |= _twin_figures(summary)
        for robot in TWIN_ROBOTS if args.twin_seconds > 0 else ():
            figures |= _twin_alone(robot, env, priority, args.twin_seconds)
    finally:
        master.send_signal(signal.SIGINT)
        master.wait(timeout=30)
    targets = {"e2e_p99_ms": "<= 2", "dropped": "<= 0", "joint_states_hz": ">= 990"}
    targets |= {"accelerometer_hz": ">= 990", "twin_hz": ">= 990"}
    targets |= {f"twin_{r.replace('-', '_')}_hz": ">= 990" for r in TWIN_ROBOTS}
    emit("ROS 1 bridge: session against the PR2 twin", figures, targets, as_json=args.json)


def _twin(robot: str, env: dict[str, str], priority: list[str]) -> subprocess.Popen[str]:
    command = [sys.executable, "-m", "teleoplab", "ros", "twin", "--robot", robot]
    return subprocess.Popen(
        [*command, "--spin-s", "0", *priority],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def _stop(twin: subprocess.Popen[str]) -> str:
    """Ctrl-C the twin; its summary (stderr)."""
    twin.send_signal(signal.SIGINT)
    return twin.communicate(timeout=60)[1]


def counter_priority(twin_priority: list[str]) -> int:
    """The counting process's SCHED_FIFO: below the twin's (the instrument must not take the
    twin's core), above every normal process (or normal, with a normal-priority twin)."""
    return max(int(twin_priority[-1]) - 5, 1) if twin_priority else 0


def _counter(env: dict[str, str], seconds: float, priority: int) -> subprocess.Popen[str]:
    pipe = subprocess.PIPE
    command = [sys.executable, "-c", COUNTER, str(seconds), str(priority)]
    return subprocess.Popen(command, env=env, text=True, stdin=pipe, stdout=pipe)


def _twin_alone(
    robot: str, env: dict[str, str], priority: list[str], seconds: float
) -> dict[str, float]:
    """The twin of ``robot`` with nothing but the counting process subscribed."""
    twin = _twin(robot, env, priority)
    try:
        counter = _counter(env, seconds, counter_priority(priority))
        rates = json.loads(counter.communicate(timeout=seconds + 600)[0])
    finally:
        summary = _stop(twin)
    key = f"twin_{robot.replace('-', '_')}"
    found = re.search(r"([\d.]+) ticks/s", summary)
    return {
        f"{key}_hz": float(found[1]) if found else float("nan"),
        f"{key}_accel_hz": rates["accelerometer"],
        f"{key}_pressure_hz": rates["pressure"],
    }


def _measure(
    env: dict[str, str],
    tmp: Path,
    seconds: float,
    rate_hz: float,
    mocap_priority: str,
    twin_priority: list[str],
) -> dict[str, float]:
    from teleoplab.runtime.session import SessionConfig, build_devices, run_session

    counter = _counter(env, 0.0, counter_priority(twin_priority))  # the twin's topics, apart
    assert counter.stdin is not None and counter.stdout is not None
    counter.stdout.readline()  # "ready": the twin serves, the counter is subscribed
    settle_s = 20.0  # the session builds its devices (MuJoCo, numba kernels) before tick 0
    mocap = subprocess.Popen(
        [
            sys.executable,
            "-c",
            PUBLISHER,
            str(rate_hz),
            str(seconds + 5),
            str(settle_s),
            mocap_priority,
        ],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    config = SessionConfig(
        tracker="ros1",
        robot="ros1",
        gripper="ros1",
        duration_s=seconds,
        rt_priority=20,
        options={"tracker": {"connect_timeout_s": 120.0}},
    )
    devices = build_devices(config)
    counter.stdin.write("start\n")
    counter.stdin.flush()
    tracker: Any = devices.tracker
    at_tick0: list[int] = []  # the tracker's losses before the loop's first tick

    def first_tick(_: object, __: float) -> None:
        if not at_tick0:
            at_tick0.append(tracker.missed)

    result = run_session(config, tmp / "bench.mcap", devices=devices, on_tick=first_tick)
    counter.stdin.write("stop\n")
    counter.stdin.flush()
    received = json.loads(counter.communicate(timeout=60)[0])
    rates = {f"{topic}_hz": rate for topic, rate in received.items()}
    sent = int(mocap.communicate(timeout=120)[0].split()[-1])
    e2e_ms = np.asarray(result.e2e_latency_s) * 1e3
    return {
        "seconds_s": seconds,
        "e2e_p50_ms": float(np.percentile(e2e_ms, 50)),
        "e2e_p99_ms": float(np.percentile(e2e_ms, 99)),
        "mocap_sent": float(sent),
        "mocap_received": float(tracker.received),
        "dropped": float(tracker.missed - at_tick0[0]),
        "dropped_before_tick0": float(at_tick0[0]),
        **rates,
        "miss_pct": float(result.timing.get("miss_pct", 0.0)),
        "tick_p99_ms": float(result.timing.get("tick_p99_ms", 0.0)),
    }


def _twin_figures(summary: str) -> dict[str, float]:
    """From the twin's last line: ``PR2 twin: N ticks, M over a period late (worst W ms)``."""
    pattern = r"(\d+) ticks, (\d+) over a period late \(worst ([\d.]+) ms\), (\d+) skipped"
    found = re.search(pattern, summary)
    if found is None:
        return {}
    ticks, late, worst, skipped = int(found[1]), int(found[2]), float(found[3]), int(found[4])
    rate = re.search(r"([\d.]+) ticks/s", summary)
    return {
        "twin_hz": float(rate[1]) if rate else float("nan"),
        "twin_late_pct": 100.0 * late / max(ticks, 1),
        "twin_worst_late_ms": worst,
        "twin_skipped_pct": 100.0 * skipped / max(ticks + skipped, 1),
    }


if __name__ == "__main__":
    main()
