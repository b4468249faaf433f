"""LSL in 3-D: a mocap stream with a z channel drives a Cartesian session, and the outlets
publish the Cartesian layout (loopback only, src/teleoplab/runtime/lsl_api.cfg)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from teleoplab.runtime.lsl_config import LSL_API_CFG

os.environ.setdefault("LSLAPICFG", str(LSL_API_CFG))  # before pylsl is ever imported
pylsl = pytest.importorskip("pylsl")

from teleoplab.io.sessionlog import read_session  # noqa: E402
from teleoplab.runtime.backends.lsl import LslOutlets  # noqa: E402
from teleoplab.runtime.cartesian import TableMapping  # noqa: E402
from teleoplab.runtime.devices import CartesianCommand, CartesianState  # noqa: E402
from teleoplab.runtime.replay import replay_log  # noqa: E402
from teleoplab.runtime.safety import SafetyOutput, SafetyState  # noqa: E402
from teleoplab.runtime.session import SessionConfig, build_devices, run_session  # noqa: E402

pytestmark = pytest.mark.lsl
SRC = Path(__file__).parents[2] / "src"
RATE_HZ = 120.0

# The mocap stand-in: a slow 3-D loop around the robot hand's start (x, y, z, valid), the
# same function here and in the publisher process (same floats on the same machine).
POSITION = """
import math
def position(n, cx, cy, cz):
    t = n / 120.0
    return (cx + 0.03 * math.sin(1.5 * t), cy + 0.02 * math.sin(t), cz + 0.04 * math.sin(2.0 * t))
"""
PUBLISHER = (
    POSITION
    + """
import sys, time, pylsl
name, cx, cy, cz, duration = sys.argv[1], *map(float, sys.argv[2:6])
info = pylsl.StreamInfo(name, "Mocap", 4, 120.0, "double64", name)
chans = info.desc().append_child("channels")
for label in ("x_m", "y_m", "z_m", "valid"):
    chans.append_child("channel").append_child_value("label", label)
outlet = pylsl.StreamOutlet(info)
print("streaming", flush=True)
t0, n = time.perf_counter(), 0
while n / 120.0 < duration:
    time.sleep(max(0.0, t0 + n / 120.0 - time.perf_counter()))
    outlet.push_sample([*position(n, cx, cy, cz), 1.0], pylsl.local_clock())
    n += 1
"""
)


def _position() -> object:
    scope: dict[str, object] = {}
    exec(POSITION, scope)
    return scope["position"]


@pytest.mark.slow
def test_a_3d_mocap_stream_drives_a_cartesian_session(tmp_path: Path):
    name = f"teleoplab_test_hand3d_{os.getpid()}"
    config = SessionConfig(
        tracker="lsl",
        robot="cartesian",
        gripper="none",
        haptic="none",
        clock="wall",
        duration_s=1.5,
        publish_lsl=True,
        options={
            "tracker": {
                "name": name,
                "resolve_timeout_s": 30.0,
                "z_channel": 2,
                "valid_channel": 3,
            }
        },
    )
    devices = build_devices(config)
    centre = [float(v) for v in devices.robot.station.scene.hand_pos_m()]  # type: ignore[attr-defined]
    env = {**os.environ, "PYTHONPATH": str(SRC), "LSLAPICFG": str(LSL_API_CFG)}
    publisher = subprocess.Popen(
        [sys.executable, "-c", PUBLISHER, name, *map(repr, centre), "30"],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert publisher.stdout is not None and "streaming" in publisher.stdout.readline()
        run_session(config, tmp_path / "lsl3d.mcap", mapping=TableMapping(), devices=devices)
    finally:
        publisher.kill()
        publisher.wait(timeout=5)

    s = read_session(tmp_path / "lsl3d.mcap")
    hand = s.streams["hand"]
    assert hand.fields[:4] == ("x_m", "y_m", "z_m", "valid") and len(hand) >= 60
    # every sample, z included, is exactly one the publisher sent (double64 end to end)
    position = _position()
    sent = {position(n, *centre) for n in range(int(30 * RATE_HZ))}  # type: ignore[operator]
    assert all(tuple(row) in sent for row in hand.values[:, :3])
    assert np.ptp(hand.column("z_m")) > 0.01  # the stream moved the hand up and down
    # the command follows the mapped hand in 3-D (the table identity): a sample moves the
    # target < 1 mm, the supervisor moves the command up to 1.5 mm a tick, so once it has
    # caught up with the start (0.1 s), the command is the sample exactly by the tick before
    # the next one (when 4 or more ticks apart and running: a stall of this loaded machine
    # may hold or stop it)
    cmd = s.streams["robot_command"]
    at = np.searchsorted(cmd.t_s, hand.t_s)
    before_next = at[1:] - 1
    state = cmd.column("state")[before_next]
    ok = (at[1:] - at[:-1] >= 4) & (hand.t_s[:-1] > 0.1) & (state == float(SafetyState.RUNNING))
    mapped = hand.values[:-1, 5:8]
    assert np.array_equal(cmd.values[before_next, :3][ok], mapped[ok])
    if ok.sum() < 30:  # few quiet stretches: the loop fell behind (a loaded machine) or the
        # supervisor answered a fault; either must show in the log
        faults = {"estop", "dropout_hold", "dropout_stop"} & {e.kind for e in s.events}
        assert faults or s.metadata["timing"]["stalls"] > 0, (int(ok.sum()), s.events)
    # the real-time 3-D session replays exactly in simulated time
    assert replay_log(tmp_path / "lsl3d.mcap", tmp_path / "replay.mcap").reproduced


def test_the_outlets_publish_the_cartesian_layout():
    prefix = f"teleoplab_test_{os.getpid()}"
    outlets = LslOutlets(1000.0, prefix=prefix, dims=3)
    found = pylsl.resolve_byprop("name", f"{prefix}_robot", 1, 10.0)
    assert found
    inlet = pylsl.StreamInlet(found[0])
    info = inlet.info(timeout=5.0)
    chan = info.desc().child("channels").child("channel")
    labels = []
    while not chan.empty():
        labels.append(chan.child_value("label"))
        chan = chan.next_sibling()
    assert tuple(labels) == LslOutlets.ROBOT_CARTESIAN
    assert info.desc().child_value("frame") == "table"
    inlet.open_stream(timeout=5.0)
    rows = []
    for k in range(5):
        out = SafetyOutput(9.0, 9.0, SafetyState.HOLD, False, False, "", 9.0)
        sent = CartesianCommand(0.1 + k, -0.2, 0.15 + math.pi)
        state = CartesianState(0.0, 0.11, -0.21, 0.16 + k, True)
        outlets.publish(k * 1e-3, out, sent, state, None)
        rows.append([*(sent.x_m, sent.y_m, sent.z_m), 0.11, -0.21, 0.16 + k, float(out.state)])
    got = []
    while len(got) < 5:
        sample, stamp = inlet.pull_sample(timeout=5.0)
        assert stamp is not None
        got.append(sample)
    assert got == rows  # the servo target sent, the measured hand, the supervisor state
