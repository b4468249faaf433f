"""Help text computed when it is shown: lists that come from a registry (backends, mapping
models) are read only by ``--help``, so starting ``teleoplab`` imports none of them."""

from __future__ import annotations

from collections.abc import Callable

import click
from typer.core import TyperCommand


def lazy_help(
    *, epilog: Callable[[], str] | None = None, options: dict[str, Callable[[], str]] | None = None
) -> type[TyperCommand]:
    """A command class (``parent.command(NAME, cls=...)``) whose epilog and option help
    (by parameter name) are produced by the given functions when help is formatted."""
    texts = dict(options or {})

    class LazyHelpCommand(TyperCommand):
        def format_help(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
            if epilog is not None:
                self.epilog = epilog()
            for param in self.params:
                if isinstance(param, click.Option) and param.name in texts:
                    param.help = texts[param.name]()
            super().format_help(ctx, formatter)

    return LazyHelpCommand


__all__ = ["lazy_help"]
