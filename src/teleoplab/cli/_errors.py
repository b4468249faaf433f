"""Turn teleoplab's own errors into one readable line and a non-zero exit code."""

from __future__ import annotations

import signal
import sys
from types import FrameType

import typer

from teleoplab.errors import TeleoplabError

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130  # the shell's code for a command ended by Ctrl-C (128 + SIGINT)


def run_with_clean_errors(app: typer.Typer) -> None:
    """Run ``app``; a :class:`TeleoplabError` prints ``error: message`` and exits with 2, and
    so does an ``OSError`` (a full disk, a read-only folder), named by its path."""
    from teleoplab.io.outputs import disk_error

    # SIGTERM (a scheduler's or a supervisor's stop) unwinds as Ctrl-C does, so that every
    # `with` closes: a log being written is finished, a Dask cluster's workers are shut down.
    # Commands that stop more gently (`teleoplab run` ramps the robot) install their own.
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        app(standalone_mode=True)
    except TeleoplabError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE) from None
    except OSError as exc:
        print(f"error: {disk_error(exc)}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE) from None


def _interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def interrupted(message: str) -> typer.Exit:
    """Print ``interrupted: message`` and return an Exit (130) to raise, for a command stopped
    by Ctrl-C or SIGTERM that says what was kept."""
    typer.echo(f"interrupted: {message}", err=True)
    return typer.Exit(EXIT_INTERRUPTED)


def fail(message: str) -> typer.Exit:
    """Print ``error: message`` and return an Exit to raise, for checks done in the CLI itself."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(EXIT_USAGE)
