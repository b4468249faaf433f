"""The typed seams of the efferent chain besides the devices: the motion mapping and the arm
controller (docs/backends.md, "A robot with its own arm controller").

A tick maps the hand sample (:meth:`transform_point`), the safety supervisor clamps the
target onto the arm's workspace (:meth:`clamp`) and the arm controller turns the command
into the robot's command (:meth:`step`). Points have the arm's ``dims`` coordinates: two
for the planar PR2 arm of 3.2.1 (robot shoulder frame, elbow-out IK), three for the
Cartesian arm of 5.2 (table frame, the servo target itself). Metres throughout.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, TypeAlias

from teleoplab.runtime.readings import CartesianCommand, JointCommand

if TYPE_CHECKING:
    from teleoplab.mapping import MotionMapping


class PlanarMapping(Protocol):
    """A 2-D mapping from outside :mod:`teleoplab.mapping`: human hand (shoulder frame) ->
    robot hand (robot shoulder frame); ``to_dict()`` is what the log's ``mapping`` records."""

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]: ...

    def to_dict(self) -> dict[str, Any]: ...


class SpatialMapping(Protocol):
    """A 3-D mapping (``dims`` 3), e.g. the table-frame identity
    :class:`~teleoplab.runtime.cartesian.TableMapping`."""

    @property
    def dims(self) -> int: ...

    def transform_point(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]: ...

    def to_dict(self) -> dict[str, Any]: ...


#: What the chain maps hands with: one of teleoplab's fitted models (2.4, saved with
#: :func:`teleoplab.mapping.serialization.mapping_to_dict`), or a mapping that describes itself.
PointMapping: TypeAlias = "MotionMapping[Any] | PlanarMapping | SpatialMapping"


class PlanarArmControl(Protocol):
    """The planar arm's controller (:class:`~teleoplab.runtime.arm_control.ArmController`:
    elbow-out IK, 3.2.1). ``to_dict()``: what the log's ``arm`` metadata records (None:
    nothing, the arm is fixed)."""

    @property
    def dims(self) -> int: ...

    def clamp(self, x_m: float, y_m: float) -> tuple[float, float]: ...

    def step(self, x_m: float, y_m: float) -> JointCommand: ...

    def to_dict(self) -> dict[str, Any] | None: ...


class CartesianArmControl(Protocol):
    """A Cartesian arm's controller (:class:`~teleoplab.runtime.cartesian.CartesianController`:
    clamp to the servo box, command = target)."""

    @property
    def dims(self) -> int: ...

    def clamp(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]: ...

    def step(self, x_m: float, y_m: float, z_m: float) -> CartesianCommand: ...

    def to_dict(self) -> dict[str, Any] | None: ...


ArmControl: TypeAlias = PlanarArmControl | CartesianArmControl

__all__ = [
    "ArmControl",
    "CartesianArmControl",
    "PlanarArmControl",
    "PlanarMapping",
    "PointMapping",
    "SpatialMapping",
]
