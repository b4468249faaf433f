"""Everything a pick-and-place trial runs on: the MuJoCo scene with the device plant, the
robot's sensor models and the haptic renderer, wired for one 1 kHz tick (Fig. 4.5, §5.2).

Per tick (:meth:`PickPlaceWorld.tick`): the pressure arrays sample the touch cells (a new frame
every 41 ms), contact onsets seen in the physics start wrist-accelerometer transients, the
renderer's closed-loop half turns robot sensors + device encoder into motor torque and the
robot gripper's effort, and MuJoCo advances robot, scene and device together by one step.

The open-loop half (the accelerometer's three 3 kHz samples, the vibrotactile pipeline, the
contact map and the coils' thermal limiters) feeds nothing back into the physics: the coils act
between the device and the fingertips, so only the operator's skin receives them, and the
simulated operator perceives at 100 Hz. It therefore runs for all queued ticks at once in
:meth:`PickPlaceWorld.flush`, with the numbers the tick-by-tick chain gives
(tests/haptics/test_blocks.py) at a fraction of the cost.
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
    index_finger_is_left,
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
from teleoplab.studies.pick_and_place.vibration_gains import threshold_gains

GRIP_CONTROLLERS = {
    "switching": GainSwitchingGripController,
    "scheduling": GainScheduledGripController,
}


_NO_PACKET = np.zeros((0, 3))  # RobotSensors' packet slot: the packets go to flush()
#: Where the operator's right index finger is from the hand, in the table frame [m]: lateral,
#: to the right (§4.3.2: with "the gripper facing directly outward ... the lateral finger is
#: labeled as the index finger"); the size only needs to exceed the jaw's offsets.
INDEX_FROM_HAND_M = np.array([0.0, -0.05, 0.0])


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
        robot: str = "slides",
    ) -> None:
        self.scene = PickPlaceScene(object_name, robot=robot)
        self.arm = None  # the PR2 arm's JT pose controller (robot "pr2-arm")
        if robot == "pr2-arm":
            from teleoplab.sim.jt_controller import JTCartesianController

            self.arm = JTCartesianController(self.scene.model, self.scene.data)
            self.scene.control = self.arm.step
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
            vibration_gains=threshold_gains(),  # set against the threshold, as in §5.2.2
        )
        self._frame = self.pressure.frame
        rows = (self._frame[0], self._frame[1])
        self._sensors = RobotSensors(0.0, *rows, 0.0, _NO_PACKET, 0.0, 0.0)
        self._stamp = 0.0
        self._touching = NOT_TOUCHING  # left pad, right pad, object base
        self.out: HapticOutput | None = None
        self._effort_n = 0.0
        a, v = self.scene.act_hand or [0], self.scene.vadr_hand or [0]  # (none on the arm)
        self._hand_ctrl = slice(a[0], a[0] + 3)  # slices, not index lists: this runs at 1 kHz
        self._hand_dofs = slice(v[0], v[0] + 3)
        ss = self.scene.sensors  # the platform's sensors, one slice when MuJoCo laid them out
        a0 = ss.adxl_a.start  # side by side (mjcf lists adxl_a, adxl_b, loadcell in a row)
        contiguous = ss.adxl_b.start == a0 + 3 and ss.loadcell == a0 + 6
        self._platform_cells = (
            slice(a0, a0 + 7) if contiguous else np.r_[ss.adxl_a, ss.adxl_b, ss.loadcell]
        )
        self._platform_raw = np.empty((64, 8))  # t, ADXL A (3), ADXL B (3), load cell
        self._platform_n = 0

    def start_block(self, modes: HapticModes, object_at: str, settle_s: float = 0.3) -> None:
        """A new block: reset the scene and renderer, let it settle (the tare window)."""
        self.flush()  # nothing of the last block left queued
        self.scene.reset(object_at)
        if self.arm is not None:
            self.arm.start()  # hold the reset's pose and posture
        self.renderer.reset()
        self.renderer.set_modes(modes)
        self._effort_n = 0.0
        d = self.scene.data
        self.scene.step(20)
        self.platform.tare(float(d.sensordata[self.scene.sensors.loadcell]))
        hand = np.asarray(mjcf.HAND_HOME_M)
        for _ in range(int(settle_s / self.scene.dt_s)):
            self.tick(hand, mjcf.MAX_APERTURE_M - 0.006)
        self.flush()

    def held(self) -> bool:
        return held(self.scene)

    def index_is_left(self) -> bool:
        """§4.3.2's finger assignment from the arm's configuration: the robot finger nearer
        the operator's index finger (:data:`INDEX_FROM_HAND_M` from the hand) is the index.
        On the slides the gripper never turns and the renderer keeps its default (left)."""
        if self.arm is None:
            return True
        sc, body = self.scene, self.scene.model.body
        left, right = (sc.data.xpos[body(f"finger_{s}").id] for s in ("left", "right"))
        return index_finger_is_left(left, right, sc.hand_pos_m() + INDEX_FROM_HAND_M)

    def tick(
        self, hand_target_m: np.ndarray | None = None, intended_aperture_m: float | None = None
    ) -> None:
        """One 1 kHz tick of the closed loop; the coils' side is queued for :meth:`flush`.

        The person's hand target and intended aperture hold until given again (the simulated
        person decides every 10 ms): ``None`` keeps the last.
        """
        sc, d = self.scene, self.scene.data
        sd, ss = d.sensordata, sc.sensors
        if hand_target_m is not None and self.arm is not None:
            self.arm.command(hand_target_m)
        elif hand_target_m is not None:
            d.ctrl[self._hand_ctrl] = hand_target_m
        if intended_aperture_m is not None:
            self.device.intend_aperture(intended_aperture_m)
        t = float(d.time)
        if t + 1e-9 >= self.pressure.next_frame_s:  # (sample's own test, without the call)
            frame = self.pressure.sample(t, sd[ss.pads])
            if frame is not None:  # the record keeps the rows until the next frame
                self._frame, self._stamp = frame, t
                self._sensors.pressure_left_n, self._sensors.pressure_right_n = frame
                self._sensors.pressure_stamp_s = t
        self._touching, _ = start_contact_transients(sc, self.wrist, self._touching)
        if self.arm is None:
            vx, vy, vz = d.qvel[self._hand_dofs].tolist()
            hand_speed = abs(vx) + abs(vy) + abs(vz)
        else:
            hand_speed = self.arm.tool_speed_m_s()
        rate = float(sd[ss.aperture_rate])
        self.wrist.queue(sd[ss.wrist], rate, hand_speed)
        sensors = self._sensors  # one record, refilled each tick
        sensors.t_s, sensors.aperture_m, sensors.aperture_velocity_m_s = (
            t,
            float(sd[ss.aperture]),
            rate,
        )
        control = self.renderer.control(sensors, self.device.encoder_counts())
        self._effort_n = drive_lag_step(self._effort_n, control.robot_effort_n, sc.dt_s)
        d.ctrl[sc.act_gripper] = self._effort_n
        self.device.command_motor(control.motor_torque_nm)
        sc.step(1)

    def flush(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Run the open-loop half for the ticks since the last flush: returns their wrist
        packets ``(n, 3, 3)`` and the coil samples sent ``(n, 3)`` (index, thumb); :attr:`out`
        becomes the last tick's full renderer output and the device's coils its forces."""
        packets = self.wrist.flush()
        index, thumb = self.renderer.render_coils(packets)
        if len(packets):
            self.out = out = self.renderer.last_output
            assert out is not None
            self.device.command_coils(out.coil_index_n, out.coil_thumb_n)
        return packets, index, thumb

    def queue_platform(self, t_s: float) -> None:
        """Keep this tick's raw platform sensors (both ADXLs and the load cell) for
        :meth:`platform_block`: the sensor model is memoryless and draws its noise in order, so
        a block of queued ticks reads as the ticks one by one would (:meth:`platform_sample`)."""
        n = self._platform_n
        if n == len(self._platform_raw):
            self._platform_raw = np.concatenate(
                [self._platform_raw, np.empty_like(self._platform_raw)]
            )
        row = self._platform_raw[n]
        row[0] = t_s
        row[1:] = self.scene.data.sensordata[self._platform_cells]
        self._platform_n = n + 1

    def platform_block(self) -> tuple[np.ndarray, np.ndarray]:
        """The queued ticks' times ``(n,)`` and platform samples ``(n, 5)`` (as
        :meth:`platform_sample`), forgotten here."""
        raw, self._platform_n = self._platform_raw[: self._platform_n], 0
        values = self.platform.read_block(raw[:, 7], raw[:, 1:4], raw[:, 4:7])
        return raw[:, 0].copy(), values

    def platform_sample(self) -> np.ndarray:
        sc, sd = self.scene, self.scene.data.sensordata
        return self.platform.read(
            float(sd[sc.sensors.loadcell]), sd[sc.sensors.adxl_a], sd[sc.sensors.adxl_b]
        )
