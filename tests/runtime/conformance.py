"""The device contract (docs/backends.md, "The conformance suite"), as checks any backend can
be put through: ``check_*(rig)`` raise AssertionError (or the backend's own error) on the
first breach. ``test_device_conformance.py`` runs them on every registered backend, and on
deliberately broken ones to show that each check can fail.

A :class:`Rig` builds fresh, unconnected devices of one backend for a seed and the clock
they run on; the checks connect them, step them through ticks 1 ms apart on that clock
(``advance`` then ``read``, as the loop does) and command them.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest

from teleoplab.errors import DeviceError
from teleoplab.runtime.clock import Clock
from teleoplab.runtime.devices import (
    DEVICE_KINDS,
    ArmState,
    CartesianCommand,
    CartesianState,
    Device,
    DeviceState,
    GripperCommand,
    GripperProtocol,
    GripperState,
    HandSample,
    HandTrackerProtocol,
    HapticCommand,
    HapticDeviceProtocol,
    JointCommand,
    RobotArmProtocol,
)

TICKS = 200  # 0.2 s of 1 kHz ticks
EXTREME = 1e3  # a command far outside every device's limits (m, rad, N, N m)
#: a robot's reading and command types by its dimensions
ARM_TYPES: dict[int, tuple[type, type]] = {
    2: (ArmState, JointCommand),
    3: (CartesianState, CartesianCommand),
}
READINGS: dict[str, type] = {"gripper": GripperState, "haptic": DeviceState}
COMMANDS: dict[str, type] = {"gripper": GripperCommand, "haptic": HapticCommand}
PROTOCOLS: dict[str, type] = {
    "tracker": HandTrackerProtocol,
    "robot": RobotArmProtocol,
    "gripper": GripperProtocol,
    "haptic": HapticDeviceProtocol,
}


@dataclass
class Rig:
    """How to test one backend: ``make(seed)`` a fresh device, ``clock()`` its clock."""

    kind: str
    make: Callable[[int], Device]
    clock: Callable[[], Clock]
    deterministic: bool = False


# -- the checks --------------------------------------------------------------------------------
def check_lifecycle(rig: Rig) -> None:
    """connect idempotent, read/command before connect and after close raise DeviceError,
    close idempotent, the context manager connects and closes (also on an error)."""
    device = rig.make(0)
    assert isinstance(device, DEVICE_KINDS[rig.kind]) and isinstance(device, PROTOCOLS[rig.kind])
    assert not device.connected
    with pytest.raises(DeviceError, match="connect"):
        device.read(0.0)
    _command_refused(rig, device)
    device.connect()
    device.connect()
    assert device.connected
    device.close()
    assert not device.connected
    device.close()
    with pytest.raises(DeviceError, match="connect"):
        device.read(0.0)
    _command_refused(rig, device)
    with rig.make(0) as inside:
        assert inside.connected
    assert not inside.connected
    failing = rig.make(0)
    with pytest.raises(RuntimeError, match="inside"), failing:
        raise RuntimeError("inside")
    assert not failing.connected


def check_readings(rig: Rig) -> None:
    """Every reading is the kind's typed reading, finite when valid, stamped on the session
    clock (not after the tick's time, not going back, not stale)."""
    device, clock = rig.make(0), rig.clock()
    with device:
        _start(device, clock)
        last_t = -math.inf
        samples = 0
        for t in _ticks():
            reading = _read(device, clock, t)
            if reading is None:
                assert rig.kind == "tracker", "only a tracker may have nothing new"
                continue
            samples += 1
            _check_reading(rig.kind, device, reading)
            assert reading.t_s <= clock.now_s() + 1e-9, f"stamped in the future: {reading}"
            assert reading.t_s >= last_t, f"time went back: {reading.t_s} < {last_t}"
            assert reading.t_s > t - 1.0, f"a second stale, or not on the session clock: {reading}"
            last_t = reading.t_s
        assert samples > 0, "no reading in 0.2 s"
        if rig.kind == "tracker":
            _check_tracker(device, samples)
        if rig.kind == "robot":
            _check_controller(device, reading)


def check_commands(rig: Rig) -> None:
    """An in-range command is sent as it is; one far out of range is clipped, and what is
    returned is what was sent (between the request and an in-range command, sent again
    unchanged, recorded as ``last_command``); close leaves the device safe."""
    if rig.kind == "tracker":
        return
    device, clock = rig.make(0), rig.clock()
    with device:
        _start(device, clock)
        state = _read(device, clock, 0.0)
        ok = _in_range(rig.kind, device, state)
        assert device.command(ok, 0.0) == ok, "an in-range command must be sent unchanged"
        _check_recorded(device, ok)
        for sign in (1.0, -1.0):
            request = _scaled(ok, sign * EXTREME)
            sent = device.command(request, 0.0)
            assert type(sent) is type(ok), f"command returned a {type(sent).__name__}"
            assert sent != request, f"{request} cannot be sent as it is; {sent} was returned"
            for f in _numeric_fields(sent):
                got, asked, good = (getattr(c, f.name) for c in (sent, request, ok))
                assert math.isfinite(got)
                assert min(asked, good) <= got <= max(asked, good), (f.name, got, asked, good)
            _check_recorded(device, sent)
            assert device.command(sent, 0.0) == sent, "what was sent must be sendable as it is"
        if hasattr(ok, "quat_wxyz"):  # an orientation sent is a unit quaternion, or none
            sent = device.command(dataclasses.replace(ok, quat_wxyz=(2.0, 0.0, 0.0, 0.0)), 0.0)
            quat = sent.quat_wxyz
            assert quat is None or abs(math.fsum(v * v for v in quat) - 1.0) < 1e-9, quat
            assert device.command(sent, 0.0) == sent, "what was sent must be sendable as it is"
    _check_safe(rig.kind, device)


def check_determinism(rig: Rig) -> None:
    """The same seed and commands give the same readings and the same commands sent."""
    if not rig.deterministic:
        pytest.skip("the backend does not declare deterministic readings")
    assert _script(rig) == _script(rig), "the same seed and commands gave other readings"


# -- pieces ------------------------------------------------------------------------------------
def _ticks() -> np.ndarray:
    return np.arange(TICKS) * 1e-3


def _start(device: Device, clock: Clock) -> None:
    clock.start()
    device.on_start(clock)


def _read(device: Device, clock: Clock, t: float) -> typing.Any:
    clock.wait_until(t)
    device.advance(t)
    return device.read(t)  # type: ignore[attr-defined]


def _check_reading(kind: str, device: Device, reading: object) -> None:
    if kind == "tracker":
        expected: type = HandSample
    elif kind == "robot":
        assert device.dims in ARM_TYPES, f"a robot has 2 or 3 dimensions, not {device.dims}"  # type: ignore[attr-defined]
        expected = ARM_TYPES[device.dims][0]  # type: ignore[attr-defined]
    else:
        expected = READINGS[kind]
    assert type(reading) is expected, f"read returned a {type(reading).__name__}"
    hints = typing.get_type_hints(expected)
    valid = getattr(reading, "valid", True)
    for f in dataclasses.fields(reading):  # type: ignore[arg-type]
        value, hint = getattr(reading, f.name), hints[f.name]
        if hint is float:
            assert isinstance(value, float) and (math.isfinite(value) or not valid), f.name
        elif hint is bool or hint is int:
            assert type(value) is hint, (f.name, type(value))
        elif f.name == "quat_wxyz":  # None (position only) or a unit quaternion
            if value is not None:
                assert len(value) == 4 and all(type(c) is float for c in value), value
                assert abs(math.fsum(c * c for c in value) - 1.0) < 1e-6 or not valid, value
        else:  # the gripper's arrays: 22 pressure cells per finger, 3 x 3 accelerations
            assert isinstance(value, np.ndarray) and value.dtype == np.float64, f.name
            assert value.shape == ((3, 3) if f.name == "accel_m_s2" else (22,)), f.name
            assert np.isfinite(value).all() or not valid, f.name
    if kind == "tracker" and device.dims == 2:  # type: ignore[attr-defined]
        assert reading.z_m == 0.0  # type: ignore[attr-defined]
    if kind == "tracker" and valid:  # an oriented tracker's samples carry the orientation
        oriented = bool(getattr(device, "oriented", False))
        assert (reading.quat_wxyz is not None) is oriented, (oriented, reading)  # type: ignore[attr-defined]


def _check_tracker(device: typing.Any, samples: int) -> None:
    assert device.dims in (2, 3, None)
    assert device.received is None or device.received >= samples
    inputs = device.operator_inputs(0.0)
    assert isinstance(inputs, list) and all(isinstance(k, str) for k, _ in inputs)


def _check_controller(device: typing.Any, state: typing.Any) -> None:
    """The robot's controller works in its dimensions and commands its command type."""
    arm = device.controller()
    assert arm.dims == device.dims
    point = (state.x_m, state.y_m) if device.dims == 2 else (state.x_m, state.y_m, state.z_m)
    clamped = arm.clamp(*point)
    assert len(clamped) == device.dims and all(math.isfinite(c) for c in clamped)
    assert type(arm.step(*clamped)) is ARM_TYPES[device.dims][1]
    doc = arm.to_dict()
    assert doc is None or isinstance(doc, dict)


def _in_range(kind: str, device: typing.Any, state: typing.Any) -> typing.Any:
    """A command the device can send unchanged: where it is, at rest."""
    if kind == "haptic":
        return HapticCommand(0.0, 0.0, 0.0)
    if kind == "gripper":
        return GripperCommand(state.aperture_m, 0.0)
    if device.dims == 2:
        return JointCommand(state.q0_rad, state.q1_rad)
    return CartesianCommand(state.x_m, state.y_m, state.z_m)


def _numeric_fields(cmd: object) -> list[dataclasses.Field[typing.Any]]:
    """A command's numbers (an optional field, such as a pose arm's orientation, is not)."""
    return [f for f in dataclasses.fields(cmd) if f.default is not None]  # type: ignore[arg-type]


def _scaled(cmd: typing.Any, value: float) -> typing.Any:
    return type(cmd)(*(value for _ in _numeric_fields(cmd)))


def _command_refused(rig: Rig, device: typing.Any) -> None:
    if rig.kind == "tracker":
        return
    if rig.kind == "robot":
        cmd: object = ARM_TYPES[device.dims][1](*([0.0] * (device.dims)))
    else:
        cmd = COMMANDS[rig.kind](*([0.0] * len(dataclasses.fields(COMMANDS[rig.kind]))))
    with pytest.raises(DeviceError, match="connect"):
        device.command(cmd, 0.0)


def _check_recorded(device: typing.Any, sent: object) -> None:
    if isinstance(device, GripperProtocol | HapticDeviceProtocol):
        assert device.last_command == sent, "last_command must be what was sent"


def _check_safe(kind: str, device: typing.Any) -> None:
    if kind == "gripper":
        assert device.last_command.effort_n == 0.0, "a closed gripper's motor must be off"
    if kind == "haptic":
        last = device.last_command
        assert last.torque_nm == 0.0 and last.thumb_n <= 0.0 and last.index_n <= 0.0, (
            "a closed haptic device must have no torque and its platforms retracted"
        )


def _script(rig: Rig) -> list[object]:
    """Readings and commands sent over the ticks for seed 7: an in-range command for the
    first half, the clipped extreme for the second."""
    device, clock = rig.make(7), rig.clock()
    out: list[object] = []
    with device:
        _start(device, clock)
        first = _read(device, clock, 0.0)
        ok = _in_range(rig.kind, device, first) if rig.kind != "tracker" else None
        for k, t in enumerate(_ticks()):
            reading = _read(device, clock, t)
            out.append(_plain(reading))
            if ok is not None:
                cmd = ok if k < TICKS // 2 else _scaled(ok, EXTREME)
                out.append(device.command(cmd, t))  # type: ignore[attr-defined]
    return out


def _plain(reading: object) -> object:
    """A reading as nested tuples (arrays as tuples of floats), comparable with ``==``."""
    if reading is None:
        return None
    return tuple(
        tuple(np.asarray(v).ravel().tolist()) if isinstance(v, np.ndarray) else v
        for v in dataclasses.astuple(reading)  # type: ignore[call-overload]
    )


__all__ = ["Rig", "check_commands", "check_determinism", "check_lifecycle", "check_readings"]
