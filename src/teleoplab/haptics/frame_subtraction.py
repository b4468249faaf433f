"""Frame-based adaptive spectral subtraction (Boll 1979; Berouti et al. 1979).

The method of 4.3.2 ("short segments of the time domain acceleration signal are transformed to
the frequency domain, where a continually updated estimate of the robot's ego-vibration spectrum
is subtracted"), after McMahan & Kuchenbecker 2012 on the PR2: per frame, the power spectrum
``|X|²`` is compared with the noise estimate ``N``; the gain is
``sqrt(max(1 − α·N/|X|², β²))`` (over-subtraction α, spectral floor β against musical noise) and
the noisy phase is kept. ``N`` is a recursive average of frames with no event (frame power
below ``event_ratio`` times the noise power), with one template per gripper state (still,
moving). The output is delayed by ``frame − 1`` samples (10.3 ms at 32 samples and 3 kHz), which
is why :class:`~teleoplab.haptics.subband.SubbandSpectralSubtractor` is the real-time default.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import ConfigError
from teleoplab.haptics.bandpass import ACCEL_RATE_HZ
from teleoplab.haptics.overlap_add import StreamingOverlapAdd

FloatArray = NDArray[np.float64]


class FrameSpectralSubtractor:
    """Streaming STFT spectral subtraction with ``frame`` samples per frame (50 % overlap)."""

    def __init__(
        self,
        frame: int = 64,
        *,
        over_subtraction: float = 1.5,
        floor: float = 0.1,
        noise_time_s: float = 0.5,
        event_ratio: float = 3.0,
        learn_s: float = 0.5,
        fs_hz: float = ACCEL_RATE_HZ,
    ) -> None:
        if over_subtraction <= 0 or not 0 < floor <= 1 or event_ratio <= 1 or noise_time_s <= 0:
            raise ConfigError("need over_subtraction > 0, 0 < floor <= 1, event_ratio > 1")
        self.frame, self.fs_hz = frame, fs_hz
        self.over_subtraction, self.floor, self.event_ratio = over_subtraction, floor, event_ratio
        self.noise_time_s, self.learn_s = noise_time_s, learn_s
        self._ola = StreamingOverlapAdd(frame, self._subtract)
        self._rate = 1.0 - math.exp(-self._ola.hop / (fs_hz * noise_time_s))
        self.reset()

    @property
    def latency_samples(self) -> int:
        return self._ola.latency_samples

    def reset(self) -> None:
        self._ola.reset()
        bins = self.frame // 2 + 1
        self.noise_power_ = np.zeros((2, bins))
        self._learned = np.zeros(2)
        self.gains_ = np.ones(bins)
        self.event_ = False
        self._state, self._adapt = 0, True
        self._leader: FrameSpectralSubtractor | None = None

    def process(
        self,
        x: FloatArray,
        *,
        moving: bool = False,
        adapt: bool = True,
        leader: FrameSpectralSubtractor | None = None,
    ) -> FloatArray:
        """Subtract from the next block of band-passed samples; output delayed by frame − 1.

        With ``leader`` (same frame size, just fed the same block of the full signal, blocks no
        longer than a hop) its frame gains are applied instead of estimated; see
        :meth:`SubbandSpectralSubtractor.process`.
        """
        self._state, self._adapt, self._leader = int(moving), adapt, leader
        return self._ola.process(np.asarray(x, dtype=np.float64))

    def _subtract(self, spectra: NDArray[np.complex128]) -> NDArray[np.complex128]:
        spec = spectra[0]
        if self._leader is not None:
            self.gains_ = self._leader.gains_
            followed: NDArray[np.complex128] = spec * self.gains_
            return followed
        power = spec.real**2 + spec.imag**2
        noise = self.noise_power_[self._state]
        learning = self._learned[self._state] < self.learn_s * self.fs_hz
        self.event_ = (not learning) and power.sum() > self.event_ratio * noise.sum()
        if self._adapt and not self.event_:
            hop = self._ola.hop
            rate = hop / (self._learned[self._state] + hop) if learning else self._rate
            noise += rate * (power - noise)
            self._learned[self._state] += hop
        ratio = noise / np.maximum(power, 1e-30)
        self.gains_ = np.sqrt(np.maximum(1.0 - self.over_subtraction * ratio, self.floor**2))
        subtracted: NDArray[np.complex128] = spec * self.gains_
        return subtracted

    def noise_rms(self, moving: bool = False) -> float:
        """RMS (per sample) of the ego-vibration estimate for the given gripper state."""
        w2 = float((self._ola.window**2).sum())
        p = self.noise_power_[int(moving)]
        total = p[0] + 2 * p[1:-1].sum() + p[-1]  # Parseval over the one-sided spectrum
        return math.sqrt(total / (self.frame * w2))


__all__ = ["FrameSpectralSubtractor"]
