"""``serial`` haptic device: the wearable gripper of §4.2.2 on USB serial (docs/device-protocol.md).

A microcontroller (firmware/, a Teensy 4) runs the device's low-level loop; this backend is
the host end: it opens the port and shakes hands (:class:`~teleoplab.runtime.serial_link.link.
SerialLink`; a device of another protocol version is refused at connect), sends one COMMAND
per tick (torque and coil forces clipped to §4.2.2's limits and quantised to the wire's units:
what it returns is what went out) and reads the newest STATE the reader thread received,
stamped with its arrival on the session clock.

Holding safe: while the link is not healthy the backend sends the safe command (no torque,
platforms retracted) whatever the renderer asked, reads are flagged invalid, and
:attr:`SerialHapticDevice.fault` says why (the loop logs each change as an event). Not
healthy is: the port failed (unplugged), no in-order STATE with a good CRC for
``stale_after_s`` (CRC errors, stale or out-of-order frames, a silent device), a fault bit in
the STATE, or the device no longer armed (it restarted). The device's own watchdog retracts
and stops the motor when this host falls silent (``watchdog_ms``).
"""

from __future__ import annotations

import logging
import time

from teleoplab.errors import DeviceError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.limits import clip_haptic, quantised
from teleoplab.runtime.clock import Clock
from teleoplab.runtime.devices import DeviceState, HapticCommand, HapticDevice, safe_haptic_command
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.serial_link.link import SerialLink
from teleoplab.runtime.serial_link.protocol import (
    FAULT_MASK,
    RETRACT_FORCE_N,
    WATCHDOG_MAX_MS,
    Command,
    Release,
    Status,
    to_wire_force,
    to_wire_torque,
)

log = logging.getLogger(__name__)


class SerialHapticDevice(HapticDevice):
    """See the module docstring."""

    SPEC = BackendSpec(
        "the wearable haptic device (4.2.2) on USB serial: a microcontroller running "
        "firmware/ (docs/device-protocol.md), or its emulator: teleoplab device emulate",
        options=(
            Option("port", str, None, "the serial port (e.g. /dev/ttyACM0, /dev/pts/3)"),
            Option("baud", int, 2_000_000, "line rate (USB CDC ignores it)", "bit/s", gt=0),
            Option(
                "watchdog_ms",
                int,
                20,
                "the device goes safe when no command arrives for this long",
                "ms",
                ge=1,
                le=WATCHDOG_MAX_MS,
            ),
            Option(
                "stale_after_s",
                float,
                0.05,
                "hold safe when no good state arrived for this long",
                "s",
                gt=0.0,
                le=1.0,
            ),
            Option("handshake_timeout_s", float, 1.0, "wait this long for the device", "s", gt=0.0),
        ),
        clock="wall",
        needs=("serial_device",),
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        port: str | None = None,
        baud: int = 2_000_000,
        watchdog_ms: int = 20,
        stale_after_s: float = 0.05,
        handshake_timeout_s: float = 1.0,
    ) -> None:
        super().__init__()
        self.port, self.baud = port, baud
        self.watchdog_ms, self.stale_after_s = watchdog_ms, stale_after_s
        self.handshake_timeout_s = handshake_timeout_s
        self.link: SerialLink | None = None
        self._origin: float | None = None
        self._fault: str | None = None
        self._fault_kind: str | None = None
        self._safe = safe_haptic_command(RETRACT_FORCE_N)
        self._rx_since = 0.0  # perf_counter of the handshake: the first state is due after it
        self.last_command = self._safe

    @property
    def fault(self) -> str | None:
        return self._fault

    def _open(self) -> None:
        if not self.port:
            raise DeviceError(
                "the serial haptic device needs its port: --port PORT or -o haptic.port=PORT "
                "(`teleoplab device emulate` prints one)"
            )
        self.link = SerialLink(
            self.port, baud=self.baud, handshake_timeout_s=self.handshake_timeout_s
        )
        self._rx_since = time.perf_counter()
        self._fault = self._fault_kind = None

    def _close(self) -> None:
        link, self.link = self.link, None
        self.last_command = self._safe
        if link is not None:
            link.send(self._command_frame(self._safe))
            link.send(Release())
            link.close()

    def on_start(self, clock: Clock) -> None:
        self._origin = clock.origin

    # -- the tick -----------------------------------------------------------------------------
    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        link = self.link
        assert link is not None
        latest = link.latest
        self._set_fault(self._health(link, time.perf_counter()))
        if latest is None:
            return DeviceState(now_s, 0, False)
        state, arrived = latest
        t_s = arrived - self._origin if self._origin is not None else now_s
        return DeviceState(min(t_s, now_s), state.encoder_counts, self._fault is None)

    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        self._require_connected()
        link = self.link
        assert link is not None
        self._set_fault(self._health(link, time.perf_counter()))
        sent = self._safe if self._fault is not None else quantised(clip_haptic(cmd))
        link.send(self._command_frame(sent))
        self.last_command = sent
        return sent

    def _command_frame(self, cmd: HapticCommand) -> Command:
        return Command(
            to_wire_torque(cmd.torque_nm),
            to_wire_force(cmd.thumb_n),
            to_wire_force(cmd.index_n),
            self.watchdog_ms,
        )

    # -- health -------------------------------------------------------------------------------
    def _health(self, link: SerialLink, now: float) -> tuple[str, str] | None:
        """``(kind, message)`` of why the device must be held safe now, or None."""
        where = f"the serial haptic device on {self.port}"
        if link.lost is not None:
            return "lost", f"{where} stopped answering ({link.lost}): unplugged?"
        latest = link.latest
        last_rx = latest[1] if latest is not None else self._rx_since
        if now - last_rx > self.stale_after_s:
            return "stale", (
                f"{where} sent no good state for over {1e3 * self.stale_after_s:.0f} ms "
                f"({link.parser.crc_errors} CRC errors, {link.out_of_order} out-of-order "
                "frames so far)"
            )
        if latest is None:
            return None
        status = Status(latest[0].status)
        if status & FAULT_MASK:
            names = ", ".join(f.name or "" for f in Status if f & FAULT_MASK & status)
            return "fault", f"{where} reports a fault: {names} (latched until it reconnects)"
        if not status & Status.ARMED:
            return "disarmed", f"{where} is not armed (it restarted or refused the handshake)"
        return None

    def _set_fault(self, health: tuple[str, str] | None) -> None:
        kind = health[0] if health is not None else None
        if kind == self._fault_kind:
            return
        self._fault_kind = kind
        self._fault = health[1] if health is not None else None
        if health is None:
            log.warning("the serial haptic device on %s is healthy again", self.port)
        else:
            log.warning("%s; holding the device safe", health[1])


__all__ = ["SerialHapticDevice"]
