"""``teleoplab mapping fit|apply|analyze|compare``: motion mappings from CSV, their geometry,
and every model under the validation tests of 2.5.

CSV files have the header ``t,x,y`` (seconds, metres, shoulder frame: x to the right, y
forward), or ``t,x,y,z`` (z up) for the 3-D mappings of 6.2: the columns choose the
dimensions. Mappings are saved as versioned JSON (see :mod:`teleoplab.mapping.serialization`).
Every refused input prints one ``error: ...`` line and exits with code 2.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from teleoplab.cli._errors import fail
from teleoplab.cli._lazy_help import lazy_help

MODEL_HELP = "The motion mapping model (dissertation 2.4)."


def models_help() -> str:
    """``--model``'s help with the models of :data:`teleoplab.mapping.MODELS` (shown lazily:
    importing the models takes most of a second)."""
    from teleoplab.mapping import MODELS

    return f"The motion mapping model (dissertation 2.4): {', '.join(MODELS)}."


@contextmanager
def _clean_errors(prefix: str = "") -> Iterator[None]:
    """Turn teleoplab's errors into one ``error:`` line and exit code 2."""
    from teleoplab.errors import TeleoplabError

    try:
        yield
    except TeleoplabError as exc:
        raise fail(f"{prefix}{exc}") from None


def _parse_arm_lengths(text: str) -> tuple[float, float]:
    try:
        human, robot = (float(v) for v in text.split(","))
    except ValueError:
        raise fail(f"--arm-lengths must be H,R in metres (e.g. 0.65,1.0), got {text!r}") from None
    return human, robot


def _matched_streams(human_csv: Path, robot_csv: Path) -> tuple[Any, Any, float]:
    """Both CSVs, checked to be sampled together; returns (human, robot, rate_hz)."""
    import numpy as np

    from teleoplab.errors import InputError
    from teleoplab.io.csv_xy import read_xy_csv

    human, robot = read_xy_csv(human_csv), read_xy_csv(robot_csv)
    if human.xy_m.shape[1] != robot.xy_m.shape[1]:
        raise InputError(
            f"{human_csv} has {human.xy_m.shape[1]} coordinates per row and {robot_csv} "
            f"{robot.xy_m.shape[1]}; both must be t,x,y (planar) or both t,x,y,z (3-D)"
        )
    if len(human.t_s) != len(robot.t_s):
        raise InputError(
            f"mismatched lengths (human {len(human.t_s)} rows, robot {len(robot.t_s)} rows); "
            "the files must be sampled together (resample and align them first)"
        )
    if len(human.t_s) < 2:
        raise InputError(f"{human_csv}: needs at least 2 samples, got {len(human.t_s)}")
    dt = float(np.median(np.diff(human.t_s)))
    worst = float(np.max(np.abs(human.t_s - robot.t_s)))
    if worst > dt / 2:
        raise InputError(
            f"the time columns differ by up to {worst:.3g} s (sample period {dt:.3g} s); "
            "resample both streams onto the same times first"
        )
    return human, robot, 1.0 / dt


