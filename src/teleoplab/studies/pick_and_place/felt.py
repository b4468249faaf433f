"""What the voice coils deliver to a person's fingertips, as the person feels it.

The coils' 3 kHz force samples of one 10 ms decision period (index and thumb, N) give the
pressure (the mean force, if pressing) and the felt vibration: what is left about the
window's straight-line trend (a pressure ramp is far below the Pacinian band, 40-800 Hz, and
is felt as pressure), weighted by frequency as the vibrotactile threshold rises above its
minimum: the threshold is U-shaped over frequency with its minimum near 250 Hz and rises
about 12 dB/octave above it (Verrillo; Brisben, Hsiao & Johnson 1999, J Neurophysiol
82:2386), so a component at f > 250 Hz is felt at (250 / f)² of its amplitude. The felt
vibration is the RMS of the weighted residual, in newtons of a 250 Hz vibration: the unit of
the person's threshold (:attr:`~teleoplab.operator.grasp_traits.GraspTraits.vibration_threshold_n`).
Below 250 Hz the weight is 1 (the chain's band-pass starts at 150 Hz, §4.3.2).
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray
from scipy import fft

COIL_RATE_HZ = 3000.0  # three coil samples per 1 ms tick (haptics.renderer)
THRESHOLD_MINIMUM_HZ = 250.0  # the threshold's minimum (Verrillo; Brisben et al. 1999)
THRESHOLD_SLOPE_DB_PER_OCTAVE = 12.0  # its rise above the minimum (same sources)
_WINDOW = 64  # samples a window holds at most (21 ms)


def threshold_weights(n: int, fs_hz: float = COIL_RATE_HZ) -> NDArray[np.float64]:
    """Amplitude weight of each ``rfft`` bin of an ``n``-sample window: 1 up to the threshold's
    minimum, falling at the threshold's slope above it."""
    f = fft.rfftfreq(n, 1.0 / fs_hz)
    octaves = np.log2(np.maximum(f, THRESHOLD_MINIMUM_HZ) / THRESHOLD_MINIMUM_HZ)
    return np.asarray(10.0 ** (-THRESHOLD_SLOPE_DB_PER_OCTAVE * octaves / 20.0))


def felt_vibration_rms(
    residual: NDArray[np.float64], fs_hz: float = COIL_RATE_HZ
) -> NDArray[np.float64]:
    """Threshold-weighted RMS (Parseval over ``rfft``) of each row of ``residual``."""
    n = residual.shape[-1]
    power = np.abs(fft.rfft(residual, axis=-1) * threshold_weights(n, fs_hz)) ** 2
    power[..., 1 : (n + 1) // 2] *= 2.0  # the negative frequencies (not the DC, not Nyquist)
    return np.asarray(np.sqrt(power.sum(axis=-1)) / n)


class FeltCoils:
    """What the voice coils delivered to the person's fingertips since their last decision.

    Collects the coils' samples over one decision period (:meth:`add`) and gives the
    person's percept of it (:meth:`take`): per finger the pressure and the felt vibration
    (see the module). The study's trial loop, the runtime's pick-and-place protocol and the
    vibration gains' calibration (:mod:`~teleoplab.studies.pick_and_place.vibration_gains`)
    feed one.
    """

    def __init__(self) -> None:
        self._buf = np.zeros((2, _WINDOW))
        self.n = 0

    def add(self, index: np.ndarray, thumb: np.ndarray) -> None:
        """The coil samples of some ticks, ``(ticks, 3)`` each (whole ticks while room lasts)."""
        ticks = min(len(index), (self._buf.shape[1] - self.n) // 3)
        if ticks > 0:
            end = self.n + 3 * ticks
            self._buf[0, self.n : end] = index[:ticks].ravel()
            self._buf[1, self.n : end] = thumb[:ticks].ravel()
            self.n = end

    def take(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((pressure_index_n, pressure_thumb_n), (vibration_index_n, vibration_thumb_n))``
        over the samples added since the last call, which it forgets."""
        samples = self._buf[:, : max(self.n, 1)]
        n = samples.shape[1]
        mean = np.add.reduce(samples, axis=1, keepdims=True) / n
        dev = samples - mean
        t, tt = _centred_ramp(n)
        if tt > 0:
            dev -= (dev @ t / tt)[:, None] * t  # (np.outer's own product, without its wrapper)
        rms = felt_vibration_rms(dev)
        self.n = 0
        p_index, p_thumb = np.maximum(mean[:, 0], 0.0).tolist()
        return (p_index, p_thumb), (float(rms[0]), float(rms[1]))


@functools.lru_cache(maxsize=8)
def _centred_ramp(n: int) -> tuple[np.ndarray, float]:
    """The sample indices of an ``n``-sample window about its centre, and their squared norm
    (the same every 10 ms decision: a window is three samples a tick for ten ticks)."""
    t = np.arange(n) - (n - 1) / 2.0
    t.flags.writeable = False
    return t, float(t @ t)


__all__ = ["FeltCoils", "felt_vibration_rms", "threshold_weights"]
