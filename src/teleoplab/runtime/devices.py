"""The device interfaces every backend implements: one lifecycle, typed readings and commands.

Each device ``connect()``s, is ``read(now_s)`` for its latest reading (with a ``valid`` flag and
the time it was measured, on the session clock), is ``command(...)``-ed and returns what was
*actually* sent after its own limits, and ``close()``s; every device is a context manager.
Simulated devices also ``advance(now_s)`` their physics to the tick's time (a no-op for real
hardware, where time advances by itself).

Shoulder frame, SI units throughout (docs/DEVELOPING.md).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from types import TracebackType
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from teleoplab.errors import DeviceError


@dataclass(frozen=True, slots=True)
class HandSample:
    """One hand-tracker sample: the operator's hand in the human shoulder frame [m] (or, for
    a Cartesian arm's 3-D trackers, in the table frame with ``z_m`` up)."""

    t_s: float  # when it was measured (session clock)
    x_m: float
    y_m: float
    valid: bool = True  # the tracker's own flag (marker occluded, stream gap...)
    z_m: float = 0.0


@dataclass(frozen=True, slots=True)
class ArmState:
    """The robot arm as measured: joint angles [rad] and hand position [m]."""

    t_s: float
    q0_rad: float
    q1_rad: float
    x_m: float
    y_m: float
    valid: bool = True


@dataclass(frozen=True, slots=True)
class JointCommand:
    """Joint-position targets for the arm's PD [rad]."""

    q0_rad: float
    q1_rad: float


@dataclass(frozen=True, slots=True)
class CartesianState:
    """A Cartesian arm's hand as measured, table frame [m]."""

    t_s: float
    x_m: float
    y_m: float
    z_m: float
    valid: bool = True


@dataclass(frozen=True, slots=True)
class CartesianCommand:
    """A Cartesian arm's hand position target for its position servo, table frame [m]."""

    x_m: float
    y_m: float
    z_m: float


@dataclass(frozen=True, slots=True)
class GripperState:
    """The robot gripper and its sensors (4.2.1), as :class:`teleoplab.haptics.RobotSensors`
    needs them: the latest 22-cell frame of each fingertip array [N per cell] with the time it
    was measured (24.4 Hz; an unchanged stamp means no new frame), the wrist accelerometer's
    three 3 kHz samples of this tick ``(3, 3)`` [m/s^2], aperture [m], its rate [m/s] and the
    jaw effort [N]."""

    t_s: float
    aperture_m: float
    velocity_m_s: float
    pressure_left_n: np.ndarray
    pressure_right_n: np.ndarray
    pressure_stamp_s: float
    accel_m_s2: np.ndarray
    effort_n: float = 0.0
    valid: bool = True


@dataclass(frozen=True, slots=True)
class GripperCommand:
    """Aperture set point [m] and jaw effort [N] (the PR2 gripper PD's output, 4.3.1)."""

    setpoint_m: float
    effort_n: float


@dataclass(frozen=True, slots=True)
class DeviceState:
    """The wearable haptic device as measured: its encoder count (4400 per revolution)."""

    t_s: float
    encoder_counts: int
    valid: bool = True


@dataclass(frozen=True, slots=True)
class HapticCommand:
    """Motor torque [N m] and the two voice-coil forces [N]; a negative force retracts."""

    torque_nm: float
    thumb_n: float
    index_n: float


def safe_haptic_command(retract_force_n: float = 1.0) -> HapticCommand:
    """The device's safe state: motor torque zero, both platforms retracted."""
    return HapticCommand(0.0, -retract_force_n, -retract_force_n)


class Device(ABC):  # noqa: B024  (the kinds below declare the abstract methods)
    """Lifecycle shared by every device: connect, close, context manager, simulated time."""

    kind: ClassVar[str] = "device"

    def __init__(self) -> None:
        self._connected = False

    def connect(self) -> None:
        """Open the device (idempotent). Subclasses extend ``_open``."""
        if not self._connected:
            self._open()
            self._connected = True

    def close(self) -> None:
        """Release the device (idempotent), leaving it in its safe state."""
        if self._connected:
            self._connected = False
            self._close()

    @property
    def connected(self) -> bool:
        return self._connected

    def on_start(self, clock: Any) -> None:  # noqa: B027
        """Called when the loop starts its clock (session time 0); a device that timestamps
        with the wall clock (LSL) converts through ``clock.origin``."""

    def advance(self, now_s: float) -> None:  # noqa: B027  (real devices need nothing)
        """Simulated devices step their physics to ``now_s``; real ones ignore it."""

    def _open(self) -> None:  # noqa: B027
        """Acquire the hardware or stream."""

    def _close(self) -> None:  # noqa: B027
        """Release the hardware or stream."""

    def _require_connected(self) -> None:
        if not self._connected:
            raise DeviceError(f"{type(self).__name__} is not connected; call connect() first")

    def __enter__(self) -> Device:
        self.connect()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


class HandTracker(Device):
    """Motion capture of the operator's hand (Vicon, LSL stream, recording, simulated person)."""

    kind = "tracker"

    @abstractmethod
    def read(self, now_s: float) -> HandSample | None:
        """The newest sample that arrived since the last read, or None if none did."""


CommandT = TypeVar("CommandT")
StateT = TypeVar("StateT")


class RobotArm(Device, Generic[CommandT, StateT]):
    """The robot arm: targets in (joint angles for the planar PR2 arm, :class:`JointCommand`;
    a hand position for a Cartesian arm, :class:`CartesianCommand`), measured arm out."""

    kind = "robot"

    @abstractmethod
    def read(self, now_s: float) -> StateT: ...

    @abstractmethod
    def command(self, cmd: CommandT, now_s: float) -> CommandT:
        """Send targets; return what was sent (after the arm's limits)."""


class Gripper(Device):
    """The robot gripper with its fingertip pressure arrays and wrist accelerometer."""

    kind = "gripper"

    @abstractmethod
    def read(self, now_s: float) -> GripperState: ...

    @abstractmethod
    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand:
        """Send an aperture set point; return what was sent (after range limits)."""


class HapticDevice(Device):
    """The wearable haptic gripper device: motor and two voice coils."""

    kind = "haptic"

    @abstractmethod
    def read(self, now_s: float) -> DeviceState: ...

    @abstractmethod
    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        """Send torque and coil forces; return what was sent (after actuator limits)."""


DEVICE_KINDS: dict[str, type[Device]] = {
    cls.kind: cls for cls in (HandTracker, RobotArm, Gripper, HapticDevice)
}

__all__ = [
    "DEVICE_KINDS",
    "ArmState",
    "CartesianCommand",
    "CartesianState",
    "Device",
    "DeviceState",
    "Gripper",
    "GripperCommand",
    "GripperState",
    "HandSample",
    "HandTracker",
    "HapticCommand",
    "HapticDevice",
    "JointCommand",
    "RobotArm",
    "safe_haptic_command",
]
