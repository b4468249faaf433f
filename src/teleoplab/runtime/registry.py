"""Backend registry: (device kind, backend name) -> the class that implements it.

Built-in backends are named by import path so that, say, ``pylsl`` is imported only when an
``lsl`` device is used. Other packages add backends without touching teleoplab through the
``teleoplab.backends`` entry-point group (entry-point name ``"<kind>.<name>"``, value
``"package.module:Class"``), or at run time with :func:`register_backend`. See docs/backends.md.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any

from teleoplab.errors import ConfigError
from teleoplab.runtime.devices import DEVICE_KINDS, Device

Factory = Callable[..., Device]

_BUILTIN: dict[tuple[str, str], str] = {
    ("tracker", "sim"): "teleoplab.runtime.backends.sim:SimHandTracker",
    ("robot", "sim"): "teleoplab.runtime.backends.sim:SimRobotArm",
    ("robot", "cartesian"): "teleoplab.runtime.backends.sim_cartesian:SimCartesianArm",
    ("gripper", "sim"): "teleoplab.runtime.backends.sim_grasp:SimGripper",
    ("haptic", "sim"): "teleoplab.runtime.backends.sim_grasp:SimHapticDevice",
    ("tracker", "replay"): "teleoplab.runtime.backends.replay:ReplayHandTracker",
    ("robot", "replay"): "teleoplab.runtime.backends.replay:ReplayCartesianArm",
    ("gripper", "replay"): "teleoplab.runtime.backends.replay:ReplayGripper",
    ("haptic", "replay"): "teleoplab.runtime.backends.replay:ReplayHapticDevice",
    ("tracker", "lsl"): "teleoplab.runtime.backends.lsl:LslHandTracker",
}
_REGISTRY: dict[tuple[str, str], str | Factory] = dict(_BUILTIN)
_ENTRY_POINT_GROUP = "teleoplab.backends"
_entry_points_loaded = False


@dataclass
class BackendContext:
    """What every backend of one session may share (e.g. one simulated world for all ``sim``
    devices, so the simulated operator sees the simulated robot)."""

    period_s: float = 1e-3
    seed: int = 0
    duration_s: float | None = None  # how long the session will run, if known
    shared: dict[str, Any] = field(default_factory=dict)


def register_backend(kind: str, name: str, factory: str | Factory) -> None:
    """Add or replace a backend; ``factory(context, **options)`` returns a Device."""
    _check_kind(kind)
    _REGISTRY[(kind, name)] = factory


def backend_names(kind: str) -> list[str]:
    _check_kind(kind)
    _load_entry_points()
    return sorted(name for k, name in _REGISTRY if k == kind)


def create_device(kind: str, name: str, context: BackendContext, /, **options: Any) -> Device:
    """Instantiate backend ``name`` of device ``kind`` (not yet connected); ``options`` go to
    the backend's constructor."""
    _check_kind(kind)
    _load_entry_points()
    try:
        factory = _REGISTRY[(kind, name)]
    except KeyError:
        raise ConfigError(
            f"no {kind} backend named {name!r}; available: {backend_names(kind)}"
        ) from None
    if isinstance(factory, str):
        factory = _import(factory)
    device = factory(context, **options)
    if not isinstance(device, DEVICE_KINDS[kind]):
        raise ConfigError(f"backend {kind}.{name} built a {type(device).__name__}, not a {kind}")
    return device


def _import(target: str) -> Factory:
    module, _, attr = target.partition(":")
    return getattr(importlib.import_module(module), attr)


def _check_kind(kind: str) -> None:
    if kind not in DEVICE_KINDS:
        raise ConfigError(f"unknown device kind {kind!r}; kinds: {sorted(DEVICE_KINDS)}")


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in entry_points(group=_ENTRY_POINT_GROUP):
        kind, _, name = ep.name.partition(".")
        if kind in DEVICE_KINDS and name:
            _REGISTRY.setdefault((kind, name), ep.value)


__all__ = ["BackendContext", "backend_names", "create_device", "register_backend"]
