"""Compiled inner loop of the wrist accelerometer (numba): one packet's samples.

:meth:`WristAccelerometer.packet <teleoplab.sim.sensors.WristAccelerometer.packet>` makes one
packet per 1 kHz tick and :meth:`~teleoplab.sim.sensors.WristAccelerometer.flush` a block of
queued ticks' packets at once; both run :func:`_packet`, the sensor model's one
implementation: noise and fan line, rigid-body acceleration, arm-motion noise while the hand
moves, motor tones while the aperture changes, each active contact transient, then saturation
and 10-bit quantisation. As numpy calls the packet cost eight array operations per tick, each
dearer than its few dozen numbers. No fast-math: the model written in numpy gives the same
numbers to the bit (tests/sim/test_wrist_accelerometer.py). ``cache=True``: compiled once per
installation; :func:`warm_up` loads them before a loop starts.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def wrist_packets(  # the block form: n ticks' packets
    out: np.ndarray,
    base: np.ndarray,
    arm: np.ndarray,
    tone: np.ndarray,
    rigid: np.ndarray,
    speed: np.ndarray,
    rate: np.ndarray,
    gains: np.ndarray,
    starts: np.ndarray,
    amplitudes: np.ndarray,
    directions: np.ndarray,
    kernel_rows: np.ndarray,
    first_packet: int,
) -> None:
    """Fill ``out`` ``(n, 3, 3)``: noise + fan (``base``) + rigid-body acceleration, arm-motion
    noise while the hand moves, motor tones while the aperture changes, each active transient
    (first packet, amplitude, direction), then saturation and 10-bit quantisation.
    ``gains`` = (arm m/s² per m/s, motor m/s² per m/s, range m/s², LSB m/s², 1 / LSB)."""
    for i in range(out.shape[0]):
        _packet(
            out[i],
            base[i],
            arm[i],
            tone[i],
            rigid[i, 0],
            rigid[i, 1],
            rigid[i, 2],
            speed[i],
            rate[i],
            gains,
            starts,
            amplitudes,
            directions,
            kernel_rows,
            first_packet + i,
        )


@njit(cache=True)
def wrist_packet(  # the per-tick form
    out: np.ndarray,
    base: np.ndarray,
    arm: np.ndarray,
    tone: np.ndarray,
    k: int,
    rigid_x: float,
    rigid_y: float,
    rigid_z: float,
    speed: float,
    rate: float,
    gains: np.ndarray,
    starts: np.ndarray,
    amplitudes: np.ndarray,
    directions: np.ndarray,
    kernel_rows: np.ndarray,
    packet_index: int,
) -> None:
    """Fill ``out`` ``(3, 3)`` as :func:`wrist_packets` fills one row; ``base``, ``arm``,
    ``tone``: the pre-computed noise, fan and tones ``(packets, 3, 3)``, this one at ``k``."""
    _packet(
        out,
        base[k],
        arm[k],
        tone[k],
        rigid_x,
        rigid_y,
        rigid_z,
        speed,
        rate,
        gains,
        starts,
        amplitudes,
        directions,
        kernel_rows,
        packet_index,
    )


@njit(cache=True)
def _packet(
    out,
    base,
    arm,
    tone,
    rx,
    ry,
    rz,
    hs,
    rate,
    gains,
    starts,
    amplitudes,
    directions,
    kernel_rows,
    packet,
):
    """One packet's samples (see :func:`wrist_packets`); ``packet``: its index since the start."""
    arm_gain, motor_gain, full_scale = gains[0], gains[1], gains[2]
    lsb, per_lsb = gains[3], gains[4]
    n_rows = kernel_rows.shape[0]
    arm_scale = arm_gain * hs
    motor = motor_gain * abs(rate)
    for s in range(3):
        for a in range(3):
            v = base[s, a] + (rx if a == 0 else ry if a == 1 else rz)
            if hs > 1e-3:
                v += arm_scale * arm[s, a]
            if motor > 0.01:
                v += motor * tone[s, a]
            for t in range(starts.shape[0]):
                j = packet - starts[t]
                if 0 <= j < n_rows:
                    v += (amplitudes[t] * kernel_rows[j, s]) * directions[t, a]
            # np.minimum / np.maximum keep a NaN; so do these comparisons
            if v > full_scale:
                v = full_scale
            if v < -full_scale:
                v = -full_scale
            out[s, a] = np.rint(v * per_lsb) * lsb


_warmed = False


def warm_up() -> None:
    """Run both kernels once on scratch arrays (loading them from numba's cache) so that no
    tick of a loop does; later calls return at once."""
    global _warmed
    if _warmed:
        return
    z, none = np.zeros((1, 3, 3)), np.zeros(0)
    gains, rows = np.ones(5), np.zeros((2, 3))
    starts, dirs = np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    wrist_packets(
        z, z, z, z, np.zeros((1, 3)), np.zeros(1), np.zeros(1), gains, starts, none, dirs, rows, 0
    )
    wrist_packet(z[0], z, z, z, 0, 0.0, 0.0, 0.0, 0.0, 0.0, gains, starts, none, dirs, rows, 0)
    _warmed = True


__all__ = ["warm_up", "wrist_packet", "wrist_packets"]
