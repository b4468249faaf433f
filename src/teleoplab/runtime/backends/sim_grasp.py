"""``sim`` gripper and haptic device: the MuJoCo PR2 jaw with its sensors, and the wearable
device worn by a simulated operator, in one shared scene (:mod:`.grasp_station`).

The gripper is commanded with the renderer's jaw effort (the PR2 gripper PD of 4.3.1 runs in
the renderer) through the drive's bandwidth; it reports the aperture, its rate, the applied
effort, the fingertip arrays' latest frame and the wrist accelerometer's packet of the tick.
The device is the 1-DOF plant of 4.2.2 (motor at the index MCP, encoder of 4400 counts per
revolution) against the operator's finger impedance; the operator pinches and releases on a
fixed cycle (:class:`PinchCycle`), and what the device's motor does to that pinch is physics.
"""

from __future__ import annotations

from dataclasses import dataclass

from teleoplab.errors import ConfigError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.grasp_station import OBJECT_OPTION, GraspStation
from teleoplab.runtime.backends.limits import clip_gripper, clip_haptic
from teleoplab.runtime.backends.sim import SimRobotArm, minimum_jerk
from teleoplab.runtime.devices import (
    DeviceState,
    Gripper,
    GripperCommand,
    GripperState,
    HapticCommand,
    HapticDevice,
)
from teleoplab.runtime.registry import BackendContext


class SimGripper(Gripper):
    """The PR2 parallel jaw of the pick-and-place scene, around a ``object_name`` (``block``
    or ``cup``) at ``grasp_height_m`` above its base, read through the simulated pressure
    arrays and wrist accelerometer (:mod:`teleoplab.sim.sensors`). ``valid`` turns False for
    good once the scene's physics guard trips (NaN, blow-up, deep penetration)."""

    SPEC = BackendSpec(
        "the PR2 parallel jaw of the MuJoCo pick-and-place scene (chapter 5) with its "
        "fingertip pressure arrays and wrist accelerometer",
        options=(
            OBJECT_OPTION,
            Option(
                "grasp_height_m",
                float,
                0.03,
                "the jaws' height above the object's base",
                "m",
                ge=0.0,
                le=0.1,
            ),
        ),
        deterministic=True,
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        object_name: str = "block",
        grasp_height_m: float = 0.03,
    ) -> None:
        super().__init__()
        self.station = GraspStation.shared(
            context, object_name=object_name, grasp_height_m=grasp_height_m
        )
        robot = context.shared.get("sim_robot")  # the planar arm, built first
        if isinstance(robot, SimRobotArm):
            self.station.hand_speed = lambda: robot.hand_speed_m_s

    def advance(self, now_s: float) -> None:
        self.station.advance(now_s)

    def read(self, now_s: float) -> GripperState:
        self._require_connected()
        st = self.station
        return GripperState(
            now_s,
            st.aperture_m(),
            st.aperture_rate_m_s(),
            st.frame_left_n,
            st.frame_right_n,
            st.stamp_s,
            st.packet,
            st.applied_effort_n(),
            st.physics_problem is None,
        )

    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand:
        self._require_connected()
        sent = self.last_command = clip_gripper(cmd)
        self.station.effort_n = sent.effort_n
        return sent

    def _close(self) -> None:
        self.station.effort_n = 0.0  # motor off
        self.last_command = GripperCommand(self.last_command.setpoint_m, 0.0)


@dataclass(frozen=True)
class PinchCycle:
    """The simulated operator's intended pinch aperture: open for ``start_s`` (the renderer
    tares the pressure arrays over the first 0.25 s, 4.3.2), then over and over: close from
    ``open_m`` to ``closed_m`` in ``move_s``, hold ``hold_s``, open in ``move_s``, rest
    ``rest_s``. Each movement is a minimum-jerk profile (Flash & Hogan 1985). A ``closed_m``
    below the object's width is a squeeze: the fingers press on as far as the device lets
    them."""

    open_m: float = 0.08
    closed_m: float = 0.03
    start_s: float = 0.5
    move_s: float = 1.0
    hold_s: float = 1.5
    rest_s: float = 0.5

    def __post_init__(self) -> None:
        if not 0.0 <= self.closed_m < self.open_m <= 0.1:
            raise ConfigError(
                f"need 0 <= closed_m < open_m <= 0.1 m, got {self.closed_m}, {self.open_m}"
            )
        if min(self.move_s, self.hold_s, self.rest_s) <= 0 or self.start_s < 0:
            raise ConfigError("pinch durations must be > 0 (start_s >= 0)")

    @property
    def period_s(self) -> float:
        return 2 * self.move_s + self.hold_s + self.rest_s

    def aperture_m(self, t_s: float) -> float:
        if t_s < self.start_s:
            return self.open_m
        phase = (t_s - self.start_s) % self.period_s
        if phase < self.move_s:
            s = minimum_jerk(phase / self.move_s)
        elif phase < self.move_s + self.hold_s:
            s = 1.0
        else:
            s = 1.0 - minimum_jerk((phase - self.move_s - self.hold_s) / self.move_s)
        return self.open_m + (self.closed_m - self.open_m) * s


class SimHapticDevice(HapticDevice):
    """The wearable device (:class:`teleoplab.sim.device.DevicePlant`) on a simulated
    operator's finger and thumb: the finger is an impedance (``finger_stiffness_n_per_m``,
    ``finger_damping_ns_per_m`` at the fingertips) toward the aperture the operator intends
    (``pinch``: a :class:`PinchCycle` or its settings as a dict). Read through the encoder;
    the motor and coils are limited to the hardware's torque and force."""

    SPEC = BackendSpec(
        "the wearable haptic device (motor at the index MCP, two voice coils; 4.2.2) on a "
        "simulated operator who pinches and releases, in the sim gripper's MuJoCo scene",
        options=(
            Option(
                "pinch",
                (PinchCycle, dict),
                None,
                "the operator's pinch: a PinchCycle or its settings (default: PinchCycle())",
            ),
            Option(
                "finger_stiffness_n_per_m",
                float,
                300.0,
                "the fingers' pinch stiffness",
                "N/m",
                gt=0.0,
            ),
            Option(
                "finger_damping_ns_per_m",
                float,
                4.0,
                "the fingers' pinch damping",
                "N s/m",
                ge=0.0,
            ),
        ),
        deterministic=True,
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        pinch: PinchCycle | dict[str, float] | None = None,
        finger_stiffness_n_per_m: float = 300.0,
        finger_damping_ns_per_m: float = 4.0,
    ) -> None:
        super().__init__()
        self.station = GraspStation.shared(context)
        self.pinch = pinch if isinstance(pinch, PinchCycle) else PinchCycle(**(pinch or {}))
        self.plant = self.station.device
        self.plant.set_finger_impedance(finger_stiffness_n_per_m, finger_damping_ns_per_m)
        self.station.intended_aperture = self.pinch.aperture_m
        self.last_command = HapticCommand(0.0, -1.0, -1.0)

    def advance(self, now_s: float) -> None:
        self.station.advance(now_s)  # a no-op when the gripper already stepped to now_s

    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        return DeviceState(now_s, self.plant.encoder_counts())

    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        self._require_connected()
        sent = clip_haptic(cmd)
        self.plant.command_fast(sent.torque_nm, sent.index_n, sent.thumb_n)
        self.last_command = sent
        return sent

    def _close(self) -> None:
        self.last_command = HapticCommand(0.0, -1.0, -1.0)  # no torque, platforms retracted
        self.plant.command_fast(0.0, -1.0, -1.0)


__all__ = ["PinchCycle", "SimGripper", "SimHapticDevice"]
