"""One 1 kHz tick of haptic rendering: robot sensors + device encoder → device commands.

:class:`HapticRenderer` composes grip-force feedback (:mod:`~teleoplab.haptics.grip`), contact
and pressure feedback (:mod:`~teleoplab.haptics.contact`) and vibrotactile feedback
(:mod:`~teleoplab.haptics.vibrotactile`) as in Fig. 4.5, plus the robot gripper's PD
(:mod:`~teleoplab.haptics.robot_gripper`). Each modality can be switched off independently (the
2³ conditions of 5.3); what it would have rendered is still computed and returned (5.3.1).

Per finger (index/thumb, assigned by arm configuration, 4.3.2) the coil force is the contact
command (retracted, or pressing in proportion to the robot finger's force) plus the scaled,
zero-mean vibration, clipped at the coil's 6.7 N and limited by its I²t thermal model
(:mod:`~teleoplab.haptics.coils`). The coil command is produced at the accelerometer's 3 kHz
(three samples per tick) so the 150–750 Hz vibration is not aliased; ``coil_*_n`` is the last
of the three.

A tick has two halves. The closed loop (encoder, pressure, grip and robot loops: what the
physics needs now) is :meth:`HapticRenderer.control`. The coil side (vibrotactile pipeline,
contact map, thermal limiters) is open loop: nothing it computes feeds back into the device
joint or the robot, it only reaches the operator's skin, so a simulation may render it for a
block of queued ticks whenever the coils' output is wanted (the simulated person perceives at
100 Hz): :meth:`HapticRenderer.render_coils`. :meth:`HapticRenderer.step` is the same two
halves for one tick, the accelerometer packet processed as it arrives. Both paths share every
stage; only the vibrotactile pipeline's linear filters run over a whole block at once in
``render_coils`` (the same filter, rounded differently: tests/haptics/test_blocks.py).

Safe fallbacks (each flagged in the output): a pressure stream silent for > 100 ms retracts both
platforms and holds the grip controller's last force; an encoder jump sends zero motor torque for
50 ms; non-finite robot gripper readings send zero motor torque and hold the robot set point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import ConfigError, InputError
from teleoplab.haptics.coils import (
    CONTACT_CMD,
    FORCE,
    HEAT,
    IN_CONTACT,
    LIMITING,
    MOVING,
    PRESSURE_INDEX,
    PRESSURE_THUMB,
    STALE,
    TICK_COLUMNS,
    VIBRATION,
    DeviceCoils,
)
from teleoplab.haptics.contact import ContactPressureMap
from teleoplab.haptics.device import PAPER_DEVICE, DeviceSpec
from teleoplab.haptics.encoder import DeviceEncoder
from teleoplab.haptics.grip import (
    DeviceGripController,
    GainSwitchingGripController,
    GripCommand,
    GripState,
)
from teleoplab.haptics.interface import HapticModes, HapticOutput, RobotSensors
from teleoplab.haptics.pressure import PadForceProcessor
from teleoplab.haptics.robot_gripper import RobotGripperPD
from teleoplab.haptics.thermal import CoilThermalLimiter
from teleoplab.haptics.vibrotactile import VibrationBlock, VibrationGains, VibrotactilePipeline

FloatArray = NDArray[np.float64]
SAMPLES_PER_TICK = 3
#: Ticks :meth:`HapticRenderer.control` has room for at first (it grows when needed).
QUEUE_START_TICKS = 64
GRIP_FORCES = {"sum": 1.0, "mean": 0.5}  # 5.2.2 sums the two fingers; chapter 4 averages


@dataclass(slots=True)
class ControlTick:
    """What :meth:`HapticRenderer.control` decided for one tick: the commands sent to the
    device's motor and the robot gripper, and the state its coils will be rendered from."""

    t_s: float
    motor_torque_nm: float
    robot_setpoint_m: float
    robot_effort_n: float
    grip: GripCommand
    device_aperture_m: float
    device_velocity_m_s: float
    grip_force_n: float
    pressure_index_n: float
    pressure_thumb_n: float
    pressure_stale: bool
    gripper_moving: bool
    encoder_fault: bool
    robot_fault: bool
    grip_tank_j: float


#: a :class:`ControlTick`'s fields in order, as :meth:`HapticRenderer._control` returns them
#: (the per-tick path makes no record: a tuple costs a tenth of the dataclass)
_Decided = tuple[
    float, float, float, float, GripCommand, float, float, float, float, float, bool, bool, bool,
    bool, float,
]  # fmt: skip
_GRIPPER_MOVING: Final = 11  # ControlTick.gripper_moving's place in a _Decided


