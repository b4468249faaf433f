"""The runtime's mapping during a targeting session: one block's mapping, then the next.

The three mappings of 3.3.2 are tested one after another in one session (one log, one clock,
as the study's). Swapping ``runtime.mapping`` in one tick would move the mapped hand by up to
tens of centimetres at once; the safety supervisor rightly rejects such a jump as a tracking
glitch and, as the rejections continue, stops the robot. So a switch blends: for ``blend_s``
the output moves from the old mapping's to the new one's with a minimum-jerk weight (Flash &
Hogan 1985), a motion the supervisor passes (it happens while the person answers the TLX, not
during a reach). Every output is kept, with its time, as the ``robot_desired`` sample of the
targeting session layout (the mapping's output before the workspace clamp).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from teleoplab.console.activities.calibration_motion import SampleLog
from teleoplab.errors import ConfigError
from teleoplab.runtime.backends.sim import minimum_jerk


class SwitchingMapping:
    """``transform_point(x, y)`` of the current mapping, blended from the previous one right
    after :meth:`switch_to`. ``now_s``: the session clock (the runtime's)."""

    dims = 2  # planar mappings (the runtime checks its seat against the arm)

    def __init__(self, mapping: Any, now_s: Callable[[], float], blend_s: float = 1.0) -> None:
        if not blend_s > 0:
            raise ConfigError(f"blend_s must be > 0, got {blend_s}")
        self.current = mapping
        self.previous: Any = None
        self.now_s = now_s
        self.blend_s = float(blend_s)
        self._from_s = 0.0
        self.desired = SampleLog(2)  # what the mapping asked for, drained into the log

    def switch_to(self, mapping: Any, t_s: float) -> float:
        """Start blending into ``mapping`` at ``t_s``; returns when the blend is over."""
        self.previous, self.current, self._from_s = self.current, mapping, float(t_s)
        return self._from_s + self.blend_s

    def cut_to(self, mapping: Any) -> None:
        """Hand the seat to ``mapping`` at once, without a blend: for a command source that
        starts exactly where the robot is commanded (the washout's programmed motion), so the
        person's hand, already mimicking, cannot pull the robot while a blend would run."""
        self.previous, self.current = None, mapping

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        t = self.now_s()
        x, y = self.current.transform_point(x_m, y_m)
        if self.previous is not None:
            if t < self._from_s + self.blend_s:
                w = minimum_jerk((t - self._from_s) / self.blend_s)
                px, py = self.previous.transform_point(x_m, y_m)
                x, y = px + w * (x - px), py + w * (y - py)
            else:
                self.previous = None
        self.desired.add(t, x, y)
        return x, y


__all__ = ["SwitchingMapping"]
