"""Low-latency sub-band spectral subtraction of the robot's ego-vibration.

Frame-based spectral subtraction (Boll 1979) delays the signal by at least one frame, ≥ 10.7 ms
for 32 samples at 3 kHz, too slow for a 5 ms budget. This variant works on sub-band signals
instead of frames:

1. *Band split*: a subtractive ("derived") crossover chain (Lipshitz & Vanderkooy 1983): band 1
   is a 2nd-order Butterworth low-pass of the signal at the first crossover, band 2 the low-pass
   of what is left at the next crossover, and so on; the last band is the remainder. The bands
   therefore add up to the input *exactly*, with no delay: with every gain at 1 the signal
   passes untouched, and with every gain at ``g`` it is scaled by ``g``.
2. *Band power*: each band's power follows a fast-attack, slower-release envelope.
3. *Noise tracking*: per band, the ego-vibration power is a recursive average of the band power
   (time constant ``noise_time_s``) updated only while no event is present — an event is the
   total power exceeding ``event_ratio`` times the noise estimate (recursive averaging gated on
   "no event"; state-conditioned templates after Ince et al. 2009 — one for a still and one for
   a moving gripper, the state McMahan & Kuchenbecker 2012 found to drive the PR2's
   ego-vibration).
4. *Gains*: power subtraction with over-subtraction ``α`` and a spectral floor ``β`` (Berouti,
   Schwartz & Makhoul 1979): ``G_b = sqrt(max(1 − α·N_b/P_b, β²))``; output ``Σ G_b·band_b``.

The latency is the gains' reaction time (the envelope's attack), not a frame. The whole band
split is one linear system, advanced by one lifted matrix product per packet
(:class:`~teleoplab.haptics.lifted.LiftedStateSpace`). Steps 2–4 are a recursion from packet to
packet that numpy cannot vectorise: :func:`subband_packet`, compiled, is their one
implementation, run by :meth:`SubbandSpectralSubtractor.process`, by its block form
:meth:`~SubbandSpectralSubtractor.process_packets` and inside the vibrotactile pipeline's packet
kernel (:mod:`~teleoplab.haptics.vibrotactile_packet`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy import signal

from teleoplab.errors import ConfigError
from teleoplab.haptics.bandpass import ACCEL_RATE_HZ
from teleoplab.haptics.lifted import LiftedStateSpace

FloatArray = NDArray[np.float64]


@njit(cache=True)
def subband_packet(
    band_power: FloatArray,
    moving: bool,
    adapt: bool,
    power: FloatArray,
    noise: FloatArray,
    learned: FloatArray,
    rates: FloatArray,
    settings: FloatArray,
    gains: FloatArray,
) -> bool:
    """Steps 2 to 4 for one packet: the envelopes, the gated noise update and the gains.

    ``band_power`` ``(bands,)``: the packet's mean band power; ``power`` ``(bands,)``,
    ``noise`` ``(2, bands)`` (still, moving) and ``learned`` ``(2,)`` (samples learned per
    template) are the carried state, updated in place; ``rates`` = (attack, release, noise
    rate) per packet; ``settings`` = (over-subtraction, floor², event ratio, samples to learn,
    samples per packet). Writes ``gains`` ``(bands,)``; returns whether an event is present.
    Python's min/max tie rules, sums from the left, no fast-math.
    """
    attack, release, noise_rate = rates[0], rates[1], rates[2]
    alpha, floor2, event_ratio = settings[0], settings[1], settings[2]
    learn_samples, n = settings[3], settings[4]
    nb = power.shape[0]
    for b in range(nb):
        p, pb = band_power[b], power[b]
        power[b] = pb + (attack if p > pb else release) * (p - pb)
    state = 1 if moving else 0
    learning = learned[state] < learn_samples
    total_power, total_noise = 0.0, 0.0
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
def subband_packets(
    band_power: FloatArray,
    moving: NDArray[np.bool_],
    adapt: NDArray[np.bool_],
    power: FloatArray,
    noise: FloatArray,
    learned: FloatArray,
    rates: FloatArray,
    settings: FloatArray,
    gains: FloatArray,
) -> bool:
    """:func:`subband_packet` for ``m`` consecutive packets: ``band_power`` and ``gains``
    ``(m, bands)``, ``moving`` and ``adapt`` ``(m,)``; returns the last packet's event flag."""
    event = False
    for k in range(band_power.shape[0]):
        event = subband_packet(
            band_power[k], moving[k], adapt[k], power, noise, learned, rates, settings, gains[k]
        )
    return event


