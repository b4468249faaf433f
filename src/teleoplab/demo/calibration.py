"""Demo section 15: the robot's calibration motions and ``teleoplab calibrate`` on one person.

The PR2's right arm traces the designed chapter 2 and 3 motions (docs/trajectories.md); one
simulated person mimics two of them twice (five loops per viewing); the recordings go through
the chain of 2.3 and the fit report of ``teleoplab calibrate``. Every number is computed here.
"""

from __future__ import annotations

from pathlib import Path

from teleoplab.demo import DemoSection, Figure

ORDER = 15


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    from teleoplab.calibration.figures import fit_figure, save_motion_figures
    from teleoplab.calibration.recording import read_recording
    from teleoplab.calibration.report import calibrate
    from teleoplab.studies.mimicry.protocol import PRACTICE, plan_study, run_subject

    motions = ("ch2/2", "ch2/3", "ch2/6") if quick else ("ch2/2", "ch2/3", "ch2/5", "ch2/6")
    folder = out_dir / "calibration"
    plan = plan_study(folder, subjects=1, seed=seed, loops=5, motions=motions)[0]
    recs = [read_recording(p) for p in run_subject(plan)]
    recs = [r for r in recs if r.metadata.motion != PRACTICE]
    mapping, report = calibrate(recs, "variable-similarity")
    (folder / "report.txt").write_text("\n".join(report.lines()) + "\n")
    ch2, ch3 = save_motion_figures(folder)
    from teleoplab.calibration.preprocess import preprocess

    fit = fit_figure(preprocess(recs[0]), mapping, f"{recs[0].metadata.motion}, all data")
    fit_path = folder / "calibration-fit.png"
    fit.savefig(fit_path, dpi=110)
    errors = {m: round(e * 1000, 1) for m, e in report.heldout_error_m.items()}
    g = report.geometry
    numbers: dict[str, float | int | str | bool] = {
        **{f"held-out error [mm] {m}": e for m, e in errors.items()},
        "lags found [ms]": ", ".join(f"{r.lag_s * 1000:.0f}" for r in report.preprocessing),
        "area scale": round(g.area_scale, 2),
        "robot front workspace covered [%]": round(100 * (g.robot_workspace_covered or 0), 1),
        "verdict": report.verdict.line(),
    }
    summary = (
        f"One simulated person mimicked {len(recs)} viewings. Leave-one-recording-out errors: "
        f"Cartesian scaling {errors['cartesian']} mm, variable similarity "
        f"{errors['variable-similarity']} mm; the fitted mapping is "
        f"{'one-to-one' if g.bijective else 'folded'} and covers "
        f"{100 * (g.robot_workspace_covered or 0):.0f} % of the robot's front workspace. "
        f"{report.verdict.line()}"
        + (
            ""
            if report.verdict.go
            else " (Few, short recordings: the verdict refuses a "
            "mapping the data do not support instead of saving it.)"
        )
    )
    rel = lambda p: str(p.relative_to(out_dir))  # noqa: E731
    figures = [
        Figure(rel(ch2), "The eight chapter 2 motions of the PR2's hand (designed; Fig. 2.2 "
               "is not in the text), coloured by speed, over the arm's reachable workspace."),
        Figure(rel(ch3), "The four chapter 3 calibration motions (Fig. 3.3's layout; the "
               "top-right one is the washout)."),
        Figure(rel(fit_path), "One recording: the person's hand (grey), the robot's (dashed) "
               "and the person's hand through the calibrated mapping, centres aligned (2.5)."),
    ]  # fmt: skip
    return DemoSection("The robot's calibration motions and `teleoplab calibrate`", summary,
                       figures, numbers)  # fmt: skip
