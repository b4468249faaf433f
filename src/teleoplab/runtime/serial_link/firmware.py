"""The device's side of the protocol, as the reference firmware runs it (firmware/src/): the
handshake, command sequencing, the watchdog and the limits of §4.2.2. No I/O and no clock of
its own: the emulator (:mod:`.emulator`) feeds it frames and the device time in µs, the same
calls the firmware's ``loop()`` makes (firmware/src/device_logic.h is this class in C++).

Limits, enforced whatever the host sends: motor torque within ±0.363 N·m (continuous, §4.2.2);
each voice coil within ±6.7 N (short-term) and, through the I²t budget of
:mod:`teleoplab.haptics.thermal`, 2.7 N continuously (§4.2.2; the 2 s the coil may stay at
6.7 N is that module's parameter, not a datasheet figure). Host silence: once no command has
arrived for the deadline the last command asked for (default 20 ms, at most 100 ms), the next
1 kHz tick sets the motor torque to zero and retracts both platforms (−1 N each), so the
device is safe at most deadline + 1 ms after the host's last command.
"""

from __future__ import annotations

from dataclasses import dataclass

from teleoplab.haptics.thermal import limit_sample
from teleoplab.runtime.serial_link.protocol import (
    COIL_CONTINUOUS_N,
    COIL_PEAK_N,
    COUNTS_PER_REV,
    FAULT_MASK,
    MOTOR_CONTINUOUS_NM,
    PROTOCOL_VERSION,
    RETRACT_FORCE_N,
    WATCHDOG_DEFAULT_MS,
    WATCHDOG_MAX_MS,
    Command,
    Frame,
    Hello,
    HelloAck,
    Message,
    Release,
    State,
    Status,
    from_wire_force,
    from_wire_torque,
    seq_newer,
    to_wire_force,
    to_wire_torque,
)

TICK_US = 1000  # the firmware's control tick: 1 kHz
COIL_PEAK_DURATION_S = 2.0  # teleoplab.haptics.thermal's default (not in the dissertation)
FIRMWARE_BUILD = 1


@dataclass
class Outputs:
    """What the actuators are driven with: torque [N·m], coil forces [N] (> 0 presses)."""

    torque_nm: float = 0.0
    thumb_n: float = -RETRACT_FORCE_N
    index_n: float = -RETRACT_FORCE_N


