"""The wearable haptic gripper over USB serial (docs/device-protocol.md): the wire protocol
(:mod:`.protocol`), the device's own logic as its firmware runs it (:mod:`.firmware`), and a
device emulator on a pseudo-terminal with the MuJoCo device model behind it (:mod:`.emulator`).
The host side is the ``serial`` haptic backend (:mod:`teleoplab.runtime.backends.serial_device`).
"""
