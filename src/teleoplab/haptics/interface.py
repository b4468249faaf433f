"""The renderer's public data: which modalities are on, what the robot reports each tick, and
what one tick sends and reports back (the contract in ``docs/DEVELOPING.md``).

Small slotted dataclasses, one of each per 1 kHz tick, SI units in every name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from itertools import product
from operator import attrgetter

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class HapticModes:
    """Which feedback modalities reach the operator (5.3: the 2³ conditions)."""

    grip: bool = True
    contact: bool = True
    vibration: bool = True

    @staticmethod
    def all_conditions() -> list[HapticModes]:
        """The eight conditions of 5.3, all-off first."""
        return [HapticModes(g, c, v) for g, c, v in product((False, True), repeat=3)]

    @property
    def label(self) -> str:
        on = [n for n, v in (("G", self.grip), ("C", self.contact), ("A", self.vibration)) if v]
        return "+".join(on) or "none"


@dataclass(slots=True)
class RobotSensors:
    """What the robot reports each 1 kHz tick (SI units).

    ``pressure_*_n``: the latest 22-cell array of each robot finger (N per cell; updated at
    24.4 Hz), stamped ``pressure_stamp_s`` (unchanged stamp = no new reading).
    ``accel_m_s2``: shape ``(3, 3)``, three 3 kHz samples (oldest first) × (x, y, z).
    ``index_is_left``: whether the robot's left finger is the operator's index (4.3.2; see
    :func:`~teleoplab.haptics.contact.index_finger_is_left`).
    """

    t_s: float
    pressure_left_n: FloatArray
    pressure_right_n: FloatArray
    pressure_stamp_s: float
    accel_m_s2: FloatArray
    aperture_m: float
    aperture_velocity_m_s: float
    effort_n: float = 0.0
    index_is_left: bool = True


@dataclass(slots=True)
class HapticOutput:
    """Commands actually sent this tick, what each modality would render, and internal state."""

    t_s: float
    # sent to the device and robot
    motor_torque_nm: float
    coil_index_n: float
    coil_thumb_n: float
    robot_setpoint_m: float
    robot_effort_n: float
    # rendered (computed even when the modality is off, 5.3.1)
    grip_torque_rendered_nm: float
    contact_index_rendered_n: float
    contact_thumb_rendered_n: float
    vibration_index_rendered_n: float
    vibration_thumb_rendered_n: float
    # state
    device_aperture_m: float
    device_velocity_m_s: float
    kp_n_per_m: float
    gain_high: bool
    grip_force_n: float
    pressure_index_n: float
    pressure_thumb_n: float
    contact_index: bool
    contact_thumb: bool
    gripper_moving: bool
    vibration_event: bool
    thermal_load_index: float
    thermal_load_thumb: float
    thermal_limiting_index: bool
    thermal_limiting_thumb: bool
    pressure_stale: bool
    encoder_fault: bool
    robot_fault: bool
    accel_bad_samples: int
    accel_saturated_samples: int
    grip_tank_j: float = math.nan  # energy tank of the gain-scheduled controller (else NaN)
    # 3 kHz samples of this tick
    coil_index_samples_n: FloatArray = field(default_factory=lambda: np.zeros(3))
    coil_thumb_samples_n: FloatArray = field(default_factory=lambda: np.zeros(3))
    vibration_m_s2: FloatArray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def scalar_fields(cls) -> list[str]:
        """Names of the per-tick scalar fields, in order (for a session-log stream)."""
        return [f.name for f in fields(cls) if not f.name.endswith(("_samples_n", "_m_s2"))]

    def scalars(self) -> list[float]:
        """The scalar fields as floats, in :meth:`scalar_fields` order."""
        # logged every 1 kHz tick: one cached attrgetter, not dataclasses.fields() per call
        return [float(v) for v in _scalar_getter(self)]

    def log_row(self) -> tuple[float | bool | int, ...]:
        """The scalar fields but ``t_s``, as they are (flags and counts not yet floats): the
        renderer stream's row, which the log converts to float64 as :meth:`scalars` would."""
        return _log_getter(self)


_scalar_getter = attrgetter(*HapticOutput.scalar_fields())
_log_getter = attrgetter(*HapticOutput.scalar_fields()[1:])


__all__ = ["HapticModes", "HapticOutput", "RobotSensors"]
