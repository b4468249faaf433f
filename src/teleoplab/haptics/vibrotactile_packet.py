"""The vibrotactile pipeline's usual 1 kHz packet in one compiled call (numba).

A packet is three 3 kHz samples of three axes; in the usual configuration (the axes summed,
sub-band subtraction, no ego level) the pipeline's stages are a few dozen numbers each, so as
numpy calls their cost was the interpreter's, not the arithmetic's. :func:`vibration_packet`
runs them in one call: the axis sum, the band-pass's and the band split's lifted 3-sample
matrices (through ``np.dot``, the BLAS ``dgemv`` that numpy's ``@`` calls in
:meth:`LiftedStateSpace.process <teleoplab.haptics.lifted.LiftedStateSpace.process>`), and the
sub-band recursion's one implementation (:func:`~teleoplab.haptics.subband.subband_packet`). So
it returns the numbers of the pipeline's general path, stage by stage, to the bit
(tests/haptics/test_kernels.py). ``cache=True``: compiled once per installation.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from teleoplab.haptics.subband import subband_packet

FloatArray = NDArray[np.float64]


@njit(cache=True)
def vibration_packet(
    accel: FloatArray,
    rail: float,
    bp_block: FloatArray,
    bp_state: FloatArray,
    bank_block: FloatArray,
    bank_state: FloatArray,
    power: FloatArray,
    noise: FloatArray,
    learned: FloatArray,
    rates: FloatArray,
    settings: FloatArray,
    moving: bool,
    adapt: bool,
    last_good: FloatArray,
    gains: FloatArray,
    signal: FloatArray,
    ego: FloatArray,
) -> int:
    """Sum the axes, band-pass, split into bands and subtract the ego-vibration.

    ``accel`` ``(3, 3)`` (sample, axis); returns -1, touching nothing, when a sample is NaN
    or at the ``rail`` (the pipeline's general path repairs it), else the event flag (0 / 1).
    ``bp_block`` / ``bank_block``: the band-pass's and the band split's lifted 3-sample
    matrices, with their states (updated in place); ``power``, ``noise``, ``learned``,
    ``rates`` and ``settings`` as :func:`~teleoplab.haptics.subband.subband_packet` takes
    them. Writes ``last_good`` (the newest sample), ``gains``, ``signal`` and ``ego``
    (3 samples).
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
    band_power = np.empty(nb)
    for b in range(nb):  # (a*a + b*b + c*c) / 3, as SubbandSpectralSubtractor.process
        a0, a1, a2 = bands[0, b], bands[1, b], bands[2, b]
        band_power[b] = (a0 * a0 + a1 * a1 + a2 * a2) / 3
    event = subband_packet(band_power, moving, adapt, power, noise, learned, rates, settings, gains)
    signal[:] = np.dot(bands, gains)
    for s in range(3):
        ego[s] = y[s] - signal[s]
    return 1 if event else 0


_warmed = False


def warm_up() -> None:
    """Run the kernel once on scratch arrays (loading it from numba's cache, or compiling it)
    so that the first packet of a loop does not; later calls return at once."""
    global _warmed
    if not _warmed:
        z3 = np.zeros(3)
        vibration_packet(
            np.zeros((3, 3)),
            1.0,
            np.zeros((11, 11)),
            np.zeros(8),
            np.zeros((23, 11)),
            np.zeros(8),
            np.zeros(5),
            np.zeros((2, 5)),
            np.zeros(2),
            z3,
            np.zeros(5),
            False,
            True,
            z3.copy(),
            np.zeros(5),
            z3.copy(),
            z3.copy(),
        )
        _warmed = True


__all__ = ["vibration_packet", "warm_up"]