def complementary_bank(crossovers_hz: FloatArray, fs_hz: float) -> LiftedStateSpace:
    """State-space of the subtractive crossover chain: one output per band, summing to input."""
    stages = [signal.tf2ss(*signal.butter(2, f, "low", fs=fs_hz)) for f in crossovers_hz]
    ns = 2 * len(stages)
    A, B = np.zeros((ns, ns)), np.zeros(ns)
    rows, feed = [], []
    rest_c, rest_d = np.zeros(ns), 1.0  # the remainder as (state row, input gain)
    for i, (a_i, b_i, c_i, d_i) in enumerate(stages):
        s = slice(2 * i, 2 * i + 2)
        band_c = d_i[0, 0] * rest_c
        band_c[s] += c_i[0]
        band_d = d_i[0, 0] * rest_d
        A[s, :] = np.outer(b_i[:, 0], rest_c)
        A[s, s] += a_i
        B[s] = b_i[:, 0] * rest_d
        rows.append(band_c)
        feed.append(band_d)
        rest_c, rest_d = rest_c - band_c, rest_d - band_d
    rows.append(rest_c)
    feed.append(rest_d)
    return LiftedStateSpace(A, B, np.array(rows), np.array(feed))


class SubbandSpectralSubtractor:
    """Streaming sub-band spectral subtraction; ``gains_``, ``power_``, ``noise_power_``,
    ``event_`` are observable."""

    def __init__(
        self,
        *,
        n_bands: int = 5,
        low_hz: float = 150.0,
        high_hz: float = 750.0,
        over_subtraction: float = 2.5,
        floor: float = 0.1,
        attack_s: float = 1e-3,
        release_s: float = 0.01,
        noise_time_s: float = 0.5,
        event_ratio: float = 3.0,
        learn_s: float = 0.5,
        fs_hz: float = ACCEL_RATE_HZ,
    ) -> None:
        if n_bands < 2 or not 0 < low_hz < high_hz < fs_hz / 2:
            raise ConfigError("need n_bands >= 2 and 0 < low_hz < high_hz < fs/2")
        if over_subtraction <= 0 or not 0 < floor <= 1 or event_ratio <= 1:
            raise ConfigError("need over_subtraction > 0, 0 < floor <= 1, event_ratio > 1")
        if min(attack_s, release_s, noise_time_s) <= 0 or learn_s < 0:
            raise ConfigError("time constants must be positive")
        self.n_bands, self.fs_hz = n_bands, fs_hz
        self.over_subtraction, self.floor, self.event_ratio = over_subtraction, floor, event_ratio
        self.attack_s, self.release_s, self.noise_time_s = attack_s, release_s, noise_time_s
        self.learn_s = learn_s
        self.crossovers_hz = np.linspace(low_hz, high_hz, n_bands + 1)[1:-1]
        self.bank = complementary_bank(self.crossovers_hz, fs_hz)
        self._kernel_args: dict[int, tuple[FloatArray, FloatArray]] = {}
        self.reset()
        _warm_up()

    def reset(self) -> None:
        nb = self.n_bands
        self.bank.reset()
        # per-band state in arrays the compiled kernels update in place
        self._power = np.zeros(nb)
        self._noise = np.zeros((2, nb))
        self._learned = np.zeros(2)
        self.gains_ = np.ones(nb)
        self.event_ = False

    @property
    def power_(self) -> FloatArray:
        """Each band's followed power (envelope), (m/s²)²."""
        return np.array(self._power)

    @property
    def noise_power_(self) -> FloatArray:
        """Ego-vibration power per band, shape (2, n_bands): still, moving."""
        return np.array(self._noise)

    def process(
        self,
        x: FloatArray,
        *,
        moving: bool = False,
        adapt: bool = True,
        leader: SubbandSpectralSubtractor | None = None,
    ) -> FloatArray:
        """Subtract the ego-vibration from the next block of band-passed samples.

        With ``leader`` (which has just processed the same block of the full signal), apply its
        gains instead of estimating: for a fixed gain trajectory the method is linear, so
        followers fed the transient and the ego-vibration alone split the output exactly.
        """
        n = len(x)
        if n == 0:
            return np.zeros(0)
        bands = self.bank.process(np.asarray(x, dtype=np.float64))
        if leader is not None:
            self.gains_ = leader.gains_
            return bands @ self.gains_
        if n == 3:  # the 1 kHz packet: (a*a + b*b + c*c) / 3 per band, as the packet kernels
            sq = bands * bands
            band_power = (sq[0] + sq[1] + sq[2]) / 3
        else:
            band_power = np.einsum("kb,kb->b", bands, bands) / n
        rates, settings = self._kernel_constants(n)
        gains = np.empty(self.n_bands)
        self.event_ = subband_packet(
            band_power,
            bool(moving),
            bool(adapt),
            self._power,
            self._noise,
            self._learned,
            rates,
            settings,
            gains,
        )
        self.gains_ = gains
        return bands @ gains

    def process_packets(
        self, x: FloatArray, moving: NDArray[np.bool_], adapt: NDArray[np.bool_]
    ) -> FloatArray:
        """:meth:`process` over consecutive packets ``x`` of shape ``(m, 3)`` at once (each
        packet's ``moving`` and ``adapt``); returns the outputs ``(m, 3)``; ``event_`` and
        ``gains_`` are the last packet's. The band split and the band powers do not depend on
        the gains, so they are computed for all packets first; only the envelopes, the noise
        estimate and the gains are a recursion from packet to packet (:func:`subband_packets`).
        The numbers are :meth:`process`'s up to the rounding of the longer lifted filter block
        (~1e-13 relative; tests/haptics/test_blocks.py)."""
        m, n = x.shape
        if n != 3:  # other packet sizes: one by one
            runs = zip(x, moving, adapt, strict=True)
            outs = [self.process(xp, moving=mv, adapt=ad) for xp, mv, ad in runs]
            return np.array(outs).reshape(m, n)
        # the band split over the whole block in one lifted product (the same filter as
        # packet by packet; only the rounding of its block matrix differs: ~1e-13 relative)
        bands = self.bank.process(np.ascontiguousarray(x).reshape(-1)).reshape(m, n, -1)
        sq = bands * bands
        band_power = (sq[:, 0] + sq[:, 1] + sq[:, 2]) / 3  # (a*a + b*b + c*c) / 3, per band
        gains = np.empty((m, self.n_bands))
        rates, settings = self._kernel_constants(n)
        self.event_ = subband_packets(
            band_power,
            np.asarray(moving, dtype=np.bool_),
            np.asarray(adapt, dtype=np.bool_),
            self._power,
            self._noise,
            self._learned,
            rates,
            settings,
            gains,
        )
        self.gains_ = gains[-1]
        out: FloatArray = np.einsum("psb,pb->ps", bands, gains)
        return out

    def _kernel_constants(self, n: int) -> tuple[FloatArray, FloatArray]:
        """The rates and settings the kernels take, for ``n``-sample packets: (attack,
        release, noise rate) and (over-subtraction, floor², event ratio, samples to learn,
        samples per packet)."""
        if n not in self._kernel_args:
            taus = (self.attack_s, self.release_s, self.noise_time_s)
            rates = [1.0 - math.exp(-n / (self.fs_hz * tau)) for tau in taus]
            settings = [self.over_subtraction, self.floor * self.floor, self.event_ratio]
            settings += [self.learn_s * self.fs_hz, float(n)]
            self._kernel_args[n] = (np.array(rates), np.array(settings))
        return self._kernel_args[n]

    @property
    def latency_samples(self) -> int:
        """Structural delay on the signal path: none (the gains react; nothing is framed)."""
        return 0

    def noise_rms(self, moving: bool = False) -> float:
        """RMS of the ego-vibration estimate (all bands) for the given gripper state."""
        return math.sqrt(sum(self._noise[int(moving)]))


_warmed = False


def _warm_up() -> None:
    """Run both kernels once on scratch arrays (loading them from numba's cache, or compiling
    them) so that no packet of a loop does; later calls return at once."""
    global _warmed
    if not _warmed:
        z, flags = np.zeros((1, 2)), np.zeros(1, dtype=np.bool_)
        args = (np.zeros(2), np.zeros((2, 2)), np.zeros(2), np.ones(3), np.ones(5))
        subband_packet(z[0], False, True, *args, np.zeros(2))
        subband_packets(z, flags, flags, *args, z.copy())
        _warmed = True


__all__ = ["SubbandSpectralSubtractor", "complementary_bank", "subband_packet", "subband_packets"]
