"""Demo section 30: the virtual teleoperator and a short chapter 3 targeting study.

A few simulated subjects are calibrated by mimicking the robot, then reach for targets with the
MuJoCo PR2 arm under the three mappings (fewer targets than 3.3.2's 3 × 40), and the analysis
of 3.4 scores every reach. Shown: the operator's overhead view, one reach, and the study's
figures with the report's own sentence on each.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from teleoplab.demo import DemoSection, Figure
from teleoplab.demo._plots import save_figure

ORDER = 30


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    from teleoplab.studies.targeting.study import STUDY, TargetingStudyConfig

    if quick:  # the study's --quick with a third subject and short washouts
        config = TargetingStudyConfig.quick(subjects=3, washout_loops=2, seed=seed, progress=False)
    else:
        config = TargetingStudyConfig(subjects=6, sets=2, targets_per_set=20, seed=seed,
                                      progress=False)  # fmt: skip
    study_dir = out_dir / "study"
    results = STUDY.analyze(STUDY.run(config, study_dir), config)
    files = STUDY.report(results, study_dir)
    study = json.loads((study_dir / "study.json").read_text())
    figures = [_overhead(out_dir), _one_reach(out_dir, study["subjects"][0]["session"])]
    drawn = {p.stem: p for p in files if p.suffix == ".png"}
    for name, sentence in results.figure_sentences().items():
        if name in drawn:
            copied = out_dir / drawn[name].name
            shutil.copyfile(drawn[name], copied)
            figures.append(Figure(str(copied), sentence))
    t = study["timing"]
    counts = [c for s in study["subjects"] for c in s["chain_counts"].values()]
    numbers: dict[str, Any] = {
        "subjects": config.subjects,
        "targets per mapping": config.sets * config.targets_per_set,
        "simulated time (s)": round(t["simulated_s"], 1),
        "real-time factor (simulated s / wall s)": round(t["realtime_factor"], 1),
        "clamped robot commands": sum(c["clamped_samples"] for c in counts),
        "reaches that never came to rest": sum(c["timeouts"] for c in counts),
    }
    return DemoSection(
        title="Targeting through the virtual teleoperator (chapter 3)",
        summary=(
            "Simulated people, calibrated by mimicking the robot, reach for briefly shown "
            "targets by moving a MuJoCo PR2 arm through Cartesian scaling and the population- "
            "and individually-fit variable similarity; their corrections, speeds and surveys "
            "come only from what they see. A short study: few subjects, few targets."
        ),
        figures=figures,
        numbers=numbers,
    )


def _overhead(out_dir: Path) -> Figure:
    """The operator's screen (Fig. 3.2): the robot from above with a target."""
    import numpy as np

    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.sim.camera import save_overhead_png
    from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of

    arm = SimulatedPlanarArm(geometry_of(PR2_RIGHT_ARM))
    arm.reset(PR2_RIGHT_ARM.ik([0.30, 0.55]))
    arm.show_target(np.array([0.42, 0.70]))
    path = out_dir / "overhead_view.png"
    try:
        save_overhead_png(arm, path, width_px=360, height_px=360)
    except Exception as exc:  # no OpenGL: say so in the figure's place
        _text_png(path, f"offscreen rendering unavailable: {exc}")
    return Figure(
        str(path),
        "What the operator sees (Fig. 3.2): the PR2 arm from above on a "
        "black background and the green target, rendered offscreen by MuJoCo.",
    )


def _one_reach(out_dir: Path, session_path: str) -> Figure:
    """One reach: the hand (through the mapping) and the robot, with the target."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from teleoplab.io.sessionlog import read_session

    session = read_session(session_path)
    shown = session.events_of("target_shown")
    ends = session.events_of("trial_end")
    k = min(5, len(shown) - 1)
    t0, t1 = shown[k].t_s, ends[k].t_s
    fig, ax = plt.subplots(figsize=(5, 5))
    for name, style, label in (("robot_command", "--", "robot command"),
                               ("robot_hand", "-", "robot hand (MuJoCo)")):  # fmt: skip
        s = session.streams[name]
        sel = (s.t_s >= t0) & (s.t_s <= t1)
        ax.plot(s.values[sel, 0], s.values[sel, 1], style, label=label)
        ax.plot(*s.values[sel][0], "o", color="0.6")
    ax.plot(shown[k].data["x_m"], shown[k].data["y_m"], "o", color="green", ms=12, label="target")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, robot shoulder frame)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"One reach under {shown[k].data['mapping']} (cf. Fig. 3.5)")
    ax.legend(fontsize=8)
    path = out_dir / "one_reach.png"
    return save_figure(
        fig,
        path,
        "One reach: the robot hand lags its command a little (PD at 1 kHz "
        "on the PR2's inertia) and the operator's visual corrections bend the path "
        "onto the target (grey: start).",
        tight=False,
    )


def _text_png(path: Path, text: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(4, 1))
    fig.text(0.02, 0.5, text, fontsize=7)
    fig.savefig(path)
    plt.close(fig)
