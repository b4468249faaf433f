"""The wire protocol of the wearable haptic gripper on USB serial (docs/device-protocol.md).

A frame is ``A5 5A | type u8 | seq u16 | length u8 | payload | crc u16``, little-endian; the
CRC is CRC-16/CCITT-FALSE (polynomial 0x1021, initial value 0xFFFF, no reflection, no final
XOR; :func:`binascii.crc_hqx` with 0xFFFF) over type, seq, length and payload. Each direction
numbers its frames with its own ``seq`` (incremented by one per frame, wrapping at 2¹⁶).

Physical values travel as integers: torque in units of 10⁻⁴ N·m (int16), forces in mN
(int16), the device clock in µs (uint32, wraps after 71.6 min). The limits are those of
§4.2.2 (6.7 N short-term and 2.7 N continuous per voice coil, 0.363 N·m continuous motor
torque), which the firmware enforces whatever it is sent.

:class:`FrameParser` is the streaming side: bytes in any pieces, garbage between frames, a
corrupted or truncated frame are skipped (counted) and parsing resumes at the next sync.
``firmware/src/protocol.h`` is the same layout in C++; ``tests/runtime/serial_link/
test_golden_frames.py`` checks that both produce the same bytes.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass
from enum import IntEnum, IntFlag

from teleoplab.errors import InputError

PROTOCOL_VERSION = 1
SYNC = b"\xa5\x5a"
HEADER = struct.Struct("<2sBHB")  # sync, type, seq, length
CRC = struct.Struct("<H")
MAX_PAYLOAD = 64
CRC_INIT = 0xFFFF

TORQUE_UNIT_NM = 1e-4  # one count of a torque field
FORCE_UNIT_N = 1e-3  # one count of a force field
TORQUE_SCALE = 10_000  # counts per N·m (exact decimal: a value decodes as counts / scale)
FORCE_SCALE = 1_000  # counts per N

#: Limits the firmware enforces on its own (§4.2.2): ``haptics.device.PAPER_DEVICE``'s, repeated
#: so that this module imports nothing heavy (a test checks they agree).
MOTOR_CONTINUOUS_NM = 0.363  # continuous output torque
COIL_PEAK_N = 6.7  # voice coil, short-term
COIL_CONTINUOUS_N = 2.7  # voice coil, continuous
COUNTS_PER_REV = 4400  # encoder counts per gearbox output revolution
#: Host silence: the deadline a command may ask for, its default and its ceiling [ms].
WATCHDOG_DEFAULT_MS = 20
WATCHDOG_MAX_MS = 100
#: What "retracted" means on the wire: each coil pulls its platform away with this force.
RETRACT_FORCE_N = 1.0


class FrameType(IntEnum):
    HELLO = 0x01  # host -> device: the host's protocol version
    COMMAND = 0x02  # host -> device, once per loop tick
    RELEASE = 0x03  # host -> device: go safe, disarm until the next HELLO
    HELLO_ACK = 0x81  # device -> host: its protocol version, identity and limits
    STATE = 0x82  # device -> host: after each command, and every 1 ms tick without one


class Status(IntFlag):
    """The device's status word (STATE ``status``)."""

    ARMED = 1 << 0  # handshake done: commands are applied
    WATCHDOG = 1 << 1  # the host went silent past the deadline: motor off, coils retracted
    MOTOR_CLIPPED = 1 << 2  # the torque asked for was beyond 0.363 N·m
    THUMB_CLIPPED = 1 << 3  # the thumb coil's force was cut (6.7 N peak or the I²t budget)
    INDEX_CLIPPED = 1 << 4
    RX_CRC_ERROR = 1 << 5  # a frame with a bad CRC arrived since the last STATE
    RX_OUT_OF_ORDER = 1 << 6  # a command not newer than the last one was dropped since then
    FAULT_OVERCURRENT = 1 << 8  # a measured current beyond its limit: latched until HELLO
    FAULT_ENCODER = 1 << 9  # the encoder jumped beyond what a finger can do: latched
    FAULT_VERSION = 1 << 10  # the host's HELLO named another protocol version


