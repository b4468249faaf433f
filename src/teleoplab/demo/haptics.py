"""Demo section 40: haptic rendering for the wearable gripper device (chapter 4, 5.2.2, 6.2).

Synthetic ego-vibration and contact transients go through the vibrotactile pipeline; a scripted
pinch closes the device on a rigid object through the full :class:`HapticRenderer` to show the
gain switching; every subtraction variant is scored for latency against suppression; and the
6.2 gain scheduling is compared with gain switching on a deformable object.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.demo import DemoSection, Figure
from teleoplab.demo._plots import save_figure

ORDER = 40
LAG_S = 0.01  # the demo gripper's response time


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    import matplotlib

    matplotlib.use("Agg")
    from teleoplab.haptics.evaluation import evaluate_subtraction, run_subtraction
    from teleoplab.haptics.synthetic import synthetic_acceleration

    data = synthetic_acceleration(4.0 if quick else 12.0, seed=seed)
    sub = evaluate_subtraction(data, "subband")
    variants = [evaluate_subtraction(data, "none"), sub] + [
        evaluate_subtraction(data, "frame", frame=n) for n in (16, 32, 64, 128)
    ]
    grasp = _grasp_trace()
    sched = _deformable_comparison()
    figures = [
        _plot_signals(data, run_subtraction(data, "subband"), out_dir / "vibrotactile.png"),
        _plot_grasp(grasp, out_dir / "gain_switching.png"),
        _plot_curve(variants, out_dir / "suppression_vs_latency.png"),
        _plot_scheduling(sched, out_dir / "gain_scheduling.png"),
    ]
    numbers: dict[str, Any] = {
        "sub-band latency_ms (target <= 5)": round(sub.latency_ms, 2),
        "sub-band ego suppression between transients_db (target >= 10)": round(
            sub.suppression_db, 1
        ),
        "sub-band ego suppression overall_db": round(sub.suppression_overall_db, 1),
        "sub-band transient energy kept_pct (target >= 80)": round(100 * sub.transient_kept, 1),
        "band-pass alone latency_ms": round(variants[0].latency_ms, 2),
        "frame-32 latency_ms": round(variants[3].latency_ms, 2),
        "grasp: time high gain on_s": round(grasp["high_on_s"], 3),
        "deformable object: felt/robot force, scheduling": round(sched["ratio_sched"], 3),
        "deformable object: felt/robot force, switching": round(sched["ratio_switch"], 3),
    }
    return DemoSection(
        title="Haptic rendering (chapter 4)",
        summary=(
            "The wearable device's three feedback channels as real-time objects: gain-switching "
            "grip force, contact/pressure on the fingertip platforms with an I²t coil limit, and "
            "vibrotactile feedback whose low-latency sub-band spectral subtraction removes the "
            "robot's ego-vibration while keeping contact transients, within the 5 ms budget."
        ),
        figures=figures,
        numbers=numbers,
    )


def _plot_signals(data: Any, run: Any, path: Path) -> Figure:
    import matplotlib.pyplot as plt

    t = data.t_s
    raw = data.total_m_s2.sum(axis=1)
    window = (t > data.onsets_s[1] - 0.15) & (t < data.onsets_s[1] + 0.25)
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
    traces = [
        (raw - raw.mean(), "raw (sum of axes, mean removed)"),
        (run.bandpassed_ego + run.bandpassed_transients, "band-passed 150-750 Hz (8th order)"),
        (run.out_ego + run.out_transients, "after sub-band spectral subtraction"),
    ]
    for ax, (y, label) in zip(axes, traces, strict=True):
        ax.plot(t[window], y[window], lw=0.7)
        ax.set_ylabel("m/s²")
        ax.set_title(label, fontsize=9)
    axes[-1].set_xlabel("time (s)")
    return save_figure(
        fig,
        path,
        "A contact transient (decaying sinusoid, Okamura et al. 2001) buried in motor tones, "
        "broadband noise and the 1 kHz line: the band-pass removes gravity and the line, and "
        "the sub-band subtraction pushes the ego-vibration down to its floor while the "
        "transient passes almost undelayed.",
    )


def _grasp_trace() -> dict[str, Any]:
    """A scripted pinch closing the device on a stiff 40 mm object and opening again.

    The gripper is quasi-static with a ``LAG_S`` first-order lag: free, it goes to its
    rate-limited set point; on the object, to where the PR2 PD's push balances the object's
    reaction (object and pads 2000 N/m).
    """
    from teleoplab.haptics import PAPER_DEVICE, HapticModes, HapticRenderer, RobotSensors
    from teleoplab.haptics.pressure import PAD_CELLS

    r = HapticRenderer(modes=HapticModes(vibration=False))
    width, k_obj, kp = 0.04, 2000.0, r.robot.kp_n_per_m
    t = np.arange(0, 4.0, 1e-3)
    human = np.interp(t, [0, 0.5, 1.9, 2.6, 3.4, 4.0], [0.07, 0.07, 0.03, 0.03, 0.07, 0.07])
    robot, velocity, rows = 0.07, 0.0, []
    for k, tk in enumerate(t):
        force = k_obj * max(0.0, width - robot)
        cells = np.zeros(22)
        cells[list(PAD_CELLS)] = force / 2 / len(PAD_CELLS)
        sensors = RobotSensors(
            tk, cells, cells.copy(), np.floor(tk * 24.4) / 24.4, np.zeros((3, 3)), robot, velocity
        )
        out = r.step(sensors, PAPER_DEVICE.counts(human[k]))
        sp = out.robot_setpoint_m
        rest = sp if sp >= width else (k_obj * width + kp * sp) / (k_obj + kp)
        new = robot + (rest - robot) * 1e-3 / LAG_S
        velocity, robot = (new - robot) / 1e-3, new
        rows.append(
            (
                out.device_aperture_m,
                robot,
                out.grip_force_n,
                out.kp_n_per_m,
                out.motor_torque_nm,
                out.gain_high,
            )
        )
    arr = np.array(rows)
    return {"t": t, "rows": arr, "high_on_s": float(arr[:, 5].sum() * 1e-3)}


def _plot_grasp(trace: dict[str, Any], path: Path) -> Figure:
    import matplotlib.pyplot as plt

    t, a = trace["t"], trace["rows"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    axes[0].plot(t, 1e3 * a[:, 0], label="operator (device)")
    axes[0].plot(t, 1e3 * a[:, 1], "--", label="robot")
    axes[0].set_ylabel("aperture (mm)")
    axes[0].legend(fontsize=8)
    axes[1].plot(t, a[:, 2], color="g", label="summed fingertip force")
    axes[1].axhline(2.0, color="k", lw=0.8, label="2 N: high when closing")
    axes[1].axhline(7.0, color="k", lw=0.8, ls="--", label="7 N: low when opening")
    axes[1].set_ylabel("force (N)")
    axes[1].legend(fontsize=8)
    axes[2].plot(t, a[:, 4], color="C3")
    axes[2].set_ylabel("motor torque (N·m)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.fill_between(
            t, 0, 1, where=a[:, 5] > 0, color="0.85", transform=ax.get_xaxis_transform()
        )
    return save_figure(
        fig,
        path,
        "Gain switching (5.2.2) during a scripted pinch on a rigid object: the robot lags the "
        "operator at its 0.04 m/s limit, the proportional gain goes high (shaded) once the "
        "fingertip force passes 2 N while closing and back to low below 7 N while opening, "
        "which steps the motor torque the operator feels.",
    )


def _plot_curve(variants: list[Any], path: Path) -> Figure:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for v in variants:
        ax.scatter(v.latency_ms, v.suppression_db, s=30 + 60 * v.transient_kept)
        ax.annotate(
            f"{v.label}\n{100 * v.transient_kept:.0f}% kept",
            (v.latency_ms, v.suppression_db),
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
        )
    ax.axvline(5.0, color="k", ls="--", lw=0.8)
    ax.axhline(10.0, color="k", ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_xticks([1, 2, 5, 10, 20, 50], labels=["1", "2", "5", "10", "20", "50"])
    ax.minorticks_off()
    ax.set_xlabel("envelope delay vs zero-phase band-pass (ms)")
    ax.set_ylabel("ego-vibration suppression (dB)")
    return save_figure(
        fig,
        path,
        "Suppression against latency: frame-based subtraction buys suppression with at least "
        "a frame of delay (10.7 ms at 32 samples), while the sub-band subtraction reaches the "
        "spectral floor inside the 5 ms budget (dashed) with the transients' energy kept.",
    )


def _deformable_comparison() -> dict[str, Any]:
    """A soft object squeezed to 20 N with the robot only 0.3 mm behind the operator."""
    from teleoplab.haptics import (
        GainScheduledGripController,
        GainSwitchingGripController,
        GripState,
    )

    force = np.interp(np.arange(1500), [0, 300, 1000, 1500], [0, 20, 20, 0])
    sched, switch = GainScheduledGripController(), GainSwitchingGripController()
    felt = np.zeros((2, len(force)))
    for k, f in enumerate(force):
        s = GripState(0.0497, 0.0, 0.05, 0.0, f)
        felt[0, k] = sched.step(s, 1e-3).force_n
        felt[1, k] = switch.step(s, 1e-3).force_n
    steady = slice(500, 1000)
    return {
        "force": force,
        "felt": felt,
        "ratio_sched": float(felt[0, steady].mean() / force[steady].mean()),
        "ratio_switch": float(felt[1, steady].mean() / force[steady].mean()),
    }


def _plot_scheduling(res: dict[str, Any], path: Path) -> Figure:
    import matplotlib.pyplot as plt

    t = np.arange(len(res["force"])) * 1e-3
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    ax.plot(t, 0.2 * res["force"], "k:", label="0.2 x robot fingertip force")
    ax.plot(t, res["felt"][0], label="gain scheduling with energy tank (6.2)")
    ax.plot(t, res["felt"][1], label="gain switching (5.2.2)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("grip force felt (N)")
    ax.legend(fontsize=8)
    return save_figure(
        fig,
        path,
        "On a deformable object the aperture error stays at 0.3 mm, so gain switching renders "
        "almost nothing, while the scheduled gain makes the felt force track the robot's "
        "(the future work of 6.2), its stiffness increases paid from a passivity energy tank.",
    )
