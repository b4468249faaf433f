"""The wrist accelerometer's pre-computed second of noise, fan line and motor tones.

:class:`~teleoplab.sim.sensors.WristAccelerometer` draws its sensor noise, arm-motion noise,
fan line and gear-mesh tones for 1000 packets at once (one second of 3 kHz samples: 18,000
normal draws and 9,000 sines, ~0.4 ms), which inside one 1 kHz tick would make that tick miss
its deadline on a loaded machine. :class:`NoiseSecond` builds the *next* second a slice at a
time, one small job per :meth:`~NoiseSecond.work` call (a loop makes one every ten ticks),
and :meth:`~NoiseSecond.finish` completes what is left and assembles the arrays. The draws come
from the same generator in the same order and every array is the same expression over the
same whole-second inputs as :meth:`~NoiseSecond.finish` alone would use, so the second is
the same to the bit (tests/sim/test_wrist_accelerometer.py).
"""

from __future__ import annotations

import numpy as np

PACKETS = 1000  # one second of 1 kHz packets
SAMPLES = 3 * PACKETS
DRAWS_PER_JOB = 200  # normal draws per work() call: 90 calls draw the 18,000
AXIS_TONE_GAINS = np.array([0.0, 1.0, 0.5])  # the gear-mesh tones on (x, y, z)


class NoiseSecond:
    """One second ``(PACKETS, 3, 3)`` of ``base`` (sensor noise + fan line on x),
    ``arm`` (unit arm-motion noise) and ``tone`` (gear-mesh tones), from sample
    ``first_sample`` on; ``fan`` = (rad per sample, m/s²), ``tones_rad`` per sample."""

    def __init__(
        self,
        rng: np.random.Generator,
        noise_m_s2: float,
        fan: tuple[float, float],
        tones_rad: np.ndarray,
        first_sample: int,
    ) -> None:
        self._rng, self._noise, self._fan, self._tones = rng, noise_m_s2, fan, tones_rad
        self.first_sample = first_sample
        self._idx = first_sample + np.arange(SAMPLES)
        self._normals = np.empty(2 * 9 * PACKETS)  # base's draws, then arm's
        self._drawn = 0
        self._fan_line: np.ndarray | None = None
        self._tone_sum: np.ndarray | None = None

    def work(self) -> bool:
        """Do the next job (a slice of draws, the fan line, or the tones); False when none
        is left."""
        if self._drawn < len(self._normals):
            n = min(DRAWS_PER_JOB, len(self._normals) - self._drawn)
            self._normals[self._drawn : self._drawn + n] = self._rng.standard_normal(n)
            self._drawn += n
        elif self._fan_line is None:
            self._fan_line = self._fan[1] * np.sin(self._fan[0] * self._idx)
        elif self._tone_sum is None:
            self._tone_sum = np.sin(self._tones[:, None] * self._idx).sum(axis=0)
        else:
            return False
        return True

    def finish(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Complete the jobs left; ``(base, arm, tone)``, each ``(PACKETS, 3, 3)``."""
        while self.work():
            pass
        assert self._fan_line is not None and self._tone_sum is not None
        half = 9 * PACKETS
        base = self._noise * self._normals[:half].reshape(PACKETS, 3, 3)
        base[:, :, 0] += self._fan_line.reshape(PACKETS, 3)
        arm = self._normals[half:].reshape(PACKETS, 3, 3)
        tone = self._tone_sum.reshape(PACKETS, 3, 1) * AXIS_TONE_GAINS
        return base, arm, tone


__all__ = ["PACKETS", "NoiseSecond"]