class DeviceFirmware:
    """Handshake, sequencing, watchdog, limits; ``version``: the protocol it speaks."""

    def __init__(self, *, version: int = PROTOCOL_VERSION, serial_number: int = 1) -> None:
        self.version = version
        self.serial_number = serial_number
        self.status = Status(0)
        self.session = False  # a host said HELLO and has not released
        self.out = Outputs()
        self._demand = Outputs()
        self._heat_n2s = [0.0, 0.0]  # thumb, index
        self._budget_n2s = (COIL_PEAK_N**2 - COIL_CONTINUOUS_N**2) * COIL_PEAK_DURATION_S
        self._last_seq: int | None = None
        self._last_command_us = 0
        self._deadline_us = WATCHDOG_DEFAULT_MS * 1000
        self.ack_seq = 0
        self.commands = 0
        self.rx_gaps = 0  # commands that never arrived (seq jumps)

    # -- frames in --------------------------------------------------------------------------
    def on_frame(self, frame: Frame, now_us: int) -> Message | None:
        """Handle one frame; returns the reply it asks for (a HELLO's HelloAck) or None."""
        m = frame.message
        if isinstance(m, Hello):
            return self._hello(m)
        if isinstance(m, Release):
            self.session = False
            self._disarm()
        elif isinstance(m, Command):
            self._command(frame.seq, m, now_us)
        return None

    def on_crc_error(self) -> None:
        self.status |= Status.RX_CRC_ERROR

    def inject_fault(self, fault: Status) -> None:
        """A hardware fault (overcurrent, encoder): latched, actuators safe until HELLO."""
        self.status |= fault & FAULT_MASK
        self._disarm()

    def _hello(self, hello: Hello) -> HelloAck:
        """A new session: faults and the watchdog cleared, actuators safe until its first
        command; armed only if the host speaks this device's protocol version."""
        self.session = True
        self._disarm()
        self.status &= ~(FAULT_MASK | Status.WATCHDOG)
        self._last_seq, self._heat_n2s = None, [0.0, 0.0]
        if hello.version == self.version:
            self.status |= Status.ARMED
        else:
            self.status |= Status.FAULT_VERSION
        return HelloAck(
            self.version,
            FIRMWARE_BUILD,
            self.serial_number,
            COUNTS_PER_REV,
            to_wire_force(COIL_PEAK_N),
            to_wire_force(COIL_CONTINUOUS_N),
            to_wire_torque(MOTOR_CONTINUOUS_NM),
        )

    def _disarm(self) -> None:
        self.status &= ~Status.ARMED
        self._demand = Outputs()
        self.out = Outputs()

    def _command(self, seq: int, cmd: Command, now_us: int) -> None:
        if not self.status & Status.ARMED:
            return
        if self._last_seq is not None and not seq_newer(seq, self._last_seq):
            self.status |= Status.RX_OUT_OF_ORDER
            return
        if self._last_seq is not None:
            self.rx_gaps += ((seq - self._last_seq) & 0xFFFF) - 1
        self._last_seq = self.ack_seq = seq
        self.commands += 1
        self._last_command_us = now_us
        wd = cmd.watchdog_ms or WATCHDOG_DEFAULT_MS
        self._deadline_us = min(wd, WATCHDOG_MAX_MS) * 1000
        self.status &= ~Status.WATCHDOG
        self._demand = Outputs(
            from_wire_torque(cmd.torque_e4nm),
            from_wire_force(cmd.thumb_mn),
            from_wire_force(cmd.index_mn),
        )
        self._apply(advance=False)

    # -- the 1 kHz tick -----------------------------------------------------------------------
    def tick(self, now_us: int) -> None:
        """The control tick: the watchdog, then the limits on the held demand (the coils'
        heat budget advances by one tick)."""
        armed = bool(self.status & Status.ARMED)
        if armed and now_us - self._last_command_us > self._deadline_us:
            self.status |= Status.WATCHDOG
        if not armed or self.status & Status.WATCHDOG:
            self._demand = Outputs()
        self._apply(advance=True)

    def _apply(self, *, advance: bool) -> None:
        d = self._demand
        torque = min(max(d.torque_nm, -MOTOR_CONTINUOUS_NM), MOTOR_CONTINUOUS_NM)
        flags = Status.MOTOR_CLIPPED if torque != d.torque_nm else Status(0)
        forces = []
        for i, (demand, bit) in enumerate(
            ((d.thumb_n, Status.THUMB_CLIPPED), (d.index_n, Status.INDEX_CLIPPED))
        ):
            force, heat, _ = limit_sample(
                demand, COIL_PEAK_N, COIL_CONTINUOUS_N**2, self._budget_n2s, self._heat_n2s[i], 1e-3
            )
            if advance:
                self._heat_n2s[i] = heat
            if force != demand:
                flags |= bit
            forces.append(force)
        clipped = Status.MOTOR_CLIPPED | Status.THUMB_CLIPPED | Status.INDEX_CLIPPED
        self.status = (self.status & ~clipped) | flags
        self.out = Outputs(torque, forces[0], forces[1])

    # -- frames out ---------------------------------------------------------------------------
    def state(self, now_us: int, encoder_counts: int) -> State:
        """The STATE of now; clears the since-last-state flags (CRC error, out of order)."""
        o = self.out
        state = State(
            now_us & 0xFFFFFFFF,
            encoder_counts,
            self.ack_seq,
            to_wire_torque(o.torque_nm),
            to_wire_force(o.thumb_n),
            to_wire_force(o.index_n),
            int(self.status),
        )
        self.status &= ~(Status.RX_CRC_ERROR | Status.RX_OUT_OF_ORDER)
        return state


__all__ = ["TICK_US", "DeviceFirmware", "Outputs"]
