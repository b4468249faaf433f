"""One 1 kHz tick of haptic rendering: robot sensors + device encoder → device commands.

:class:`HapticRenderer` composes grip-force feedback (:mod:`~teleoplab.haptics.grip`), contact
and pressure feedback (:mod:`~teleoplab.haptics.contact`) and vibrotactile feedback
(:mod:`~teleoplab.haptics.vibrotactile`) as in Fig. 4.5, plus the robot gripper's PD
(:mod:`~teleoplab.haptics.robot_gripper`). Each modality can be switched off independently (the
2³ conditions of 5.3); what it would have rendered is still computed and returned (5.3.1).

Per finger (index/thumb, assigned by arm configuration, 4.3.2) the coil force is the contact
command (retracted, or pressing in proportion to the robot finger's force) plus the scaled,
zero-mean vibration, clipped at the coil's 6.7 N and limited by its I²t thermal model. The coil
command is produced at the accelerometer's 3 kHz (three samples per tick) so the 150–750 Hz
vibration is not aliased; ``coil_*_n`` is the last of the three.

The coil side of a tick (vibrotactile pipeline, contact map, thermal limiters) is open loop:
nothing it computes feeds back into the device joint or the robot, it only reaches the
operator's skin. A simulation may therefore split :meth:`HapticRenderer.step` in two:
:meth:`~HapticRenderer.control` every tick (encoder, pressure, grip and robot loops: what the
physics needs now) and :meth:`~HapticRenderer.render_coils` for the queued ticks whenever the
coils' output is wanted (the simulated person perceives at 100 Hz). The pair gives the numbers
``step`` gives, tick for tick (tests/haptics/test_blocks.py), at a fraction of the cost.
Within :meth:`~HapticRenderer.step` the vibrotactile packet and both coils run in compiled
kernels (:mod:`~teleoplab.haptics.tick_kernels`) with the Python path's numbers to the bit.

Safe fallbacks (each flagged in the output): a pressure stream silent for > 100 ms retracts both
platforms and holds the grip controller's last force; an encoder jump sends zero motor torque for
50 ms; non-finite robot gripper readings send zero motor torque and hold the robot set point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teleoplab.haptics.block_kernels import coil_block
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
from teleoplab.haptics.tick_kernels import coil_tick, warm_up
from teleoplab.haptics.vibrotactile import VibrationBlock, VibrationGains, VibrotactilePipeline

FloatArray = NDArray[np.float64]
SAMPLES_PER_TICK = 3


class _Finger:
    """One finger's pressure processing, thermal limiter and last rendered values."""

    def __init__(self, pressure: PadForceProcessor, limiter: CoilThermalLimiter) -> None:
        self.pressure, self.limiter = pressure, limiter
        self.samples = np.zeros(SAMPLES_PER_TICK)


@dataclass(slots=True)
class _QueuedTick:
    """What :meth:`HapticRenderer.control` decided and the coils will need."""

    t_s: float
    motor_torque_nm: float
    robot_setpoint_m: float
    robot_effort_n: float
    grip: GripCommand
    device_aperture_m: float
    device_velocity_m_s: float
    grip_force_n: float
    f_index_n: float
    f_thumb_n: float
    stale: bool
    moving: bool
    index_is_left: bool
    encoder_fault: bool
    robot_fault: bool
    tank_j: float


