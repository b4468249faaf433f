"""The chain counts what it had to fix: samples whose target it clamped onto the workspace,
samples it rejected as gaps and their runs; the joint targets stay reachable throughout."""

from __future__ import annotations

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import read_session
from teleoplab.mapping import population_mapping
from teleoplab.runtime.faults import Faults, FaultyTracker
from teleoplab.runtime.session import SessionConfig, build_devices, run_session


def test_clamped_and_gap_samples_are_counted_and_the_commands_stay_reachable(tmp_path) -> None:  # type: ignore[no-untyped-def]
    reaches = {"motion": "reaches", "reach_s": 1.5, "pause_s": 0.2, "span_m": 1.4}
    config = SessionConfig(
        duration_s=3.0, gripper="none", haptic="none", options={"tracker": reaches}
    )
    devices = build_devices(config)
    # three gaps of the tracker, each within the supervisor's jump tolerance (0.10 m) at the
    # hand's speed: since issue 15 a gap the hand outruns ends in a stop (it used to resume by
    # following the far sample), and a stopped robot clamps nothing
    nan = [(0.40, 0.42), (1.00, 1.02), (1.60, 1.62)]
    devices.tracker = FaultyTracker(devices.tracker, Faults(nan=nan))
    seen = []
    run_session(
        config,
        tmp_path / "c.mcap",
        mapping=population_mapping(),
        devices=devices,
        on_tick=lambda runtime, t_s: seen.append(runtime.counts),
    )
    counts = seen[-1].as_dict()
    s = read_session(tmp_path / "c.mcap")
    hand = s.streams["hand"]
    gaps = np.isnan(hand.column("x_m"))
    assert counts["samples"] == len(hand) == 360
    assert counts["gap_samples"] == gaps.sum() > 5 and counts["gap_episodes"] == 3
    # a sample the supervisor took (not a gap, not a jump) whose mapped hand is out of reach
    jumps = [e.t_s for e in s.events if e.kind == "rejected_sample" and e.data["reason"] == "jump"]
    taken = ~gaps & ~np.isin(hand.t_s, jumps)
    mapped = np.column_stack([hand.column("mapped_x_m"), hand.column("mapped_y_m")])
    outside = np.zeros(len(hand), dtype=bool)
    outside[taken] = ~PR2_RIGHT_ARM.reachable(mapped[taken])
    assert counts["clamped_samples"] == outside.sum() > 20
    # the joint targets sent are elbow-out IK of reachable points (a straight, speed-capped
    # move between two clamped targets may cut the inner edge; IK then holds the joints)
    command = s.streams["robot_command"]
    q = np.column_stack([command.column("q0_rad"), command.column("q1_rad")])
    assert PR2_RIGHT_ARM.reachable(PR2_RIGHT_ARM.fk(q)).all()
