"""A device emulator on a pseudo-terminal: the firmware's logic (:mod:`.firmware`) in front of
the MuJoCo device model, speaking the exact bytes of docs/device-protocol.md.

:class:`DeviceEmulator` opens a pty (``os.openpty``), puts its terminal end in raw mode and
serves it from a thread: frames in are handed to :class:`~.firmware.DeviceFirmware`, each
command is answered at once with a STATE, and every 1 ms tick without one a STATE goes out
anyway while a host is in session (the heartbeat that carries the watchdog bit). Behind the
firmware is the wearable device of §4.2.2 on a simulated wearer: the MuJoCo plant of
:class:`teleoplab.sim.device.DevicePlant` in the grasp station's scene, the wearer pinching on
the :class:`~teleoplab.runtime.backends.sim_grasp.PinchCycle` the ``sim`` device uses, stepped
to the emulator's wall time. ``port`` is the path to open (``/dev/pts/N``).

Faults for drills and tests: :meth:`unplug` (the port hangs up), :meth:`corrupt` (the next
frames go out with a flipped byte), :meth:`reorder` (the next STATEs go out with old sequence
numbers), :meth:`mute` (nothing goes out for a while), :meth:`inject_fault` (a latched
hardware fault bit), and ``version=`` (a device that speaks another protocol version).
"""

from __future__ import annotations

import contextlib
import os
import select
import threading
import time
import tty
from typing import Protocol

from teleoplab.runtime.serial_link.firmware import TICK_US, DeviceFirmware
from teleoplab.runtime.serial_link.protocol import (
    PROTOCOL_VERSION,
    Command,
    FrameParser,
    Message,
    State,
    Status,
    encode,
)


class DeviceModel(Protocol):
    """What stands behind the firmware: actuators in, encoder out, stepped to a time."""

    def advance(self, now_s: float) -> None: ...

    def encoder_counts(self) -> int: ...

    def drive(self, torque_nm: float, thumb_n: float, index_n: float) -> None: ...


class MujocoWearer:
    """The MuJoCo device plant worn by a simulated operator who pinches and releases."""

    def __init__(self, *, seed: int = 0) -> None:
        from teleoplab.runtime.backends.grasp_station import GraspStation
        from teleoplab.runtime.backends.sim_grasp import PinchCycle

        self.station = GraspStation("block", seed=seed)
        self.station.intended_aperture = PinchCycle().aperture_m
        self.plant = self.station.device

    def advance(self, now_s: float) -> None:
        self.station.advance(now_s)

    def encoder_counts(self) -> int:
        return self.plant.encoder_counts()

    def drive(self, torque_nm: float, thumb_n: float, index_n: float) -> None:
        self.plant.command_fast(torque_nm, index_n, thumb_n)


class DeviceEmulator:
    """See the module docstring. ``model``: default a :class:`MujocoWearer`."""

    def __init__(
        self,
        *,
        version: int = PROTOCOL_VERSION,
        model: DeviceModel | None = None,
        seed: int = 0,
    ) -> None:
        self.firmware = DeviceFirmware(version=version)
        self.model: DeviceModel = model if model is not None else MujocoWearer(seed=seed)
        self.parser = FrameParser()
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._seq = 0
        self._t0 = time.monotonic()
        self._corrupt = self._reorder = 0
        self._mute_until = 0.0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()
        self.sent_frames = self.dropped_writes = 0

    # -- running ------------------------------------------------------------------------------
    def start(self) -> DeviceEmulator:
        """Serve the port from a daemon thread; returns self."""
        if self._thread is None:
            self._thread = threading.Thread(target=self.serve, name="device-emulator", daemon=True)
            self._thread.start()
        return self

    def serve(self) -> None:
        """Serve until :meth:`stop` (or :meth:`unplug`): frames in, the 1 kHz tick."""
        next_tick = time.monotonic()
        stated = False  # a STATE went out since the last tick
        while not self._stop.is_set():
            timeout = max(0.0, next_tick - time.monotonic())
            try:
                ready, _, _ = select.select([self._master], [], [], timeout)
                data = os.read(self._master, 4096) if ready else b""
            except OSError:  # the port was closed under us (unplug)
                return
            if data:
                stated |= self._receive(data)
            now = time.monotonic()
            if now >= next_tick:
                self._tick(now, stated)
                stated = False
                next_tick = max(next_tick + TICK_US * 1e-6, now - 0.01)

    def stop(self) -> None:
        """Stop serving and close the port (idempotent)."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._master = self._slave = -1

    def __enter__(self) -> DeviceEmulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- faults -------------------------------------------------------------------------------
    def unplug(self) -> None:
        """The cable is pulled: the port hangs up and the device stops."""
        self.stop()

    def corrupt(self, frames: int) -> None:
        """The next ``frames`` frames go out with one payload byte flipped (bad CRC)."""
        self._corrupt = frames

    def reorder(self, frames: int) -> None:
        """The next ``frames`` STATEs go out numbered 1000 behind (stale, out of order)."""
        self._reorder = frames

    def mute(self, seconds: float) -> None:
        """Nothing goes out for ``seconds`` (the device keeps running)."""
        self._mute_until = time.monotonic() + seconds

    def inject_fault(self, fault: Status) -> None:
        """A latched hardware fault: the firmware holds the actuators safe."""
        with self._lock:
            self.firmware.inject_fault(fault)

    # -- inside -------------------------------------------------------------------------------
    def _now_us(self, now: float) -> int:
        return int((now - self._t0) * 1e6)

    def _receive(self, data: bytes) -> bool:
        """Handle what arrived; True if a STATE went out."""
        fw, stated = self.firmware, False
        crc_before = self.parser.crc_errors
        frames = self.parser.feed(data)
        with self._lock:
            for _ in range(self.parser.crc_errors - crc_before):
                fw.on_crc_error()
            for frame in frames:
                now = time.monotonic()
                reply = fw.on_frame(frame, self._now_us(now))
                if reply is not None:
                    self._send(reply)
                if isinstance(frame.message, Command):
                    self.model.advance(now - self._t0)
                    self._drive()
                    self._send(fw.state(self._now_us(now), self.model.encoder_counts()))
                    stated = True
        return stated

    def _tick(self, now: float, stated: bool) -> None:
        fw = self.firmware
        with self._lock:
            fw.tick(self._now_us(now))
            self.model.advance(now - self._t0)
            self._drive()
            if fw.session and not stated:
                self._send(fw.state(self._now_us(now), self.model.encoder_counts()))

    def _drive(self) -> None:
        o = self.firmware.out
        self.model.drive(o.torque_nm, o.thumb_n, o.index_n)

    def _send(self, message: Message) -> None:
        now = time.monotonic()
        if now < self._mute_until:
            return
        seq = self._seq
        self._seq = (self._seq + 1) & 0xFFFF
        if self._reorder and isinstance(message, State):
            self._reorder -= 1
            seq = (seq - 1000) & 0xFFFF
        frame = bytearray(encode(seq, message))
        if self._corrupt:
            self._corrupt -= 1
            frame[6] ^= 0xFF
        try:
            os.write(self._master, frame)
            self.sent_frames += 1
        except BlockingIOError:  # nobody reads the port: the frame is dropped, as on USB
            self.dropped_writes += 1
        except OSError:  # the port is gone: the device stops
            self._stop.set()


__all__ = ["DeviceEmulator", "DeviceModel", "MujocoWearer"]
