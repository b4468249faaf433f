"""The typed readings and commands that pass between the runtime and its devices.

Frozen, slotted dataclasses: one per reading (``read(now_s)`` returns it, ``t_s`` on the
session clock, ``valid`` the device's own flag) and one per command (``command(cmd, now_s)``
takes it and returns what was actually sent). Shoulder frame (the Cartesian arm: the table
frame), SI units throughout (docs/DEVELOPING.md). Re-exported by
:mod:`teleoplab.runtime.devices`.
"""

from __future__ import annotations

from dataclasses import dataclass

from teleoplab.validation import FloatArray


@dataclass(frozen=True, slots=True)
class HandSample:
    """One hand-tracker sample: the operator's hand in the human shoulder frame [m] (or, for
    a Cartesian arm's 3-D trackers, in the table frame with ``z_m`` up)."""

    t_s: float  # when it was measured (session clock)
    x_m: float
    y_m: float
    valid: bool = True  # the tracker's own flag (marker occluded, stream gap...)
    z_m: float = 0.0
    # the hand's orientation in the same frame as a unit quaternion, scalar first (w, x, y, z:
    # MuJoCo's convention); None for a position-only tracker (issue 17)
    quat_wxyz: tuple[float, float, float, float] | None = None


@dataclass(frozen=True, slots=True)
class ArmState:
    """The robot arm as measured: joint angles [rad] and hand position [m]."""

    t_s: float
    q0_rad: float
    q1_rad: float
    x_m: float
    y_m: float
    valid: bool = True


@dataclass(frozen=True, slots=True)
class JointCommand:
    """Joint-position targets for the arm's PD [rad]."""

    q0_rad: float
    q1_rad: float


@dataclass(frozen=True, slots=True)
class CartesianState:
    """A Cartesian arm's hand as measured, table frame [m]."""

    t_s: float
    x_m: float
    y_m: float
    z_m: float
    valid: bool = True


@dataclass(frozen=True, slots=True)
class CartesianCommand:
    """A Cartesian arm's hand position target for its position servo, table frame [m]; an
    arm under pose control (``pr2-arm``) also takes the hand's orientation, a unit quaternion
    scalar first in the same frame (None: keep the present orientation target)."""

    x_m: float
    y_m: float
    z_m: float
    quat_wxyz: tuple[float, float, float, float] | None = None


@dataclass(frozen=True, slots=True)
class GripperState:
    """The robot gripper and its sensors (4.2.1), as :class:`teleoplab.haptics.RobotSensors`
    needs them: the latest 22-cell frame of each fingertip array [N per cell] with the time it
    was measured (24.4 Hz; an unchanged stamp means no new frame), the wrist accelerometer's
    three 3 kHz samples of this tick ``(3, 3)`` [m/s^2], aperture [m], its rate [m/s] and the
    jaw effort [N]."""

    t_s: float
    aperture_m: float
    velocity_m_s: float
    pressure_left_n: FloatArray
    pressure_right_n: FloatArray
    pressure_stamp_s: float
    accel_m_s2: FloatArray
    effort_n: float = 0.0
    valid: bool = True


@dataclass(frozen=True, slots=True)
class GripperCommand:
    """Aperture set point [m] and jaw effort [N] (the PR2 gripper PD's output, 4.3.1)."""

    setpoint_m: float
    effort_n: float


@dataclass(frozen=True, slots=True)
class DeviceState:
    """The wearable haptic device as measured: its encoder count (4400 per revolution)."""

    t_s: float
    encoder_counts: int
    valid: bool = True


@dataclass(frozen=True, slots=True)
class HapticCommand:
    """Motor torque [N m] and the two voice-coil forces [N]; a negative force retracts."""

    torque_nm: float
    thumb_n: float
    index_n: float


def safe_haptic_command(retract_force_n: float = 1.0) -> HapticCommand:
    """The device's safe state: motor torque zero, both platforms retracted."""
    return HapticCommand(0.0, -retract_force_n, -retract_force_n)


__all__ = [
    "ArmState",
    "CartesianCommand",
    "CartesianState",
    "DeviceState",
    "GripperCommand",
    "GripperState",
    "HandSample",
    "HapticCommand",
    "JointCommand",
    "safe_haptic_command",
]
