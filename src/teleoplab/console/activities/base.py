"""What the operator does in the console, as one runtime session: the :class:`Activity` base.

An activity (free teleoperation, calibration, targeting, gripper mode) is started by the
driver's ``start`` message, runs on :func:`teleoplab.runtime.session.run_session` with the
wall clock in the :class:`~teleoplab.console.runner.ActivityRunner`'s thread, and talks to
the page through ``state()`` (merged into every ``state`` message) and screens (``show``).
Threads: ``on_tick``, ``state``, ``screens`` and ``done`` run in the runtime thread;
``__init__`` and ``handle`` in the server thread. docs/console-protocol.md is the contract.
"""

from __future__ import annotations

import importlib
import itertools
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

# the console's own backends (tracker "console", haptic "console") register on import; every
# activity's session names them, so an activity must not depend on the server having run first
from teleoplab.console import haptic_device as _haptic_device  # noqa: F401
from teleoplab.console import pointer as _pointer  # noqa: F401
from teleoplab.errors import ConfigError, InputError
from teleoplab.runtime.session import SessionConfig

TRACKERS = ("console", "lsl")


@dataclass
class ActivityContext:
    """What the console gives an activity: where its files go and the session's mappings.

    ``out_dir``: this console session's folder (``--out DIR/<session id>``), served under
    ``files_url`` (``/files/<session id>/``). ``mappings``: name -> mapping object of every
    mapping the person may choose (``welcome.mappings``); an activity that fits one adds it
    with :meth:`add_mapping`. ``run_index``: n of ``<activity>-<n>.mcap``.
    """

    out_dir: Path
    files_url: str = "/files/"
    run_index: int = 1
    mappings: dict[str, Any] = field(default_factory=dict)
    scene: dict[str, Any] = field(default_factory=dict)
    on_mappings_changed: Callable[[], None] | None = None

    def add_mapping(self, name: str, mapping: Any) -> None:
        self.mappings[name] = mapping
        if self.on_mappings_changed is not None:
            self.on_mappings_changed()

    def url_of(self, path: Path) -> str:
        """The URL under which a file of ``out_dir`` is served."""
        return self.files_url + Path(path).resolve().relative_to(self.out_dir.resolve()).as_posix()


class Activity:
    """Base class; subclasses set ``name`` and override what they need.

    ``options`` is the ``start`` message's object. Read by the base: ``tracker`` (``console``:
    the pointer, or ``lsl`` with ``lsl_stream`` (the stream's name)), ``mapping`` (a name of
    ``context.mappings`` or a saved mapping's JSON object; default ``population``),
    ``duration_s`` (the longest the run may last; default one hour). Unknown options are
    refused by :meth:`check_options` so a typo fails at ``start``, not silently.
    """

    name: ClassVar[str] = ""
    OPTIONS: ClassVar[tuple[str, ...]] = (
        "tracker",
        "lsl_stream",
        "lsl_timeout_s",
        "mapping",
        "duration_s",
    )
    MAX_DURATION_S: ClassVar[float] = 4 * 3600.0

    def __init__(self, options: dict[str, Any], context: ActivityContext) -> None:
        self.options = dict(options)
        self.context = context
        self.check_options()
        self._mapping = self._resolve_mapping(self.options.get("mapping", "population"))
        self._screens: list[dict[str, Any]] = []
        self._events: list[tuple[str, dict[str, Any]]] = []
        self._lock = threading.Lock()
        self._screen_ids = itertools.count(1)

    # -- what the runner asks -----------------------------------------------------------------
    def session_config(self) -> SessionConfig:
        """The session (the runner forces ``clock="wall"`` and binds the pointer feed)."""
        tracker = self.options.get("tracker", "console")
        options: dict[str, dict[str, Any]] = {"robot": {}}
        if tracker == "lsl":
            options["tracker"] = {
                "name": self.options.get("lsl_stream", "teleoplab_hand"),
                "resolve_timeout_s": self._number("lsl_timeout_s", 5.0, 60.0),
            }
        return SessionConfig(
            tracker=tracker,
            robot="sim",
            gripper="none",
            haptic="none",
            options=options,
            clock="wall",
            duration_s=self.duration_s(),
            metadata={"protocol": f"console.{self.name}", "console_options": self._json_options()},
        )

    def mapping(self) -> Any:
        return self._mapping

    def log_path(self, out_dir: Path) -> Path:
        return Path(out_dir) / f"{self.name}-{self.context.run_index}.mcap"

    def on_tick(self, runtime: Any, t_s: float) -> None:
        """Every tick, in the runtime thread: targets, phases, ``runtime.stop()``..."""

    def handle(self, msg: dict[str, Any]) -> None:
        """A validated message for this activity (``answer``, ``aperture``); server thread."""
        if msg["type"] == "answer":
            self.post_event("answer", {"screen": msg["screen"], "data": msg["data"]})

    def state(self) -> dict[str, Any]:
        return {}

    def pause(self, log: Any, t_s: float, cause: str) -> None:
        """The run paused (an e-stop, the participant's page lost; runtime thread): ``cause``
        says why in plain words. The base does nothing: the robot is held, the run goes on."""

    def resume(self, runtime: Any, t_s: float) -> None:
        """The experimenter cleared the stop (runtime thread); the hand picks up next."""

    def done(self) -> bool:
        return False

    def messages(self) -> list[dict[str, Any]]:
        """Other messages for every client since the last call (drained; runtime thread):
        gripper mode's ``haptics`` and ``vibration``. Sent as they are, not logged."""
        return []

    # -- helpers for subclasses -----------------------------------------------------------------
    def show(self, kind: str, data: dict[str, Any]) -> str:
        """Queue a screen for the page; returns its id (answers name it)."""
        screen_id = f"{self.name}-{next(self._screen_ids)}"
        with self._lock:
            self._screens.append({"type": "screen", "id": screen_id, "kind": kind, "data": data})
        return screen_id

    def screens(self) -> list[dict[str, Any]]:
        """Screens queued since the last call (drained)."""
        with self._lock:
            out, self._screens = self._screens, []
        return out

    def post_event(self, kind: str, data: dict[str, Any]) -> None:
        """An event for the session log from any thread (written at the next tick)."""
        with self._lock:
            self._events.append((kind, data))

    def drain_events(self) -> list[tuple[str, dict[str, Any]]]:
        with self._lock:
            out, self._events = self._events, []
        return out

    # -- options --------------------------------------------------------------------------------
    def check_options(self) -> None:
        unknown = sorted(set(self.options) - set(self.OPTIONS))
        if unknown:
            raise InputError(
                f"unknown option(s) {unknown} for activity {self.name!r}; known: "
                f"{sorted(self.OPTIONS)}"
            )
        tracker = self.options.get("tracker", "console")
        if tracker not in TRACKERS:
            raise InputError(f"options.tracker must be one of {list(TRACKERS)}, got {tracker!r}")
        stream = self.options.get("lsl_stream", "teleoplab_hand")
        if not (isinstance(stream, str) and 0 < len(stream) <= 200):
            raise InputError(f"options.lsl_stream must be a stream name, got {stream!r}")
        self.duration_s()
        self._number("lsl_timeout_s", 5.0, 60.0)

    def duration_s(self) -> float:
        """``options.duration_s``: the longest the run may last [s]."""
        return self._number("duration_s", 3600.0, self.MAX_DURATION_S)

    def _number(self, name: str, default: float, high: float) -> float:
        value = self.options.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"options.{name} must be a number, got {value!r}")
        if not 0 < value <= high:
            raise InputError(f"options.{name} must be in (0, {high}], got {value!r}")
        return float(value)

    def _resolve_mapping(self, spec: Any) -> Any:
        if isinstance(spec, dict):
            from teleoplab.mapping.serialization import mapping_from_dict

            try:
                return mapping_from_dict(spec)
            except (ValueError, KeyError, TypeError) as exc:
                raise InputError(f"options.mapping is not a saved mapping: {exc}") from None
        if isinstance(spec, str) and spec in self.context.mappings:
            return self.context.mappings[spec]
        raise InputError(
            f"options.mapping must be one of {sorted(self.context.mappings)} or a saved "
            f"mapping's JSON object, got {spec!r}"
        )

    def _json_options(self) -> dict[str, Any]:
        return {k: v for k, v in self.options.items() if k != "mapping" or isinstance(v, str)}


