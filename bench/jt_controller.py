"""The PR2 arm's Jacobian-transpose pose controller (§5.2.3): its step, its tracking, settling.

- ``jt_step_*_us``: one tick of :class:`teleoplab.sim.jt_controller.JTCartesianController`
  (``mj_jacSite`` and the compiled law) inside the physics loop, timed call by call while the
  arm moves (issue 17: median <= 20 µs in the 1 kHz loop).
- tracking: a live-session chain on the simulated clock (``--robot pr2-arm --tracker sim``:
  a person of the population copying calibration motion ch2/1, given in the frame of §5.2.3,
  position only, so the orientation is held) for ``--duration`` s; the error between the
  gripper and the supervisor's command at every tick after the first second, in mm (the
  command is the hand clamped to the arm's box: ``clamped_fraction`` of the ticks); again
  without the posture term (``*_no_posture``: ``k_posture`` 0).
- settling: from rest at home, a 5 cm step forward and a 20° turn about Z; the time until the
  error is within ``1 cm`` / ``1°`` for good, and what is left after 3 s.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _harness import emit, parse_args

sys.path.insert(0, str(Path(__file__).parents[1] / "src"))

from scipy.spatial.transform import Rotation

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.session import SessionConfig, run_session
from teleoplab.sim import mjcf
from teleoplab.sim.jt_controller import JTCartesianController
from teleoplab.sim.scene import PickPlaceScene

TARGETS = {"jt_step_median_us": "<= 20"}


def step_times_us(steps: int) -> np.ndarray:
    scene = PickPlaceScene("block", robot="pr2-arm")
    jt = JTCartesianController(scene.model, scene.data)
    times = np.empty(steps)
    i = 0
    pc = time.perf_counter_ns

    def timed() -> None:
        nonlocal i
        t0 = pc()
        jt.step()
        times[i % steps] = (pc() - t0) / 1e3
        i += 1

    scene.control = timed
    home = np.array(mjcf.HAND_HOME_M)
    scene.step(200)  # warm: the kernel loaded, the caches filled
    i = 0
    for k in range(steps // 500):  # a new target every 0.5 s: the arm keeps moving
        jt.command(home + 0.05 * np.array([np.cos(k), np.sin(k), 0.5 * np.sin(2 * k)]))
        scene.step(500)
    return times[: min(i, steps)]


def tracking(duration_s: float, k_posture: float) -> dict[str, float]:
    config = SessionConfig(
        tracker="sim", robot="pr2-arm", gripper="none", haptic="none", clock="sim",
        duration_s=duration_s, view3d=False, options={"robot": {"k_posture": k_posture}},
    )  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "arm.mcap"
        run_session(config, log)
        s = read_session(log)
    cmd, robot = s.streams["robot_command"], s.streams["robot_hand"]
    keep = cmd.t_s >= 1.0
    err_mm = 1e3 * np.linalg.norm(robot.values[keep, :3] - cmd.values[keep, :3], axis=1)
    inside = ~cmd.column("clamped")[keep].astype(bool)
    return {
        "track_pos_rms_unclamped_mm": float(np.sqrt(np.mean(err_mm[inside] ** 2))),
        "track_pos_rms_mm": float(np.sqrt(np.mean(err_mm**2))),
        "track_pos_p95_mm": float(np.percentile(err_mm, 95)),
        "track_pos_max_mm": float(err_mm.max()),
        "command_path_m": float(np.linalg.norm(np.diff(cmd.values[:, :3], axis=0), axis=1).sum()),
        "clamped_fraction": float(np.mean(cmd.column("clamped")[keep])),
    }


def settling(kind: str) -> tuple[float, float]:
    """(settling time s, error left after 3 s) of a 5 cm step forward or a 20° turn."""
    scene = PickPlaceScene("block", robot="pr2-arm")
    jt = JTCartesianController(scene.model, scene.data)
    scene.control = jt.step
    home = np.array(mjcf.HAND_HOME_M)
    if kind == "pos":
        jt.command(home + np.array([0.05, 0.0, 0.0]))
    else:
        jt.command(home, Rotation.from_euler("z", 20, degrees=True).as_quat(scalar_first=True))
    band = 0.01 if kind == "pos" else np.radians(1.0)
    last_out = 0.0
    err = 0.0
    for k in range(3000):
        scene.step(1)
        pos, ang = jt.pose_error()
        err = pos if kind == "pos" else ang
        if err > band:
            last_out = (k + 1) * scene.dt_s
    return last_out, err


def main() -> None:
    parser = __import__("argparse").ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--duration", type=float, default=20.0)
    args = parse_args(__doc__.splitlines()[0], parser)
    times = step_times_us(args.steps)
    figures = {
        "jt_step_median_us": float(np.median(times)),
        "jt_step_p99_us": float(np.percentile(times, 99)),
    }
    figures.update(tracking(args.duration, 15.0))
    no_posture = tracking(args.duration, 0.0)
    figures.update({f"{k}_no_posture": v for k, v in no_posture.items() if "track" in k})
    t_pos, left_pos = settling("pos")
    t_rot, left_rot = settling("rot")
    figures.update(
        {
            "settle_5cm_to_1cm_s": t_pos,
            "left_after_3s_5cm_mm": 1e3 * left_pos,
            "settle_20deg_to_1deg_s": t_rot,
            "left_after_3s_20deg_deg": float(np.degrees(left_rot)),
        }
    )
    emit("JT Cartesian pose control of the PR2 arm", figures, TARGETS, as_json=args.json)


if __name__ == "__main__":
    main()
