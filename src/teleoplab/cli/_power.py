"""``teleoplab study power NAME``: the power of a study, from many simulated studies.

One command per registered study that lists its tested effects
(:meth:`~teleoplab.studies.base.Study.tested_effects`), with the study's own design options
(generated from its Config as ``teleoplab study NAME`` does, less those a power run sets per
study: subjects, seed, scheduler, workers) plus the grid's: ``--subjects 6,8,12``,
``--studies``, ``--alpha``, ``--seed``, ``--scheduler``, ``--workers``, ``--out``, ``--quick``
and ``--overwrite``. OUT is checked as every study's is (:mod:`teleoplab.io.outputs`), except
that an OUT holding this very design's stored studies is resumed, not refused.
"""

from __future__ import annotations

import dataclasses
import inspect
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

from teleoplab.cli._errors import fail, interrupted
from teleoplab.errors import ConfigError, TeleoplabError
from teleoplab.studies.base import Study

#: Config fields the power command does not offer: the grid sets them per study.
GRID_FIELDS = ("subjects", "seed", "scheduler", "workers", "progress")


def power_app(studies: dict[str, Study[Any, Any]]) -> typer.Typer:
    """The ``power`` group: one command per study that lists its tested effects."""
    app = typer.Typer(help="Plan a study: how many subjects find each of its effects, from "
                      "many simulated studies (docs/power.md).", no_args_is_help=True)  # fmt: skip
    for study in studies.values():
        if type(study).tested_effects is not Study.tested_effects:
            app.command(study.name, help=_help(study), short_help=f"Power of: {study.summary}")(
                power_command(study)
            )
    return app


def _help(study: Study[Any, Any]) -> str:
    return (
        f"The power of the {study.name} study: for each subject count of --subjects, --studies "
        "simulated studies (each its own population, the full protocol, the study's own "
        "analysis); for every effect the study tests, the share of studies with p < --alpha "
        "and its 95 % Wilson interval, in OUT/power.csv, OUT/power_curves.png and "
        "OUT/index.html. Every study is stored in OUT/runs as it finishes: the same command "
        "again resumes an interrupted run. Runs on a local Dask cluster of one process per "
        "core, or on --scheduler tcp://HOST:PORT."
    )


def power_command(study: Study[Any, Any]) -> Callable[..., None]:
    """A function whose signature typer reads as the options; it runs the power grid."""
    from teleoplab.cli.study import _field_param, _param

    def command(**options: Any) -> None:
        grid = {name: options.pop(name) for name in _GRID}
        given = {name: tuple(value) if isinstance(value, list) else value
                 for name, value in options.items() if value not in (None, [])}  # fmt: skip
        run_power_command(study, given, **grid)

    fields = [f for f in dataclasses.fields(study.Config)
              if f.metadata.get("cli", True) and f.name not in GRID_FIELDS]  # fmt: skip
    hints = typing.get_type_hints(study.Config)
    params = [_param(name, Annotated[kind, info], default)
              for name, (kind, info, default) in _grid_options(study).items()]  # fmt: skip
    params += [_field_param(f, hints[f.name], study.Config) for f in fields]
    command.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
    command.__name__ = f"power_{study.name.replace('-', '_')}"
    return command


_GRID = ("out", "subjects", "studies", "alpha", "seed", "scheduler", "workers", "quick",
         "overwrite")  # fmt: skip