# Activity name -> "module:Class", imported when first started (flows' modules may be absent).
ACTIVITIES: dict[str, str] = {
    "free": "teleoplab.console.activities.free:FreeActivity",
    "calibration": "teleoplab.console.activities.calibration:CalibrationActivity",
    "targeting": "teleoplab.console.activities.targeting:TargetingActivity",
    "gripper": "teleoplab.console.activities.gripper:GripperActivity",
}


def activity_class(name: str) -> type[Activity]:
    """The class of activity ``name``; ConfigError if unknown or not installed."""
    target = ACTIVITIES.get(name)
    if target is None:
        raise ConfigError(f"no activity named {name!r}; activities: {sorted(ACTIVITIES)}")
    module, _, attr = target.partition(":")
    try:
        cls = getattr(importlib.import_module(module), attr)
    except ModuleNotFoundError as exc:
        if exc.name != module:  # a bug inside the activity's module: show it
            raise
        raise ConfigError(f"activity {name!r} is not available in this build") from None
    if not (isinstance(cls, type) and issubclass(cls, Activity)):
        raise ConfigError(f"{target} is not an Activity")
    return cls


def load_protocol(path: Path) -> dict[str, dict[str, Any]]:
    """Per-activity default options from a JSON file, checked against each activity's options.

    ``{"calibration": {"loops": 2}, "targeting": {"n_sets": 1, "targets_per_set": 10}}``: a lab
    shortens or adapts a protocol once for all its sessions; the page's own ``start`` options
    override these. Unknown activities or option names are refused here, at start-up."""
    from pydantic import JsonValue, RootModel

    from teleoplab.validation import load_json, parse_document

    try:
        text = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read the protocol file {path}: {exc.strerror or exc}") from None
    raw = load_json(text, f"the protocol file {path} is not JSON", error=InputError)
    if not isinstance(raw, dict):
        raise InputError(f"the protocol file {path} must hold an object of activity names")
    for name, options in raw.items():
        if not isinstance(options, dict):
            shown = repr(options) if len(repr(options)) < 40 else repr(options)[:37] + "..."
            raise InputError(f"protocol {name!r}: options must be an object, got {shown}")
    schema = RootModel[dict[str, dict[str, JsonValue]]]
    doc = parse_document(schema, raw, f"the protocol file {path}", error=InputError).root
    for name, options in doc.items():
        cls = activity_class(name)
        unknown = sorted(set(options) - set(cls.OPTIONS))
        if unknown:
            raise InputError(
                f"protocol {name!r}: unknown options {unknown}; known: {sorted(cls.OPTIONS)}"
            )
    return doc


def available_activities() -> list[str]:
    """Names of the activities whose modules import (listed in ``welcome``)."""
    out = []
    for name in ACTIVITIES:
        try:
            activity_class(name)
        except ConfigError:
            continue
        out.append(name)
    return out


__all__ = [
    "ACTIVITIES",
    "TRACKERS",
    "Activity",
    "ActivityContext",
    "activity_class",
    "available_activities",
]
