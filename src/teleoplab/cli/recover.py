"""``teleoplab recover``: a session log cut short by a kill, made whole for every MCAP reader."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def recover(
    log: Annotated[Path, typer.Argument(help="A session log, e.g. of a killed run.")],
    out: Annotated[Path, typer.Option(help="Where to write the complete log (MCAP).")],
    overwrite: Annotated[bool, typer.Option(help="Replace an existing --out file.")] = False,
) -> None:
    """Rewrite a session log whose writer was killed as a complete MCAP file.

    Everything up to the writer's last flush is kept, byte for byte, and the summary, indexes
    and footer a killed writer never wrote are added, so standard MCAP readers (the mcap
    libraries, Foxglove) open it. teleoplab's own commands read a cut-short log as it is.
    """
    from teleoplab.cli._errors import fail
    from teleoplab.errors import TeleoplabError
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.io.sessionlog_recover import recover_session

    try:
        check_output_file(out, overwrite=overwrite)
        with writing(out):
            done = recover_session(log, out)
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    state = "was complete" if done.was_complete else "was cut short (no footer)"
    typer.echo(f"{log} {state}: {done.messages} messages, {done.metadata_records} metadata "
               f"records -> {out}")  # fmt: skip


def register(parent: typer.Typer) -> None:
    parent.command("recover")(recover)
