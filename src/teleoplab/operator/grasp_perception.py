"""What reaches a simulated person, and when: the stimuli of one 10 ms operator tick, kept in a
history so each channel reads them with its own latency (vision also only at the robot camera's
15 frames/s, §5.2.1).

The stimuli are physical: the scene as the camera shows it (the person adds noise and
thresholds), the device's own aperture (proprioception), the motor's force on the fingers and
what the voice coils deliver to each fingertip (pressure, vibration). No condition flag is
in here: a modality that is off simply delivers nothing.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

CAMERA_FPS = 15.0


@dataclass(frozen=True)
class Stimuli:
    """Everything physically available at ``t_s`` (table frame, SI units)."""

    t_s: float
    hand_m: np.ndarray  # the robot hand (pads' centre) as the camera shows it
    object_m: np.ndarray  # the object's base centre
    object_tilt_rad: float
    gaps_m: tuple[float, float]  # finger pad to object surface, left and right (< 0: pressed)
    object_lift_m: float  # object base above the support under it
    wall_deflection_m: float  # cup dent seen (0 for the block)
    own_aperture_m: float  # the person's finger-thumb aperture (device)
    felt_force_n: float  # motor force pushing the fingers open (N)
    pressure_n: tuple[float, float]  # coil platforms on index and thumb (N)
    vibration_n: tuple[float, float]  # RMS vibratory force on index and thumb (N)
    object_yaw_rad: float = 0.0  # the object's heading about the vertical, as the camera shows


class StimulusHistory:
    """Stimuli in time order; ``seen(t, latency)`` and ``felt(t, latency)`` read the past."""

    def __init__(self, horizon_s: float = 1.0) -> None:
        self._t: list[float] = []
        self._s: list[Stimuli] = []
        self._horizon = horizon_s

    def add(self, stimuli: Stimuli) -> None:
        self._t.append(stimuli.t_s)
        self._s.append(stimuli)
        if len(self._t) > 400 and self._t[0] < stimuli.t_s - self._horizon:
            cut = bisect_right(self._t, stimuli.t_s - self._horizon) - 1
            del self._t[:cut], self._s[:cut]

    def felt(self, t_s: float, latency_s: float) -> Stimuli | None:
        """The stimuli of ``latency_s`` ago (``None`` before the first)."""
        i = bisect_right(self._t, t_s - latency_s) - 1
        return self._s[i] if i >= 0 else None

    def seen(self, t_s: float, latency_s: float) -> Stimuli | None:
        """The last camera frame that had reached the eye ``latency_s`` ago."""
        frame_t = np.floor((t_s - latency_s) * CAMERA_FPS) / CAMERA_FPS
        return self.felt(frame_t + 1e-9, 0.0)

    def window(self, t_s: float, latency_s: float, length_s: float) -> list[Stimuli]:
        lo = bisect_right(self._t, t_s - latency_s - length_s)
        hi = bisect_right(self._t, t_s - latency_s)
        return self._s[lo:hi]
