"""The browser as the wearable haptic device: backend ``haptic.console`` (docs/console-protocol.md).

The device of 4.2.2 senses the operator's pinch with its encoder and acts on it with a motor
and two voice coils. In the console the pinch is the scroll wheel or the aperture slider (the
``aperture`` message, 0..1, 1 = fully open), so :meth:`ConsoleHapticDevice.read` reports the
encoder count that aperture would give on the paper's device (``PAPER_DEVICE.counts``), and the
renderer's commands are shown rather than felt: motor torque and coil forces go to the page's
traces, the vibrotactile signal to Gamepad rumble or the audio out (the gripper activity sends
them). There is no motor on a scroll wheel, so nothing pushes back on the person's "fingers";
the torque the device would apply is what the trace shows.

Thread hand-off: the server thread stores the newest ``(value, seq)`` as one tuple (an atomic
reference swap); the runtime thread reads it once per tick and records ``consumed_seq``, the
highest ``seq`` it applied (the console's ``ack_seq``).
"""

from __future__ import annotations

import math

from teleoplab.errors import InputError
from teleoplab.haptics.device import PAPER_DEVICE, DeviceSpec
from teleoplab.haptics.robot_gripper import PR2_MAX_APERTURE_M
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.limits import clip_haptic
from teleoplab.runtime.devices import DeviceState, HapticCommand, HapticDevice, safe_haptic_command
from teleoplab.runtime.registry import BackendContext, register_backend

#: the span the 0..1 aperture value covers: the PR2 gripper's full opening (4.2.1)
APERTURE_SPAN_M = PR2_MAX_APERTURE_M


class ApertureInput:
    """The person's aperture from the page: the newest ``(value 0..1, seq)``."""

    def __init__(self, value: float = 1.0) -> None:
        self._latest: tuple[float, int] = (self._check(value), -1)

    @staticmethod
    def _check(value: float) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise InputError(f"aperture value must be a number, got {value!r}")
        if not 0.0 <= value <= 1.0:
            raise InputError(f"aperture value must be in 0..1, got {value}")
        return float(value)

    def set(self, value: float, seq: int) -> None:
        """Server thread: a new value (an older ``seq`` than the newest is ignored)."""
        if int(seq) >= self._latest[1]:
            self._latest = (self._check(value), int(seq))

    def latest(self) -> tuple[float, int]:
        return self._latest


class ConsoleHapticDevice(HapticDevice):
    """See the module docstring. ``aperture``: the input the activity feeds (a fresh one, held
    fully open, if none); ``span_m``: the aperture of value 1; ``device``: whose encoder."""

    SPEC = BackendSpec(
        "the browser as the wearable device: the page's aperture (scroll wheel, slider) read "
        "as the encoder; the commands shown, not felt",
        options=(
            Option("aperture", ApertureInput, None, "the page's aperture (a fresh one: open)"),
            Option("span_m", float, APERTURE_SPAN_M, "the aperture of value 1", "m", gt=0.0),
            Option("device", DeviceSpec, PAPER_DEVICE, "the device whose encoder is reported"),
        ),
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        aperture: ApertureInput | None = None,
        span_m: float = APERTURE_SPAN_M,
        device: DeviceSpec = PAPER_DEVICE,
    ) -> None:
        super().__init__()
        if not 0.0 < span_m <= device.max_aperture_m:
            raise InputError(f"span_m must be in (0, {device.max_aperture_m}] m, got {span_m}")
        self.input = aperture if aperture is not None else ApertureInput()
        self.span_m = float(span_m)
        self.device = device
        self.consumed_seq = -1
        self.value = self.input.latest()[0]
        self.last_command: HapticCommand = safe_haptic_command()

    def aperture_m(self) -> float:
        return self.value * self.span_m

    def read(self, now_s: float) -> DeviceState:
        self.value, seq = self.input.latest()
        self.consumed_seq = max(self.consumed_seq, seq)
        return DeviceState(now_s, self.device.counts(self.aperture_m()))

    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        self._require_connected()
        self.last_command = clip_haptic(cmd)  # the paper device's torque and coil limits
        return self.last_command

    def _close(self) -> None:
        self.last_command = safe_haptic_command()


register_backend("haptic", "console", ConsoleHapticDevice)

__all__ = ["APERTURE_SPAN_M", "ApertureInput", "ConsoleHapticDevice"]
