"""What defines a runtime session, checked when it is made.

:class:`SessionConfig` names a backend per device kind (registry names), their options, the
clock and the loop's numbers. It validates itself on construction: every backend name
against the registry, every backend's options against its spec (unknown keys, types,
ranges, choices), the clock against what the backends need, and every duration, rate and
modality, raising one :class:`~teleoplab.errors.ConfigError` that says what is wrong. The
command line builds one and prints that same message (docs/backends.md).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Any, TypeAlias, TypeGuard

from teleoplab.errors import ConfigError
from teleoplab.runtime.clock import CLOCKS
from teleoplab.runtime.faults import parse_faults
from teleoplab.runtime.haptic_chain import MODALITIES, parse_modalities
from teleoplab.runtime.registry import backend_spec, check_options, describe
from teleoplab.runtime.safety import SafetyLimits

JSONValue: TypeAlias = str | int | float | bool | list["JSONValue"] | dict[str, "JSONValue"] | None
#: A JSON object as a session log gives it back (metadata, an event's data, a recipe): its
#: values are whatever ``json.loads`` made of them, unknown until the reader narrows them, so
#: they are typed as such (Any: the one place the runtime leaves values dynamic).
JSONObject: TypeAlias = dict[str, Any]

KINDS = ("tracker", "robot", "gripper", "haptic")
NONE = "none"  # a gripper or haptic backend of "none": the efferent chain only
OPTIONAL_KINDS = ("gripper", "haptic")
LOG_LOSS_POLICIES = ("stop", "continue")


@dataclass
class SessionConfig:
    """Everything that defines a run; stored in the log's ``configuration`` metadata.

    Backend names are registry names (``sim``, ``lsl``, ``replay``, or your own);
    ``options`` holds per-kind keyword arguments (``{"tracker": {"log": "s.mcap"}}``). A
    gripper or haptic backend of ``"none"`` runs the efferent chain only. ``clock`` None:
    the wall clock if a chosen backend needs it (a live stream), else simulated time.
    """

    tracker: str = "sim"
    robot: str = "sim"
    gripper: str = "sim"
    haptic: str = "sim"
    options: dict[str, dict[str, object]] = field(default_factory=dict)
    modalities: tuple[str, ...] = MODALITIES
    clock: str | None = None
    period_s: float = 1e-3
    duration_s: float = 10.0
    seed: int = 0
    limits: SafetyLimits = field(default_factory=SafetyLimits)
    tracker_rate_hz: float = 120.0
    publish_lsl: bool = False  # LSL outlets for the robot state and haptic commands
    rt_priority: int | None = None  # SCHED_FIFO priority of the loop in wall-clock runs
    rt_cpu: int | None = None  # its core; None: the last free one with rt_priority; -1: any
    spin_s: float = 6e-4  # wall clock: spin this long before each deadline instead of sleeping
    flush_interval_s: float = 0.1  # the most wall-clock time a crash can lose from the log
    log_process: bool | None = None  # write the log in a child process; None: in wall-clock runs
    # the log process dies or the disk fills mid-run: "stop" the robot safely at once, or
    # "continue" the session unlogged with a loud warning
    on_log_loss: str = "stop"
    # rehearsal faults on the hand tracker (runtime.faults): "dropout@1.0:0.5", ...
    faults: tuple[str, ...] = ()
    view3d: bool = True  # write the Foxglove 3-D view beside the streams (docs/foxglove.md)
    foxglove_port: int | None = None  # serve it live on this port (0: any free one); None: off
    foxglove_host: str = "127.0.0.1"  # the live server's address: loopback unless asked
    metadata: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._check_backends()
        self.clock = self._checked_clock()
        self.modalities = tuple(sorted(parse_modalities(self.modalities)))
        self._check_numbers()

    def backends(self) -> dict[str, str]:
        """Device kind -> backend name (``"none"`` for an absent gripper or device)."""
        return {
            "tracker": self.tracker,
            "robot": self.robot,
            "gripper": self.gripper,
            "haptic": self.haptic,
        }

    # -- checks ------------------------------------------------------------------------------
    def _check_backends(self) -> None:
        chosen = self.backends()
        for kind, name in chosen.items():
            if not isinstance(name, str):
                raise ConfigError(f"{kind} must be a backend name, got {name!r}")
            if name == NONE and kind not in OPTIONAL_KINDS:
                only = " and ".join(OPTIONAL_KINDS)
                raise ConfigError(f"a session needs a {kind}; 'none' is only for the {only}")
            if name != NONE:
                backend_spec(kind, name)  # an unknown name says which ones exist
        if not isinstance(self.options, dict):
            raise ConfigError(f"options must be a dict of kind -> options, got {self.options!r}")
        for kind, options in self.options.items():
            if kind not in chosen:
                raise ConfigError(f"options for unknown device kind {kind!r}; kinds: {KINDS}")
            if not isinstance(options, dict):
                raise ConfigError(f"options[{kind!r}] must be a dict, got {options!r}")
            if chosen[kind] == NONE and options:
                raise ConfigError(f"options given for the {kind}, but the {kind} is 'none'")
            if chosen[kind] != NONE:
                check_options(kind, chosen[kind], options)

    def _checked_clock(self) -> str:
        needed = {
            (kind, name): clock
            for kind, name in self.backends().items()
            if name != NONE and (clock := backend_spec(kind, name).clock) is not None
        }
        if self.clock is None:
            clocks = set(needed.values())
            if len(clocks) > 1:
                raise ConfigError(f"the backends need different clocks: {needed}")
            return clocks.pop() if clocks else "sim"
        if self.clock not in CLOCKS:
            raise ConfigError(f"clock must be one of {sorted(CLOCKS)}, got {self.clock!r}")
        for (kind, name), clock in needed.items():
            if clock != self.clock:
                raise ConfigError(
                    f"{describe(kind, name)} needs the {clock} clock (clock={clock!r}), "
                    f"not {self.clock!r}"
                )
        return self.clock

    def _check_numbers(self) -> None:
        _positive("duration_s", self.duration_s, "s")
        _positive("tracker_rate_hz", self.tracker_rate_hz, "Hz")
        _positive("flush_interval_s", self.flush_interval_s, "s")
        if not (_number(self.period_s) and 1e-4 <= self.period_s <= 0.1):
            raise ConfigError(f"period_s must be in [1e-4, 0.1] s, got {self.period_s!r}")
        if self.foxglove_port is not None and not 0 <= self.foxglove_port < 65536:
            raise ConfigError(f"foxglove_port must be in [0, 65535], got {self.foxglove_port}")
        if self.foxglove_port is not None and not self.view3d:
            raise ConfigError("a live Foxglove view (foxglove_port) needs view3d=True")
        if not (_number(self.spin_s) and 0.0 <= self.spin_s < 0.1):
            raise ConfigError(f"spin_s must be in [0, 0.1) s, got {self.spin_s!r}")
        if not (_integer(self.seed) and self.seed >= 0):
            raise ConfigError(f"seed must be an integer >= 0, got {self.seed!r}")
        if self.rt_priority is not None and not (
            _integer(self.rt_priority) and 1 <= self.rt_priority <= 99
        ):
            raise ConfigError(f"rt_priority must be None or in 1..99, got {self.rt_priority!r}")
        if self.rt_cpu is not None and not (_integer(self.rt_cpu) and self.rt_cpu >= -1):
            raise ConfigError(f"rt_cpu must be None, -1 (any) or a CPU number, got {self.rt_cpu!r}")
        if not isinstance(self.limits, SafetyLimits):
            raise ConfigError(f"limits must be a SafetyLimits, got {type(self.limits).__name__}")
        if not isinstance(self.publish_lsl, bool):
            raise ConfigError(f"publish_lsl must be True or False, got {self.publish_lsl!r}")
        if self.log_process is not None and not isinstance(self.log_process, bool):
            raise ConfigError(f"log_process must be None, True or False, got {self.log_process!r}")
        if isinstance(self.faults, str) or not all(isinstance(f, str) for f in self.faults):
            raise ConfigError(f"faults must be a list of fault specs, got {self.faults!r}")
        self.faults = tuple(self.faults)
        parse_faults(self.faults)  # refused here, with the form, before anything runs
        if self.on_log_loss not in LOG_LOSS_POLICIES:
            raise ConfigError(
                f"on_log_loss must be one of {list(LOG_LOSS_POLICIES)}, got {self.on_log_loss!r}"
            )
        if not isinstance(self.metadata, dict):
            raise ConfigError(f"metadata must be a dict, got {type(self.metadata).__name__}")

    # -- the log's configuration -------------------------------------------------------------
    def to_json(self) -> dict[str, object]:
        d: dict[str, object] = dataclasses.asdict(dataclasses.replace(self, options={}))
        d["options"] = {
            k: {n: _option_json(v) for n, v in o.items()} for k, o in self.options.items()
        }
        return d

    @classmethod
    def from_json(cls, d: JSONObject, **overrides: object) -> SessionConfig:
        """The configuration stored in a log (backend options, which may not be
        JSON-typed, are left out), with ``overrides`` (a replay's own backends; fields by
        name, of their own types) applied before it is checked."""
        known = {f.name for f in dataclasses.fields(cls)} - {"options", "limits"}
        # fields by name, each of its own type: the constructor checks them
        kwargs: dict[str, Any] = {k: v for k, v in d.items() if k in known} | overrides
        kwargs["modalities"] = tuple(kwargs.get("modalities", ()))
        return cls(**kwargs, limits=SafetyLimits(**d.get("limits", {})))


def _option_json(value: object) -> JSONValue:
    """Backend options as JSON: plain values, lists and dicts of them as they are, others
    (a Session, a PinchCycle) by type."""
    if value is None or isinstance(value, str | int | float | bool):
        return value
    if isinstance(value, list | tuple):
        return [_option_json(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _option_json(v) for k, v in value.items()}
    return f"<{type(value).__name__}>"


def _number(x: object) -> TypeGuard[float]:
    return isinstance(x, Real) and not isinstance(x, bool) and math.isfinite(x)


def _integer(x: object) -> TypeGuard[int]:
    return isinstance(x, Integral) and not isinstance(x, bool)


def _positive(name: str, value: object, unit: str) -> None:
    if not (_number(value) and value > 0):
        raise ConfigError(f"{name} must be a finite number > 0 {unit}, got {value!r}")


__all__ = [
    "KINDS",
    "LOG_LOSS_POLICIES",
    "NONE",
    "OPTIONAL_KINDS",
    "JSONObject",
    "JSONValue",
    "SessionConfig",
]
