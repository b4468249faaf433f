"""``teleoplab study mimicry``: the chapter 2 study on simulated people, end to end."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from teleoplab.cli._errors import fail


def mimicry(
    out: Annotated[Path, typer.Option(help="Folder for the recordings, results and figures.")],
    subjects: Annotated[int, typer.Option(help="Simulated people (2.3: nine).")] = 9,
    seed: Annotated[int, typer.Option(help="Study seed: the same seed, the same study.")] = 0,
    scheduler: Annotated[
        str | None,
        typer.Option(
            help="Dask scheduler address (tcp://127.0.0.1:8786); its workers must see OUT "
            "(same machine or a shared disk). Default: local processes."
        ),
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Local processes (default: one per core; 0: in-process).")
    ] = None,
    loops: Annotated[
        int | None,
        typer.Option(
            help="Loops per motion (default: each motion's own 6-10, about 90 s); "
            "3 or more, since 2.3 drops the first 20 s."
        ),
    ] = None,
    vs_method: Annotated[
        str,
        typer.Option(
            help="Variable-similarity fit: 'refined' (the default: 2.4.4's segment fit, then "
            "least squares on all samples) or 'segments' (2.4.4 as written)."
        ),
    ] = "refined",
    analyze_only: Annotated[
        bool, typer.Option(help="Re-run the analysis on the recordings already in --out.")
    ] = False,
) -> None:
    """Simulate the mimicry study of chapter 2 and analyse it as 2.5 did.

    Each simulated person watches the robot trace the practice motion, then each of the seven
    numbered motions twice (random order, 2.3), while a simulated motion capture records their
    markers at 120 Hz. The recordings (session logs, MCAP) go to OUT/recordings/SUBJECT/.
    The analysis reads them back, preprocesses them (resample, align, trim, gaps), runs the four
    validation tests of 2.5 on the four mappings, a two-way ANOVA per test (mapping fixed,
    subject random) with Tukey-Kramer comparisons, and writes OUT/results.json,
    per_subject_errors.csv, validation_rows.csv, fig_2_3_errors.png and
    fig_2_10_variable_similarity.png. Subjects run in parallel; results do not depend on
    where they ran.
    """
    from teleoplab.errors import TeleoplabError
    from teleoplab.studies.mimicry.protocol import plan_study, run_study
    from teleoplab.studies.mimicry.report import write_outputs
    from teleoplab.studies.mimicry.statistics import analyze_study

    try:
        if not analyze_only:
            plans = plan_study(out, subjects=subjects, seed=seed, loops=loops)
            run_study(plans, scheduler=scheduler, workers=workers)
        results = analyze_study(out / "recordings", scheduler=scheduler, workers=workers,
                                vs_method=vs_method)  # fmt: skip
        paths = write_outputs(results, out)
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    _print_summary(results)
    for role, path in paths.items():
        typer.echo(f"{role:>16}: {path}")


def _print_summary(results: object) -> None:
    from teleoplab.studies.mimicry.statistics import MimicryResults

    assert isinstance(results, MimicryResults)
    for subject, reason in results.settings.get("failed_subjects", {}).items():
        typer.echo(f"left out: {subject}: {reason}", err=True)
    table = (results.mean_errors_m() * 1000).round(1)
    typer.echo("mean error per test and model [mm] (2.5):")
    typer.echo(table.to_string())
    for test, anova in results.anovas.items():
        e = anova.effects["model"]
        pairs = ", ".join(f"{p.a}<>{p.b}" for p in anova.pairs if p.significant) or "none"
        eta = results.eta_squared[test]
        typer.echo(
            f"test {test}: F({e.df:.0f},{e.df_resid:.0f}) = {e.f:.2f}, p = {e.p:.4g}, "
            f"eta^2 = {eta:.3f}; Tukey-Kramer pairs: {pairs}"
        )


def register(study_app: typer.Typer) -> None:
    study_app.command("mimicry")(mimicry)
