"""The vibrotactile band-pass: Butterworth 150–750 Hz on the 3 kHz accelerometer (4.3.2).

4.3.2 says "a fourth order 150 to 750 Hz Butterworth bandpass filter". In MATLAB and scipy,
``butter(4, [150, 750], 'bandpass')`` returns an 8th-order filter (each low-pass pole becomes a
pole pair), and a lab writing "fourth order" most likely meant that call. We implement the
8th-order filter by default: it is what the call gives, and the band-pass exists to "remove ...
a strong signal at 1000 Hz" — at 1 kHz the 8th-order filter attenuates by 23 dB, a true 4th-order
one by only 12 dB. Its cost is delay: the group delay at 250–335 Hz is about 1.3–1.9 ms (a
4th-order filter about 0.7–1.1 ms), which fits the 5 ms budget with the sub-band subtraction.
``order`` is the band-pass's own order (the number of poles, even); scipy's ``N`` is half of it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from teleoplab.errors import ConfigError
from teleoplab.haptics.lifted import LiftedStateSpace, sos_state_space

ACCEL_RATE_HZ = 3000.0


def design_bandpass(
    order: int = 8, low_hz: float = 150.0, high_hz: float = 750.0, fs_hz: float = ACCEL_RATE_HZ
) -> NDArray[np.float64]:
    """Second-order sections of the Butterworth band-pass of total order ``order`` (even)."""
    if order < 2 or order % 2:
        raise ConfigError(f"band-pass order must be an even number >= 2, got {order}")
    if not 0 < low_hz < high_hz < fs_hz / 2:
        raise ConfigError(
            f"need 0 < low_hz < high_hz < fs/2 = {fs_hz / 2}, got {low_hz}, {high_hz}"
        )
    sos = signal.butter(order // 2, [low_hz, high_hz], "bandpass", fs=fs_hz, output="sos")
    return np.asarray(sos, dtype=np.float64)


class StreamingBandpass:
    """The band-pass run block by block with carried state.

    ``method="sosfilt"`` streams with ``scipy.signal.sosfilt`` and its ``zi``; ``"lifted"``
    (the default) advances the same sections' state-space by a whole block in one matrix
    product (:mod:`~teleoplab.haptics.lifted`), ten times cheaper for 3-sample packets. Both
    give, for any split of a signal, the output of ``sosfilt`` on the whole signal.
    """

    def __init__(
        self,
        order: int = 8,
        low_hz: float = 150.0,
        high_hz: float = 750.0,
        fs_hz: float = ACCEL_RATE_HZ,
        *,
        method: str = "lifted",
    ) -> None:
        if method not in ("lifted", "sosfilt"):
            raise ConfigError(f"method must be 'lifted' or 'sosfilt', got {method!r}")
        self.order, self.low_hz, self.high_hz, self.fs_hz = order, low_hz, high_hz, fs_hz
        self.method = method
        self.sos = design_bandpass(order, low_hz, high_hz, fs_hz)
        self._lifted = LiftedStateSpace(*sos_state_space(self.sos))
        self.reset()

    @property
    def lifted(self) -> LiftedStateSpace:
        """The sections' state-space, which ``method="lifted"`` advances."""
        return self._lifted

    def reset(self) -> None:
        self._zi = np.zeros((self.sos.shape[0], 2))
        self._lifted.reset()

    def process(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Filter the next block of samples (any length)."""
        if self.method == "lifted":
            return self._lifted.process(np.asarray(x, dtype=np.float64))[:, 0]
        y, self._zi = signal.sosfilt(self.sos, x, zi=self._zi)
        return np.asarray(y)

    def zero_phase(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Offline zero-phase version (``sosfiltfilt``): the latency reference."""
        return np.asarray(signal.sosfiltfilt(self.sos, x))


__all__ = ["ACCEL_RATE_HZ", "StreamingBandpass", "design_bandpass"]
