"""``teleoplab study targeting``: the chapter 3 targeting study on simulated people."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def targeting(
    out: Annotated[Path, typer.Option(help="Folder for session logs, tables, figures.")],
    subjects: Annotated[
        int, typer.Option(min=1, help="Simulated subjects (3.3: twelve; orders balanced per 6).")
    ] = 12,
    seed: Annotated[int, typer.Option(help="Study seed: the same seed gives the same study.")] = 0,
    scheduler: Annotated[
        str | None,
        typer.Option(help="Dask scheduler address (tcp://127.0.0.1:8786); default: local cores."),
    ] = None,
    workers: Annotated[
        int | None, typer.Option(min=0, help="Local worker processes (0: run in this process).")
    ] = None,
    sets: Annotated[int, typer.Option(min=1, help="Sets per mapping (3.3.2: three).")] = 3,
    targets_per_set: Annotated[
        int, typer.Option(min=1, help="Targets per set (3.3.2: forty).")
    ] = 40,
    calibration_loops: Annotated[
        int | None,
        typer.Option(min=1, help="Loops per calibration motion (default: the motion's own)."),
    ] = None,
    population_mapping: Annotated[
        Path | None,
        typer.Option(help="A saved mapping (JSON) to use instead of Table 3.1's population fit."),
    ] = None,
    allow_fold: Annotated[
        bool,
        typer.Option(help="Drive the robot with a given mapping even if it folds a workspace."),
    ] = False,
    refuse_folded_fits: Annotated[
        bool,
        typer.Option(help="Stop when a subject's individual fit folds (default: use, report)."),
    ] = False,
) -> None:
    """Simulate the targeting study of chapter 3 and analyse it as 3.4-3.5 did.

    Each simulated subject is calibrated (3.3.1), then runs the targeting task (3.3.2) under
    the three mappings (Cartesian scaling, population- and individually-fit variable
    similarity) in a balanced order, with the NASA-TLX and a washout after each and a final
    preference. Every reach is scored (3.4.1) and OUT gets results.json, trials.csv,
    subject_means.csv, tlx.csv, washout.csv, study.json and the figures of 3.4.
    """
    from teleoplab.studies.targeting.study import run_targeting_study
    from teleoplab.studies.targeting.trial import TargetingConfig

    outcome = run_targeting_study(
        out,
        subjects=subjects,
        seed=seed,
        config=TargetingConfig(n_sets=sets, targets_per_set=targets_per_set),
        calibration_loops=calibration_loops,
        allow_fold=allow_fold,
        allow_folded_fit=not refuse_folded_fits,
        population_file=population_mapping,
        scheduler=scheduler,
        workers=workers,
    )
    t = outcome.timing
    typer.echo(
        f"{len(outcome.subjects)} subjects, {t['simulated_s']:.0f} s simulated in "
        f"{t['wall_subjects_s']:.1f} s ({t['realtime_factor']:.0f}x real time); "
        f"report in {outcome.out_dir}"
    )
    for figure in outcome.report.figures:
        typer.echo(f"  {figure.path.name}: {figure.sentence}")


def register(parent: typer.Typer) -> None:
    parent.command("targeting")(targeting)