class HapticRenderer:
    """Composes the three feedback modalities; call :meth:`step` once per 1 kHz tick (or
    :meth:`control` every tick and :meth:`render_coils` now and then)."""

    def __init__(
        self,
        *,
        device: DeviceSpec = PAPER_DEVICE,
        grip: DeviceGripController | None = None,
        robot: RobotGripperPD | None = None,
        contact: ContactPressureMap | None = None,
        vibrotactile: VibrotactilePipeline | None = None,
        vibration_gains: VibrationGains | tuple[VibrationGains, VibrationGains] | None = None,
        modes: HapticModes | None = None,
        grip_force: str = "sum",
        moving_above_m_s: float = 0.002,
        coil_peak_duration_s: float = 2.0,
        rate_hz: float = 1000.0,
    ) -> None:
        if grip_force not in GRIP_FORCES:
            raise ConfigError(
                f"grip_force must be one of {sorted(GRIP_FORCES)}, got {grip_force!r}"
            )
        self.device = device
        self.grip = grip or GainSwitchingGripController(device=device, rate_hz=rate_hz)
        self.robot = robot or RobotGripperPD()
        self.contact = contact or ContactPressureMap()
        self.vibrotactile = vibrotactile or VibrotactilePipeline()
        gains = vibration_gains or VibrationGains()
        # (index, thumb): the two coils may need their own four gains (4.3.2)
        self.vibration_gains = gains if isinstance(gains, tuple) else (gains, gains)
        self._grip_share = GRIP_FORCES[grip_force]
        self.moving_above_m_s = moving_above_m_s
        self.dt_s = 1.0 / rate_hz
        self.encoder = DeviceEncoder(
            device, rate_hz=rate_hz, velocity_cutoff_hz=self.grip.velocity_cutoff_hz
        )
        self._pressures = (PadForceProcessor(), PadForceProcessor())  # robot's left, right
        rating = CoilThermalLimiter(
            device.coil_peak_force_n, device.coil_continuous_force_n, coil_peak_duration_s
        )
        self.coils = DeviceCoils(
            self.contact,
            self.vibration_gains,
            rating,
            coil_peak_n=device.coil_peak_force_n,
            sample_dt_s=self.dt_s / SAMPLES_PER_TICK,
        )
        self._modes = HapticModes()
        self.set_modes(modes or HapticModes())
        self._grip_state = GripState()
        self._last_robot = (0.0, 0.0)
        # the coil rows of the ticks controlled but not yet rendered (columns: coils.TICK_...)
        self._rows = np.empty((QUEUE_START_TICKS, TICK_COLUMNS))
        self._queued = 0
        self._decided: _Decided | None = None  # the last tick's
        self.last_output: HapticOutput | None = None

    @property
    def modes(self) -> HapticModes:
        return self._modes

    def set_modes(self, modes: HapticModes) -> None:
        """Switch condition between trials (5.3); state carries on."""
        self._modes = modes
        self.coils.set_modes(bool(modes.contact), bool(modes.vibration))

    def reset(self) -> None:
        """Forget all state (tare, gains, filters, thermal budget) before a new session."""
        self._queued = 0
        self.encoder.reset()
        self.robot.reset()
        self.vibrotactile.reset()
        for pressure in self._pressures:
            pressure.reset()
        self.coils.reset()
        self.grip.reset()

    def step(self, sensors: RobotSensors, encoder_counts: int) -> HapticOutput:
        """Render one tick: :meth:`control`, then the coils for this tick's packet. Never
        raises on bad data (faults are flagged and made safe); refuses to run over ticks that
        :meth:`control` queued and :meth:`render_coils` has not rendered."""
        if self._queued:
            raise InputError(
                f"step() with {self._queued} ticks queued by control(): render_coils() first"
            )
        moving = self._control(sensors, encoder_counts)[_GRIPPER_MOVING]
        vib = self.vibrotactile.process(sensors.accel_m_s2, moving=moving)
        signal = _three_samples(vib.signal_m_s2)
        return self._render(vib, signal[None])[0]

    def control(self, sensors: RobotSensors, encoder_counts: int) -> ControlTick:
        """The closed-loop half of a tick: the motor torque and the robot gripper's command,
        the tick queued for :meth:`render_coils` (``sensors.accel_m_s2`` is not read: the
        packets come with ``render_coils``)."""
        return ControlTick(*self._control(sensors, encoder_counts))

    def _control(self, sensors: RobotSensors, encoder_counts: int) -> _Decided:
        t, stamp = sensors.t_s, sensors.pressure_stamp_s
        lp, rp = self._pressures
        f_left = lp.update(sensors.pressure_left_n, stamp, t)
        f_right = rp.update(sensors.pressure_right_n, stamp, t)
        stale = lp.stale(t) or rp.stale(t)
        f_index, f_thumb = (f_left, f_right) if sensors.index_is_left else (f_right, f_left)
        grip_force = (f_left + f_right) * self._grip_share

        enc = self.encoder
        a_dev = enc.update(encoder_counts)
        v_dev = enc.velocity_m_s
        robot_ok = math.isfinite(sensors.aperture_m) and math.isfinite(
            sensors.aperture_velocity_m_s
        )
        a_rob, v_rob = (
            (sensors.aperture_m, sensors.aperture_velocity_m_s) if robot_ok else self._last_robot
        )
        self._last_robot = (a_rob, v_rob)
        moving = abs(v_rob) > self.moving_above_m_s

        gs = self._grip_state
        gs.device_aperture_m, gs.device_velocity_m_s = a_dev, v_dev
        gs.robot_aperture_m, gs.robot_velocity_m_s, gs.grip_force_n = a_rob, v_rob, grip_force
        grip_cmd = self.grip.step(gs, self.dt_s)
        torque_ok = self._modes.grip and not enc.fault and robot_ok
        torque = grip_cmd.torque_nm if torque_ok else 0.0
        robot_cmd = self.robot.step(a_dev, a_rob, v_rob, self.dt_s, v_dev)

        i = self._queued
        if i == len(self._rows):  # grow: nothing queued is ever dropped
            self._rows = np.resize(self._rows, (2 * i, TICK_COLUMNS))
        row = self._rows[i]
        row[PRESSURE_INDEX], row[PRESSURE_THUMB] = f_index, f_thumb
        row[STALE], row[MOVING] = stale, moving
        self._queued = i + 1
        decided = self._decided = (
            t,
            torque,
            robot_cmd.setpoint_m,
            robot_cmd.effort_n,
            grip_cmd,
            a_dev,
            v_dev,
            grip_force,
            f_index,
            f_thumb,
            stale,
            moving,
            enc.fault,
            not robot_ok,
            self.grip.tank_j,
        )
        return decided

    def render_coils(self, packets: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The open-loop half for every tick queued by :meth:`control`: ``packets``
        ``(n, 3, 3)`` are those ticks' accelerometer packets. Returns the coil samples sent,
        ``(n, 3)`` for the index and for the thumb; :attr:`last_output` becomes the last
        tick's full :class:`HapticOutput` (what :meth:`step` would have returned)."""
        n = self._queued
        if len(packets) != n:
            raise InputError(f"{len(packets)} accelerometer packets for {n} queued ticks")
        if n == 0:
            empty = np.empty((0, SAMPLES_PER_TICK))
            return empty, empty.copy()
        vib = self.vibrotactile.process_packets(packets, self._rows[:n, MOVING] > 0.0)
        signal = vib.signal_m_s2
        if signal.shape != (n, SAMPLES_PER_TICK):
            signal = np.array([_three_samples(row) for row in signal.reshape(n, -1)])
        sent = self._render(vib, signal)[1]
        return sent[0], sent[1]

    def _render(self, vib: VibrationBlock, signal: FloatArray) -> tuple[HapticOutput, FloatArray]:
        """Both coils for the queued ticks (``signal``: their contact vibration, ``(n, 3)``);
        returns the last tick's output (also :attr:`last_output`) and the samples sent
        ``(2, n, 3)`` (index, thumb)."""
        n, self._queued = self._queued, 0
        sent = self.coils.render(self._rows[:n], signal)
        assert self._decided is not None
        (t, torque, setpoint, effort, g, a_dev, v_dev, grip_force, f_index, f_thumb, stale, moving,
         encoder_fault, robot_fault, tank_j) = self._decided  # fmt: skip
        index, thumb = self.coils.state.tolist()
        budget = self.coils.budget_n2s
        load_index = index[HEAT] / budget if budget > 0 else 0.0
        load_thumb = thumb[HEAT] / budget if budget > 0 else 0.0
        out = self.last_output = HapticOutput(
            t,
            torque,
            index[FORCE],
            thumb[FORCE],
            setpoint,
            effort,
            g.rendered_torque_nm,
            index[CONTACT_CMD],
            thumb[CONTACT_CMD],
            index[VIBRATION],
            thumb[VIBRATION],
            a_dev,
            v_dev,
            g.kp_n_per_m,
            g.gain_high,
            grip_force,
            f_index,
            f_thumb,
            index[IN_CONTACT] > 0.0,
            thumb[IN_CONTACT] > 0.0,
            moving,
            vib.event,
            load_index,
            load_thumb,
            index[LIMITING] > 0.0,
            thumb[LIMITING] > 0.0,
            stale,
            encoder_fault,
            robot_fault,
            vib.bad_samples,
            vib.saturated_samples,
            tank_j,
            sent[0, -1],
            sent[1, -1],
            signal[-1],
        )
        return out, sent


def _three_samples(x: FloatArray) -> FloatArray:
    """A packet of other than three samples (dropped or merged packets): keep the newest three,
    zero-padding in front, so one tick always drives three coil samples."""
    if len(x) == SAMPLES_PER_TICK:
        return x
    out = np.zeros(SAMPLES_PER_TICK)
    tail = x[-SAMPLES_PER_TICK:]
    out[SAMPLES_PER_TICK - len(tail) :] = tail
    return out


__all__ = [
    "SAMPLES_PER_TICK",
    "ControlTick",
    "HapticModes",
    "HapticOutput",
    "HapticRenderer",
    "RobotSensors",
]
