"""Turn teleoplab's own errors into one readable line and a non-zero exit code."""

from __future__ import annotations

import sys

import typer

from teleoplab.errors import TeleoplabError

EXIT_USAGE = 2


def run_with_clean_errors(app: typer.Typer) -> None:
    """Run ``app``; a :class:`TeleoplabError` prints ``error: message`` and exits with 2, and
    so does an ``OSError`` (a full disk, a read-only folder), named by its path."""
    from teleoplab.io.outputs import disk_error

    try:
        app(standalone_mode=True)
    except TeleoplabError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE) from None
    except OSError as exc:
        print(f"error: {disk_error(exc)}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE) from None


def fail(message: str) -> typer.Exit:
    """Print ``error: message`` and return an Exit to raise, for checks done in the CLI itself."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(EXIT_USAGE)