class HapticRenderer:
    """Composes the three feedback modalities; call :meth:`step` once per 1 kHz tick."""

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
        self.device = device
        self.grip = grip or GainSwitchingGripController(device=device, rate_hz=rate_hz)
        self.robot = robot or RobotGripperPD()
        self.contact = contact or ContactPressureMap()
        self.vibrotactile = vibrotactile or VibrotactilePipeline()
        gains = vibration_gains or VibrationGains()
        # (index, thumb): the two coils may need their own four gains (4.3.2)
        self.vibration_gains = gains if isinstance(gains, tuple) else (gains, gains)
        self.modes = modes or HapticModes()
        self.grip_force_mean = {"sum": False, "mean": True}[grip_force]  # 5.2.2 sum; ch. 4 mean
        self.moving_above_m_s = moving_above_m_s
        self.dt_s = 1.0 / rate_hz
        self._coil_dt_s = self.dt_s / SAMPLES_PER_TICK
        self.encoder = DeviceEncoder(
            device, rate_hz=rate_hz, velocity_cutoff_hz=self.grip.velocity_cutoff_hz
        )
        self._fingers = {
            side: _Finger(
                PadForceProcessor(),
                CoilThermalLimiter(
                    device.coil_peak_force_n, device.coil_continuous_force_n, coil_peak_duration_s
                ),
            )
            for side in ("left", "right")
        }
        self._grip_state = GripState()
        self._last_robot = (0.0, 0.0)
        self._pressures = (self._fingers["left"].pressure, self._fingers["right"].pressure)
        # ticks controlled but not yet rendered on the coils (control / render_coils)
        self._queued: list[_QueuedTick] = []
        self.last_output: HapticOutput | None = None
        self._coil_cache: tuple | None = None  # (contact, gains, constants, fingers by side)
        warm_up()  # the compiled tick kernels, loaded now rather than in a loop's first tick

    def set_modes(self, modes: HapticModes) -> None:
        """Switch condition between trials (5.3); state carries on."""
        self.modes = modes

    def reset(self) -> None:
        """Forget all state (tare, gains, filters, thermal budget) before a new session."""
        self._queued.clear()
        self.encoder.reset()
        self.robot.reset()
        self.vibrotactile.reset()
        for finger in self._fingers.values():
            finger.pressure.reset()
            finger.limiter.reset()
        reset = getattr(self.grip, "reset", None)
        if reset is not None:
            reset()

    def step(self, sensors: RobotSensors, encoder_counts: int) -> HapticOutput:
        """Render one tick. Never raises on bad data: faults are flagged and made safe."""
        t = sensors.t_s
        left, right = self._fingers["left"], self._fingers["right"]
        f_left = left.pressure.update(sensors.pressure_left_n, sensors.pressure_stamp_s, t)
        f_right = right.pressure.update(sensors.pressure_right_n, sensors.pressure_stamp_s, t)
        stale = left.pressure.stale(t) or right.pressure.stale(t)
        index, thumb = (left, right) if sensors.index_is_left else (right, left)
        f_index, f_thumb = (f_left, f_right) if sensors.index_is_left else (f_right, f_left)
        grip_force = (f_left + f_right) * (0.5 if self.grip_force_mean else 1.0)

        a_dev = self.encoder.update(encoder_counts)
        robot_ok = math.isfinite(sensors.aperture_m) and math.isfinite(
            sensors.aperture_velocity_m_s
        )
        a_rob, v_rob = (
            (sensors.aperture_m, sensors.aperture_velocity_m_s) if robot_ok else self._last_robot
        )
        self._last_robot = (a_rob, v_rob)
        moving = abs(v_rob) > self.moving_above_m_s

        gs = self._grip_state
        gs.device_aperture_m, gs.device_velocity_m_s = a_dev, self.encoder.velocity_m_s
        gs.robot_aperture_m, gs.robot_velocity_m_s, gs.grip_force_n = a_rob, v_rob, grip_force
        grip_cmd = self.grip.step(gs, self.dt_s)
        torque_ok = self.modes.grip and not self.encoder.fault and robot_ok
        torque = grip_cmd.torque_nm if torque_ok else 0.0
        robot_cmd = self.robot.step(a_dev, a_rob, v_rob, self.dt_s, self.encoder.velocity_m_s)

        vib = self.vibrotactile.process(sensors.accel_m_s2, moving=moving)
        vib_tick = _three_samples(vib.signal_m_s2)
        c_index = self.contact.in_contact(f_index) and not stale
        c_thumb = self.contact.in_contact(f_thumb) and not stale
        r_index, r_thumb = self._render_tick(
            index,
            thumb,
            f_index,
            f_thumb,
            c_index,
            c_thumb,
            vib_tick,
            moving,
            sensors.index_is_left,
        )
        return HapticOutput(
            t,
            torque,
            float(index.samples[-1]),
            float(thumb.samples[-1]),
            robot_cmd.setpoint_m,
            robot_cmd.effort_n,
            grip_cmd.rendered_torque_nm,
            r_index[0],
            r_thumb[0],
            r_index[1],
            r_thumb[1],
            a_dev,
            self.encoder.velocity_m_s,
            grip_cmd.kp_n_per_m,
            grip_cmd.gain_high,
            grip_force,
            f_index,
            f_thumb,
            c_index,
            c_thumb,
            moving,
            vib.event,
            index.limiter.load,
            thumb.limiter.load,
            index.limiter.limiting,
            thumb.limiter.limiting,
            stale,
            self.encoder.fault,
            not robot_ok,
            vib.bad_samples,
            vib.saturated_samples,
            getattr(self.grip, "tank_j", math.nan),
            index.samples.copy(),
            thumb.samples.copy(),
            vib_tick,
        )

    # -- the same tick in two halves --------------------------------------------------
    def control(self, sensors: RobotSensors, encoder_counts: int) -> _QueuedTick:
        """The closed-loop half of :meth:`step`: returns the motor torque and the robot
        gripper's command for this tick and queues the tick for :meth:`render_coils`
        (``sensors.accel_m_s2`` is not read: the packets come with ``render_coils``)."""
        t, stamp = sensors.t_s, sensors.pressure_stamp_s
        lp, rp = self._pressures  # (the step's arithmetic with its lookups bound once)
        f_left = lp.update(sensors.pressure_left_n, stamp, t)
        f_right = rp.update(sensors.pressure_right_n, stamp, t)
        stale = lp.stale(t) or rp.stale(t)
        f_index, f_thumb = (f_left, f_right) if sensors.index_is_left else (f_right, f_left)
        grip_force = (f_left + f_right) * (0.5 if self.grip_force_mean else 1.0)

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
        torque_ok = self.modes.grip and not enc.fault and robot_ok
        torque = grip_cmd.torque_nm if torque_ok else 0.0
        robot_cmd = self.robot.step(a_dev, a_rob, v_rob, self.dt_s, v_dev)
        tick = _QueuedTick(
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
            sensors.index_is_left,
            enc.fault,
            not robot_ok,
            getattr(self.grip, "tank_j", math.nan),
        )
        self._queued.append(tick)
        return tick

    def render_coils(self, packets: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The open-loop half of :meth:`step` for every tick queued by :meth:`control`:
        ``packets`` ``(n, 3, 3)`` are those ticks' accelerometer packets. Returns the coil
        samples sent, ``(n, 3)`` for the index and for the thumb; :attr:`last_output` becomes
        the last tick's full :class:`HapticOutput` (what :meth:`step` would have returned)."""
        ticks, self._queued = self._queued, []
        n = len(ticks)
        if len(packets) != n:
            raise ValueError(f"{len(packets)} accelerometer packets for {n} queued ticks")
        index_out, thumb_out = np.empty((n, SAMPLES_PER_TICK)), np.empty((n, SAMPLES_PER_TICK))
        if n == 0:
            return index_out, thumb_out
        vib = self.vibrotactile.process_packets(packets, [q.moving for q in ticks])
        signal = vib.signal_m_s2
        if signal.shape != (n, SAMPLES_PER_TICK):
            signal = np.array([_three_samples(row) for row in signal.reshape(n, -1)])
        stale = [q.stale for q in ticks]
        moving = [q.moving for q in ticks]
        left, right = self._fingers["left"], self._fingers["right"]
        g_index, g_thumb = self.vibration_gains
        sides = {q.index_is_left for q in ticks}
        if len(sides) == 1:  # the usual case: index and thumb fingers fixed over the block
            index, thumb = (left, right) if sides.pop() else (right, left)
            flags = np.array([stale, moving])
            r_index = self._render_block(
                index, [q.f_index_n for q in ticks], flags, signal, g_index, index_out
            )
            r_thumb = self._render_block(
                thumb, [q.f_thumb_n for q in ticks], flags, signal, g_thumb, thumb_out
            )
        else:  # the fingers swap within the block: tick by tick
            for i, q in enumerate(ticks):
                index, thumb = (left, right) if q.index_is_left else (right, left)
                v = signal[i].tolist()
                ci = self.contact.in_contact(q.f_index_n) and not q.stale
                ct = self.contact.in_contact(q.f_thumb_n) and not q.stale
                r_index = self._render_finger(index, q.f_index_n, ci, v, moving[i], g_index)
                r_thumb = self._render_finger(thumb, q.f_thumb_n, ct, v, moving[i], g_thumb)
                index_out[i], thumb_out[i] = index.samples, thumb.samples
        q = ticks[-1]
        index, thumb = (left, right) if q.index_is_left else (right, left)
        index.samples[:], thumb.samples[:] = index_out[-1], thumb_out[-1]
        c_index = self.contact.in_contact(q.f_index_n) and not q.stale
        c_thumb = self.contact.in_contact(q.f_thumb_n) and not q.stale
        self.last_output = self._output(
            q, index, thumb, r_index, r_thumb, c_index, c_thumb, vib, signal[-1]
        )
        return index_out, thumb_out

    def _render_block(
        self,
        finger: _Finger,
        force_n: list[float],
        stale_moving: NDArray[np.bool_],
        vibration: FloatArray,
        gains: VibrationGains,
        sent: FloatArray,
    ) -> tuple[float, float]:
        """:meth:`_render_finger` over a block of ticks (compiled: the same arithmetic);
        fills ``sent`` and returns the last tick's contact command and rendered vibration."""
        c, lim = self.contact, finger.limiter
        contact_cmd, rendered, lim.heat_n2s, lim.limiting = coil_block(
            np.array(force_n),
            stale_moving[0],
            stale_moving[1],
            vibration,
            np.array(
                [
                    c.contact_threshold_n,
                    c.gain,
                    c.max_force_n,
                    c.retract_force_n,
                    float(self.modes.contact),
                    float(self.modes.vibration),
                ]
            ),
            np.array([gains.out_still, gains.out_moving, gains.in_still, gains.in_moving]),
            np.array(
                [
                    lim.heat_n2s,
                    lim.peak_force_n,
                    lim.continuous_force_n,
                    lim.budget_n2s,
                    self._coil_dt_s,
                ]
            ),
            sent,
        )
        return contact_cmd, rendered

    def _output(
        self,
        q: _QueuedTick,
        index: _Finger,
        thumb: _Finger,
        r_index: tuple[float, float],
        r_thumb: tuple[float, float],
        c_index: bool,
        c_thumb: bool,
        vib: VibrationBlock,
        vib_tick: FloatArray,
    ) -> HapticOutput:
        g = q.grip
        return HapticOutput(
            q.t_s,
            q.motor_torque_nm,
            float(index.samples[-1]),
            float(thumb.samples[-1]),
            q.robot_setpoint_m,
            q.robot_effort_n,
            g.rendered_torque_nm,
            r_index[0],
            r_thumb[0],
            r_index[1],
            r_thumb[1],
            q.device_aperture_m,
            q.device_velocity_m_s,
            g.kp_n_per_m,
            g.gain_high,
            q.grip_force_n,
            q.f_index_n,
            q.f_thumb_n,
            c_index,
            c_thumb,
            q.moving,
            vib.event,
            index.limiter.load,
            thumb.limiter.load,
            index.limiter.limiting,
            thumb.limiter.limiting,
            q.stale,
            q.encoder_fault,
            q.robot_fault,
            vib.bad_samples,
            vib.saturated_samples,
            q.tank_j,
            index.samples.copy(),
            thumb.samples.copy(),
            np.array(vib_tick, dtype=np.float64),
        )

    def _render_tick(
        self,
        index: _Finger,
        thumb: _Finger,
        f_index_n: float,
        f_thumb_n: float,
        c_index: bool,
        c_thumb: bool,
        vibration: FloatArray,
        moving: bool,
        index_is_left: bool,
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """:meth:`_render_finger` for both fingers of one tick, compiled
        (:func:`~teleoplab.haptics.tick_kernels.coil_tick`: the same arithmetic, the same
        numbers); fills both fingers' ``samples`` and returns what each rendered."""
        constants, fingers = self._coil_constants(index_is_left)
        li, lt = index.limiter, thumb.limiter
        ci, ri, li.heat_n2s, li.limiting, ct, rt, lt.heat_n2s, lt.limiting = coil_tick(
            f_index_n,
            f_thumb_n,
            c_index,
            c_thumb,
            moving,
            bool(self.modes.contact),  # (bools as numba compiled them: no new signature)
            bool(self.modes.vibration),
            vibration,
            constants,
            fingers,
            li.heat_n2s,
            lt.heat_n2s,
            index.samples,
            thumb.samples,
        )
        return (ci, ri), (ct, rt)

    def _coil_constants(self, index_is_left: bool) -> tuple[FloatArray, FloatArray]:
        """:func:`coil_tick`'s ``constants`` and ``fingers`` (index, thumb) as arrays, made
        again only when the contact map or the vibration gains are replaced."""
        c, gains = self.contact, self.vibration_gains
        cached = self._coil_cache
        if cached is None or cached[0] is not c or cached[1] is not gains:
            peak = self.device.coil_peak_force_n
            constants = np.array([c.gain, c.max_force_n, c.retract_force_n, peak, self._coil_dt_s])
            limits = {
                side: [f.limiter.peak_force_n, f.limiter.continuous_force_n, f.limiter.budget_n2s]
                for side, f in self._fingers.items()
            }
            g = [[x.out_still, x.out_moving, x.in_still, x.in_moving] for x in gains]
            fingers = {  # rows in (index, thumb) order, for either side as the index
                True: np.array([limits["left"] + g[0], limits["right"] + g[1]]),
                False: np.array([limits["right"] + g[0], limits["left"] + g[1]]),
            }
            cached = self._coil_cache = (c, gains, constants, fingers)
        return cached[2], cached[3][index_is_left]

    def _render_finger(
        self,
        finger: _Finger,
        force_n: float,
        in_contact: bool,
        vibration: list[float],
        moving: bool,
        gains: VibrationGains,
    ) -> tuple[float, float]:
        """Fill ``finger.samples`` with the coil forces sent; return what was rendered."""
        contact_cmd = self.contact.force_n(force_n) if in_contact else -self.contact.retract_force_n
        pressed = in_contact and self.modes.contact
        base = contact_cmd if pressed else -self.contact.retract_force_n
        gain = gains.gain(pressed, moving)
        peak = self.device.coil_peak_force_n
        if self.modes.vibration:
            demands = [min(max(base + gain * v, -peak), peak) for v in vibration]
        else:
            demands = [min(max(base + 0.0, -peak), peak)] * len(vibration)
        finger.samples[:] = finger.limiter.step_all(demands, self._coil_dt_s)
        return contact_cmd, gain * vibration[-1]


def _three_samples(x: FloatArray) -> FloatArray:
    """A packet of other than three samples (dropped or merged packets): keep the newest three,
    zero-padding in front, so one tick always drives three coil samples."""
    if len(x) == SAMPLES_PER_TICK:
        return x
    out = np.zeros(SAMPLES_PER_TICK)
    tail = x[-SAMPLES_PER_TICK:]
    out[SAMPLES_PER_TICK - len(tail) :] = tail
    return out


__all__ = ["SAMPLES_PER_TICK", "HapticModes", "HapticOutput", "HapticRenderer", "RobotSensors"]