def fit(
    model: Annotated[str, typer.Option(help=MODEL_HELP)],
    human: Annotated[
        Path,
        typer.Option(help="Human hand CSV (t,x,y: s, m, shoulder frame; t,x,y,z for 3-D)."),
    ],
    robot: Annotated[Path, typer.Option(help="Robot hand CSV sampled at the same times.")],
    out: Annotated[Path, typer.Option(help="Where to write the fitted mapping (JSON).")],
    method: Annotated[
        str | None,
        typer.Option(
            help="variable-similarity only: 'refined' (default; nonlinear least squares of all "
            "12 parameters) or 'segments' (the dissertation's half-second segment-plane fit)."
        ),
    ] = None,
    arm_lengths: Annotated[
        str | None,
        typer.Option(
            help="cartesian only (required): human,robot arm lengths in m, e.g. 0.65,1.0."
        ),
    ] = None,
    allow_fold: Annotated[
        bool,
        typer.Option(
            help="Accept a variable similarity or warp that folds the workspace (unsafe)."
        ),
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the fit report as JSON.")] = False,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing --out file.")] = False,
) -> None:
    """Fit a motion mapping from matched human and robot hand positions (2.4).

    t,x,y,z files fit the model in 3-D (6.2: cartesian, similarity, affine and
    variable-similarity). The sampling rate is taken from the time column (the variable
    similarity cuts half-second segments). The report gives the 2.5 error (median distance
    after aligning the centres) and, for the planar variable similarity, both fitting methods
    side by side.
    """
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.mapping.fit_report import fit_with_report
    from teleoplab.mapping.registry import model_class
    from teleoplab.mapping.serialization import save_mapping

    with _clean_errors():
        check_output_file(out, overwrite=overwrite)
        h, r, rate_hz = _matched_streams(human, robot)
        dims = int(h.xy_m.shape[1])
        cls = model_class(model, dims)
        wanted = {"method": method, "rate_hz": rate_hz, "allow_fold": allow_fold}
        settings = {k: v for k, v in wanted.items() if k in _settings_of(cls) and v is not None}
        if method is not None and "method" not in settings:
            raise fail(f"--method applies only to --model {_models_with('method')}")
        kwargs: dict[str, Any] = {}
        if "arm_lengths_m" in cls.fit_keywords:
            if arm_lengths is None:
                raise fail(f"--model {model} needs --arm-lengths H,R (human, robot; metres)")
            kwargs["arm_lengths_m"] = _parse_arm_lengths(arm_lengths)
        mapping, report = fit_with_report(
            cls.name, h.xy_m, r.xy_m, settings=settings, dims=dims, **kwargs
        )
        with writing(out):
            save_mapping(out, mapping)
    if as_json:
        typer.echo(json.dumps(report.to_dict()))
        return
    _print_report(report, out)


def _settings_of(cls: type) -> set[str]:
    """The settings a model's constructor takes (its estimator contract: ``__init__`` stores
    settings only)."""
    import inspect

    return set(inspect.signature(cls).parameters)


def _models_with(setting: str) -> str:
    from teleoplab.mapping import MODELS

    return " or ".join(name for name, cls in MODELS.items() if setting in _settings_of(cls))


def _print_report(report: Any, out: Path) -> None:
    typer.echo(f"{report.model}: {report.n_samples} samples -> {out}")
    typer.echo(f"  mapping_error_m (2.5, centres aligned)  {report.mapping_error_m:.5f}")
    typer.echo(f"  rms_m                                   {report.rms_m:.5f}")
    refined = report.methods.get("refined")
    stderr = refined.param_stderr if refined and report.settings.get("method") == "refined" else {}
    for name, value in report.params.items():
        if isinstance(value, tuple):
            typer.echo(f"  {name:<22} {len(value)} values")
            continue
        se = f" ± {stderr[name]:.2g}" if stderr else ""
        typer.echo(f"  {name:<22} {value:.6g}{se}")
    for name, value in report.details.items():
        if not isinstance(value, dict):
            typer.echo(
                f"  {name:<30} {value:.6g}" if isinstance(value, float) else f"  {name:<30} {value}"
            )
    _say_bijectivity(report.details)
    for name, summary in report.methods.items():
        selected = " (saved)" if name == report.settings.get("method") else ""
        typer.echo(
            f"  method {name}{selected}: mapping_error_m {summary.mapping_error_m:.5f}, "
            f"rms_m {summary.rms_m:.5f}, bijective {summary.bijective}"
            + (", scale at its bound (docs/mapping.md)" if summary.scale_at_bound else "")
            + (f"; not kept: {summary.rejected}" if summary.rejected else "")
        )


def _say_bijectivity(details: dict[str, Any]) -> None:
    """The warp's promise, in words: was λ raised to keep the workspace unfolded?"""
    raised = details.get("raised_for_bijectivity")
    if raised is None:
        return
    if raised:
        typer.echo(
            f"  smoothing raised {raised}x tenfold above the cross-validated "
            f"{details['smoothing_cv']:.3g} so that the Jacobian determinant keeps its sign "
            "on the workspace grid (bijective)"
        )
    elif details.get("folded_cells"):
        typer.echo(f"  WARNING: folds {details['folded_cells']} workspace cells (--allow-fold)")
    else:
        typer.echo("  bijective on the workspace at the cross-validated smoothing (not raised)")


