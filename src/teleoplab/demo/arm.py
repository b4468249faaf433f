"""Demo section: the PR2 right arm under Jacobian-transpose pose control (§5.2.3), driven by a
scripted hand pose over the pick-and-place table: an overhead view and the joints over time.

A reach, not a whole pick-and-place trial (``teleoplab study pick-and-place --robot pr2-arm``
runs those): the hand goes from the gripper's start to above the block, turning the wrist on
the way, and down to grasp height.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from teleoplab.demo import DemoSection, Figure
from teleoplab.demo._plots import save_figure
from teleoplab.runtime.devices import HandSample, HandTracker

ORDER = 55
#: The scripted hand in the frame of §5.2.3 (centred at the start, X forward, Y left, Z up):
#: (time s, position m, yaw deg) way points, minimum-jerk between them.
WAYPOINTS = (
    (0.0, (0.0, 0.0, 0.0), 0.0),
    (2.0, (0.22, 0.0, 0.0), 25.0),
    (3.5, (0.22, 0.0, 0.0), 0.0),
    (5.0, (0.22, 0.0, -0.09), 0.0),
)


class _ScriptedHand(HandTracker):
    """A 120 Hz hand pose through :data:`WAYPOINTS` (the demo's operator)."""

    dims = 3

    def __init__(self) -> None:
        super().__init__()
        self._next = 0

    def read(self, now_s: float) -> HandSample | None:
        k = math.floor(now_s * 120.0 + 1e-9)
        if k < self._next:
            return None
        self._next = k + 1
        t = k / 120.0
        pos, yaw = pose_at(t)
        half = math.radians(yaw) / 2
        quat = (math.cos(half), 0.0, 0.0, math.sin(half))
        return HandSample(t, pos[0], pos[1], True, pos[2], quat)


def pose_at(t_s: float) -> tuple[np.ndarray, float]:
    """The scripted hand's position [m] and yaw [deg] at ``t_s``."""
    from teleoplab.runtime.backends.sim import minimum_jerk

    for (t0, p0, y0), (t1, p1, y1) in itertools.pairwise(WAYPOINTS):
        if t_s <= t1:
            s = minimum_jerk((t_s - t0) / (t1 - t0))
            return np.add(p0, s * np.subtract(p1, p0)), y0 + s * (y1 - y0)
    return np.asarray(WAYPOINTS[-1][1], dtype=float), WAYPOINTS[-1][2]


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    import matplotlib

    matplotlib.use("Agg")
    from teleoplab.io.sessionlog import read_session
    from teleoplab.runtime.backends.sim_pr2_arm import SimPR2Arm
    from teleoplab.runtime.loop import Devices
    from teleoplab.runtime.registry import BackendContext
    from teleoplab.runtime.session import SessionConfig, run_session

    duration = WAYPOINTS[-1][0] + 1.0
    config = SessionConfig(
        robot="pr2-arm", gripper="none", haptic="none", clock="sim", duration_s=duration,
        seed=seed, view3d=False,
    )  # fmt: skip
    robot = SimPR2Arm(BackendContext(seed=seed, duration_s=duration))
    devices = Devices(tracker=_ScriptedHand(), robot=robot, gripper=None, haptic=None)
    joints: list[np.ndarray] = []
    sc = robot.station.scene

    def record(runtime: object, t_s: float) -> None:
        joints.append(np.r_[t_s, sc.data.qpos[sc.qadr_arm]])

    log = out_dir / "arm.mcap"
    run_session(config, log, devices=devices, on_tick=record)
    session = read_session(log)
    q = np.array(joints)
    hand, cmd = session.streams["robot_hand"], session.streams["robot_command"]
    end_err_mm = 1e3 * float(np.linalg.norm(hand.values[-1, :3] - cmd.values[-1, :3]))
    figures = [
        _overhead(robot.origin_m, hand.values, cmd.values, out_dir / "arm_overhead.png"),
        _joints(q, out_dir / "arm_joints.png"),
    ]
    return DemoSection(
        title="The PR2 arm under pose control (5.2.3)",
        summary=(
            "The PR2's seven-joint right arm (pr2_description) carries the pick-and-place "
            "gripper; the PR2's Jacobian-transpose controller drives it in the 1 kHz loop to "
            "a scripted hand pose: a reach to above the block turning the wrist 25 degrees and "
            f"back, then down to grasp height. At the end the gripper is {end_err_mm:.1f} mm "
            "from the command (docs/arm.md)."
        ),
        figures=figures,
        numbers={"end_error_mm": end_err_mm, "ticks": len(q)},
    )


def _overhead(origin: np.ndarray, hand: np.ndarray, cmd: np.ndarray, path: Path) -> Figure:
    import matplotlib.pyplot as plt

    from teleoplab.sim import mjcf

    fig, ax = plt.subplots(figsize=(5, 5))
    tx, ty = mjcf.TABLE_HALF_M
    ax.add_patch(plt.Rectangle((-tx, -ty), 2 * tx, 2 * ty, color="0.9"))
    for (x, y), colour in ((mjcf.WHITE_XY_M, "0.6"), (mjcf.BLUE_XY_M, "tab:blue")):
        ax.add_patch(plt.Circle((x, y), mjcf.TARGET_RADIUS_M, fill=False, color=colour))
    ax.plot(cmd[:, 0] + origin[0], cmd[:, 1] + origin[1], lw=2, label="command (hand)")
    ax.plot(hand[:, 0] + origin[0], hand[:, 1] + origin[1], "--", lw=1.5, label="gripper")
    ax.set_aspect("equal")
    ax.set_xlabel("table x, forward [m]")
    ax.set_ylabel("table y, left [m]")
    ax.legend(fontsize=8)
    return save_figure(
        fig, path, "Seen from above: the gripper follows the hand from its start to the block."
    )


def _joints(q: np.ndarray, path: Path) -> Figure:
    import matplotlib.pyplot as plt

    from teleoplab.sim.pr2_description import JOINTS

    fig, axes = plt.subplots(7, 1, figsize=(7, 9), sharex=True)
    for ax, joint, column in zip(axes, JOINTS, q[:, 1:].T, strict=True):
        ax.plot(q[:, 0], column, lw=1)
        if joint.limits_rad is not None:
            for bound in joint.limits_rad:
                if abs(bound - column).min() < 0.5:
                    ax.axhline(bound, color="tab:red", lw=0.8, ls=":")
        ax.set_ylabel(joint.name.removeprefix("r_").removesuffix("_joint"), fontsize=7)
    axes[-1].set_xlabel("session time [s]")
    return save_figure(
        fig,
        path,
        "The seven joints [rad] (dotted: a limit within 0.5 rad): the JT law spreads the "
        "reach and the wrist's turn over the whole arm.",
    )
