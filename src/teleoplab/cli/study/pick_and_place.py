"""``teleoplab study pick-and-place``: the chapter 5 haptic feedback study on simulated people."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def register(study_app: typer.Typer) -> None:
    study_app.command("pick-and-place")(pick_and_place)


def pick_and_place(
    out: Annotated[Path, typer.Option("--out", help="folder for logs/, tables, figures, report")],
    subjects: Annotated[
        int,
        typer.Option(
            help="subjects; the first half use the flexible cup, the rest the rigid block (§5.3)"
        ),
    ] = 30,
    seed: Annotated[int, typer.Option(help="study seed: same seed, same people, same run")] = 0,
    trials: Annotated[int, typer.Option(help="trials per condition block (§5.3: 10)")] = 10,
    scheduler: Annotated[
        str | None,
        typer.Option(
            help="Dask scheduler address (e.g. tcp://127.0.0.1:8786); default: local processes"
        ),
    ] = None,
    workers: Annotated[int | None, typer.Option(help="local processes (0: one process)")] = None,
    quick: Annotated[
        bool, typer.Option(help="2 subjects x 8 conditions x 1 trial, for a look in about a minute")
    ] = False,
    gain_scheduling: Annotated[
        bool,
        typer.Option(
            "--gain-scheduling",
            help="add a ninth block: grip-force feedback with the "
            "gain-scheduling controller (§6.2), compared with switching",
        ),
    ] = False,
    wrist: Annotated[bool, typer.Option(help="also log the 3 kHz wrist accelerometer")] = False,
    conditions: Annotated[
        str | None,
        typer.Option(
            help="the design as comma-separated labels (default all eight: "
            "none,G,C,A,G+C,G+A,C+A,G+C+A); it must be the full 2x2x2 factorial"
        ),
    ] = None,
) -> None:
    """Run the pick-and-place study: eight haptic conditions (grip force, contact, acceleration
    on/off) in a random blinded order per subject, ten trials each (white -> blue -> white),
    the experimenter's counted events, the sensor-based metrics of Table 5.1 with outliers
    beyond 1.5 SD removed and a three-factor repeated-measures ANOVA, the presence ratings,
    tables like 5.1 and 5.2 and figures like 5.4-5.21. Everything is recomputed from the
    session logs written to OUT/logs."""
    from teleoplab.studies.pick_and_place.protocol import design_study, parse_conditions, run_study
    from teleoplab.studies.pick_and_place.report import write_report
    from teleoplab.studies.pick_and_place.statistics import analyze_logs

    if quick:
        subjects, trials = 2, 1
    design = parse_conditions(conditions) if conditions else None
    specs = design_study(
        subjects,
        seed,
        out,
        trials_per_block=trials,
        gain_scheduling=gain_scheduling,
        log_wrist=wrist,
        conditions=design,
    )
    results = run_study(specs, scheduler=scheduler, workers=workers)
    unstable = sum(r.unstable_trials for r in results)
    report = write_report(analyze_logs(out / "logs"), out)
    typer.echo(
        f"{len(results)} subjects, {sum(r.sim_time_s for r in results):.0f} s simulated; "
        f"{unstable} trial(s) with unstable physics marked and excluded"
    )
    typer.echo(f"report: {report}")
