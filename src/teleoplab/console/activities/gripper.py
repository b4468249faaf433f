"""``gripper``: the person's pinch drives the simulated PR2 gripper; the renderer answers (5.2.2).

The runtime's afferent chain runs as in ``teleoplab run`` with the ``sim`` gripper (the MuJoCo
jaw around a block or a cup, its pressure arrays and wrist accelerometer) and the browser as
the haptic device (:mod:`teleoplab.console.haptic_device`): the ``aperture`` messages set the
device's encoder, the haptic renderer of chapter 4 computes grip force, contact and vibration
feedback and the robot gripper's PD, and what the device was sent streams back to the page:
``haptics`` messages (traces, every 5th 1 kHz tick) and ``vibration`` messages (the index
coil's 3 kHz samples, for Gamepad rumble or a voice-coil tactor on the audio out). While the
safety supervisor holds the device safe (e-stop, lost hand tracking) the sent torque is zero
and the coils are retracted, so the vibration is zeros. The arm follows the hand tracker
under the chosen mapping as in free teleoperation.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from typing import Any

import numpy as np

from teleoplab.console.activities._flow import Options
from teleoplab.console.activities.base import Activity, ActivityContext
from teleoplab.console.haptic_device import ApertureInput
from teleoplab.errors import ConfigError
from teleoplab.runtime.haptic_chain import MODALITIES

NAME = "gripper"
OPTIONS = ("modalities", "object", "haptics_hz")
TRACE_EVERY_TICKS = 5  # 1 kHz / 5 = 200 Hz trace samples: smooth to the eye, 1/5 the bytes
#: the renderer computes three coil samples per tick (3 kHz at 1 kHz, 4.3.3); all are sent
TRACE_FIELDS = (
    "motor_torque_nm",
    "coil_index_n",
    "coil_thumb_n",
    "grip_force_n",
    "pressure_index_n",
    "pressure_thumb_n",
    "device_aperture_m",
    "robot_aperture_m",
)


class GripperActivity(Activity):
    """See the module docstring; options: :data:`OPTIONS` and the base's."""

    name = NAME
    OPTIONS = (*Activity.OPTIONS, *OPTIONS)

    def __init__(self, options: dict[str, Any], context: ActivityContext) -> None:
        super().__init__(options, context)
        o = Options(NAME, options, self.OPTIONS)
        self.modalities = o.names("modalities", MODALITIES, MODALITIES)
        self.object = o.text("object", "block")
        if self.object not in ("block", "cup"):
            raise ConfigError(f"{NAME}: object must be 'block' or 'cup', got {self.object!r}")
        self.period_s = 1.0 / o.number("haptics_hz", 30.0, low=5.0, high=60.0)
        self.aperture = ApertureInput(1.0)  # open until the person says otherwise
        self._outbox: deque[dict[str, Any]] = deque()
        self._trace: dict[str, list[float]] = {f: [] for f in TRACE_FIELDS}
        self._vibration: list[float] = []
        self._ticks = 0
        self._next_send_s = self.period_s
        self._state: dict[str, Any] = {"aperture": 1.0, "grip_force_n": 0.0, "contact": False}

    # -- the Activity contract ------------------------------------------------------------------
    def session_config(self) -> Any:
        import teleoplab.console.haptic_device  # noqa: F401  (registers haptic.console)

        base = super().session_config()
        return dataclasses.replace(
            base,
            gripper="sim",
            haptic="console",
            modalities=self.modalities,
            options={
                **base.options,
                "gripper": {"object_name": self.object},
                "haptic": {"aperture": self.aperture},
            },
            metadata={**base.metadata, "object": self.object, "modalities": list(self.modalities)},
        )

    def handle(self, msg: dict[str, Any]) -> None:
        if msg.get("type") == "aperture":
            self.aperture.set(msg["value"], msg["seq"])
        super().handle(msg)

    def state(self) -> dict[str, Any]:
        return dict(self._state)

    def messages(self) -> list[dict[str, Any]]:
        """``haptics`` and ``vibration`` messages since the last call (runtime thread); the
        runner sends them as they are (docs/console-protocol.md)."""
        out = []
        while self._outbox:
            out.append(self._outbox.popleft())
        return out

    def on_tick(self, runtime: Any, t_s: float) -> None:
        chain, device = runtime.haptics, runtime.devices.haptic
        out = chain.last_output if chain is not None else None
        if out is None:
            return
        sent = device.last_command
        safe = sent == chain.safe_command
        self._vibration.extend((0.0, 0.0, 0.0) if safe else out.coil_index_samples_n)
        if self._ticks % TRACE_EVERY_TICKS == 0:
            self._sample(runtime, t_s, out, sent)
        self._ticks += 1
        if t_s >= self._next_send_s:
            self._next_send_s = t_s + self.period_s
            self._send(t_s, safe, runtime.period_s)
            self._state = {
                "aperture": round(device.value, 4),
                "grip_force_n": round(float(out.grip_force_n), 4),
                "contact": bool(out.contact_index or out.contact_thumb),
                "haptics_safe": safe,
            }

    # -- the pieces -----------------------------------------------------------------------------
    def _sample(self, runtime: Any, t_s: float, out: Any, sent: Any) -> None:
        grip = runtime.devices.gripper.read(t_s)
        values = (sent.torque_nm, sent.index_n, sent.thumb_n, out.grip_force_n,
                  out.pressure_index_n, out.pressure_thumb_n, out.device_aperture_m,
                  grip.aperture_m)  # fmt: skip
        for name, value in zip(TRACE_FIELDS, values, strict=True):
            self._trace[name].append(round(float(value), 6))

    def _send(self, t_s: float, safe: bool, period_s: float) -> None:
        trace, self._trace = self._trace, {f: [] for f in TRACE_FIELDS}
        rate = 1.0 / (period_s * TRACE_EVERY_TICKS)
        self._outbox.append({"type": "haptics", "t_s": t_s, "rate_hz": rate, "safe": safe, **trace})
        samples = np.round(np.asarray(self._vibration), 5).tolist()
        self._vibration = []
        self._outbox.append(
            {"type": "vibration", "t_s": t_s, "rate_hz": 3.0 / period_s, "samples": samples}
        )


__all__ = ["TRACE_FIELDS", "GripperActivity"]