FAULT_MASK = Status.FAULT_OVERCURRENT | Status.FAULT_ENCODER | Status.FAULT_VERSION

# Messages are plain slotted dataclasses (not frozen: a frozen one costs ~3 µs to build, a
# third of the per-frame budget); treat them as values.
_HELLO = struct.Struct("<H")
_HELLO_ACK = struct.Struct("<HHIHHHH")
_COMMAND = struct.Struct("<hhhH")
_STATE = struct.Struct("<IiHhhhH")


@dataclass(slots=True)
class Hello:
    version: int = PROTOCOL_VERSION


@dataclass(slots=True)
class HelloAck:
    """``counts_per_rev``: encoder counts per output revolution (4400, §4.2.2)."""

    version: int
    firmware_build: int
    serial_number: int
    counts_per_rev: int
    coil_peak_mn: int
    coil_continuous_mn: int
    motor_continuous_e4nm: int  # torque in 10⁻⁴ N·m


@dataclass(slots=True)
class Command:
    """Set points in wire units; ``watchdog_ms``: go safe if the next command is later
    than this (0: the default, 20 ms; at most 100 ms)."""

    torque_e4nm: int
    thumb_mn: int
    index_mn: int
    watchdog_ms: int = WATCHDOG_DEFAULT_MS


@dataclass(slots=True)
class Release:
    pass


@dataclass(slots=True)
class State:
    """What the device applied and measured: ``ack_seq`` is the seq of the last command it
    applied; torque and forces are the motor and coil currents as the torque and forces
    they produce (the firmware's current sense times its calibrated constants)."""

    t_us: int
    encoder_counts: int
    ack_seq: int
    torque_e4nm: int
    thumb_mn: int
    index_mn: int
    status: int

    @property
    def faults(self) -> Status:
        return Status(self.status) & FAULT_MASK


Message = Hello | HelloAck | Command | Release | State


@dataclass(slots=True)
class Frame:
    seq: int
    message: Message


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF): check value 0x29B1 for b"123456789"."""
    return binascii.crc_hqx(data, CRC_INIT)


def _payload(message: Message) -> tuple[FrameType, bytes]:
    if isinstance(message, Command):
        return FrameType.COMMAND, _COMMAND.pack(
            message.torque_e4nm, message.thumb_mn, message.index_mn, message.watchdog_ms
        )
    if isinstance(message, State):
        m = message
        body = (m.t_us, m.encoder_counts, m.ack_seq, m.torque_e4nm, m.thumb_mn, m.index_mn)
        return FrameType.STATE, _STATE.pack(*body, m.status)
    if isinstance(message, Hello):
        return FrameType.HELLO, _HELLO.pack(message.version)
    if isinstance(message, HelloAck):
        a = message
        return FrameType.HELLO_ACK, _HELLO_ACK.pack(
            a.version,
            a.firmware_build,
            a.serial_number,
            a.counts_per_rev,
            a.coil_peak_mn,
            a.coil_continuous_mn,
            a.motor_continuous_e4nm,
        )
    return FrameType.RELEASE, b""


def encode(seq: int, message: Message) -> bytes:
    """One frame's bytes. Raises InputError for a value that does not fit its field."""
    try:
        kind, payload = _payload(message)
        body = HEADER.pack(SYNC, kind, seq & 0xFFFF, len(payload)) + payload
    except struct.error as exc:
        raise InputError(f"cannot encode {message!r}: {exc}") from None
    return body + CRC.pack(crc16(body[2:]))


_DECODERS: dict[int, tuple[struct.Struct, type]] = {
    FrameType.STATE: (_STATE, State),
    FrameType.COMMAND: (_COMMAND, Command),
    FrameType.HELLO: (_HELLO, Hello),
    FrameType.HELLO_ACK: (_HELLO_ACK, HelloAck),
    FrameType.RELEASE: (struct.Struct(""), Release),
}


