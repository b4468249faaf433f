"""``teleoplab study NAME``: one command per registered study, generated from its interface.

Each study (:data:`teleoplab.studies.STUDIES`, plug-ins included) becomes a command whose
options are its Config's fields (name, help, default, bounds and choices from
:func:`~teleoplab.studies.base.setting`) plus the options every study shares: ``--out``,
``--quick`` (the Config's preset; options given as well override it), ``--logs`` (analyze
existing logs instead of running) and ``--overwrite``. Values are checked by the Config
itself, so a bad one gives the same message as from Python; nothing in OUT is written over
unless ``--overwrite`` says so.
"""

from __future__ import annotations

import dataclasses
import inspect
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

from teleoplab.cli._errors import fail
from teleoplab.errors import ConfigError, TeleoplabError
from teleoplab.studies.base import Study, StudyConfig
from teleoplab.studies.reproduction.ablation import write_ablation

SHARED = ("out", "quick", "logs", "overwrite")


def register(parent: typer.Typer) -> None:
    from teleoplab.studies import STUDIES

    study_app = typer.Typer(
        help="Run a study on simulated people, or analyze recorded session logs, end to end.",
        no_args_is_help=True,
    )
    for study in STUDIES.values():
        study_app.command(study.name, help=_help(study), short_help=study.summary)(
            study_command(study)
        )
    from teleoplab.cli._power import power_app

    study_app.add_typer(power_app(STUDIES), name="power")
    parent.add_typer(study_app, name="study")


def study_command(study: Study[Any, Any]) -> Callable[..., None]:
    """A function whose signature typer reads as the study's options; it runs the study."""

    def command(**options: Any) -> None:
        options.pop("list_mechanisms", None)  # handled eagerly (prints and exits)
        shared = {name: options.pop(name) for name in SHARED}
        given = {name: tuple(value) if isinstance(value, list) else value
                 for name, value in options.items() if value not in (None, [])}  # fmt: skip
        run_study(study, given, **shared)

    fields = [f for f in dataclasses.fields(study.Config) if f.metadata.get("cli", True)]
    hints = typing.get_type_hints(study.Config)
    params = [_shared_param(name, study) for name in SHARED]
    params.append(_list_mechanisms_param(study))
    params += [_field_param(f, hints[f.name], study.Config) for f in fields]
    command.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
    command.__name__ = study.name.replace("-", "_")
    return command


def run_study(
    study: Study[Any, Any],
    given: dict[str, Any],
    *,
    out: Path,
    quick: bool,
    logs: list[Path] | None,
    overwrite: bool,
) -> None:
    """Config from ``given`` (on the quick preset with ``quick``), then run (unless ``logs``),
    analyze and report; a teleoplab error becomes one line and exit code 2."""
    try:
        config = study.Config.quick(**given) if quick else study.Config(**given)
        check_out(out, analyzing=bool(logs), overwrite=overwrite)
        out.mkdir(parents=True, exist_ok=True)
        inputs = list(logs) if logs else [study.run(config, out)]
        results = study.analyze(inputs, config)
        files = study.report(results, out)
        if not logs:  # what the simulated people ran without (for ablation tables)
            files.append(write_ablation(out, config.ablate))
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    for line in results.describe():
        typer.echo(line)
    typer.echo(f"{len(files)} files in {out}; start with {files[0]}" if files else "no files")


def check_out(out: Path, *, analyzing: bool, overwrite: bool) -> None:
    """Refuse to write over a study: a run needs an empty (or new) OUT, an analysis an OUT
    without results.json, unless ``overwrite``."""
    if overwrite or not out.exists():
        return
    if not out.is_dir():
        raise ConfigError(f"--out {out} is a file; give a folder")
    if analyzing and (out / "results.json").exists():
        raise ConfigError(
            f"{out} already holds a study's results (results.json); choose another --out, "
            "or pass --overwrite to replace them"
        )
    held = sorted(p.name for p in out.iterdir())
    if not analyzing and held:
        shown = ", ".join(held[:4]) + (", ..." if len(held) > 4 else "")
        raise ConfigError(
            f"{out} is not empty ({shown}); choose a new or empty --out, pass --logs to "
            "analyze the logs already there, or pass --overwrite to write over them"
        )


