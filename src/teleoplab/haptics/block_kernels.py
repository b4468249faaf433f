"""Compiled inner loops of the block paths (numba): the sub-band gains and the coils' thermal
limiter, run over a block of packets or samples at once.

Both are recursions from one packet (or sample) to the next, so numpy cannot vectorise them,
and in Python their per-packet cost dominated a simulated trial. Each kernel is the scalar
arithmetic of the per-tick code it mirrors (:meth:`SubbandSpectralSubtractor.process`,
:meth:`CoilThermalLimiter.step`), in the same order and without fast-math, so it returns the
same numbers (tests/haptics/test_blocks.py). ``cache=True`` keeps the compiled code next to
this file: it is compiled once per installation, not per process.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def subband_gains(
    band_power: np.ndarray,
    moving: np.ndarray,
    adapt: np.ndarray,
    power: np.ndarray,
    noise: np.ndarray,
    learned: np.ndarray,
    rates: np.ndarray,
    settings: np.ndarray,
    gains: np.ndarray,
) -> bool:
    """Envelopes, gated noise tracking and gains for each packet of ``n_samples`` samples.

    ``band_power`` ``(m, bands)`` is each packet's mean band power; ``power`` ``(bands,)``,
    ``noise`` ``(2, bands)`` and ``learned`` ``(2,)`` are the carried state (updated in
    place); ``rates`` = (attack, release, noise rate); ``settings`` = (over-subtraction,
    floor², event ratio, samples to learn, samples per packet). Writes ``gains`` ``(m, bands)``
    and returns the last packet's event flag.
    """
    attack, release, noise_rate = rates[0], rates[1], rates[2]
    alpha, floor2, event_ratio = settings[0], settings[1], settings[2]
    learn_samples, n = settings[3], settings[4]
    nb = power.shape[0]
    event = False
    for k in range(band_power.shape[0]):
        for b in range(nb):
            p, pb = band_power[k, b], power[b]
            power[b] = pb + (attack if p > pb else release) * (p - pb)
        state = 1 if moving[k] else 0
        learning = learned[state] < learn_samples
        total_power, total_noise = 0.0, 0.0
        for b in range(nb):
            total_power += power[b]
            total_noise += noise[state, b]
        event = (not learning) and total_power > event_ratio * total_noise
        if adapt[k] and not event:
            step = n / (learned[state] + n) if learning else noise_rate
            for b in range(nb):
                noise[state, b] += step * (power[b] - noise[state, b])
            learned[state] += n
        for b in range(nb):
            pb = power[b]
            g2 = 1.0 - alpha * noise[state, b] / (1e-30 if pb < 1e-30 else pb)
            gains[k, b] = math.sqrt(floor2 if floor2 > g2 else g2)
    return event


@njit(cache=True)
def thermal_limit(
    demands: np.ndarray,
    sent: np.ndarray,
    heat: float,
    peak: float,
    continuous: float,
    budget: float,
    dt_s: float,
) -> tuple[float, bool]:
    """The I²t limiter over consecutive force demands (N); writes ``sent`` and returns the
    heat budget used afterwards and whether the last sample was limited."""
    fc2 = continuous * continuous
    limiting = False
    for i in range(demands.shape[0]):
        demand = demands[i]
        headroom = fc2 + (budget - heat) / dt_s
        allowed = peak
        if headroom < allowed * allowed:
            allowed = math.sqrt(fc2 if fc2 > headroom else headroom)
        # min/max written out with Python's tie and NaN rules: the same numbers as step()
        force = -allowed if -allowed > demand else demand
        force = allowed if allowed < force else force
        limiting = allowed < peak and abs(demand) > allowed
        h = heat + (force * force - fc2) * dt_s
        h = 0.0 if h < 0.0 else h
        heat = budget if budget < h else h
        sent[i] = force
    return heat, limiting


__all__ = ["subband_gains", "thermal_limit"]