def _decode(kind: int, buf: bytearray, length: int) -> Message | None:
    """The message of a frame whose CRC checked (its payload at ``buf[6:6 + length]``), or
    None for an unknown type or a payload of the wrong length."""
    decoder = _DECODERS.get(kind)
    if decoder is None or decoder[0].size != length:
        return None
    message: Message = decoder[1](*decoder[0].unpack_from(buf, HEADER.size))
    return message


def decode(data: bytes) -> Frame:
    """Exactly one whole frame -> :class:`Frame`; InputError says what is wrong."""
    parser = FrameParser()
    frames = parser.feed(data)
    if len(frames) != 1 or parser.pending:
        raise InputError(
            f"expected one whole frame, got {len(frames)} frame(s), {parser.pending} bytes "
            f"left over, {parser.crc_errors} CRC error(s), {parser.malformed} malformed"
        )
    return frames[0]


class FrameParser:
    """A byte stream -> frames. Counts what it skipped: ``garbage_bytes`` (bytes before a
    sync), ``crc_errors`` (a whole frame whose CRC failed: resynchronised one byte past its
    sync, so a frame hidden inside it is still found), ``malformed`` (a length beyond
    :data:`MAX_PAYLOAD`, an unknown type or a payload of the wrong size)."""

    def __init__(self) -> None:
        self._buf = bytearray()
        self.garbage_bytes = 0
        self.crc_errors = 0
        self.malformed = 0

    @property
    def pending(self) -> int:
        """Bytes held for a frame that has not fully arrived."""
        return len(self._buf)

    def feed(self, data: bytes) -> list[Frame]:
        buf = self._buf
        buf += data
        out: list[Frame] = []
        while buf:
            start = buf.find(SYNC)
            if start < 0:  # keep a trailing A5: it may be half a sync
                keep = 1 if buf[-1:] == SYNC[:1] else 0
                self.garbage_bytes += len(buf) - keep
                del buf[: len(buf) - keep]
                return out
            if start:
                self.garbage_bytes += start
                del buf[:start]
            if len(buf) < HEADER.size:
                return out
            kind, seq, length = buf[2], buf[3] | buf[4] << 8, buf[5]
            if length > MAX_PAYLOAD:
                self.malformed += 1
                del buf[:2]
                continue
            end = HEADER.size + length + CRC.size
            if len(buf) < end:
                return out
            crc = buf[end - 2] | buf[end - 1] << 8
            if binascii.crc_hqx(buf[2 : end - 2], CRC_INIT) != crc:
                self.crc_errors += 1
                del buf[:2]
                continue
            message = _decode(kind, buf, length)
            del buf[:end]
            if message is None:
                self.malformed += 1
            else:
                out.append(Frame(seq, message))
        return out


def seq_newer(seq: int, than: int) -> bool:
    """Serial-number arithmetic on 16 bits (RFC 1982): ``seq`` comes after ``than`` when it is
    at most 2¹⁵ - 1 ahead, so a counter that wrapped is still newer."""
    return 0 < ((seq - than) & 0xFFFF) < 0x8000


def to_wire_torque(torque_nm: float) -> int:
    return round(torque_nm * TORQUE_SCALE)


def to_wire_force(force_n: float) -> int:
    return round(force_n * FORCE_SCALE)


def from_wire_torque(counts: int) -> float:
    return counts / TORQUE_SCALE


def from_wire_force(counts: int) -> float:
    return counts / FORCE_SCALE


__all__ = [
    "COIL_CONTINUOUS_N",
    "COIL_PEAK_N",
    "COUNTS_PER_REV",
    "FAULT_MASK",
    "MOTOR_CONTINUOUS_NM",
    "PROTOCOL_VERSION",
    "RETRACT_FORCE_N",
    "SYNC",
    "WATCHDOG_DEFAULT_MS",
    "WATCHDOG_MAX_MS",
    "Command",
    "Frame",
    "FrameParser",
    "FrameType",
    "Hello",
    "HelloAck",
    "Message",
    "Release",
    "State",
    "Status",
    "crc16",
    "decode",
    "encode",
    "from_wire_force",
    "from_wire_torque",
    "seq_newer",
    "to_wire_force",
    "to_wire_torque",
]
