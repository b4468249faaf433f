"""The host end of the serial link: the port (pyserial), the handshake and a reader thread.

The 1 kHz tick never waits on the port: :meth:`SerialLink.send` writes to the non-blocking
port (a full output buffer drops the frame and counts it), and a reader thread parses what
arrives and publishes the newest in-order STATE with its arrival time as one tuple (an atomic
reference swap) that :attr:`SerialLink.latest` hands the tick as it is. STATEs not newer than
the last (serial-number arithmetic on their ``seq``) are dropped and counted, and so are
frames that fail their CRC; a port that errors (unplugged) ends the thread with ``lost`` set
to what the OS said. The round trip of each command (sent -> the first STATE that
acknowledges it) is kept for the benchmark.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections import deque

from teleoplab.errors import DeviceError
from teleoplab.runtime.serial_link.protocol import (
    PROTOCOL_VERSION,
    Command,
    FrameParser,
    Hello,
    HelloAck,
    Message,
    Release,
    State,
    encode,
    seq_newer,
)

#: How long the tick thread may hold the GIL while the reader thread waits for it: CPython's
#: default (5 ms) would let a tick that spins toward its deadline (``WallClock``) delay every
#: frame's arrival by up to 5 ms. Set while a link is open, restored at close.
SWITCH_INTERVAL_S = 1e-4
#: ``(state, arrival perf_counter [s])``
Latest = tuple[State, float]


class SerialLink:
    """One open port to a device built to docs/device-protocol.md."""

    def __init__(self, port: str, *, baud: int = 2_000_000, handshake_timeout_s: float = 1.0):
        import serial  # pyserial

        self.port = port
        try:
            self._serial = serial.Serial(port, baud, timeout=0.01, write_timeout=0)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise DeviceError(f"cannot open the serial device {port!r}: {exc}") from None
        self._serial_errors = (serial.SerialException, OSError, TypeError)
        self._write_timeout = serial.SerialTimeoutException
        fd = getattr(self._serial, "fd", None)
        self._fd: int | None = fd if isinstance(fd, int) else None
        self.parser = FrameParser()
        self._seq = 0
        self._sent_at = [0.0] * 0x10000
        self.latest: Latest | None = None
        self.lost: str | None = None
        self.states = self.out_of_order = self.state_gaps = 0
        self.sent = self.send_drops = 0
        self.rtt_s: deque[float] = deque(maxlen=120_000)
        self._acked: int | None = None  # the newest ack_seq seen
        self._last_seq: int | None = None  # the newest STATE seq accepted
        self.ack = self._handshake(handshake_timeout_s)
        self._stop = threading.Event()
        self._switch_s = sys.getswitchinterval()
        sys.setswitchinterval(min(self._switch_s, SWITCH_INTERVAL_S))
        self._thread = threading.Thread(target=self._read_loop, name="serial-reader", daemon=True)
        self._thread.start()
        self._first_state(handshake_timeout_s)

    def _first_state(self, timeout_s: float) -> None:
        """Wait for the first STATE, so that every read after connect has one."""
        deadline = time.perf_counter() + timeout_s
        while self.latest is None and self.lost is None and time.perf_counter() < deadline:
            time.sleep(1e-3)
        if self.latest is None:
            self.close()
            raise DeviceError(
                f"the device on {self.port} answered the handshake but sent no state within "
                f"{timeout_s:g} s ({self.lost or 'silent'})"
            )

    # -- the handshake ----------------------------------------------------------------------
    def _handshake(self, timeout_s: float) -> HelloAck:
        self._serial.reset_input_buffer()
        self.send(Hello(PROTOCOL_VERSION))
        deadline = time.perf_counter() + timeout_s
        while time.perf_counter() < deadline:
            try:
                data = self._serial.read(max(1, self._serial.in_waiting))
            except self._serial_errors as exc:
                self._serial.close()
                raise DeviceError(f"the serial device {self.port} failed: {exc}") from None
            for frame in self.parser.feed(data):
                if isinstance(frame.message, HelloAck):
                    return self._check(frame.message)
        self._serial.close()
        raise DeviceError(
            f"no answer to the handshake from {self.port} within {timeout_s:g} s: is it a "
            "device running firmware/ (docs/device-protocol.md), or `teleoplab device emulate`?"
        )

    def _check(self, ack: HelloAck) -> HelloAck:
        if ack.version != PROTOCOL_VERSION:
            self.send(Release())
            self._serial.close()
            raise DeviceError(
                f"the device on {self.port} speaks protocol version {ack.version}; this "
                f"teleoplab speaks version {PROTOCOL_VERSION}. Flash the firmware/ of this "
                "teleoplab (or run the teleoplab that matches the device); the device stays "
                "disarmed, motor off and coils retracted"
            )
        return ack

    # -- the tick's side --------------------------------------------------------------------
    def send(self, message: Message) -> bool:
        """Write one frame without waiting; False if it could not go out (the port's buffer
        is full: the frame is dropped and counted, and the device's watchdog covers the gap)."""
        seq = self._seq
        self._seq = (seq + 1) & 0xFFFF
        frame = encode(seq, message)
        if isinstance(message, Command):  # before the write: the reply may be parsed first
            self._sent_at[seq] = time.perf_counter()
        try:
            if self._fd is not None:  # POSIX: the port is non-blocking; pyserial's write
                written = os.write(self._fd, frame)  # would retry a full buffer in a spin
            else:
                written = self._serial.write(frame) or 0
        except (BlockingIOError, self._write_timeout):
            written = 0
        except self._serial_errors as exc:
            self.lost = self.lost or f"writing failed: {exc}"
            return False
        if written != len(frame):
            self.send_drops += 1
            return False
        if isinstance(message, Command):
            self.sent += 1
        return True

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._serial.close()
        sys.setswitchinterval(self._switch_s)

    # -- the reader thread ------------------------------------------------------------------
    def _read_loop(self) -> None:
        ser = self._serial
        while not self._stop.is_set():
            try:
                data = ser.read(max(1, ser.in_waiting))
            except self._serial_errors as exc:
                if not self._stop.is_set():
                    self.lost = self.lost or str(exc) or type(exc).__name__
                return
            if data:
                self._receive(data, time.perf_counter())

    def _receive(self, data: bytes, now: float) -> None:
        for frame in self.parser.feed(data):
            state = frame.message
            if not isinstance(state, State):
                continue
            last = self._last_seq
            if last is not None and not seq_newer(frame.seq, last):
                self.out_of_order += 1
                continue
            if last is not None:
                self.state_gaps += ((frame.seq - last) & 0xFFFF) - 1
            self._last_seq = frame.seq
            self.states += 1
            if self._acked is None or seq_newer(state.ack_seq, self._acked):
                self._acked = state.ack_seq
                sent_at = self._sent_at[state.ack_seq]
                if sent_at > 0.0:
                    self.rtt_s.append(now - sent_at)
            self.latest = (state, now)


__all__ = ["Latest", "SerialLink"]
