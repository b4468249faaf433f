"""The wearable device's kinematics and actuator limits (dissertation 4.2.2, 5.2.2).

One revolute joint at the index MCP carries a geared DC motor (Maxon RE13 with a 275:1 GP13A
gearbox, 4400 encoder counts per revolution of the gearbox output, 0.363 N·m continuous output
torque). Rotation and aperture are converted with the length r = 0.056 m (4.3.1): aperture
``a = a0 + r·θ`` and fingertip force ``F = τ / r``. Two voice coils (BEI Kimco LA10-08-000A) press
platforms on the index and thumb pads with a force proportional to the current: 6.7 N for short
times, 2.7 N continuously; a negative current retracts the platform (4.2.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from teleoplab.errors import ConfigError


@dataclass(frozen=True)
class DeviceSpec:
    """Kinematics and limits of the wearable haptic gripper device (4.2.2).

    ``reflected_damping_n_s_per_m`` is the device's own viscous damping seen at the aperture
    (motor, gearbox and the finger straps). The dissertation gives no figure; 0 is the
    conservative choice for the sampled-loop stability check (:mod:`teleoplab.haptics.stability`).
    ``rotor_inertia_kg_m2`` (motor plus gearhead input, order of the Maxon RE 13 catalogue value;
    not in the dissertation) dominates the moving mass once reflected through the 275:1 gearbox.
    """

    radius_m: float = 0.056
    gear_ratio: float = 275.0
    counts_per_output_rev: int = 4400
    motor_continuous_torque_nm: float = 0.363
    coil_peak_force_n: float = 6.7
    coil_continuous_force_n: float = 2.7
    aperture_at_zero_count_m: float = 0.0
    max_aperture_m: float = 0.12
    reflected_damping_n_s_per_m: float = 0.0
    rotor_inertia_kg_m2: float = 5e-8

    def __post_init__(self) -> None:
        for name, value in (
            ("radius_m", self.radius_m),
            ("gear_ratio", self.gear_ratio),
            ("motor_continuous_torque_nm", self.motor_continuous_torque_nm),
            ("coil_peak_force_n", self.coil_peak_force_n),
            ("coil_continuous_force_n", self.coil_continuous_force_n),
            ("max_aperture_m", self.max_aperture_m),
        ):
            if not math.isfinite(value) or value <= 0:
                raise ConfigError(f"DeviceSpec.{name} must be finite and positive, got {value!r}")
        if self.counts_per_output_rev <= 0:
            raise ConfigError("DeviceSpec.counts_per_output_rev must be a positive integer")
        if self.coil_continuous_force_n > self.coil_peak_force_n:
            raise ConfigError("coil_continuous_force_n cannot exceed coil_peak_force_n")
        if self.rotor_inertia_kg_m2 <= 0:
            raise ConfigError("rotor_inertia_kg_m2 must be positive")
        if self.reflected_damping_n_s_per_m < 0:
            raise ConfigError("reflected_damping_n_s_per_m cannot be negative")

    @property
    def reflected_mass_kg(self) -> float:
        """Rotor inertia seen at the aperture, J·N²/r² (≈ 1.2 kg); the finger is excluded."""
        return self.rotor_inertia_kg_m2 * self.gear_ratio**2 / self.radius_m**2

    @property
    def rad_per_count(self) -> float:
        """Output-shaft angle of one encoder count (4400 counts per output revolution)."""
        return 2.0 * math.pi / self.counts_per_output_rev

    @property
    def aperture_per_count_m(self) -> float:
        """Aperture resolution: r·(2π/4400) ≈ 0.080 mm."""
        return self.radius_m * self.rad_per_count

    @property
    def max_fingertip_force_n(self) -> float:
        """Grip force at the continuous torque limit: 0.363 N·m / 0.056 m ≈ 6.48 N."""
        return self.motor_continuous_torque_nm / self.radius_m

    def aperture_m(self, counts: int) -> float:
        """Device aperture from encoder counts: a0 + r·θ (4.3.1)."""
        return self.aperture_at_zero_count_m + self.radius_m * counts * self.rad_per_count

    def counts(self, aperture_m: float) -> int:
        """Nearest encoder count of an aperture (inverse of :meth:`aperture_m`)."""
        return round((aperture_m - self.aperture_at_zero_count_m) / self.aperture_per_count_m)

    def torque_nm(self, force_n: float) -> float:
        """Output torque that produces ``force_n`` at the fingertips: τ = r·F."""
        return self.radius_m * force_n

    def force_n(self, torque_nm: float) -> float:
        """Fingertip grip force of an output torque: F = τ / r."""
        return torque_nm / self.radius_m


PAPER_DEVICE = DeviceSpec()
"""The device of chapters 4-5 with the dissertation's numbers."""

__all__ = ["PAPER_DEVICE", "DeviceSpec"]
