"""What a device backend declares next to its class: a one-line summary and its options.

Every backend class carries ``SPEC = BackendSpec(summary, options=(Option(...), ...))``. The
registry lists it (``teleoplab run --help``), :class:`~teleoplab.runtime.session.SessionConfig`
checks a session's options against it before any device is built (unknown keys, types,
ranges, choices), and the command line parses ``-o KIND.NAME=VALUE`` with it. An option is
named with its unit (``rate_hz``, ``span_m``; docs/DEVELOPING.md) and says it again in
``unit`` for the help.
"""

from __future__ import annotations

import builtins
import json
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from numbers import Integral, Real
from pathlib import Path

from teleoplab.errors import ConfigError

OptionType = type | tuple[type, ...]


@dataclass(frozen=True, slots=True)
class Option:
    """One keyword argument of a backend's constructor.

    ``type``: the accepted Python type(s) (an ``int`` is accepted where ``float`` is;
    ``bool`` is never taken for a number); ``length``: a sequence of that many numbers of
    ``type``; a ``default`` of None (or ``nullable``) also accepts None. ``ge``/``gt``/``le``/
    ``lt`` bound a number (each element of a sequence); ``choices`` lists the accepted values.
    """

    name: str
    type: OptionType
    default: object
    help: str
    unit: str = ""
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[object, ...] = ()
    length: int | None = None
    nullable: bool = False

    @property
    def types(self) -> tuple[builtins.type, ...]:
        return self.type if isinstance(self.type, tuple) else (self.type,)

    @property
    def accepts_none(self) -> bool:
        return self.nullable or self.default is None

    def check(self, value: object, where: str) -> None:
        """Raise :class:`ConfigError` unless ``value`` is acceptable; ``where`` names the
        backend in the message (``"the sim tracker"``)."""
        if value is None:
            if not self.accepts_none:
                raise ConfigError(f"{where}: option {self.name} must not be None")
            return
        items = self._items(value, where)
        for item in items:
            if not any(_is(item, t) for t in self.types):
                raise ConfigError(
                    f"{where}: option {self.name} must be {self.type_name()}, "
                    f"got {_show(value)} ({type(value).__name__})"
                )
            if isinstance(item, Real) and not isinstance(item, bool):
                self._check_range(float(item), where)
        if self.choices and value not in self.choices:
            raise ConfigError(
                f"{where}: option {self.name} must be one of "
                f"{', '.join(map(str, self.choices))}, got {_show(value)}"
            )

    def _items(self, value: object, where: str) -> list[object]:
        if self.length is None:
            return [value]
        if isinstance(value, str | Mapping) or not isinstance(value, Collection):
            raise ConfigError(
                f"{where}: option {self.name} must be {self.type_name()}, got {_show(value)}"
            )
        items = list(value)
        if len(items) != self.length:
            raise ConfigError(
                f"{where}: option {self.name} must have {self.length} values, got {len(items)}"
            )
        return items

    def _check_range(self, x: float, where: str) -> None:
        if not math.isfinite(x):
            raise ConfigError(f"{where}: option {self.name} must be finite, got {x}")
        bad = (
            (self.ge is not None and x < self.ge)
            or (self.gt is not None and x <= self.gt)
            or (self.le is not None and x > self.le)
            or (self.lt is not None and x >= self.lt)
        )
        if bad:
            raise ConfigError(f"{where}: option {self.name} must be {self.range_text()}, got {x}")

    def parse(self, text: str, where: str) -> object:
        """The value of ``text`` as typed on the command line (``none``, numbers, ``a,b`` for
        a sequence, JSON for a mapping, text)."""
        if self.accepts_none and text.strip().lower() == "none":
            return None
        if self.length is not None:
            parts = [p.strip() for p in text.split(",")]
            return tuple(self._scalar(p, where) for p in parts)
        return self._scalar(text, where)

    def _scalar(self, text: str, where: str) -> object:
        types = self.types
        try:
            if bool in types:
                return _parse_bool(text)
            if int in types:
                return int(text)
            if float in types:
                return float(text)
        except ValueError:
            raise ConfigError(
                f"{where}: option {self.name} must be {self.type_name()}, got {text!r}"
            ) from None
        if str in types or Path in types:
            return text
        if dict in types:
            try:
                value = json.loads(text)
            except json.JSONDecodeError:
                value = None
            if not isinstance(value, dict):
                raise ConfigError(
                    f"{where}: option {self.name} takes a JSON object on the command line, "
                    f"got {text!r}"
                )
            return value
        raise ConfigError(
            f"{where}: option {self.name} ({self.type_name()}) cannot be given on the command "
            "line; set it from Python"
        )

    def type_name(self) -> str:
        names = [_TYPE_NAMES.get(t, t.__name__) for t in self.types]
        one = " or ".join(dict.fromkeys(names))
        return f"{self.length} values, each {one}" if self.length is not None else one

    def range_text(self) -> str:
        parts = [
            f"{op} {bound:g}"
            for op, bound in ((">=", self.ge), (">", self.gt), ("<=", self.le), ("<", self.lt))
            if bound is not None
        ]
        return " and ".join(parts)

    def metavar(self) -> str:
        """How the command line writes a value: ``FLOAT``, ``INT``, ``X,Y``, ``JSON``..."""
        types = self.types
        one = next(
            (name for t, name in _METAVARS if t in types),
            "VALUE",
        )
        if self.length is not None:
            one = ",".join([one] * self.length)
        return f"{one}|none" if self.accepts_none and one != "VALUE" else one

    def describe(self) -> str:
        """One line for the help: meaning, unit, range or choices, default (a default of None
        is explained by the help itself)."""
        facts = [f"[{self.unit}]"] if self.unit else []
        if self.choices:
            facts.append("one of " + ", ".join(map(str, self.choices)))
        elif self.range_text():
            facts.append(self.range_text())
        if self.default is not None:
            facts.append(f"default {_show(self.default)}")
        if self.metavar() == "VALUE":
            facts.append("from Python only")
        return f"{self.help} ({'; '.join(facts)})" if facts else self.help


