"""The pick-and-place task (§5.3) against the PR2 twin over a real roscore (issue 18): the same
session as the simulated one (``run_pick_and_place_session``), its robot the 7-DOF twin
(``teleoplab ros twin --robot pr2-arm``, a process of its own) over ``robot.ros1_cartesian``
and ``gripper.ros1``, the scene seen over the twin's ``object_pose`` and ``platform`` topics
and reset over ``teleoplab/reset_object``; the log is scored by the study's ``trial_table``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from teleoplab.io.sessionlog import read_session
from teleoplab.sim.scene import target_surface_m
from teleoplab.studies.pick_and_place.metrics import trial_table

from .ros1_world import RosWorld, ros_env

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: the simulated person (seed 0) lifts the block at 4.7 s on the sim chain, at 7.2 s against
#: the twin here (the JT arm lagging over ROS; 2026-12-25, load average 4)
TRIAL_S = 9.0
SESSION = f"""
import sys
from teleoplab.haptics import HapticModes
from teleoplab.studies.pick_and_place.live import RuntimeTrials, run_pick_and_place_session

spec = RuntimeTrials(modes=HapticModes(grip=True, contact=False, vibration=False), trials=1,
                     max_trial_s={TRIAL_S}, seed=0, robot="pr2-arm", link="ros1")
patient = {{"stale_after_s": 5.0}}  # a busy test machine delays the twin's ticks by tens of ms
# SCHED_FIFO (as CI runs, as root): at normal priority a busy machine's late ticks made the
# person's samples drop out and the supervisor stop the robot
_, protocol = run_pick_and_place_session(spec, sys.argv[1], clock="wall", rt_priority=20,
                                         options={{"robot": patient, "gripper": patient}})
assert protocol.done
"""


def test_a_pick_and_place_trial_runs_against_the_twin_and_is_scored(
    ros1_world: RosWorld, tmp_path: Path
) -> None:
    ros1_world.cartesian("cart")  # the 7-DOF twin, its topics under /cart
    log = tmp_path / "pnp.mcap"
    run = subprocess.run([sys.executable, "-c", SESSION, str(log)],
                         env=ros_env(ros1_world.tmp, "/cart"), capture_output=True, text=True,
                         timeout=600)  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    s = read_session(log)
    assert s.complete
    config = s.metadata["configuration"]
    assert (config["robot"], config["gripper"]) == ("ros1_cartesian", "ros1")
    kinds = [e.kind for e in s.events]
    assert kinds.count("trial_start") == kinds.count("trial_end") == kinds.count("survey") == 1
    table = trial_table(s)  # the study's own scoring
    assert len(table) == 1
    row = table.iloc[0]
    assert (row["group"], row["from"], row["to"]) == ("block", "white", "blue")
    # the object as the twin's mocap topic showed it: standing on the white target, where the
    # experimenter's reset (teleoplab/reset_object) put it at the block's start
    g = s.streams["gripper"]
    white = target_surface_m("white")
    first = np.array([g.column(f"object_{a}_m")[0] for a in "xyz"])
    np.testing.assert_allclose(first, white + np.array([0.0, 0.0, 0.0005]), atol=0.003)
    # the platform's DAQ topic, in session time, inside the session (how many of its rows
    # arrive depends on the twin keeping up: a starved twin drops its queued messages)
    p = s.streams["platform"]
    assert len(p) >= 10 and np.all(np.diff(p.t_s) > 0)
    assert 0.0 <= p.t_s[0] < p.t_s[-1] <= g.t_s[-1] + 0.1
    assert np.abs(np.median(p.column("force_n"))) < 0.5  # tared at rest: nothing on the blue
    # the person reached for the object they saw: their hand (the tracker's samples, whatever
    # the supervisor then let through to a late twin) came over it
    person = s.streams["hand"]
    xy = np.column_stack([person.column("x_m"), person.column("y_m")])
    to_object = np.linalg.norm(xy - first[:2], axis=1)
    assert to_object[0] > 0.1 and to_object.min() < 0.02, (to_object[0], to_object.min())
    hand = s.streams["robot_hand"]
    if hand.column("valid").all() and g.column("object_lift_m").max() > 0.01:
        # the twin kept up (not starved): the lift is scored as on the sim chain
        assert np.isfinite(row["peak_grip_force_n"]) and row["peak_grip_force_n"] > 0
