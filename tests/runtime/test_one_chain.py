"""One chain, two clocks: the per-tick path a live session runs on the wall clock and the
virtual clock's blocks (a full tick at each event horizon, the robot coasted between) give
the same samples, bit for bit, from the same seed and inputs, through every safety state."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import Session, SessionLogWriter, read_session
from teleoplab.mapping import population_mapping
from teleoplab.runtime.arm_control import ArmController
from teleoplab.runtime.blocks import TickGrid, TickList
from teleoplab.runtime.clock import SimClock
from teleoplab.runtime.faults import Faults, FaultyTracker
from teleoplab.runtime.loop import Runtime
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.replay import replay_log
from teleoplab.runtime.safety import SafetySupervisor
from teleoplab.runtime.session import SessionConfig, build_devices, run_session

DURATION_S = 2.4
STREAMS = ("hand", "robot_command", "robot_hand")
FAULTS = dict(dropout=[(0.50, 0.95)], nan=[(1.30, 1.34)], jump=[(1.60, 1.62)])
# (time, input): clutch to resume after the dropout's stop, an e-stop, its reset and a clutch
INPUTS = ((1.00, "clutch_on"), (1.05, "clutch_off"), (1.90, "estop"), (2.00, "reset"),
          (2.05, "clutch_on"), (2.10, "clutch_off"))  # fmt: skip


class ScriptedOperator:
    """Presses the inputs of :data:`INPUTS` at their ticks; says when it acts next."""

    def __init__(self) -> None:
        self.pending = list(INPUTS)

    def __call__(self, runtime: Runtime, t_s: float) -> None:
        while self.pending and self.pending[0][0] <= t_s + 1e-9:
            _, kind = self.pending.pop(0)
            if kind == "estop":
                runtime.estop("drill")
            elif kind == "reset":
                runtime.reset_estop()
            else:
                runtime.clutch(kind == "clutch_on")

    def horizon_s(self, now_s: float) -> float:
        return self.pending[0][0] if self.pending else math.inf


def _config() -> SessionConfig:
    reaches = {"motion": "reaches", "reach_s": 0.4, "pause_s": 0.3, "span_m": 0.35}
    return SessionConfig(
        duration_s=DURATION_S, gripper="none", haptic="none", options={"tracker": reaches}
    )


def _devices(config: SessionConfig):  # type: ignore[no-untyped-def]
    devices = build_devices(config)
    devices.tracker = FaultyTracker(devices.tracker, Faults(**FAULTS))  # type: ignore[arg-type]
    return devices


def _per_tick(path: Path) -> Runtime:
    """The live session's composition (run_session's) stepped tick by tick on virtual time."""
    config = _config()
    devices = _devices(config)
    arm = ArmController(PR2_RIGHT_ARM)
    for device in devices.all():
        device.connect()
    with SessionLogWriter(path, {}) as log:
        runtime = Runtime(
            devices,
            population_mapping(),
            arm,
            clock=SimClock(blocks=False),
            safety=SafetySupervisor(config.limits, clamp=arm.clamp),
            recorder=RuntimeRecorder(log, 1000.0, config.tracker_rate_hz),
            on_tick=ScriptedOperator(),
        )
        runtime.run(DURATION_S)
    return runtime


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> tuple[Session, Session, Path]:
    folder = tmp_path_factory.mktemp("one_chain")
    _per_tick(folder / "ticks.mcap")
    config = _config()  # run_session's virtual clock runs in blocks
    run_session(
        config,
        folder / "blocks.mcap",
        mapping=population_mapping(),
        devices=_devices(config),
        on_tick=ScriptedOperator(),
    )
    return read_session(folder / "ticks.mcap"), read_session(folder / "blocks.mcap"), folder


def test_the_two_clocks_give_the_same_samples_bit_for_bit(logs) -> None:  # type: ignore[no-untyped-def]
    ticks, blocks, _ = logs
    for name in STREAMS:
        a, b = ticks.streams[name], blocks.streams[name]
        np.testing.assert_array_equal(a.t_s, b.t_s, err_msg=name)
        np.testing.assert_array_equal(a.values, b.values, err_msg=name)
    assert [(e.t_s, e.kind, e.data) for e in ticks.events] == [
        (e.t_s, e.kind, e.data) for e in blocks.events
    ]


def test_the_samples_cross_every_safety_state_and_the_blocks_skip_most_ticks(logs) -> None:  # type: ignore[no-untyped-def]
    ticks, blocks, _ = logs
    state = ticks.streams["robot_command"].column("state")
    assert set(np.unique(state).astype(int)) == {0, 1, 2, 3, 4, 5}  # running .. e-stop
    kinds = {e.kind for e in ticks.events}
    assert {"dropout_hold", "dropout_stop", "stopped", "clutch", "estop"} <= kinds
    assert {e.data["reason"] for e in ticks.events if e.kind == "rejected_sample"} == {
        "nan",
        "jump",
    }
    n = round(DURATION_S * 1000)
    assert len(ticks.streams["timing"]) == n  # a timing row per full tick
    assert len(blocks.streams["timing"]) < 0.4 * n  # most ticks coasted
    assert blocks.metadata["timing"]["ticks"] == len(blocks.streams["timing"])


def test_a_log_of_the_blocks_replays_exactly(logs) -> None:  # type: ignore[no-untyped-def]
    _, _, folder = logs
    report = replay_log(folder / "blocks.mcap", folder / "replay.mcap")
    assert report.reproduced, report.comparisons
    replayed = read_session(folder / "replay.mcap")
    assert len(replayed.streams["timing"]) < len(replayed.streams["robot_command"])  # in blocks


@pytest.mark.parametrize("engine", ["mujoco", "compiled", "analytic"])
def test_a_coast_is_the_per_tick_calls_and_leaves_the_robot_at_the_next_tick(engine: str) -> None:
    """SimRobotArm.coast against advance/read tick by tick, each block ending with the advance
    to the next tick (the loop's next tick then finds its robot there), a command between."""
    from teleoplab.runtime.devices import JointCommand
    from teleoplab.runtime.registry import BackendContext, create_device

    ticks, blocks = (create_device("robot", "sim", BackendContext(), engine=engine) for _ in "ab")
    rng, k = np.random.default_rng(5), 1
    with ticks, blocks:
        for _ in range(40):
            q = JointCommand(*PR2_RIGHT_ARM.ik(rng.uniform([-0.1, 0.4], [0.4, 0.7])).tolist())
            assert ticks.command(q, (k - 1) * 1e-3) == blocks.command(q, (k - 1) * 1e-3)
            n = int(rng.integers(1, 12))
            times = [(k + m) * 1e-3 for m in range(n)]
            per_tick = []
            for t in times:
                ticks.advance(t)
                per_tick.append(ticks.read(t))
            ticks.advance((k + n) * 1e-3)
            states = blocks.coast(times, (k + n) * 1e-3)
            rows = [(s.x_m, s.y_m, s.q0_rad, s.q1_rad, float(s.valid)) for s in per_tick]
            assert list(states.rows) == rows and list(states.t_s) == times
            assert states.last() == per_tick[-1]
            t_next = (k + n) * 1e-3
            blocks.advance(t_next)  # nothing left to do: the state stays the one reached
            assert ticks.read(t_next) == blocks.read(t_next)
            assert ticks.hand_speed_m_s == blocks.hand_speed_m_s
            k += n + 1


def test_tick_sequences_put_each_horizon_on_the_first_tick_at_or_after_it() -> None:
    grid = TickGrid(10, 20, 1e-3)  # ticks 10 .. 19 ms
    assert grid.first_at(0, 0.012) == 2  # exactly on a tick
    assert grid.first_at(0, 0.012 + 1e-10) == 2  # a rounding error after one: that one (safe)
    assert grid.first_at(0, 0.012 + 1e-8) == 3  # really after one: the next
    assert grid.first_at(0, 0.0125) == 3
    assert grid.first_at(4, 0.0125) == 4  # never before where the loop is
    assert grid.first_at(0, 1.0) == grid.first_at(0, math.inf) == 10  # past the end
    assert grid.times(0, 2) == [0.010, 0.011]
    listed = TickList([0.010, 0.011, 0.013, 0.020], 1e-3)  # a replay's ticks, one skipped
    assert listed.first_at(0, 0.012) == 2 and listed.first_at(0, 0.013) == 2
    assert listed.first_at(1, 0.5) == 4
    at_zero = TickGrid(0, 40, 1e-3)  # 120 Hz samples in float: 1/120 s reads at 9 ms, 3/120 at 25
    assert at_zero.first_at(0, 1 / 120) == 9 and at_zero.first_at(0, 3 / 120) == 25
