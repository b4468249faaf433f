"""Backend registry: (device kind, backend name) -> the class that implements it, and its spec.

The built-in backends are one table, :data:`BUILTIN` (entry-point name ``"<kind>.<name>"`` ->
``"package.module:Class"``), named by import path so that, say, MuJoCo or ``pylsl`` is
imported only when a backend that needs it is used. The package's ``pyproject.toml``
declares the same table as entry points of the ``teleoplab.backends`` group (a test checks
they agree), and the registry reads both, so a checkout that was never reinstalled works
too. Other packages add backends without touching teleoplab through that entry-point group,
or at run time with :func:`register_backend`. Each backend class declares its
:class:`~teleoplab.runtime.backend_spec.BackendSpec` (summary and options) as ``SPEC``; the
command line and :class:`~teleoplab.runtime.session.SessionConfig` read it from here.
See docs/backends.md.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Literal, overload

from teleoplab.errors import ConfigError
from teleoplab.runtime.backend_spec import BackendSpec, undeclared_spec
from teleoplab.runtime.devices import (
    DEVICE_KINDS,
    ArmState,
    CartesianCommand,
    CartesianState,
    Device,
    Gripper,
    HandTracker,
    HapticDevice,
    JointCommand,
    RobotArm,
)

Factory = Callable[..., Device]

ENTRY_POINT_GROUP = "teleoplab.backends"

#: The built-in backends, as entry points: ``"<kind>.<name>": "module:Class"``.
BUILTIN: dict[str, str] = {
    "tracker.sim": "teleoplab.runtime.backends.sim:SimHandTracker",
    "robot.sim": "teleoplab.runtime.backends.sim:SimRobotArm",
    "robot.cartesian": "teleoplab.runtime.backends.sim_cartesian:SimCartesianArm",
    "robot.pr2-arm": "teleoplab.runtime.backends.sim_pr2_arm:SimPR2Arm",
    "gripper.sim": "teleoplab.runtime.backends.sim_grasp:SimGripper",
    "haptic.sim": "teleoplab.runtime.backends.sim_grasp:SimHapticDevice",
    "tracker.replay": "teleoplab.runtime.backends.replay:ReplayHandTracker",
    "robot.replay": "teleoplab.runtime.backends.replay:ReplayCartesianArm",
    "gripper.replay": "teleoplab.runtime.backends.replay:ReplayGripper",
    "haptic.replay": "teleoplab.runtime.backends.replay:ReplayHapticDevice",
    "tracker.lsl": "teleoplab.runtime.backends.lsl:LslHandTracker",
    "haptic.serial": "teleoplab.runtime.backends.serial_device:SerialHapticDevice",
    "tracker.ros1": "teleoplab.runtime.backends.ros1:RosHandTracker",
    "robot.ros1": "teleoplab.runtime.backends.ros1:RosArm",
    "robot.ros1_cartesian": "teleoplab.runtime.backends.ros1_cartesian:RosCartesianArm",
    "gripper.ros1": "teleoplab.runtime.backends.ros1:RosGripper",
    "tracker.ros2": "teleoplab.runtime.backends.ros2:Ros2HandTracker",
    "robot.ros2": "teleoplab.runtime.backends.ros2:Ros2Arm",
    "robot.ros2_cartesian": "teleoplab.runtime.backends.ros2_cartesian:Ros2CartesianArm",
    "gripper.ros2": "teleoplab.runtime.backends.ros2:Ros2Gripper",
}


@dataclass
class BackendContext:
    """What every backend of one session may share (e.g. one simulated world for all ``sim``
    devices, so the simulated operator sees the simulated robot)."""

    period_s: float = 1e-3
    seed: int = 0
    duration_s: float | None = None  # how long the session will run, if known
    shared: dict[str, object] = field(default_factory=dict)


@dataclass
class _Entry:
    target: str | Factory  # an import path until first used
    spec: BackendSpec | None = None  # given at registration; else the class's SPEC
    declared: bool = False  # built in or an entry point (not registered by running code)


def _split(entry_point_name: str) -> tuple[str, str]:
    kind, _, name = entry_point_name.partition(".")
    return kind, name


_REGISTRY: dict[tuple[str, str], _Entry] = {
    _split(key): _Entry(target, declared=True) for key, target in BUILTIN.items()
}
_entry_points_loaded = False


def register_backend(
    kind: str, name: str, factory: str | Factory, *, spec: BackendSpec | None = None
) -> None:
    """Add or replace a backend; ``factory(context, **options)`` returns a Device (a class
    with a ``SPEC``, an import path ``"module:Class"``, or a function with ``spec`` given)."""
    _check_kind(kind)
    _REGISTRY[(kind, name)] = _Entry(factory, spec)


def backend_names(kind: str, *, declared_only: bool = False) -> list[str]:
    """The names of ``kind``'s backends; ``declared_only``: built-in and entry-point ones
    (not those registered by code that happened to run)."""
    _check_kind(kind)
    _load_entry_points()
    return sorted(
        n for (k, n), e in _REGISTRY.items() if k == kind and (e.declared or not declared_only)
    )


def backend_factory(kind: str, name: str) -> Factory:
    """The class (or function) that builds backend ``name`` of ``kind``, imported."""
    entry = _entry(kind, name)
    if isinstance(entry.target, str):
        entry.target = _import(entry.target)
    return entry.target


def backend_spec(kind: str, name: str) -> BackendSpec:
    """What backend ``name`` of ``kind`` declares (summary, options, clock, needs)."""
    entry = _entry(kind, name)
    if entry.spec is None:
        factory = backend_factory(kind, name)
        declared = (
            factory.SPEC if isinstance(factory, type) and issubclass(factory, Device) else None
        )
        entry.spec = declared or undeclared_spec(factory.__doc__)
    return entry.spec


def describe(kind: str, name: str) -> str:
    """``"the sim hand tracker"``: how messages name a backend."""
    return f"the {name} {DEVICE_KINDS[kind].label}"


def check_options(kind: str, name: str, options: Mapping[str, object]) -> None:
    """Refuse options that backend ``name`` of ``kind`` does not take (ConfigError)."""
    backend_spec(kind, name).check(options, describe(kind, name))


@overload
def create_device(
    kind: Literal["tracker"], name: str, context: BackendContext, /, **options: object
) -> HandTracker: ...
@overload
def create_device(
    kind: Literal["robot"], name: str, context: BackendContext, /, **options: object
) -> RobotArm[JointCommand, ArmState] | RobotArm[CartesianCommand, CartesianState]: ...
@overload
def create_device(
    kind: Literal["gripper"], name: str, context: BackendContext, /, **options: object
) -> Gripper: ...
@overload
def create_device(
    kind: Literal["haptic"], name: str, context: BackendContext, /, **options: object
) -> HapticDevice: ...
@overload
def create_device(
    kind: str, name: str, context: BackendContext, /, **options: object
) -> Device: ...
def create_device(kind: str, name: str, context: BackendContext, /, **options: object) -> Device:
    """Instantiate backend ``name`` of device ``kind`` (not yet connected); ``options`` are
    checked against its spec and go to its constructor. Typed as the kind's base class."""
    check_options(kind, name, options)
    device = backend_factory(kind, name)(context, **options)
    if not isinstance(device, DEVICE_KINDS[kind]):
        raise ConfigError(f"backend {kind}.{name} built a {type(device).__name__}, not a {kind}")
    return device


def _entry(kind: str, name: str) -> _Entry:
    _check_kind(kind)
    _load_entry_points()
    try:
        return _REGISTRY[(kind, name)]
    except KeyError:
        raise ConfigError(
            f"no {kind} backend named {name!r}; available: {backend_names(kind)}"
        ) from None


def _import(target: str) -> Factory:
    module, _, attr = target.partition(":")
    factory: object = getattr(importlib.import_module(module), attr)
    if not callable(factory):
        raise ConfigError(f"backend {target!r} is not a class or function")
    return factory  # create_device checks what it builds


def _check_kind(kind: str) -> None:
    if kind not in DEVICE_KINDS:
        raise ConfigError(f"unknown device kind {kind!r}; kinds: {sorted(DEVICE_KINDS)}")


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        kind, name = _split(ep.name)
        if kind in DEVICE_KINDS and name and (kind, name) not in _REGISTRY:
            _REGISTRY[(kind, name)] = _Entry(ep.value, declared=True)


__all__ = [
    "BUILTIN",
    "ENTRY_POINT_GROUP",
    "BackendContext",
    "Factory",
    "backend_factory",
    "backend_names",
    "backend_spec",
    "check_options",
    "create_device",
    "describe",
    "register_backend",
]
