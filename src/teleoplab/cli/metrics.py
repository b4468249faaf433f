"""``teleoplab metrics ...``: score recorded trials with the dissertation's metrics."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from teleoplab.cli._errors import fail


def _parse_target(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise fail(f"--target must be X,Y in metres (e.g. 0.1,0.45), got {text!r}") from None
    return x, y


def reach(
    trial: Annotated[
        Path,
        typer.Option(help="Trial CSV with header t,human_x,human_y,robot_x,robot_y (s, m)."),
    ],
    target: Annotated[
        str, typer.Option(help="Target X,Y in metres, robot shoulder frame (e.g. 0.1,0.45).")
    ],
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot: Annotated[
        Path | None,
        typer.Option(help="Also draw the trial (path, 1 cm circle, speeds, δ) to this PNG."),
    ] = None,
) -> None:
    """Score one targeting trial with the thirteen metrics of dissertation 3.4.1.

    The trial runs from one target's appearance to the next, with the hand still at both ends.
    It is segmented where the human hand's speed crosses δ = 0.002 m/s (raised by 0.0001 m/s
    until a movement is found; the δ used is reported as threshold_m_s). The robot's start is
    its first sample. A bad file or target is refused with a message and exit code 2.
    """
    from teleoplab.analysis.reach_score import score_reach
    from teleoplab.analysis.trial_csv import read_trial_csv
    from teleoplab.errors import TeleoplabError

    target_xy = _parse_target(target)
    try:
        arrays = read_trial_csv(trial)
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    try:
        score = score_reach(arrays.t_s, arrays.human_xy_m, arrays.robot_xy_m, target_xy)
    except TeleoplabError as exc:
        raise fail(f"{trial}: {exc}") from None
    if plot is not None:
        from teleoplab.analysis.trial_figure import trial_figure

        fig = trial_figure(arrays.t_s, arrays.human_xy_m, arrays.robot_xy_m, target_xy)
        fig.savefig(plot, dpi=120)
    values = score.as_dict()
    if as_json:
        typer.echo(json.dumps(values))
        return
    width = max(len(k) for k in values)
    for key, value in values.items():
        typer.echo(f"{key:<{width}}  {value:.6g}")


def session(
    log: Annotated[Path, typer.Option(help="A targeting session log (MCAP) to score.")],
    out: Annotated[Path | None, typer.Option(help="Write the per-trial table to this CSV.")] = None,
) -> None:
    """Score every trial of a targeting session log (3.4.1) and summarise per mapping.

    The log needs the streams hand, robot_command and robot_hand and one target_shown event
    per target (see docs/DEVELOPING.md, "Targeting session"). Trials that cannot be scored
    keep their row, with the reason in the error column.
    """
    from teleoplab.errors import TeleoplabError
    from teleoplab.io.sessionlog import read_session
    from teleoplab.studies.targeting.metrics import score_session

    if not log.is_file():
        raise fail(f"{log}: no such file")
    try:
        table = score_session(read_session(log), progress=True)
    except TeleoplabError as exc:
        raise fail(f"{log}: {exc}") from None
    if out is not None:
        table.to_csv(out, index=False)
    scored = table[table["error"] == ""]
    typer.echo(f"{len(table)} trials, {len(table) - len(scored)} not scored")
    summary = scored.groupby("mapping")[
        ["final_distance_error_m", "initial_direction_error_deg", "human_peak_speed_m_s"]
    ].mean()
    typer.echo(summary.to_string(float_format=lambda v: f"{v:.4g}"))


def register(parent: typer.Typer) -> None:
    metrics_app = typer.Typer(
        help="Score recorded trials with the dissertation's metrics.", no_args_is_help=True
    )
    metrics_app.command("reach")(reach)
    metrics_app.command("session")(session)
    parent.add_typer(metrics_app, name="metrics")
