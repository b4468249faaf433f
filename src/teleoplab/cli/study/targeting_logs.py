"""``teleoplab study targeting-logs``: the chapter 3 study's analysis of recorded session logs."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def targeting_logs(
    logs: Annotated[
        list[Path],
        typer.Argument(
            metavar="LOG_OR_DIR",
            help="Session logs (.mcap) or folders searched recursively for them: console "
            "session folders, `teleoplab run` logs, a `teleoplab study targeting --out` folder.",
        ),
    ],
    out: Annotated[Path, typer.Option(help="Folder for results, tables, figures, index.html.")],
    refuse_incomplete: Annotated[
        bool,
        typer.Option(
            help="Stop at a log its writer never closed (default: analyse what it holds, note it)."
        ),
    ] = False,
    subject_from: Annotated[
        str,
        typer.Option(
            help="Who a log belongs to: metadata (its `subject`) or folder (the log's folder "
            "name, e.g. console sessions all run under the default id `console`)."
        ),
    ] = "metadata",
) -> None:
    """Analyse recorded targeting sessions (3.3.2) exactly as `teleoplab study targeting` does.

    Targeting session logs (streams hand, robot_command, robot_hand and target_shown events)
    are grouped per subject (metadata `subject`) and every trial scored (3.4.1); the NASA-TLX
    and preference events, washout recordings (washout-ch3) and each subject's mappings (the
    log's mapping_switch events, a console folder's kept calibration.json, mapping_NAME.json
    beside the log) feed the statistics of 3.4-3.5. Other logs are skipped with a note. OUT
    gets results.json, trials.csv, subject_means.csv, tlx.csv, washout.csv, the figures,
    logs.json (which logs made whom, what was skipped) and index.html.
    """
    from teleoplab.studies.targeting.logs import analyse_targeting_logs

    outcome = analyse_targeting_logs(
        logs, out, refuse_incomplete=refuse_incomplete, subject_from=subject_from
    )
    n_logs = sum(len(s.logs) for s in outcome.subjects)
    typer.echo(
        f"{len(outcome.subjects)} subjects from {n_logs} targeting logs "
        f"({len(outcome.skipped)} other logs skipped); report in {outcome.page}"
    )
    reasons: dict[str, int] = {}
    for _, why in outcome.skipped:
        reasons[why] = reasons.get(why, 0) + 1
    for why, count in reasons.items():
        typer.echo(f"  skipped {count} log(s): {why}")
    for note in outcome.notes:
        typer.echo(f"  note: {note}")
    for figure in outcome.report.figures:
        typer.echo(f"  {figure.path.name}: {figure.sentence}")


def register(parent: typer.Typer) -> None:
    parent.command("targeting-logs")(targeting_logs)
