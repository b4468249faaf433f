"""Compiled kernels of the per-tick path (numba): one 1 kHz packet through the vibrotactile
pipeline, and both coils' contact map, vibration gain, clipping and thermal limiter.

At 1 kHz these stages are a few dozen numbers each, so in Python or numpy their cost was the
interpreter's (a call, a list, a small array per stage: ~25 µs of the renderer's ~45 µs).
Each kernel is the scalar arithmetic of the Python code it stands in for
(:meth:`VibrotactilePipeline.process` with :meth:`SubbandSpectralSubtractor.process` for a
3-sample packet; :meth:`HapticRenderer._render_finger` with
:meth:`CoilThermalLimiter.step_all`), in the same order, with Python's min/max tie rules and
without fast-math; the two lifted filter products go through ``np.dot``, the same BLAS
``dgemv`` numpy's ``@`` calls. So it returns the same numbers to the bit
(tests/haptics/test_tick_kernels.py). ``cache=True``: compiled once per installation;
:func:`warm_up` loads them before a loop starts, so no tick pays for it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from teleoplab.haptics.block_kernels import coil_sample, subband_packet


@njit(cache=True)
def vibration_packet(  # VibrotactilePipeline.process for the usual 3 x 3 packet
    accel: np.ndarray,
    rail: float,
    bp_block: np.ndarray,
    bp_state: np.ndarray,
    bank_block: np.ndarray,
    bank_state: np.ndarray,
    power: np.ndarray,
    noise: np.ndarray,
    learned: np.ndarray,
    rates: np.ndarray,
    settings: np.ndarray,
    moving: bool,
    adapt: bool,
    last_good: np.ndarray,
    gains: np.ndarray,
    signal: np.ndarray,
    ego: np.ndarray,
) -> int:
    """Sum the axes, band-pass, split into bands and subtract the ego-vibration.

    ``accel`` ``(3, 3)`` (sample, axis); returns -1, touching nothing, when a sample is NaN
    or at the ``rail`` (the repair path is Python's), else the event flag (0 / 1).
    ``bp_block`` / ``bank_block``: the band-pass's and the band split's lifted 3-sample
    matrices, with their states (updated in place); ``power`` ``(bands,)``, ``noise``
    ``(2, bands)``, ``learned`` ``(2,)``: the subtractor's state (in place); ``rates`` /
    ``settings`` as :func:`~teleoplab.haptics.block_kernels.subband_gains` takes them. Writes
    ``last_good`` (the newest sample), ``gains``, ``signal`` and ``ego`` (3 samples).
    """
    for s in range(3):
        for a in range(3):
            v = accel[s, a]
            if not (-rail < v and v < rail):
                return -1
    last_good[:] = accel[2]
    ns_bp = bp_state.shape[0]
    u = np.empty(ns_bp + 3)
    u[:ns_bp] = bp_state
    for s in range(3):  # AxisReducer "sum": (x + y) + z
        u[ns_bp + s] = accel[s, 0] + accel[s, 1] + accel[s, 2]
    y = np.dot(bp_block, u)
    bp_state[:] = y[3:]
    ns_bank, nb = bank_state.shape[0], power.shape[0]
    w = np.empty(ns_bank + 3)
    w[:ns_bank] = bank_state
    w[ns_bank:] = y[:3]
    out = np.dot(bank_block, w)
    bank_state[:] = out[3 * nb :]
    bands = out[: 3 * nb].copy().reshape(3, nb)
    event = _subband_gains(bands, moving, adapt, power, noise, learned, rates, settings, gains)
    signal[:] = np.dot(bands, gains)
    for s in range(3):
        ego[s] = y[s] - signal[s]
    return 1 if event else 0


@njit(cache=True)
def _subband_gains(bands, moving, adapt, power, noise, learned, rates, settings, gains):
    """The packet's mean band power (``bands`` ``(3, bands)``) through
    :func:`~teleoplab.haptics.block_kernels.subband_packet`; returns the event flag."""
    band_power = np.empty(power.shape[0])
    for b in range(power.shape[0]):
        a0, a1, a2 = bands[0, b], bands[1, b], bands[2, b]
        band_power[b] = (a0 * a0 + a1 * a1 + a2 * a2) / 3
    return subband_packet(band_power, moving, adapt, power, noise, learned, rates, settings, gains)


@njit(cache=True)
def coil_tick(  # HapticRenderer._render_finger for both fingers of one tick
    f_index_n: float,
    f_thumb_n: float,
    c_index: bool,
    c_thumb: bool,
    moving: bool,
    contact_on: bool,
    vibration_on: bool,
    vibration: np.ndarray,
    constants: np.ndarray,
    fingers: np.ndarray,
    heat_index_n2s: float,
    heat_thumb_n2s: float,
    index_sent: np.ndarray,
    thumb_sent: np.ndarray,
) -> tuple[float, float, float, bool, float, float, float, bool]:
    """Each coil's contact command, vibration gain, clipping at the coil's peak and I²t limit
    for the tick's three samples.

    ``f_*_n``: pad forces (N); ``c_*``: in contact (and the pressure not stale);
    ``vibration`` ``(3,)`` m/s²; ``constants`` = (gain N/N, maximum N, retract N, the coil's
    peak N, coil sample period s); ``fingers`` ``(2, 7)``, index then thumb: (limiter peak N,
    continuous N, budget N²s, gains out still, out moving, in still, in moving);
    ``heat_*_n2s``: the limiters' heat. Writes ``index_sent`` / ``thumb_sent``; returns per
    finger the contact command, the rendered vibration, the heat afterwards and whether the
    last sample was limited.
    """
    ci, ri, hi, li = _coil(
        f_index_n,
        c_index,
        moving,
        contact_on,
        vibration_on,
        vibration,
        constants,
        fingers[0],
        heat_index_n2s,
        index_sent,
    )
    ct, rt, ht, lt = _coil(
        f_thumb_n,
        c_thumb,
        moving,
        contact_on,
        vibration_on,
        vibration,
        constants,
        fingers[1],
        heat_thumb_n2s,
        thumb_sent,
    )
    return ci, ri, hi, li, ct, rt, ht, lt


@njit(cache=True)
def _coil(
    force_n, touching, moving, contact_on, vibration_on, vibration, constants, finger, heat, sent
):
    """One finger of :func:`coil_tick` (``finger``: its row of ``fingers``)."""
    c_gain, c_max, retract, peak, dt_s = (
        constants[0],
        constants[1],
        constants[2],
        constants[3],
        constants[4],
    )
    contact_cmd = -retract
    if touching:
        f = c_gain * force_n
        contact_cmd = c_max if c_max < f else f
    pressed = touching and contact_on
    base = contact_cmd if pressed else -retract
    gain = finger[3 + (2 if pressed else 0) + (1 if moving else 0)]  # VibrationGains.gain
    lim_peak, continuous, budget = finger[0], finger[1], finger[2]
    fc2 = continuous * continuous
    limiting = False
    for j in range(vibration.shape[0]):
        d = base + gain * vibration[j] if vibration_on else base + 0.0
        sent[j], heat, limiting = coil_sample(d, peak, lim_peak, fc2, budget, heat, dt_s)
    return contact_cmd, gain * vibration[vibration.shape[0] - 1], heat, limiting


_warmed = False


def warm_up() -> None:
    """Run each kernel once on scratch arrays (loading it from numba's cache, or compiling
    it) so that the first tick of a loop does not; later calls return at once."""
    global _warmed
    if _warmed:
        return
    z1, z2, z3 = np.zeros(3), np.zeros((2, 5)), np.zeros((3, 3))
    vibration_packet(
        z3,
        1.0,
        np.zeros((11, 11)),
        np.zeros(8),
        np.zeros((23, 11)),
        np.zeros(8),
        np.zeros(5),
        z2,
        np.zeros(2),
        z1,
        np.zeros(5),
        False,
        True,
        np.zeros(3),
        np.zeros(5),
        z1.copy(),
        z1.copy(),
    )
    fingers = np.ones((2, 7))
    coil_tick(
        1.0,
        1.0,
        True,
        False,
        False,
        True,
        True,
        z1,
        np.ones(5),
        fingers,
        0.0,
        0.0,
        z1.copy(),
        z1.copy(),
    )
    _warmed = True


__all__ = ["coil_tick", "vibration_packet", "warm_up"]
