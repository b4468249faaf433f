"""Demo section 50: the chapter 5 pick-and-place study on simulated people (short version).

Runs the study (two subjects, one per object, every condition once with ``quick``; four
subjects and two trials per condition otherwise) through the same code as
``teleoplab study pick-and-place``, then shows one trial's signals, the event counts and the
grip-force comparison from the session logs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from teleoplab.demo import DemoSection, Figure

ORDER = 50


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    from teleoplab.io.sessionlog import read_session
    from teleoplab.studies.pick_and_place.figures import trial_figure
    from teleoplab.studies.pick_and_place.study import STUDY, PickAndPlaceStudyConfig

    folder = out_dir / "pick_and_place"
    config = PickAndPlaceStudyConfig.quick(seed=seed, progress=False)
    if not quick:
        config = PickAndPlaceStudyConfig(subjects=4, trials=2, seed=seed, progress=False)
    logs = STUDY.run(config, folder)
    analysis = STUDY.analyze(logs, config)
    STUDY.report(analysis, folder)
    sessions = [read_session(p) for p in sorted(logs.glob("*.mcap"))]
    session = sessions[-1]
    trial_png = trial_figure(session, 0, 0, folder / "figures" / "trial_block.png")
    trials = analysis.trials
    grip = trials.groupby(["group", "grip"])["peak_grip_force_n"].mean()
    rel = lambda p: str(Path(p).relative_to(out_dir))  # noqa: E731
    numbers: dict[str, float | int | str | bool] = {
        "trials": len(trials),
        "simulated time (s)": round(sum(map(_trial_time_s, sessions)), 1),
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


def _trial_time_s(session: Any) -> float:
    """The simulated time of a session's trials (trial_start to trial_end)."""
    starts = session.events_of("trial_start")
    return float(sum(e.t_s - s.t_s for s, e in zip(starts, session.events_of("trial_end"),
                                                      strict=True)))  # fmt: skip
