"""Haptic rendering for the wearable gripper device (dissertation chapter 4, 5.2.2, 6.2).

Pure numpy/scipy real-time objects with no I/O, so the same objects run in a simulation, a
1 kHz loop, a replay and a test:

- :mod:`~teleoplab.haptics.device`: kinematics and actuator limits of the device.
- :mod:`~teleoplab.haptics.grip`, :mod:`~teleoplab.haptics.grip_scheduled`: grip-force feedback
  (gain switching; gain scheduling with an energy tank), checked by
  :mod:`~teleoplab.haptics.stability`; :mod:`~teleoplab.haptics.robot_gripper`: the PR2 side.
- :mod:`~teleoplab.haptics.pressure`, :mod:`~teleoplab.haptics.contact`,
  :mod:`~teleoplab.haptics.thermal`: contact and pressure feedback and the coil's I²t limit;
  :mod:`~teleoplab.haptics.coils`: both coils' rendering from them.
- :mod:`~teleoplab.haptics.vibrotactile` (with :mod:`~teleoplab.haptics.reduce`,
  :mod:`~teleoplab.haptics.bandpass`, :mod:`~teleoplab.haptics.subband`,
  :mod:`~teleoplab.haptics.frame_subtraction`): acceleration feedback.
- :mod:`~teleoplab.haptics.renderer`: one call per 1 kHz tick composing all three (or the
  tick's closed-loop half every tick and the coils for a block of ticks), with its inputs and
  outputs in :mod:`~teleoplab.haptics.interface`.

The recursions from one sample or packet to the next (the coils' heat budget, the sub-band
gains, the usual accelerometer packet) are compiled with numba, one implementation each,
defined next to the object that runs them and shared by the per-tick and the block paths.
"""

from __future__ import annotations

from teleoplab.haptics.bandpass import StreamingBandpass, design_bandpass
from teleoplab.haptics.contact import CHAPTER4_CONTACT, ContactPressureMap, index_finger_is_left
from teleoplab.haptics.device import PAPER_DEVICE, DeviceSpec
from teleoplab.haptics.encoder import DeviceEncoder
from teleoplab.haptics.frame_subtraction import FrameSpectralSubtractor
from teleoplab.haptics.grip import GainSwitchingGripController, GripCommand, GripState
from teleoplab.haptics.grip_scheduled import GainScheduledGripController
from teleoplab.haptics.interface import HapticModes, HapticOutput, RobotSensors
from teleoplab.haptics.pressure import PadForceProcessor
from teleoplab.haptics.reduce import AxisReducer
from teleoplab.haptics.renderer import ControlTick, HapticRenderer
from teleoplab.haptics.robot_gripper import RobotGripperCommand, RobotGripperPD
from teleoplab.haptics.stability import check_device_gains, max_stable_kp_n_per_m
from teleoplab.haptics.subband import SubbandSpectralSubtractor
from teleoplab.haptics.thermal import CoilThermalLimiter
from teleoplab.haptics.vibrotactile import VibrationBlock, VibrationGains, VibrotactilePipeline

__all__ = [
    "CHAPTER4_CONTACT",
    "PAPER_DEVICE",
    "AxisReducer",
    "CoilThermalLimiter",
    "ContactPressureMap",
    "ControlTick",
    "DeviceEncoder",
    "DeviceSpec",
    "FrameSpectralSubtractor",
    "GainScheduledGripController",
    "GainSwitchingGripController",
    "GripCommand",
    "GripState",
    "HapticModes",
    "HapticOutput",
    "HapticRenderer",
    "PadForceProcessor",
    "RobotGripperCommand",
    "RobotGripperPD",
    "RobotSensors",
    "StreamingBandpass",
    "SubbandSpectralSubtractor",
    "VibrationBlock",
    "VibrationGains",
    "VibrotactilePipeline",
    "check_device_gains",
    "design_bandpass",
    "index_finger_is_left",
    "max_stable_kp_n_per_m",
]
