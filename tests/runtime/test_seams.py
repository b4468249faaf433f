"""The chain's typed seams: mapping, arm controller and robot are paired by the ``dims`` each
declares (a mismatch refused, also for a mapping put in the seat later), and a wrapped tracker
passes on what its tracker declares."""

from __future__ import annotations

import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import ConfigError
from teleoplab.mapping import population_mapping
from teleoplab.runtime.arm_control import ArmController
from teleoplab.runtime.cartesian import CartesianController, TableMapping
from teleoplab.runtime.devices import (
    CartesianCommand,
    CartesianState,
    HandSample,
    HandTracker,
    OperatorInput,
    RobotArm,
)
from teleoplab.runtime.faults import Faults, FaultyTracker
from teleoplab.runtime.loop import Devices, Runtime
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.safety import SafetyState

BOX = ((0.3, 0.7), (-0.2, 0.2), (0.0, 0.3))


class StillHand(HandTracker):
    """The hand at one place, sampled every tick; a clutch press at ``press_s``."""

    def __init__(self, *, dims: int | None = None, press_s: float = 0.02) -> None:
        super().__init__()
        self._dims, self.press_s, self.pressed = dims, press_s, False

    @property
    def dims(self) -> int | None:
        return self._dims

    @property
    def received(self) -> int:
        return 7

    def read(self, now_s: float) -> HandSample:
        return HandSample(now_s, 0.1, 0.4)

    def operator_inputs(self, now_s: float) -> list[OperatorInput]:
        if self.pressed or now_s < self.press_s:
            return []
        self.pressed = True
        return [("clutch", {"engaged": True})]


class BoxArm(RobotArm[CartesianCommand, CartesianState]):
    """A Cartesian arm that is where it was last sent."""

    dims = 3

    def __init__(self) -> None:
        super().__init__()
        self.at = CartesianCommand(0.5, 0.0, 0.1)

    def controller(self) -> CartesianController:
        return CartesianController(BOX)

    def read(self, now_s: float) -> CartesianState:
        return CartesianState(now_s, self.at.x_m, self.at.y_m, self.at.z_m)

    def command(self, cmd: CartesianCommand, now_s: float) -> CartesianCommand:
        self.at = cmd
        return cmd


class CountingMapping:
    """A planar mapping that is not one of teleoplab's: the identity, counting its calls."""

    dims = 2

    def __init__(self) -> None:
        self.calls = 0

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        self.calls += 1
        return (x_m, y_m)

    def to_dict(self) -> dict[str, object]:
        return {"model": "identity"}


def _sim_arm() -> RobotArm:  # type: ignore[type-arg]
    return create_device("robot", "sim", BackendContext(), engine="analytic")


def test_a_mapping_or_robot_of_other_dimensions_than_the_controller_is_refused() -> None:
    planar = ArmController(PR2_RIGHT_ARM)
    with pytest.raises(ConfigError, match="3-D mapping"):
        Runtime(Devices(StillHand(), _sim_arm()), TableMapping(), planar)
    with pytest.raises(ConfigError, match=r"works in 3-D but its controller .* in 2-D"):
        Runtime(Devices(StillHand(), BoxArm()), population_mapping(), planar)
    cartesian = BoxArm()
    runtime = Runtime(Devices(StillHand(), cartesian), TableMapping(), cartesian.controller())
    assert runtime.dims == 3


def test_a_mapping_put_in_the_seat_is_checked_and_drives_the_next_ticks() -> None:
    robot = _sim_arm()
    first = population_mapping()
    runtime = Runtime(Devices(StillHand(press_s=1.0), robot), first, ArmController(PR2_RIGHT_ARM))
    with pytest.raises(ConfigError, match="3-D mapping"):
        runtime.mapping = TableMapping()  # type: ignore[assignment]
    assert runtime.mapping is first
    counting = CountingMapping()
    runtime.mapping = counting
    with robot:
        runtime.run(0.05)
    assert counting.calls == 50  # a sample every tick, each mapped by the mapping in the seat


def test_a_faulty_tracker_passes_on_what_its_tracker_declares() -> None:
    inner = StillHand(dims=2)
    tracker = FaultyTracker(inner, Faults(dropout=[(0.0, 1.0)]))
    assert (tracker.dims, tracker.received) == (2, 7)
    robot = _sim_arm()
    runtime = Runtime(Devices(tracker, robot), population_mapping(), ArmController(PR2_RIGHT_ARM))
    with robot, tracker:
        runtime.run(0.05)
    inputs = [e for e in runtime.safety.events if e[1] == "input"]
    assert inputs == [(0.02, "input", {"input": "clutch", "engaged": True})]
    assert runtime.safety.state is SafetyState.CLUTCHED  # the samples dropped, the button not
