"""Compiled inner loops of the block paths (numba): the sub-band gains, and each coil's
contact map, vibration gain, clipping and thermal limiter, over a block of packets at once.

Both are recursions from one packet (or sample) to the next, so numpy cannot vectorise them,
and in Python their per-packet cost dominated a simulated trial. Each kernel is the scalar
arithmetic of the per-tick code it mirrors (:meth:`SubbandSpectralSubtractor.process`,
:meth:`HapticRenderer._render_finger`, :meth:`CoilThermalLimiter.step_all`), in the same
order, with Python's min/max tie rules and without fast-math, so it returns the same numbers
(tests/haptics/test_blocks.py). ``cache=True`` keeps the compiled code next to this file: it
is compiled once per installation, not per process.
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
    event = False
    for k in range(band_power.shape[0]):
        event = subband_packet(
            band_power[k], moving[k], adapt[k], power, noise, learned, rates, settings, gains[k]
        )
    return event


@njit(cache=True)
def subband_packet(
    band_power: np.ndarray,
    moving: bool,
    adapt: bool,
    power: np.ndarray,
    noise: np.ndarray,
    learned: np.ndarray,
    rates: np.ndarray,
    settings: np.ndarray,
    gains: np.ndarray,
) -> bool:
    """One packet of :func:`subband_gains` (:meth:`SubbandSpectralSubtractor.process`'s
    envelopes, gated noise update and gains): ``band_power`` and ``gains`` ``(bands,)``, the
    state as there. Shared by the block and the tick kernels."""
    attack, release, noise_rate = rates[0], rates[1], rates[2]
    alpha, floor2, event_ratio = settings[0], settings[1], settings[2]
    learn_samples, n = settings[3], settings[4]
    nb = power.shape[0]
    for b in range(nb):
        p, pb = band_power[b], power[b]
        power[b] = pb + (attack if p > pb else release) * (p - pb)
    state = 1 if moving else 0
    learning = learned[state] < learn_samples
    total_power, total_noise = 0.0, 0.0  # left to right from 0, as Python's sum()
    for b in range(nb):
        total_power += power[b]
        total_noise += noise[state, b]
    event = (not learning) and total_power > event_ratio * total_noise
    if adapt and not event:
        step = n / (learned[state] + n) if learning else noise_rate
        for b in range(nb):
            noise[state, b] += step * (power[b] - noise[state, b])
        learned[state] += n
    for b in range(nb):
        pb = power[b]
        g2 = 1.0 - alpha * noise[state, b] / (1e-30 if pb < 1e-30 else pb)
        gains[b] = math.sqrt(floor2 if floor2 > g2 else g2)
    return event


@njit(cache=True)
def coil_block(  # one finger's coil over a block of ticks
    force_n: np.ndarray,
    stale: np.ndarray,
    moving: np.ndarray,
    vibration: np.ndarray,
    contact: np.ndarray,
    gains: np.ndarray,
    limiter: np.ndarray,
    sent: np.ndarray,
) -> tuple[float, float, float, bool]:
    """:meth:`HapticRenderer._render_finger` over ``m`` ticks: contact map, vibration gain,
    clipping at the coil's peak and the I²t limiter, sample by sample.

    ``force_n``/``stale``/``moving`` ``(m,)``, ``vibration`` ``(m, 3)`` (m/s²); ``contact`` =
    (threshold N, gain N/N, maximum N, retract N, contact on 0/1, vibration on 0/1);
    ``gains`` = (out still, out moving, in still, in moving); ``limiter`` = (heat, peak,
    continuous, budget, dt). Writes ``sent`` ``(m, 3)``; returns the last tick's contact
    command and rendered vibration, the heat afterwards and whether the last sample was limited.
    """
    threshold, c_gain, c_max, retract = contact[0], contact[1], contact[2], contact[3]
    contact_on, vibration_on = contact[4] > 0.0, contact[5] > 0.0
    heat, peak, continuous, budget, dt_s = (
        limiter[0],
        limiter[1],
        limiter[2],
        limiter[3],
        limiter[4],
    )
    fc2 = continuous * continuous
    contact_cmd, rendered, limiting = -retract, 0.0, False
    for k in range(force_n.shape[0]):
        touching = force_n[k] > threshold and not stale[k]
        contact_cmd = -retract
        if touching:
            f = c_gain * force_n[k]
            contact_cmd = c_max if c_max < f else f
        pressed = touching and contact_on
        base = contact_cmd if pressed else -retract
        if pressed:
            gain = gains[3] if moving[k] else gains[2]
        else:
            gain = gains[1] if moving[k] else gains[0]
        for j in range(vibration.shape[1]):
            d = base + gain * vibration[k, j] if vibration_on else base + 0.0
            sent[k, j], heat, limiting = coil_sample(d, peak, peak, fc2, budget, heat, dt_s)
        rendered = gain * vibration[k, vibration.shape[1] - 1]
    return contact_cmd, rendered, heat, limiting


__all__ = ["coil_block", "subband_gains"]


@njit(cache=True)
def coil_sample(
    demand_n: float,
    peak_n: float,
    limit_peak_n: float,
    continuous_n2: float,
    budget_n2s: float,
    heat_n2s: float,
    dt_s: float,
) -> tuple[float, float, bool]:
    """One coil sample: the demand clipped at the coil's ``peak_n``, then the I²t limiter
    (:meth:`CoilThermalLimiter.step_all`'s arithmetic, its peak ``limit_peak_n`` and the
    square of its continuous force ``continuous_n2``). Returns the force sent, the heat after
    it and whether the limiter cut the demand. Shared by the block and the tick kernels."""
    d = -peak_n if -peak_n > demand_n else demand_n
    d = peak_n if peak_n < d else d
    headroom = continuous_n2 + (budget_n2s - heat_n2s) / dt_s
    allowed = limit_peak_n
    if headroom < allowed * allowed:
        allowed = math.sqrt(continuous_n2 if continuous_n2 > headroom else headroom)
    force = -allowed if -allowed > d else d
    force = allowed if allowed < force else force
    limiting = allowed < limit_peak_n and abs(d) > allowed
    h = heat_n2s + (force * force - continuous_n2) * dt_s
    h = 0.0 if h < 0.0 else h
    return force, (budget_n2s if budget_n2s < h else h), limiting
