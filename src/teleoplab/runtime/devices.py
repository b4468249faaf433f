"""The device interfaces every backend implements: one lifecycle, typed readings and commands.

Each device ``connect()``s (idempotent), is ``read(now_s)`` for its latest reading (a
:mod:`~teleoplab.runtime.readings` dataclass, measured on the session clock, with a ``valid``
flag), is ``command(...)``-ed and returns what was *actually* sent after its own limits, and
``close()``s (idempotent), leaving the hardware in its safe state; every device is a context
manager, and reading or commanding one that is not connected raises :class:`DeviceError`.
Simulated devices also ``advance(now_s)`` their physics to the tick's time (a no-op for real
hardware, where time advances by itself). This is LeRobot's device lifecycle.

The seams are typed twice: as :class:`typing.Protocol` classes (``HandTrackerProtocol``, ...:
what the runtime relies on, so an object that has these members is a device whatever its
base class) and as abstract base classes (``HandTracker``, ...: the lifecycle implemented
once, which backends subclass). ``tests/runtime/test_device_conformance.py`` checks every
registered backend against the contract.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from types import TracebackType
from typing import (
    TYPE_CHECKING,
    ClassVar,
    Generic,
    Protocol,
    Self,
    TypeAlias,
    TypeVar,
    runtime_checkable,
)

from teleoplab.errors import DeviceError
from teleoplab.runtime.readings import (
    ArmState,
    CartesianCommand,
    CartesianState,
    DeviceState,
    GripperCommand,
    GripperState,
    HandSample,
    HapticCommand,
    JointCommand,
    safe_haptic_command,
)

if TYPE_CHECKING:
    from teleoplab.runtime.backend_spec import BackendSpec
    from teleoplab.runtime.clock import Clock
    from teleoplab.runtime.seams import ArmControl

#: An operator input a tracker delivers: ``("clutch", {"engaged": True})``, ``("estop", ...)``;
#: the data is what the log's ``input`` event records (JSON values).
OperatorInput = tuple[str, dict[str, object]]

CommandT = TypeVar("CommandT")
StateT = TypeVar("StateT")
StateT_co = TypeVar("StateT_co", covariant=True)


# -- the protocols: what the runtime relies on -----------------------------------------------
@runtime_checkable
class DeviceProtocol(Protocol):
    """The lifecycle of every device."""

    @property
    def connected(self) -> bool: ...

    def connect(self) -> None: ...

    def close(self) -> None: ...

    def on_start(self, clock: Clock) -> None: ...

    def advance(self, now_s: float) -> None: ...

    def __enter__(self) -> Self: ...

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None: ...


@runtime_checkable
class HandTrackerProtocol(DeviceProtocol, Protocol):
    """``dims``: 2 (a hand in the human shoulder frame) or 3 (table frame, ``z_m`` up), None
    if the tracker cannot tell; ``received``: samples that arrived (None if not counted)."""

    @property
    def dims(self) -> int | None: ...

    @property
    def received(self) -> int | None: ...

    def read(self, now_s: float) -> HandSample | None: ...

    def operator_inputs(self, now_s: float) -> list[OperatorInput]: ...


@runtime_checkable
class RobotArmProtocol(DeviceProtocol, Protocol[CommandT, StateT_co]):
    """``dims`` 2 (planar: :class:`JointCommand` in, :class:`ArmState` out) or 3 (Cartesian:
    :class:`CartesianCommand`, :class:`CartesianState`); ``controller()`` is the arm
    controller the chain runs for it."""

    @property
    def dims(self) -> int: ...

    @property
    def fault(self) -> str: ...

    def controller(self) -> ArmControl: ...

    def read(self, now_s: float) -> StateT_co: ...

    def command(self, cmd: CommandT, now_s: float) -> CommandT: ...


@runtime_checkable
class GripperProtocol(DeviceProtocol, Protocol):
    """``last_command``: what was last sent (zero effort once closed: the motor off)."""

    @property
    def last_command(self) -> GripperCommand: ...

    def read(self, now_s: float) -> GripperState: ...

    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand: ...


@runtime_checkable
class HapticDeviceProtocol(DeviceProtocol, Protocol):
    """``last_command``: what was last sent (no torque, platforms retracted once closed);
    ``fault``: why the device holds itself safe (a lost link, a fault bit), None if healthy."""

    @property
    def last_command(self) -> HapticCommand: ...

    @property
    def fault(self) -> str | None: ...

    def read(self, now_s: float) -> DeviceState: ...

    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand: ...


#: The robot of a planar arm (``dims`` 2) and of a Cartesian arm (``dims`` 3); the loop's robot
#: is either, as its ``dims`` declare (:func:`teleoplab.runtime.seams.efferent_path`).
PlanarRobot: TypeAlias = RobotArmProtocol[JointCommand, ArmState]
CartesianRobot: TypeAlias = RobotArmProtocol[CartesianCommand, CartesianState]
Robot: TypeAlias = PlanarRobot | CartesianRobot


# -- the base classes: the lifecycle implemented once ----------------------------------------
class Device(ABC):  # noqa: B024  (the kinds below declare the abstract methods)
    """Lifecycle shared by every device: connect, close, context manager, simulated time.

    ``SPEC`` (a :class:`~teleoplab.runtime.backend_spec.BackendSpec`) is what a backend
    class declares for the registry: its summary and options."""

    kind: ClassVar[str] = "device"
    label: ClassVar[str] = "device"  # how messages name the kind
    SPEC: ClassVar[BackendSpec | None] = None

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

    def on_start(self, clock: Clock) -> None:  # noqa: B027
        """Called when the loop starts its clock (session time 0); a device that timestamps
        with the wall clock (LSL) converts through ``clock.origin``."""

    def advance(self, now_s: float) -> None:  # noqa: B027  (real devices need nothing)
        """Simulated devices step their physics to ``now_s``; real ones ignore it."""

    def _open(self) -> None:  # noqa: B027
        """Acquire the hardware or stream."""

    def _close(self) -> None:  # noqa: B027
        """Release the hardware or stream, sending it its safe state first."""

    def _require_connected(self) -> None:
        if not self._connected:
            raise DeviceError(f"{type(self).__name__} is not connected; call connect() first")

    def __enter__(self) -> Self:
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
    label = "hand tracker"

    @property
    def dims(self) -> int | None:
        """2 (shoulder-frame hand) or 3 (table frame with ``z_m``); None: not declared."""
        return None

    @property
    def received(self) -> int | None:
        """How many samples arrived since connect (more than were read when several came in
        one tick); None for a tracker that does not count them."""
        return None

    @property
    def oriented(self) -> bool:
        """True if its samples carry the hand's orientation (``quat_wxyz``), known once
        connected; the session log then records it (docs/session-log.md)."""
        return False

    @abstractmethod
    def read(self, now_s: float) -> HandSample | None:
        """The newest sample that arrived since the last read, or None if none did."""

    def operator_inputs(self, now_s: float) -> list[OperatorInput]:
        """Operator inputs (clutch, e-stop) this tracker delivers by ``now_s``: a replay
        re-delivers the logged ones; a live tracker has none."""
        return []


class RobotArm(Device, Generic[CommandT, StateT]):
    """The robot arm: targets in (joint angles for the planar PR2 arm, :class:`JointCommand`;
    a hand position for a Cartesian arm, :class:`CartesianCommand`), measured arm out."""

    kind = "robot"
    label = "robot arm"
    dims: ClassVar[int]  # 2: planar arm; 3: Cartesian arm

    @property
    def fault(self) -> str:
        """Why the last reading was invalid (its link, driver or the robot gone), or ""."""
        return ""

    @abstractmethod
    def controller(self) -> ArmControl:
        """The arm controller of the efferent chain for this arm (IK, or the servo box)."""

    @abstractmethod
    def read(self, now_s: float) -> StateT: ...

    @abstractmethod
    def command(self, cmd: CommandT, now_s: float) -> CommandT:
        """Send targets; return what was sent (after the arm's limits)."""


class Gripper(Device):
    """The robot gripper with its fingertip pressure arrays and wrist accelerometer."""

    kind = "gripper"
    label = "gripper"

    def __init__(self) -> None:
        super().__init__()
        self.last_command = GripperCommand(0.0, 0.0)  # nothing sent: no effort

    @abstractmethod
    def read(self, now_s: float) -> GripperState: ...

    @abstractmethod
    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand:
        """Send an aperture set point; return what was sent (after range limits)."""


class HapticDevice(Device):
    """The wearable haptic gripper device: motor and two voice coils."""

    kind = "haptic"
    label = "haptic device"

    def __init__(self) -> None:
        super().__init__()
        self.last_command = safe_haptic_command()

    @property
    def fault(self) -> str | None:
        """Why the device holds itself safe (sending no torque, platforms retracted, whatever
        it is commanded), in words for the operator; None while it is healthy. The loop logs
        each change as a ``haptic_fault`` event (a simulated device never faults)."""
        return None

    @abstractmethod
    def read(self, now_s: float) -> DeviceState: ...

    @abstractmethod
    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        """Send torque and coil forces; return what was sent (after actuator limits)."""


DEVICE_KINDS: dict[str, type[Device]] = {
    cls.kind: cls for cls in (HandTracker, RobotArm, Gripper, HapticDevice)
}
if TYPE_CHECKING:  # the base classes satisfy the protocols: mypy checks this function

    def _bases_satisfy_the_protocols(
        t: HandTracker,
        r: RobotArm[JointCommand, ArmState],
        c: RobotArm[CartesianCommand, CartesianState],
        g: Gripper,
        h: HapticDevice,
    ) -> tuple[
        HandTrackerProtocol, PlanarRobot, CartesianRobot, GripperProtocol, HapticDeviceProtocol
    ]:
        return t, r, c, g, h


__all__ = [
    "DEVICE_KINDS",
    "ArmState",
    "CartesianCommand",
    "CartesianRobot",
    "CartesianState",
    "Device",
    "DeviceProtocol",
    "DeviceState",
    "Gripper",
    "GripperCommand",
    "GripperProtocol",
    "GripperState",
    "HandSample",
    "HandTracker",
    "HandTrackerProtocol",
    "HapticCommand",
    "HapticDevice",
    "HapticDeviceProtocol",
    "JointCommand",
    "OperatorInput",
    "PlanarRobot",
    "Robot",
    "RobotArm",
    "RobotArmProtocol",
    "safe_haptic_command",
]
