"""Actuator limits shared by a simulated device and the replay of a session recorded with it,
so the replay returns the same "actually sent" commands as the original run.

The values are those of the MuJoCo models the ``sim`` backends drive (``teleoplab.sim.mjcf``,
``teleoplab.sim.device``; a test checks they agree); they are repeated here so that a replay
needs no MuJoCo.
"""

from __future__ import annotations

from teleoplab.runtime.devices import GripperCommand, HapticCommand
from teleoplab.runtime.serial_link.protocol import (
    from_wire_force,
    from_wire_torque,
    to_wire_force,
    to_wire_torque,
)

DEVICE_TORQUE_NM = 0.363  # continuous motor torque at the output (4.2.2)
COIL_PEAK_N = 6.7  # voice-coil force for short times (4.2.2)
GRIPPER_MAX_APERTURE_M = 0.09  # PR2 parallel jaw fully open
GRIPPER_STALL_FORCE_N = 30.0  # PR2 jaw motor's stall force per finger (sim.mjcf.STALL_FORCE_N)


def _clip(value: float, bound: float) -> float:
    return min(max(value, -bound), bound)


def clip_haptic(cmd: HapticCommand) -> HapticCommand:
    return HapticCommand(
        _clip(cmd.torque_nm, DEVICE_TORQUE_NM),
        _clip(cmd.thumb_n, COIL_PEAK_N),
        _clip(cmd.index_n, COIL_PEAK_N),
    )


def quantised(cmd: HapticCommand) -> HapticCommand:
    """A haptic command as the serial wire carries it (10⁻⁴ N·m, 1 mN;
    docs/device-protocol.md): what the ``serial`` device sends, and its replay returns."""
    return HapticCommand(
        from_wire_torque(to_wire_torque(cmd.torque_nm)),
        from_wire_force(to_wire_force(cmd.thumb_n)),
        from_wire_force(to_wire_force(cmd.index_n)),
    )


def clip_gripper(cmd: GripperCommand) -> GripperCommand:
    """The set point within the jaw's travel, the effort within the motor's stall force (the
    renderer's PD may ask for more, 4.3.1)."""
    return GripperCommand(
        min(max(cmd.setpoint_m, 0.0), GRIPPER_MAX_APERTURE_M),
        _clip(cmd.effort_n, GRIPPER_STALL_FORCE_N),
    )


__all__ = [
    "COIL_PEAK_N",
    "DEVICE_TORQUE_NM",
    "GRIPPER_MAX_APERTURE_M",
    "GRIPPER_STALL_FORCE_N",
    "clip_gripper",
    "clip_haptic",
    "quantised",
]