@dataclass(frozen=True, slots=True)
class BackendSpec:
    """A backend's declaration: ``summary`` (one line, for ``--help``), its ``options``,
    the ``clock`` it needs (``"wall"`` for a live source, else None), what it ``needs`` from
    its surroundings beyond its options (free-form names, e.g. ``"session_log"``,
    ``"lsl_stream"``: the conformance suite provides those it knows and skips the others),
    and whether its readings are ``deterministic`` (a function of the seed, the options and
    the commands sent). ``checked=False`` marks a backend that declared nothing: its options
    are passed on as they are."""

    summary: str
    options: tuple[Option, ...] = ()
    clock: str | None = None
    needs: tuple[str, ...] = ()
    deterministic: bool = False
    checked: bool = True

    def __post_init__(self) -> None:
        names = [o.name for o in self.options]
        if len(set(names)) != len(names):
            raise ConfigError(f"backend spec {self.summary!r} names an option twice: {names}")
        for option in self.options:
            if option.default is not None:
                option.check(option.default, f"backend spec {self.summary!r}")

    def option(self, name: str) -> Option | None:
        return next((o for o in self.options if o.name == name), None)

    def defaults(self) -> dict[str, object]:
        return {o.name: o.default for o in self.options}

    def check(self, options: Mapping[str, object], where: str) -> None:
        """Refuse unknown keys and bad values (one :class:`ConfigError`, naming ``where``)."""
        if not self.checked:
            return
        unknown = sorted(set(options) - {o.name for o in self.options})
        if unknown:
            takes = ", ".join(o.name for o in self.options) or "no options"
            raise ConfigError(f"{where} has no option {', '.join(unknown)}; it takes: {takes}")
        for name, value in options.items():
            option = self.option(name)
            assert option is not None  # every key is known
            option.check(value, where)


def parse_assignments(
    texts: list[str], specs: Mapping[str, BackendSpec]
) -> dict[str, dict[str, object]]:
    """Command-line options ``KIND.NAME=VALUE`` (one backend's) or ``NAME=VALUE`` (every
    chosen backend that takes ``NAME``) -> per-kind options, each value parsed by its
    :class:`Option`; ``specs``: the chosen backends' specs by kind. A name (or kind) no
    chosen backend declares is passed on as text, for the session's own check to refuse."""
    out: dict[str, dict[str, object]] = {}
    for text in texts:
        key, eq, value = text.partition("=")
        kind, dot, name = key.strip().rpartition(".")
        if not eq or not name:
            raise ConfigError(f"a backend option is KIND.NAME=VALUE or NAME=VALUE, got {text!r}")
        kinds = [kind] if dot else [k for k, spec in specs.items() if spec.option(name)]
        if not kinds:
            raise ConfigError(f"{text!r}: none of the chosen backends takes an option {name!r}")
        for k in kinds:
            option = specs[k].option(name) if k in specs else None
            out.setdefault(k, {})[name] = option.parse(value, repr(text)) if option else value
    return out


def undeclared_spec(doc: str | None) -> BackendSpec:
    """The spec of a backend that declares none: its docstring's first line, options passed
    on unchecked."""
    lines = (doc or "").strip().splitlines()
    return BackendSpec(lines[0] if lines else "(undocumented)", checked=False)


_METAVARS: tuple[tuple[type, str], ...] = (
    (bool, "BOOL"),
    (int, "INT"),
    (float, "FLOAT"),
    (Path, "PATH"),
    (str, "TEXT"),
    (dict, "JSON"),
)
_TYPE_NAMES: dict[type, str] = {
    float: "a number",
    int: "an integer",
    bool: "true/false",
    str: "text",
    dict: "a mapping",
    Path: "a path",
}


def _is(value: object, t: type) -> bool:
    if t is float:
        return isinstance(value, Real) and not isinstance(value, bool)
    if t is int:
        return isinstance(value, Integral) and not isinstance(value, bool)
    return isinstance(value, t)


def _parse_bool(text: str) -> bool:
    word = text.strip().lower()
    if word in ("1", "true", "yes", "on"):
        return True
    if word in ("0", "false", "no", "off"):
        return False
    raise ValueError(text)


def _show(value: object) -> str:
    if isinstance(value, Real) and not isinstance(value, bool):
        return repr(int(value) if isinstance(value, Integral) else float(value))
    return repr(value)


__all__ = ["BackendSpec", "Option", "OptionType", "parse_assignments", "undeclared_spec"]
