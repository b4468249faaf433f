"""One MuJoCo world shared by a session's ``sim`` gripper and ``sim`` haptic device.

The pick-and-place scene of chapter 5 (:class:`teleoplab.sim.scene.PickPlaceScene`: the PR2
parallel jaw with its 2 x 22 touch cells, the wrist accelerometer site, the block or the cup)
and the wearable device's joint (:class:`teleoplab.sim.device.DevicePlant`, §4.2.2) are one
MuJoCo model, so one ``mj_step`` per millisecond integrates robot gripper, object and device
together. With the planar PR2 arm of chapter 3 as the session's robot, the robot's hand is
held at a grasp pose around the object (the jaws straddle it at ``grasp_height_m`` above its
base), and the arm's motion reaches the gripper only through the accelerometer's arm-motion
noise. With the ``cartesian`` robot (:mod:`.sim_cartesian`) the hand is free: the robot
moves it through the scene's Cartesian position servos; with the ``pr2-arm`` robot
(:mod:`.sim_pr2_arm`) the gripper is on the PR2's seven-joint arm under pose control, whose
torques the scene asks for before every step (``PickPlaceScene.control``); and the station
can be built around a
scene someone else set up (:meth:`GraspStation.around`: the pick-and-place protocol's world).

After every physics step the robot's sensors are read through the sensor models of
:mod:`teleoplab.sim.sensors` (pressure arrays at 24.4 Hz with drift and hysteresis, the
BMA150's three 3 kHz samples per tick with contact transients, §4.2.1), so the gripper
backend hands the renderer exactly what the real sensors would have delivered at that tick.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.runtime.backend_spec import Option
from teleoplab.runtime.registry import BackendContext

if TYPE_CHECKING:
    from teleoplab.sim.device import DevicePlant
    from teleoplab.sim.scene import PickPlaceScene
    from teleoplab.sim.sensors import PressureArrays, WristAccelerometer

    Parts = tuple[PickPlaceScene, DevicePlant, PressureArrays, WristAccelerometer]

#: How often the physics guard (NaN, blow-up, deep penetration) looks at the state.
GUARD_EVERY_STEPS = 10
_SHARED_KEY = "sim_grasp_station"

#: The option of every backend that shares the station: what the gripper holds. Its choices
#: are ``teleoplab.sim.objects.OBJECTS`` (a test checks), named here so that listing the
#: backends (``teleoplab run --help``) imports no physics.
OBJECT_OPTION = Option(
    "object_name",
    str,
    "block",
    "what the gripper holds: block (rigid, 5 cm) or cup (squeezable walls that buckle)",
    choices=("block", "cup"),
)


class GraspStation:
    """The scene, the device plant and the robot's sensor models, stepped to tick times.

    ``intended_aperture`` (set by the haptic backend's simulated operator) gives the
    operator's intended pinch aperture at a time; ``effort_n`` (set by the gripper backend)
    is the jaw effort last commanded; ``hand_speed`` the robot hand's speed (m/s) for the
    accelerometer's arm-motion noise.
    """

    def __init__(
        self,
        object_name: str = "block",
        *,
        seed: int = 0,
        grasp_height_m: float = 0.03,
        settle_s: float = 0.1,
        parts: Parts | None = None,
        start_s: float = 0.0,
        robot: str = "slides",
    ) -> None:
        from teleoplab.sim import NOT_TOUCHING, drive_lag_step, mjcf, start_contact_transients
        from teleoplab.sim.device import DevicePlant
        from teleoplab.sim.scene import PickPlaceScene
        from teleoplab.sim.sensors import PressureArrays, WristAccelerometer

        if not 0.0 <= grasp_height_m <= 0.1:
            raise ConfigError(f"grasp_height_m must be in [0, 0.1] m, got {grasp_height_m}")
        self.object_name = object_name
        if parts is None:
            self.scene = PickPlaceScene(object_name, robot=robot)
            self.device = DevicePlant(self.scene)
            self.pressure = PressureArrays(seed=seed + 1)
            self.wrist = WristAccelerometer(seed=seed + 2)
        else:
            self.scene, self.device, self.pressure, self.wrist = parts
        self.stall_force_n = mjcf.STALL_FORCE_N
        self.intended_aperture: Callable[[float], float] | None = None
        self.hand_speed: Callable[[], float] = lambda: 0.0
        self.effort_n = 0.0
        self.physics_problem: str | None = None
        self.impacts = 0  # contact transients started so far
        self.last_impact: tuple[float, float] | None = None  # (t_s, amplitude m/s^2)
        self._drive_n = 0.0
        self._steps = 0
        # MjData's arrays stay where mj_makeData put them: views taken once (every attribute
        # read of one builds a new array object, a dozen per tick)
        data, ss = self.scene.data, self.scene.sensors
        self._ctrl, self._sensordata = data.ctrl, data.sensordata
        self._actuator_force = data.actuator_force
        self._pads, self._wrist_imu = self._sensordata[ss.pads], self._sensordata[ss.wrist]
        if parts is None and robot == "pr2-arm":
            self._settle(settle_s)  # the arm's gripper at home, its controller holding it
        elif parts is None:
            self._grasp_pose(grasp_height_m, settle_s)
        else:  # set up by its owner: keep its state, and its clock as session time 0
            self._drive_n = self.effort_n = float(self.scene.data.ctrl[self.scene.act_gripper])
        self._t0_s = float(self.scene.data.time) - start_s  # scene time at session time 0
        self.frame = self.pressure.frame.copy()
        self.frame_left_n, self.frame_right_n = self.frame  # per-finger views, made per frame
        self.stamp_s = 0.0
        self.packet = np.zeros((3, 3))
        self._touching = NOT_TOUCHING  # left pad, right pad, object base
        self._drive_lag_step = drive_lag_step  # the sim's shared gripper rules, bound once
        self._start_contact_transients = start_contact_transients

    @classmethod
    def around(
        cls,
        context: BackendContext,
        scene: PickPlaceScene,
        device: DevicePlant,
        pressure: PressureArrays,
        wrist: WristAccelerometer,
        *,
        start_s: float = 0.0,
    ) -> GraspStation:
        """The session's station on a scene, device plant and sensor models built and settled
        by the caller (a protocol's world); its sim gripper, device and Cartesian arm use it.
        The scene's present time is the session's ``start_s`` (a block that starts later in
        the subject's session)."""
        if _SHARED_KEY in context.shared:
            raise ConfigError("this session already has a simulated grasp station")
        station = cls(scene.object.name, parts=(scene, device, pressure, wrist), start_s=start_s)
        context.shared[_SHARED_KEY] = station
        return station

    @classmethod
    def shared(
        cls,
        context: BackendContext,
        *,
        object_name: str | None = None,
        grasp_height_m: float = 0.03,
        robot: str | None = None,
    ) -> GraspStation:
        """The session's station (built by the first sim gripper, device or arm that asks,
        around ``object_name``, default the block, with the gripper on ``robot``: its
        Cartesian slides by default, or the PR2 arm, :data:`teleoplab.sim.mjcf.ROBOTS`)."""
        station = context.shared.get(_SHARED_KEY)
        if not isinstance(station, GraspStation):
            station = cls(
                object_name or "block",
                seed=context.seed,
                grasp_height_m=grasp_height_m,
                robot=robot or "slides",
            )
            context.shared[_SHARED_KEY] = station
        elif robot is not None and robot != station.scene.robot:
            raise ConfigError(
                f"this session's simulated scene carries its gripper on {station.scene.robot}; "
                f"cannot also have it on {robot}"
            )
        elif object_name is not None and object_name != station.object_name:
            raise ConfigError(
                f"the sim gripper and device share one scene with a {station.object_name}; "
                f"cannot also have a {object_name}"
            )
        return station

    def _grasp_pose(self, height_m: float, settle_s: float) -> None:
        """Hand home -> around the object, open; settle, then start the clock at 0."""
        sc = self.scene
        pose = sc.object_pos_m() + np.array([0.0, 0.0, height_m])
        sc.data.qpos[sc.qadr_hand] = pose
        sc.data.ctrl[sc.act_hand] = pose
        sc.step(max(1, round(settle_s / sc.dt_s)))
        sc.data.time = 0.0
        self._drive_n = float(sc.data.ctrl[sc.act_gripper])  # the reset's gentle opening push
        self.effort_n = self._drive_n

    def _settle(self, settle_s: float) -> None:
        """The scene as reset (the arm's gripper at home, open), settled; the clock at 0."""
        sc = self.scene
        sc.step(max(1, round(settle_s / sc.dt_s)))
        sc.data.time = 0.0
        self._drive_n = float(sc.data.ctrl[sc.act_gripper])
        self.effort_n = self._drive_n

    @property
    def time_s(self) -> float:
        """Session time of the physics."""
        return self.scene.time_s - self._t0_s

    def advance(self, now_s: float) -> None:
        """Step the physics to ``now_s`` (whole steps), sensing after each step."""
        dt, end = self.scene.dt_s, self._t0_s + now_s - self.scene.dt_s / 2
        while self.scene.data.time < end:
            self._step(dt)

    def _step(self, dt: float) -> None:
        sc, d = self.scene, self.scene.data
        if self.intended_aperture is not None:
            self.device.intend_aperture(self.intended_aperture(float(d.time) - self._t0_s))
        self._drive_n = self._drive_lag_step(
            self._drive_n, self.effort_n, dt
        )  # the drive's bandwidth
        self._ctrl[sc.act_gripper] = self._drive_n
        t_before = float(d.time)
        sc.step(1)
        if d.time < t_before:  # MuJoCo reset an unstable simulation (its bad-qacc/qvel guard)
            self.physics_problem = self.physics_problem or "MuJoCo reset an unstable simulation"
            d.time = t_before + dt  # keep the session clock; the state is no longer valid
        sc.update_cup_plasticity()
        self._steps += 1
        if self._steps % GUARD_EVERY_STEPS == 0 and self.physics_problem is None:
            self.physics_problem = sc.physics_problem()
        self._sense(float(d.time) - self._t0_s)

    def _sense(self, t_s: float) -> None:
        # the arrays' 24.4 Hz schedule runs on the scene's clock (an owner may have sampled
        # before session time 0); frames are stamped on the session clock
        frame = self.pressure.sample(t_s + self._t0_s, self._pads)
        if frame is not None:
            self.frame, self.stamp_s = frame, t_s
            self.frame_left_n, self.frame_right_n = frame
        self._contact_transients()
        rate = self.aperture_rate_m_s()
        self.packet = self.wrist.packet(self._wrist_imu, rate, self.hand_speed())

    def _contact_transients(self) -> None:
        """An accelerometer transient at each contact onset: the rule every simulated wrist
        uses (:func:`teleoplab.sim.start_contact_transients`, Okamura et al. 2001)."""
        self._touching, started = self._start_contact_transients(
            self.scene, self.wrist, self._touching
        )
        for amplitude in started:
            self.impacts += 1
            self.last_impact = (self.time_s, amplitude)

    # -- readings --------------------------------------------------------------------------
    def aperture_m(self) -> float:
        return float(self._sensordata[self.scene.sensors.aperture])  # scene.aperture_m()

    def aperture_rate_m_s(self) -> float:
        return float(self._sensordata[self.scene.sensors.aperture_rate])

    def applied_effort_n(self) -> float:
        """The jaw motor's force as applied (after the drive lag and the stall limit)."""
        return float(self._actuator_force[self.scene.act_gripper])


__all__ = ["OBJECT_OPTION", "GraspStation"]
