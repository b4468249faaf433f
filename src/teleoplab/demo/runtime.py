"""Demo section: a logged simulated session with a tracker dropout, its exact replay, its
export to tables, and the loop's latency in real time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from teleoplab.demo import DemoSection, Figure
from teleoplab.demo._plots import save_figure

ORDER = 60


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    import matplotlib

    matplotlib.use("Agg")
    from teleoplab.io.sessionlog import read_session
    from teleoplab.io.sessionlog_export import export_session
    from teleoplab.runtime.faults import Faults, FaultyTracker
    from teleoplab.runtime.replay import replay_log
    from teleoplab.runtime.session import SessionConfig, build_devices, run_session

    duration = 6.0 if quick else 20.0
    config = SessionConfig(duration_s=duration, seed=seed, metadata={"subject": "demo"})
    devices = build_devices(config)
    devices.tracker = FaultyTracker(devices.tracker, Faults(dropout=[(3.0, 3.6)]))
    log = out_dir / "session.mcap"

    def operator(runtime: object, t_s: float) -> None:  # re-engages after the dropout
        if round(t_s * 1000) in (4500, 4700):
            runtime.clutch(round(t_s * 1000) == 4500)  # type: ignore[attr-defined]

    run_session(config, log, devices=devices, on_tick=operator)
    report = replay_log(log, out_dir / "replay.mcap")
    export_session(log, out_dir / "tables")

    # SCHED_FIFO if permitted (root on Linux); otherwise a warning and ordinary scheduling.
    wall = SessionConfig(duration_s=2.0 if quick else 10.0, clock="wall", seed=seed, rt_priority=50)
    live = run_session(wall, out_dir / "live.mcap")
    targeting = _targeting_block(out_dir, seed)
    session = read_session(log)
    figures = [
        _tracking_figure(session, out_dir / "tracking.png"),
        _grasp_figure(session, out_dir / "grasp.png"),
        _latency_figure(live, out_dir / "latency.png"),
    ]
    t = live.timing
    return DemoSection(
        title="Real-time runtime: logging, safety, replay, latency",
        summary=(
            f"A {duration:.0f} s simulated session (a simulated person copying a chapter-2 "
            "motion, mapped by the Table 3.1 preset, driving the PR2 arm at 1 kHz with grip, "
            "contact and vibration feedback) lost its tracker for 0.6 s: the supervisor held, "
            "then ramped the robot to a stop and made the device safe; at 4.5 s the operator "
            "clutched and the mapping's origin was re-latched. Meanwhile the simulated "
            "operator pinched the MuJoCo device and the MuJoCo PR2 gripper closed on the "
            "block through the real renderer. The log replays "
            f"{'exactly' if report.reproduced else 'NOT exactly'} and exports to tables; a "
            f"{wall.duration_s:.0f} s wall-clock run measured the loop's timing on this "
            "(shared, loaded) machine. A simulated person also did five targeting trials "
            "through the runtime, scored by the study's own analysis."
        ),
        figures=figures,
        numbers={
            "replay_reproduced": report.reproduced,
            "peak_pad_force_n": round(
                float(session.streams["renderer"].column("grip_force_n").max()), 1
            ),
            "log_mb": round(log.stat().st_size / 1e6, 2),
            "wall_tick_p50_ms": round(t["tick_p50_ms"], 3),
            "wall_tick_p99_ms": round(t["tick_p99_ms"], 3),
            "wall_lateness_p99_ms": round(t["lateness_p99_ms"], 3),
            "wall_miss_pct": round(t["miss_pct"], 3),
            "targeting_trials_on_runtime": len(targeting),
            "targeting_median_final_error_m": round(
                float(targeting["final_distance_error_m"].median()), 4
            ),
        },
    )


def _targeting_block(out_dir: Path, seed: int) -> Any:
    """Five targets for a simulated person through the runtime, scored as in the study."""
    import numpy as np

    from teleoplab.io.sessionlog import read_session
    from teleoplab.mapping import population_mapping
    from teleoplab.operator import draw_person
    from teleoplab.operator.reach_traits import with_reach_traits
    from teleoplab.studies.targeting.live import run_targeting
    from teleoplab.studies.targeting.metrics import score_session
    from teleoplab.studies.targeting.trial import TargetingConfig

    rng = np.random.default_rng(seed)
    person = with_reach_traits(draw_person(rng, "demo"), rng)
    path = run_targeting(
        person,
        population_mapping(),
        out_dir / "targeting.mcap",
        mapping_name="population",
        seed=seed,
        config=TargetingConfig(n_sets=1, targets_per_set=5),
    )
    return score_session(read_session(path))


def _tracking_figure(session: object, path: Path) -> Figure:
    import matplotlib.pyplot as plt

    s = session
    hand, state = s.streams["hand"], s.streams["robot_hand"]  # type: ignore[attr-defined]
    cmd = s.streams["robot_command"]  # type: ignore[attr-defined]
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, i, label in ((axes[0], 0, "x"), (axes[1], 1, "y")):
        ax.plot(hand.t_s, hand.values[:, 4 + i], ".", ms=2, label="mapped hand (target)")
        ax.plot(cmd.t_s, cmd.values[:, i], lw=1, label="command after safety")
        ax.plot(state.t_s, state.values[:, i], lw=1, label="robot hand")
        stopped = cmd.column("state") >= 1
        ax.fill_between(cmd.t_s, *ax.get_ylim(), where=stopped, color="0.85", label="hold/stop")
        ax.set_ylabel(f"{label} [m]")
    axes[0].legend(fontsize=7, loc="upper right")
    axes[1].set_xlabel("session time [s]")
    return save_figure(
        fig,
        path,
        "The robot follows the mapped hand; after the tracker dropout it "
        "holds, ramps to a stop and waits (grey) until the operator "
        "clutches, then follows again from where it stopped.",
    )


def _grasp_figure(session: object, path: Path) -> Figure:
    import matplotlib.pyplot as plt

    r = session.streams["renderer"]  # type: ignore[attr-defined]
    g = session.streams["gripper_state"]  # type: ignore[attr-defined]
    h = session.streams["haptic_command"]  # type: ignore[attr-defined]
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(g.t_s, g.column("aperture_m") * 100, label="robot gripper")
    axes[0].plot(r.t_s, r.column("device_aperture_m") * 100, label="operator's device")
    axes[0].set_ylabel("aperture [cm]")
    axes[1].plot(r.t_s, r.column("pressure_index_n"), label="index-side pad (tared)")
    axes[1].plot(r.t_s, r.column("pressure_thumb_n"), label="thumb-side pad (tared)")
    axes[1].set_ylabel("pad force [N]")
    axes[2].plot(h.t_s, h.column("torque_nm"), label="motor torque [N m]")
    axes[2].plot(h.t_s, h.column("index_n"), label="index coil [N]")
    axes[2].set_ylabel("sent")
    axes[2].set_xlabel("session time [s]")
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
    return save_figure(
        fig,
        path,
        "The operator pinches; the MuJoCo PR2 jaw follows and stops on the 5 cm block, its "
        "pressure arrays read the squeeze, and the device's motor pushes the fingers back "
        "while the coil presses (both safe, torque zero and coil retracted, in the dropout).",
    )


def _latency_figure(result: object, path: Path) -> Figure:
    import matplotlib.pyplot as plt
    import numpy as np

    from teleoplab.runtime.timing import FIGURES

    rows = result.timing_rows * 1e3  # type: ignore[attr-defined]
    fig, ax = plt.subplots(figsize=(8, 4))
    for j, name in enumerate(FIGURES):
        x = np.sort(rows[:, j])
        ax.plot(x, np.linspace(0, 1, len(x)), label=name)
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.axvline(1.0, color="k", lw=0.8, ls="--")
    ax.set_xlabel("time per tick [ms] (dashed: the 1 ms period)")
    ax.set_ylabel("share of ticks")
    ax.legend(fontsize=7)
    return save_figure(
        fig,
        path,
        "Per-stage time and start lateness of every tick of the wall-clock "
        "run: the haptic renderer is most of the work.",
    )
