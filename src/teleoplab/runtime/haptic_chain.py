"""The haptic (afferent) chain at 1 kHz: gripper sensors + device encoder -> commands.

One :class:`teleoplab.haptics.HapticRenderer` tick (grip force, contact/pressure and
vibrotactile feedback, and the PR2 gripper's PD toward the operator's aperture; 4.3, 5.2.2).
When the safety supervisor asks for the safe state, the device gets zero motor torque and
retracted platforms whatever was rendered; the gripper keeps following the operator.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from teleoplab.errors import ConfigError
from teleoplab.runtime.devices import (
    DeviceState,
    GripperCommand,
    GripperState,
    HapticCommand,
    safe_haptic_command,
)

if TYPE_CHECKING:
    from teleoplab.haptics import HapticOutput, HapticRenderer

MODALITIES = ("grip", "contact", "accel")


def parse_modalities(text: str | Iterable[str]) -> frozenset[str]:
    """``"grip,contact"`` -> ``{"grip", "contact"}``; ``""`` or ``"none"`` -> no feedback."""
    names = [n.strip() for n in text.split(",")] if isinstance(text, str) else list(text)
    chosen = frozenset(n for n in names if n and n != "none")
    unknown = chosen - set(MODALITIES)
    if unknown:
        raise ConfigError(f"unknown haptic modalities {sorted(unknown)}; choose from {MODALITIES}")
    return chosen


class HapticChain:
    """``modalities``: any of grip, contact, accel (the 2³ conditions of 5.3).
    ``index_is_left``: the robot's left finger is the operator's index (4.3.2)."""

    def __init__(
        self,
        modalities: Iterable[str] | str = MODALITIES,
        *,
        renderer: HapticRenderer | None = None,
        index_is_left: bool = True,
        period_s: float = 1e-3,
    ) -> None:
        from teleoplab.haptics import HapticModes, HapticRenderer, RobotSensors

        self.modalities = parse_modalities(modalities)
        modes = HapticModes(
            grip="grip" in self.modalities,
            contact="contact" in self.modalities,
            vibration="accel" in self.modalities,
        )
        self.renderer = renderer or HapticRenderer(modes=modes, rate_hz=1.0 / period_s)
        self.renderer.set_modes(modes)
        self.index_is_left = index_is_left
        self.safe_command = safe_haptic_command(self.renderer.contact.retract_force_n)
        self.last_output: HapticOutput | None = None
        self._sensors = RobotSensors  # bound once: an import statement per tick costs µs

    def step(
        self, t_s: float, device: DeviceState, gripper: GripperState, safe: bool
    ) -> tuple[HapticCommand, GripperCommand]:
        sensors = self._sensors(
            t_s,
            gripper.pressure_left_n,
            gripper.pressure_right_n,
            gripper.pressure_stamp_s,
            gripper.accel_m_s2,
            gripper.aperture_m,
            gripper.velocity_m_s,
            gripper.effort_n,
            self.index_is_left,
        )
        out = self.last_output = self.renderer.step(sensors, device.encoder_counts)
        grip = GripperCommand(out.robot_setpoint_m, out.robot_effort_n)
        if safe:
            return self.safe_command, grip
        return HapticCommand(out.motor_torque_nm, out.coil_thumb_n, out.coil_index_n), grip


__all__ = ["MODALITIES", "HapticChain", "parse_modalities"]