def apply(
    mapping: Annotated[Path, typer.Option(help="A mapping JSON from 'teleoplab mapping fit'.")],
    in_: Annotated[
        Path, typer.Option("--in", help="Human hand CSV (t,x,y: s, m; t,x,y,z for 3-D).")
    ],
    out: Annotated[Path, typer.Option(help="Where to write the robot hand CSV (same columns).")],
    overwrite: Annotated[bool, typer.Option(help="Replace an existing --out file.")] = False,
) -> None:
    """Map human hand positions to desired robot hand positions (same CSV layout out; a 3-D
    mapping takes and writes t,x,y,z)."""
    from teleoplab.errors import InputError
    from teleoplab.io.csv_xy import read_xy_csv, write_xy_csv
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.mapping.serialization import load_mapping
    from teleoplab.validation import check_metres

    with _clean_errors():
        check_output_file(out, overwrite=overwrite)
        model = load_mapping(mapping, dims=None)
        series = read_xy_csv(in_)
        if series.xy_m.shape[1] != model.dims:
            columns = "t,x,y,z" if model.dims == 3 else "t,x,y"
            raise InputError(
                f"{in_} has {series.xy_m.shape[1]} coordinates per row, but the mapping is "
                f"{model.dims}-D; give a {columns} file"
            )
        check_metres(series.xy_m, str(in_))
        with writing(out):
            write_xy_csv(out, series.t_s, model.transform(series.xy_m))
    typer.echo(f"{len(series.t_s)} samples mapped by {model.name} -> {out}")


def _robot_workspace() -> Any:
    """The PR2 right arm's reachable area in front of its shoulder line, as the calibration
    report uses it (targets were shown in front of the robot, 3.3.2)."""
    from teleoplab.calibration.report import front_workspace

    return front_workspace()


def _load_or_preset(mapping: Path | None, preset: str | None) -> Any:
    from teleoplab.mapping.presets import PRESETS
    from teleoplab.mapping.serialization import load_mapping

    if (mapping is None) == (preset is None):
        raise fail("give exactly one of --mapping FILE or --preset population")
    if preset is not None:
        make: Callable[[], Any] | None = PRESETS.get(preset)
        if make is None:
            raise fail(f"unknown preset {preset!r}; choose one of {', '.join(PRESETS)}")
        return make()
    return load_mapping(mapping, dims=None)  # type: ignore[arg-type]


