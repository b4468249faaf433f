"""Three accelerometer axes → one vibration signal (4.3.2).

- ``sum``: the dissertation's choice — add the axes; no delay, "a good temporal and spectral
  match with the original three-axis signal" (Landin et al. 2010, the dissertation's [57]).
- ``dft321``: Landin, Romano, McMahan & Kuchenbecker 2010 ("Dimensional reduction of
  high-frequency accelerations for haptic rendering", EuroHaptics): per frame, magnitude
  ``sqrt(Σ|A_i(f)|²)`` and the phase of ``Σ A_i(f)``, then the inverse transform. It keeps the
  spectral energy of all three axes and is rotation-invariant, but being frame-based it adds a
  window of delay (``frame − 1`` samples, 10.3 ms at 32 samples).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import ConfigError
from teleoplab.haptics.overlap_add import StreamingOverlapAdd

FloatArray = NDArray[np.float64]
REDUCTIONS = ("sum", "dft321")


def _dft321(spectra: NDArray[np.complex128]) -> NDArray[np.complex128]:
    magnitude = np.sqrt((spectra.real**2 + spectra.imag**2).sum(axis=0))
    phase = np.angle(spectra.sum(axis=0))
    reduced: NDArray[np.complex128] = magnitude * np.exp(1j * phase)
    return reduced


class AxisReducer:
    """Streaming reduction of ``(3, n)`` accelerations to ``(n,)``; ``latency_samples`` says
    how much it delays."""

    def __init__(self, method: str = "sum", *, frame: int = 32) -> None:
        if method not in REDUCTIONS:
            raise ConfigError(f"unknown reduction {method!r}; choose one of {REDUCTIONS}")
        self.method = method
        self._ola = StreamingOverlapAdd(frame, _dft321, channels=3) if method == "dft321" else None

    @property
    def latency_samples(self) -> int:
        return 0 if self._ola is None else self._ola.latency_samples

    def reset(self) -> None:
        if self._ola is not None:
            self._ola.reset()

    def process(self, xyz: FloatArray) -> FloatArray:
        """``xyz`` shape ``(3, n)`` in m/s² → ``(n,)``."""
        if self._ola is None:
            return np.asarray(xyz.sum(axis=0))
        return self._ola.process(xyz)


__all__ = ["REDUCTIONS", "AxisReducer"]
