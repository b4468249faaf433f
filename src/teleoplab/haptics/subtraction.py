"""What an ego-vibration subtractor is (4.3.2): the seam between the vibrotactile pipeline and
its two methods, :class:`~teleoplab.haptics.subband.SubbandSpectralSubtractor` (the
low-latency default) and :class:`~teleoplab.haptics.frame_subtraction.FrameSpectralSubtractor`
(Boll's frames)."""

from __future__ import annotations

from typing import Protocol, Self

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class EgoSubtractor(Protocol):
    """Streaming subtraction of the robot's ego-vibration from band-passed samples."""

    #: the gains applied last (per band or per frequency bin)
    gains_: FloatArray
    #: whether the last block held an event (a transient above the noise estimate)
    event_: bool

    @property
    def latency_samples(self) -> int:
        """Structural delay of the signal path, in samples."""
        ...

    def reset(self) -> None: ...

    def process(
        self,
        x: FloatArray,
        *,
        moving: bool = False,
        adapt: bool = True,
        leader: Self | None = None,
    ) -> FloatArray:
        """The next block with the ego-vibration removed; with ``leader`` (a subtractor of the
        same kind that has just processed the same block of the full signal) its gains are
        applied instead of estimated."""
        ...

    def noise_rms(self, moving: bool = False) -> float:
        """RMS of the ego-vibration estimate for the still or the moving gripper."""
        ...


__all__ = ["EgoSubtractor"]