def _help(study: Study[Any, Any]) -> str:
    doc = inspect.getdoc(type(study)) or ""
    return f"{study.summary}\n\n{doc}" if doc and doc != study.summary else study.summary


def _shared_param(name: str, study: Study[Any, Any]) -> inspect.Parameter:
    quick = ", ".join(f"{k}={v}" for k, v in study.Config.QUICK.items()) or "the defaults"
    options: dict[str, tuple[Any, Any, Any]] = {
        "out": (Path, typer.Option(help="Folder for the logs, results, tables and figures."),
                inspect.Parameter.empty),
        "quick": (bool, typer.Option("--quick", help=f"The small preset for a look in about a "
                                     f"minute ({quick}); options given as well override it."),
                  False),
        "logs": (list[Path] | None, typer.Option(
            metavar="LOG_OR_DIR", show_default=False,
            help=f"Analyze these instead of running the study (repeatable): {study.logs_help}."),
            None),
        "overwrite": (bool, typer.Option("--overwrite", help="Write into an OUT that already "
                                         "holds a run or results (files of the same name are "
                                         "replaced)."), False),
    }  # fmt: skip
    kind, info, default = options[name]
    return _param(name, Annotated[kind, info], default)


def _list_mechanisms_param(study: Study[Any, Any]) -> inspect.Parameter:
    """``--list-mechanisms``: print the mechanisms ``--ablate`` can switch off, and exit."""

    def show(value: bool) -> None:
        if not value:
            return
        from teleoplab.operator.mechanisms import MECHANISMS, mechanisms_of

        for name in mechanisms_of(getattr(study.Config, "MECHANISMS_OF", None) or ""):
            typer.echo(f"{name:20s} {MECHANISMS[name].summary}")
        raise typer.Exit()

    info = typer.Option("--list-mechanisms", is_eager=True, callback=show,
                        help="List the mechanisms --ablate can switch off, and exit.")  # fmt: skip
    return _param("list_mechanisms", Annotated[bool, info], False)


def _field_param(
    f: dataclasses.Field[Any], hint: Any, config: type[StudyConfig]
) -> inspect.Parameter:
    """``--field-name`` (``--flag/--no-flag`` for a bool) with the field's help, choices,
    bounds, default and quick value; ``None`` when not given, so the Config's default holds."""
    meta = f.metadata
    text = [meta.get("help", "")]
    if meta.get("choices"):
        text.append(f"One of: {', '.join(meta['choices'])}.")
    bounds = [f"at least {meta['low']}" if meta.get("low") is not None else "",
              f"at most {meta['high']}" if meta.get("high") is not None else ""]  # fmt: skip
    if any(bounds):
        text.append(f"Bounds: {' and '.join(b for b in bounds if b)}.")
    text.append(_defaults(f, config))
    names = [f"--{f.name.replace('_', '-')}"]
    base = _strip_none(hint)
    if base is bool:
        names = [f"{names[0]}/--no-{names[0][2:]}"]
    if typing.get_origin(base) is tuple:  # a repeatable option (tuple[str, ...])
        base = list[typing.get_args(base)[0]]  # type: ignore[misc]
    info = typer.Option(*names, help=" ".join(t for t in text if t), show_default=False)
    return _param(f.name, Annotated[base | None, info], None)


def _defaults(f: dataclasses.Field[Any], config: type[StudyConfig]) -> str:
    """``[default: 12; --quick: 2]``, as the help shows it."""
    value = f.default
    text = "none" if value is None else str(value).lower() if isinstance(value, bool) else value
    quick = f"; --quick: {config.QUICK[f.name]}" if f.name in config.QUICK else ""
    return f"[default: {text}{quick}]"


def _strip_none(hint: Any) -> Any:
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    return args[0] if typing.get_args(hint) and len(args) == 1 else hint


def _param(name: str, annotation: Any, default: Any) -> inspect.Parameter:
    return inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default,
                             annotation=annotation)  # fmt: skip


__all__ = ["check_out", "register", "run_study", "study_command"]