def analyze(
    arm_length: Annotated[float, typer.Option(help="The human's arm length in metres.")],
    mapping: Annotated[Path | None, typer.Option(help="A mapping JSON file.")] = None,
    preset: Annotated[
        str | None,
        typer.Option(help="A named mapping instead of a file: 'population' (Table 3.1)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot: Annotated[
        Path | None, typer.Option(help="Write the warped-workspace figure (Fig. 3.1/3.4) here.")
    ] = None,
) -> None:
    """Geometry of a mapping over the semicircle workspace of an arm length (3.5).

    Prints area_scale (eq. 3.5.1), inversion_point_m (where the mapped lateral axis is locally
    unrotated; positive to the LEFT of the shoulder; null if none), overall_rotation_deg (line
    through the mapped ends of the lateral axis, counter-clockwise), bijective (no fold-over),
    robot_workspace_covered (share of the PR2 right arm's reachable area in front of its
    shoulder, y >= 0, that the mapped workspace covers) and human_workspace_used (share of the
    human workspace that maps into that area).

    A 3-D mapping is analysed over the half-ball of the arm length in front of the shoulder
    (6.2): volume_scale (mean |det J|), bijective (det J keeps one sign: no fold-over), the
    Jacobian determinant's range, and the rotation of J (mean and largest angle, degrees).
    """
    from teleoplab.mapping.geometry import analyze as analyze_geometry
    from teleoplab.mapping.geometry_plot import plot_warped_workspace

    with _clean_errors():
        model = _load_or_preset(mapping, preset)
        if model.dims == 3:
            if plot is not None:
                raise fail("--plot draws planar mappings only (Fig. 3.1/3.4)")
            _print_geometry_3d(model, arm_length, as_json)
            return
        robot = _robot_workspace()
        report = analyze_geometry(model, arm_length, robot=robot)
        if plot is not None:
            plot_warped_workspace(model, arm_length, plot, robot=robot)
    values = report.to_dict()
    if as_json:
        typer.echo(json.dumps(values))
        return
    for key in (
        "area_scale",
        "inversion_point_m",
        "overall_rotation_deg",
        "bijective",
        "robot_workspace_covered",
        "human_workspace_used",
    ):
        value = values[key]
        typer.echo(f"{key:<24} {value:.4f}" if isinstance(value, float) else f"{key:<24} {value}")
    if plot is not None:
        typer.echo(f"figure: {plot}")


def _print_geometry_3d(model: Any, arm_length: float, as_json: bool) -> None:
    from teleoplab.mapping.geometry3d import analyze3d

    values = analyze3d(model, arm_length).to_dict()
    if as_json:
        typer.echo(json.dumps(values))
        return
    for key, value in values.items():
        if key != "arm_length_m":
            typer.echo(
                f"{key:<24} {value:.4f}" if isinstance(value, float) else f"{key:<24} {value}"
            )


def compare(
    recordings: Annotated[
        list[Path] | None,
        typer.Argument(
            help="Mimicry recordings: folders of SUBJECT/*.mcap as `teleoplab study mimicry` "
            "writes them, or recordings to import (session logs, CSV, C3D, XDF, or folders of "
            "them; each file's subject from its metadata). None: simulate the default study."
        ),
    ] = None,
    out: Annotated[Path, typer.Option(help="Folder for the table, figure and rows.")] = Path(
        "mapping-compare"
    ),
    models: Annotated[
        str | None, typer.Option(help="Comma-separated models (default: all of them).")
    ] = None,
    subjects: Annotated[int, typer.Option(help="Simulated people, if simulating.", min=2)] = 9,
    seed: Annotated[int, typer.Option(help="Seed of the simulated study.")] = 0,
    loops: Annotated[
        int | None, typer.Option(help="Loops per motion, if simulating (default 2.3's).", min=3)
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Processes (default: one per core; 0: inline).")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the comparison as JSON.")] = False,
) -> None:
    """Every mapping under the four validation tests of 2.5 (6.2's comparison).

    Fits all models (Cartesian, similarity, affine, variable similarity, thin-plate warp and
    the two theory-based mappings) per test, with the two-way ANOVA and Tukey-Kramer pairs of
    Fig. 2.3 and each model's number of fitted numbers; writes OUT/comparison.md, .csv,
    .json, comparison_rows.csv and fig_comparison.png.
    """
    from teleoplab.studies.mimicry.compare import compare_recordings, write_comparison

    with _clean_errors():
        names = None if models is None else [m.strip() for m in models.split(",") if m.strip()]
        if names:
            from teleoplab.mapping import model_class

            for name in names:
                model_class(name)  # an unknown name fails here, before any work
        folders = _comparison_folders(recordings or [], out, subjects, seed, loops, workers)
        comparison = compare_recordings(folders, models=names, workers=workers)
        paths = write_comparison(comparison, out)
    if as_json:
        typer.echo(json.dumps(comparison.to_json()))
        return
    typer.echo(comparison.markdown())
    for role, path in paths.items():
        typer.echo(f"{role:<10} {path}")


def _comparison_folders(
    recordings: list[Path], out: Path, subjects: int, seed: int, loops: int | None,
    workers: int | None,
) -> list[Path]:  # fmt: skip
    """Folders of SUBJECT/*.mcap: given, imported into OUT/imported, or simulated."""
    from teleoplab.studies.mimicry.compare import import_recordings, simulate_default_study

    if not recordings:
        typer.echo(f"simulating the default mimicry study ({subjects} people) in {out}", err=True)
        return [simulate_default_study(out, subjects=subjects, seed=seed, loops=loops,
                                       workers=workers)]  # fmt: skip
    if all(p.is_dir() and any(d.is_dir() and any(d.glob("*.mcap")) for d in p.iterdir())
           for p in recordings):  # fmt: skip
        return recordings
    from teleoplab.cli.calibrate import _expand, _load

    recs = _load(_expand(recordings), [], {})
    return [import_recordings(recs, out / "imported")]


def register(parent: typer.Typer) -> None:
    app = typer.Typer(
        help="Motion mappings (2.4, 3.5, 6.2): fit from CSV, apply to CSV, analyse their "
        "geometry, compare every model under the tests of 2.5.",
        no_args_is_help=True,
    )
    app.command("fit", cls=lazy_help(options={"model": models_help}))(fit)
    app.command("apply")(apply)
    app.command("analyze")(analyze)
    app.command("compare")(compare)
    parent.add_typer(app, name="mapping")
