"""Everything a pick-and-place trial runs on: the MuJoCo scene with the device plant, the
robot's sensor models and the haptic renderer, wired for one 1 kHz tick (Fig. 4.5, §5.2).

Per tick: the pressure arrays sample the touch cells (a new frame every 41 ms), the wrist
accelerometer delivers its packet of three 3 kHz samples (with contact transients triggered by
contact onsets seen in the physics), the renderer turns robot sensors + device encoder into
motor torque, coil forces and the robot gripper's effort, and MuJoCo advances robot, scene and
device together by one step.
"""

from __future__ import annotations

import numpy as np

from teleoplab.haptics import (
    GainScheduledGripController,
    GainSwitchingGripController,
    HapticModes,
    HapticOutput,
    HapticRenderer,
    RobotGripperPD,
    RobotSensors,
)
from teleoplab.sim import (
    NOT_TOUCHING,
    drive_lag_step,
    held,
    mjcf,
    start_contact_transients,
)
from teleoplab.sim.device import DevicePlant
from teleoplab.sim.scene import PickPlaceScene
from teleoplab.sim.sensors import PlatformSensors, PressureArrays, WristAccelerometer

GRIP_CONTROLLERS = {
    "switching": GainSwitchingGripController,
    "scheduling": GainScheduledGripController,
}


class PickPlaceWorld:
    """Scene + device + sensors + renderer for one subject (object fixed for the session)."""

    def __init__(
        self,
        object_name: str,
        *,
        seed: int = 0,
        grip_controller: str = "switching",
        finger_stiffness_n_per_m: float = 300.0,
        finger_damping_ns_per_m: float = 4.0,
    ) -> None:
        self.scene = PickPlaceScene(object_name)
        self.device = DevicePlant(
            self.scene,
            finger_stiffness_n_per_m=finger_stiffness_n_per_m,
            finger_damping_ns_per_m=finger_damping_ns_per_m,
        )
        self.pressure = PressureArrays(seed=seed)
        self.wrist = WristAccelerometer(seed=seed + 1)
        self.platform = PlatformSensors(seed=seed + 2)
        self.grip_controller = grip_controller
        self.renderer = HapticRenderer(
            grip=GRIP_CONTROLLERS[grip_controller](),
            robot=RobotGripperPD(max_effort_n=mjcf.STALL_FORCE_N),
        )
        self._frame = self.pressure.frame
        self._stamp = 0.0
        self._touching = NOT_TOUCHING  # left pad, right pad, object base
        self.out: HapticOutput | None = None
        self._effort_n = 0.0
        a, v = self.scene.act_hand, self.scene.vadr_hand
        assert a == list(range(a[0], a[0] + 3)) and v == list(range(v[0], v[0] + 3))
        self._hand_ctrl = slice(a[0], a[0] + 3)  # slices, not index lists: this runs at 1 kHz
        self._hand_dof0 = v[0]

    def start_block(self, modes: HapticModes, object_at: str, settle_s: float = 0.3) -> None:
        """A new block: reset the scene and renderer, let it settle (the tare window)."""
        self.scene.reset(object_at)
        self.renderer.reset()
        self.renderer.set_modes(modes)
        self._effort_n = 0.0
        d = self.scene.data
        self.scene.step(20)
        self.platform.tare(float(d.sensordata[self.scene.sensors.loadcell]))
        hand = np.asarray(mjcf.HAND_HOME_M)
        for _ in range(int(settle_s / self.scene.dt_s)):
            self.tick(hand, mjcf.MAX_APERTURE_M - 0.006)

    def held(self) -> bool:
        return held(self.scene)

    def tick(self, hand_target_m: np.ndarray, intended_aperture_m: float) -> HapticOutput:
        """One 1 kHz tick of the whole loop; returns what the renderer did."""
        sc, d = self.scene, self.scene.data
        sd = d.sensordata
        d.ctrl[self._hand_ctrl] = hand_target_m
        self.device.intend_aperture(intended_aperture_m)
        t = float(d.time)
        frame = self.pressure.sample(t, sd[sc.sensors.pads])
        if frame is not None:
            self._frame, self._stamp = frame, t
        self._touching, _ = start_contact_transients(sc, self.wrist, self._touching)
        qv, i = d.qvel, self._hand_dof0
        hand_speed = abs(float(qv[i])) + abs(float(qv[i + 1])) + abs(float(qv[i + 2]))
        rate = float(sd[sc.sensors.aperture_rate])
        accel = self.wrist.packet(sd[sc.sensors.wrist], rate, hand_speed)
        sensors = RobotSensors(
            t,
            self._frame[0],
            self._frame[1],
            self._stamp,
            accel,
            float(sd[sc.sensors.aperture]),
            rate,
        )
        out = self.renderer.step(sensors, self.device.encoder_counts())
        self._effort_n = drive_lag_step(self._effort_n, out.robot_effort_n, sc.dt_s)
        d.ctrl[sc.act_gripper] = self._effort_n
        self.device.command_fast(out.motor_torque_nm, out.coil_index_n, out.coil_thumb_n)
        sc.step(1)
        self.out = out
        return out

    def platform_sample(self) -> np.ndarray:
        sc, sd = self.scene, self.scene.data.sensordata
        return self.platform.read(
            float(sd[sc.sensors.loadcell]), sd[sc.sensors.adxl_a], sd[sc.sensors.adxl_b]
        )
