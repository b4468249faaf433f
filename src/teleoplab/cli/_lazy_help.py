"""Help text computed when it is shown: lists that come from a registry (backends, mapping
models) are read only by ``--help``, so starting ``teleoplab`` imports none of them."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from typer.core import TyperCommand, TyperOption


def lazy_help(
    *, epilog: Callable[[], str] | None = None, options: dict[str, Callable[[], str]] | None = None
) -> type[TyperCommand]:
    """A command class (``parent.command(NAME, cls=...)``) whose epilog and option help
    (by parameter name) are produced by the given functions when help is formatted."""
    texts = dict(options or {})

    class LazyHelpCommand(TyperCommand):
        def format_help(self, *args: Any, **kwargs: Any) -> None:  # (ctx, formatter)
            if epilog is not None:
                self.epilog = epilog()
            for param in self.params:
                if isinstance(param, TyperOption) and param.name in texts:
                    param.help = texts[param.name]()
            super().format_help(*args, **kwargs)

    return LazyHelpCommand


__all__ = ["lazy_help"]
