"""Compiled inner loop of the wrist accelerometer's block path (numba).

:meth:`WristAccelerometer.flush` turns a block of queued ticks into packets. With numpy the
block still cost a dozen array calls per flush, each dearer than its few dozen numbers; this
kernel does the per-element arithmetic of :meth:`WristAccelerometer.packet` in one pass, in
the same order and without fast-math, so the packets are the same to the bit
(tests/haptics/test_blocks.py). ``cache=True``: compiled once per installation.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def wrist_packets(  # the whole per-element recipe of packet(), as arrays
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
    arm_gain, motor_gain, full_scale = gains[0], gains[1], gains[2]
    lsb, per_lsb = gains[3], gains[4]
    n_rows = kernel_rows.shape[0]
    for i in range(out.shape[0]):
        hs = speed[i]
        arm_scale = arm_gain * hs
        motor = motor_gain * abs(rate[i])
        for s in range(3):
            for a in range(3):
                v = base[i, s, a] + rigid[i, a]
                if hs > 1e-3:
                    v += arm_scale * arm[i, s, a]
                if motor > 0.01:
                    v += motor * tone[i, s, a]
                for t in range(starts.shape[0]):
                    j = first_packet + i - starts[t]
                    if 0 <= j < n_rows:
                        v += (amplitudes[t] * kernel_rows[j, s]) * directions[t, a]
                # np.minimum / np.maximum keep a NaN; so do these comparisons
                if v > full_scale:
                    v = full_scale
                if v < -full_scale:
                    v = -full_scale
                out[i, s, a] = np.rint(v * per_lsb) * lsb


__all__ = ["wrist_packets"]