def _grid_options(study: Study[Any, Any]) -> dict[str, tuple[Any, Any, Any]]:
    quick = ", ".join(f"{k}={v}" for k, v in study.Config.QUICK.items() if k != "subjects")
    return {
        "out": (Path, typer.Option(help="Folder for power.csv, the figures, the page and the "
                                   "stored studies (OUT/runs)."), inspect.Parameter.empty),
        "subjects": (str, typer.Option(help="Subject counts to simulate, comma-separated."),
                     "6,8,12"),
        "studies": (int, typer.Option(help="Simulated studies per subject count.", min=1), 20),
        "alpha": (float, typer.Option(help="Significance level of every test."), 0.05),
        "seed": (int, typer.Option(help="Base seed: each study's population seed derives from "
                                   "it, the subject count and the study's index."), 0),
        "scheduler": (str | None, typer.Option(help="A Dask scheduler to run on "
                      "(tcp://HOST:PORT); its workers need teleoplab. Default: a local cluster "
                      "on 127.0.0.1."), None),
        "workers": (int | None, typer.Option(help="Local worker processes (default: one per "
                    "core; 0: every study in this process, without Dask)."), None),
        "quick": (bool, typer.Option("--quick", help=f"Each study on the study's small preset "
                  f"({quick or 'its defaults'}); options given as well override it."), False),
        "overwrite": (bool, typer.Option("--overwrite", help="Write into an OUT that holds "
                      "other files or another design's run (power.csv and the figures are "
                      "replaced; stored studies are kept, filed by design)."), False),
    }  # fmt: skip


def run_power_command(
    study: Study[Any, Any],
    given: dict[str, Any],
    *,
    out: Path,
    subjects: str,
    studies: int,
    alpha: float,
    seed: int,
    scheduler: str | None,
    workers: int | None,
    quick: bool,
    overwrite: bool,
) -> None:
    """Plan, check OUT, run (resuming), report; a teleoplab error is one line and exit 2."""
    from teleoplab.studies.power.grid import refused_studies, resumable, run_power
    from teleoplab.studies.power.plan import PowerPlan, parse_subjects
    from teleoplab.studies.power.report import write_power_report

    try:
        counts = parse_subjects(subjects)
        make = study.Config.quick if quick else study.Config
        base = make(**given, seed=seed, subjects=counts[0])
        plan = PowerPlan(study, base, counts, studies, alpha)
        stored = resumable(plan, out) if out.is_dir() else 0
        check_power_out(out, plan, overwrite=overwrite)
        if stored:
            typer.echo(f"resuming: {stored} of {len(plan.tasks())} studies already in {out}/runs")
        effects = run_power(plan, out, scheduler=scheduler, workers=workers)
        files = write_power_report(plan, effects, out, refused_studies(plan, out))
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    except KeyboardInterrupt:
        raise interrupted(f"the studies finished so far are stored in {out}/runs; the same "
                          "command resumes the run") from None  # fmt: skip
    typer.echo(f"{len(files)} files in {out}; start with {files[0]}")


def check_power_out(out: Path, plan: Any, *, overwrite: bool) -> None:
    """OUT as for every study (:func:`teleoplab.io.outputs.check_output_dir`), except that an
    OUT holding this design's stored studies (``OUT/runs/KEY``) is resumed."""
    from teleoplab.io.outputs import check_output_dir

    resuming = (Path(out) / "runs" / plan.key).is_dir()
    try:
        check_output_dir(out, overwrite=overwrite or resuming)
    except TeleoplabError as exc:
        older = _made_by_other_code(Path(out), plan)
        if older:
            raise ConfigError(
                f"{out} holds this design's studies made by other teleoplab code (source "
                f"{', '.join(older)}; now {plan.code}), which are not reused; pass --overwrite "
                "to simulate anew beside them, or use a new OUT"
            ) from None
        raise ConfigError(f"{exc} (an OUT holding this same design's power run is resumed "
                          "without it)") from None  # fmt: skip


def _made_by_other_code(out: Path, plan: Any) -> list[str]:
    """The source fingerprints of OUT's stored runs of this very design made by other code."""
    import json

    from teleoplab.studies.power.plan import design_settings

    settings = json.loads(json.dumps(design_settings(plan.base), sort_keys=True))
    codes = []
    for design in sorted((out / "runs").glob("*/design.json")):
        try:
            doc = json.loads(design.read_text())
        except (OSError, ValueError):
            continue  # not a run this command made: check_output_dir's message stands
        if (doc.get("study") == plan.study.name and doc.get("settings") == settings
                and doc.get("code") != plan.code):  # fmt: skip
            codes.append(str(doc.get("code", "unknown")))
    return codes


__all__ = ["check_power_out", "power_app", "power_command", "run_power_command"]
