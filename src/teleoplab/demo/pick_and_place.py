"""Demo section 50: the chapter 5 pick-and-place study on simulated people (short version).

Runs the study (two subjects, one per object, every condition once with ``quick``; four
subjects and two trials per condition otherwise) through the same code as
``teleoplab study pick-and-place``, then shows one trial's signals, the event counts and the
grip-force comparison from the session logs.
"""

from __future__ import annotations

from pathlib import Path

from teleoplab.demo import DemoSection, Figure

ORDER = 50


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    from teleoplab.io.sessionlog import read_session
    from teleoplab.studies.pick_and_place.figures import trial_figure
    from teleoplab.studies.pick_and_place.protocol import design_study, run_study
    from teleoplab.studies.pick_and_place.report import write_report
    from teleoplab.studies.pick_and_place.statistics import analyze_logs

    folder = out_dir / "pick_and_place"
    specs = design_study(2 if quick else 4, seed, folder, trials_per_block=1 if quick else 2)
    results = run_study(specs, progress=False)
    analysis = analyze_logs(folder / "logs")
    write_report(analysis, folder)
    session = read_session(results[-1].log_path)
    trial_png = trial_figure(session, 0, 0, folder / "figures" / "trial_block.png")
    trials = analysis.trials
    grip = trials.groupby(["group", "grip"])["peak_grip_force_n"].mean()
    rel = lambda p: str(Path(p).relative_to(out_dir))  # noqa: E731
    numbers: dict[str, float | int | str | bool] = {
        "trials": len(trials),
        "simulated time (s)": round(sum(r.sim_time_s for r in results), 1),
        "trials with unstable physics (marked, excluded)": len(analysis.unstable),
    }
    for (group, on), value in grip.items():
        numbers[f"{group}: peak grip force, grip feedback {'on' if on else 'off'} (N)"] = round(
            float(value), 2
        )
    for event in ("crush", "small_deformation", "failed_pickup", "drop_on_placement"):
        numbers[f"{event} (all conditions)"] = int(trials[event].sum())
    return DemoSection(
        title="Pick-and-place with haptic feedback (chapter 5)",
        summary=(
            "Simulated subjects moved a flexible cup or a rigid block between two targets "
            "through the PR2 gripper under the eight grip-force/contact/acceleration "
            "conditions; every number is recomputed from the session logs."
        ),
        figures=[
            Figure(
                rel(trial_png),
                "One block trial: the device and robot apertures, pad "
                "forces, what the coils and motor rendered, and the load cell.",
            ),
            Figure(
                rel(analysis.figures["peak_grip_force_n"]),
                "Peak grip force with each feedback mode on and off (per-subject means).",
            ),
            Figure(
                rel(analysis.figures["small_deformation"]),
                "Small cup deformations per condition, in the dissertation's colours.",
            ),
        ],
        numbers=numbers,
    )
