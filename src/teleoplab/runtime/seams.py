"""The typed seams of the efferent chain besides the devices: the motion mapping and the arm
controller (docs/backends.md, "A robot with its own arm controller").

A tick maps the hand sample (:meth:`transform_point`), the safety supervisor clamps the
target onto the arm's workspace (:meth:`clamp`) and the arm controller turns the command
into the robot's command (:meth:`step`). Points have the arm's ``dims`` coordinates: two
for the planar PR2 arm of 3.2.1 (robot shoulder frame, elbow-out IK), three for the
Cartesian arm of 5.2 (table frame, the servo target itself). Metres throughout.

Mapping, controller and robot each declare their ``dims``; :func:`efferent_path` pairs the
three once, by those declarations, into a :class:`PlanarPath` or a :class:`CartesianPath`,
so the loop calls each stage with the arity and the command type it has.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, Protocol, TypeAlias

from teleoplab.errors import ConfigError
from teleoplab.runtime.readings import CartesianCommand, JointCommand

if TYPE_CHECKING:
    from typing_extensions import TypeIs

    from teleoplab.runtime.devices import CartesianRobot, PlanarRobot, Robot


class PlanarMapping(Protocol):
    """A 2-D mapping (``dims`` 2): human hand (shoulder frame) -> robot hand (robot shoulder
    frame); ``to_dict()`` is what the log's ``mapping`` records. teleoplab's fitted models
    (:class:`teleoplab.mapping.MotionMapping`, 2.4) are planar mappings."""

    @property
    def dims(self) -> int: ...

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]: ...

    def to_dict(self) -> dict[str, object]: ...


class SpatialMapping(Protocol):
    """A 3-D mapping (``dims`` 3), e.g. the table-frame identity
    :class:`~teleoplab.runtime.cartesian.TableMapping`."""

    @property
    def dims(self) -> int: ...

    def transform_point(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]: ...

    def to_dict(self) -> dict[str, object]: ...


#: What the chain maps hands with (its ``dims`` say which).
PointMapping: TypeAlias = PlanarMapping | SpatialMapping


class PlanarArmControl(Protocol):
    """The planar arm's controller (:class:`~teleoplab.runtime.arm_control.ArmController`:
    elbow-out IK, 3.2.1). ``to_dict()``: what the log's ``arm`` metadata records (None:
    nothing, the arm is fixed)."""

    @property
    def dims(self) -> int: ...

    def clamp(self, x_m: float, y_m: float) -> tuple[float, float]: ...

    def step(self, x_m: float, y_m: float) -> JointCommand: ...

    def to_dict(self) -> dict[str, object] | None: ...


class CartesianArmControl(Protocol):
    """A Cartesian arm's controller (:class:`~teleoplab.runtime.cartesian.CartesianController`:
    clamp to the servo box, command = target)."""

    @property
    def dims(self) -> int: ...

    def clamp(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]: ...

    def step(self, x_m: float, y_m: float, z_m: float) -> CartesianCommand: ...

    def to_dict(self) -> dict[str, object] | None: ...


ArmControl: TypeAlias = PlanarArmControl | CartesianArmControl


@dataclass(frozen=True, slots=True)
class PlanarPath:
    """Mapping, arm controller and robot of a planar arm (3.2.1)."""

    mapping: PlanarMapping
    arm: PlanarArmControl
    robot: PlanarRobot
    dims: Literal[2] = 2


@dataclass(frozen=True, slots=True)
class CartesianPath:
    """Mapping, arm controller and robot of a Cartesian arm (5.2)."""

    mapping: SpatialMapping
    arm: CartesianArmControl
    robot: CartesianRobot
    dims: Literal[3] = 3


EfferentPath: TypeAlias = PlanarPath | CartesianPath


def efferent_path(mapping: PointMapping, arm: ArmControl, robot: Robot) -> EfferentPath:
    """The efferent stages in the arm controller's dimensions; :class:`ConfigError` if the
    mapping or the robot declares others (a Cartesian arm needs a 3-D mapping)."""
    if mapping.dims != arm.dims:
        raise ConfigError(
            f"the arm controller works in {arm.dims} dimensions but the mapping does not "
            "(a Cartesian arm needs a 3-D mapping such as backends.sim_cartesian.TableMapping)"
        )
    if robot.dims != arm.dims:
        raise ConfigError(
            f"the robot arm ({type(robot).__name__}) works in {robot.dims}-D but its "
            f"controller ({type(arm).__name__}) in {arm.dims}-D"
        )
    if _cartesian_arm(arm) and _spatial(mapping) and _cartesian_robot(robot):
        return CartesianPath(mapping, arm, robot)
    if (
        arm.dims == 2
        and not _cartesian_arm(arm)
        and not _spatial(mapping)
        and not _cartesian_robot(robot)
    ):
        return PlanarPath(mapping, arm, robot)
    raise ConfigError(f"an arm controller works in 2 or 3 dimensions, not {arm.dims}")


# The declared dimensions tell the two kinds of each stage apart (their members have the same
# names, so an isinstance check of the protocol could not).
def _spatial(mapping: PointMapping) -> TypeIs[SpatialMapping]:
    return mapping.dims == 3


def _cartesian_arm(arm: ArmControl) -> TypeIs[CartesianArmControl]:
    return arm.dims == 3


def _cartesian_robot(robot: Robot) -> TypeIs[CartesianRobot]:
    return robot.dims == 3


__all__ = [
    "ArmControl",
    "CartesianArmControl",
    "CartesianPath",
    "EfferentPath",
    "PlanarArmControl",
    "PlanarMapping",
    "PlanarPath",
    "PointMapping",
    "SpatialMapping",
    "efferent_path",
]
