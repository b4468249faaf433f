"""Grip-force feedback: the device side of the position-position gripper loop (4.3.1, 5.2.2).

A PD drives the device (the operator's pinch) toward the robot's aperture through the device
kinematics: ``F = kp·(a_robot − a_device) + kd·(v_robot − v_device)``, ``τ = r·F`` clipped at the
motor's continuous torque. Positive torque opens the operator's hand. Position-position control
with a fixed ``kp`` is either too stiff in free space or too soft on an object, so the
proportional gain switches (Ni & Wang 2002, the dissertation's [68]):

- low → high when the summed fingertip force rises above ``close_above_n`` (2 N) while the
  operator is not opening the device;
- high → low when the force falls below ``open_below_n`` (7 N) while the operator opens the
  device (read from the encoder, 4.3.1), or when the force is gone entirely (< ``close_above_n``).

The derivative gain is constant (5.2.2). With the modality off both gains are zero (5.3) but the
command that would have been sent is still computed and returned.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

from teleoplab.errors import ConfigError
from teleoplab.haptics.device import PAPER_DEVICE, DeviceSpec
from teleoplab.haptics.stability import check_device_gains


@dataclass(slots=True)
class GripState:
    """Measured state the device loop reacts to (SI units, aperture space)."""

    device_aperture_m: float = 0.0
    device_velocity_m_s: float = 0.0
    robot_aperture_m: float = 0.0
    robot_velocity_m_s: float = 0.0
    grip_force_n: float = 0.0


@dataclass(slots=True)
class GripCommand:
    """The motor command actually sent, and what would have been rendered."""

    torque_nm: float
    rendered_torque_nm: float
    force_n: float
    kp_n_per_m: float
    gain_high: bool
    saturated: bool


def velocity_filter_alpha(cutoff_hz: float, rate_hz: float) -> float:
    """Smoothing factor of the encoder's first-order velocity low-pass."""
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz / rate_hz)


class DeviceGripController(ABC):
    """Shared PD, torque clipping and on/off for the device loop; subclasses choose ``kp``.

    ``velocity_cutoff_hz`` is the encoder velocity filter the loop runs with (the renderer
    builds its :class:`~teleoplab.haptics.encoder.DeviceEncoder` with it); the stability check
    includes it, because filtering the derivative erodes the damping the gains rely on.
    """

    #: the energy tank's level (J) for a controller that keeps one, else NaN
    tank_j: float = math.nan

    def __init__(
        self,
        kd: float,
        *,
        device: DeviceSpec = PAPER_DEVICE,
        rate_hz: float = 1000.0,
        delay_samples: int = 0,
        velocity_cutoff_hz: float = 20.0,
    ) -> None:
        if rate_hz <= 0 or velocity_cutoff_hz <= 0:
            raise ConfigError(f"rate_hz and velocity_cutoff_hz must be positive, got {rate_hz}")
        self.velocity_cutoff_hz = float(velocity_cutoff_hz)
        self.kd = float(kd)
        self.device = device
        self.rate_hz = float(rate_hz)
        self.delay_samples = int(delay_samples)
        self.enabled = True
        self._tau_max = device.motor_continuous_torque_nm

    def _check(self, kp: float, name: str) -> None:
        check_device_gains(
            kp,
            self.kd,
            1.0 / self.rate_hz,
            mass_kg=self.device.reflected_mass_kg,
            damping_n_s_per_m=self.device.reflected_damping_n_s_per_m,
            delay_samples=self.delay_samples,
            velocity_alpha=velocity_filter_alpha(self.velocity_cutoff_hz, self.rate_hz),
            name=name,
        )

    @abstractmethod
    def reset(self) -> None:
        """Forget the controller's state before a new session."""

    @abstractmethod
    def _choose_kp(self, state: GripState, dt_s: float) -> tuple[float, bool]:
        """The proportional gain for this tick and whether it counts as "high"."""

    def step(self, state: GripState, dt_s: float) -> GripCommand:
        """One device-loop tick; returns the torque sent after the limit (0 when off)."""
        kp, high = self._choose_kp(state, dt_s)
        return self._pd(state, kp, high)

    def _pd(self, state: GripState, kp: float, high: bool) -> GripCommand:
        """The PD force at gain ``kp``, as a torque clipped at the motor limit (0 sent when off)."""
        force = kp * (state.robot_aperture_m - state.device_aperture_m) + self.kd * (
            state.robot_velocity_m_s - state.device_velocity_m_s
        )
        demanded = self.device.radius_m * force
        tau = min(max(demanded, -self._tau_max), self._tau_max)
        sent = tau if self.enabled else 0.0
        return GripCommand(sent, tau, tau / self.device.radius_m, kp, high, tau != demanded)


class GainSwitchingGripController(DeviceGripController):
    """Gain-switching position-position PD for the device (5.2.2; Ni & Wang 2002).

    Gains are in aperture units (N/m, N·s/m). ``opening_above_m_s`` is the encoder-velocity
    dead band that separates opening from holding still. Every gain is checked against the
    sampled-loop stability bound at construction
    (:func:`~teleoplab.haptics.stability.check_device_gains`).
    """

    def __init__(
        self,
        kp_low: float = 60.0,
        kp_high: float = 650.0,
        kd: float = 20.0,
        close_above_n: float = 2.0,
        open_below_n: float = 7.0,
        *,
        opening_above_m_s: float = 0.005,
        device: DeviceSpec = PAPER_DEVICE,
        rate_hz: float = 1000.0,
        delay_samples: int = 0,
        velocity_cutoff_hz: float = 20.0,
    ) -> None:
        super().__init__(
            kd,
            device=device,
            rate_hz=rate_hz,
            delay_samples=delay_samples,
            velocity_cutoff_hz=velocity_cutoff_hz,
        )
        if not 0 <= kp_low <= kp_high:
            raise ConfigError(f"need 0 <= kp_low <= kp_high, got {kp_low}, {kp_high}")
        if close_above_n < 0 or open_below_n < 0:
            raise ConfigError("force thresholds must be non-negative")
        self._check(kp_low, "kp_low")
        self._check(kp_high, "kp_high")
        self.kp_low = float(kp_low)
        self.kp_high = float(kp_high)
        self.close_above_n = float(close_above_n)
        self.open_below_n = float(open_below_n)
        self.opening_above_m_s = float(opening_above_m_s)
        self.gain_high = False

    def reset(self) -> None:
        self.gain_high = False

    def update_gain_state(self, grip_force_n: float, device_velocity_m_s: float) -> bool:
        """Advance the switching state machine; return whether the high gain is on."""
        opening = device_velocity_m_s > self.opening_above_m_s
        if not self.gain_high:
            if grip_force_n > self.close_above_n and not opening:
                self.gain_high = True
        elif (opening and grip_force_n < self.open_below_n) or grip_force_n < self.close_above_n:
            self.gain_high = False
        return self.gain_high

    def _choose_kp(self, state: GripState, dt_s: float) -> tuple[float, bool]:
        high = self.update_gain_state(state.grip_force_n, state.device_velocity_m_s)
        return (self.kp_high if high else self.kp_low), high


__all__ = ["DeviceGripController", "GainSwitchingGripController", "GripCommand", "GripState"]
