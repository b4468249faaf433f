"""What the chain had to fix, counted over the hand samples it read (a study reports them).

Per sample: whether the supervisor clamped its target onto the robot's workspace, and whether
it was rejected as a gap (flagged invalid, or not a number: the tracker lost the hand); runs of
gap samples are counted as episodes. A sample rejected as a jump is neither (it is an event).
"""

from __future__ import annotations

from dataclasses import dataclass

from teleoplab.runtime.safety import SafetyOutput

_GAPS = ("invalid", "nan")


@dataclass
class ChainCounts:
    samples: int = 0
    clamped: int = 0
    gap_samples: int = 0
    gap_episodes: int = 0
    _in_gap: bool = False

    def count(self, out: SafetyOutput) -> None:
        """One sample's tick: the supervisor's output for it."""
        self.samples += 1
        gap = out.rejected in _GAPS
        if gap:
            self.gap_samples += 1
            self.gap_episodes += not self._in_gap
        elif out.clamped and not out.rejected:
            self.clamped += 1
        self._in_gap = gap

    def as_dict(self) -> dict[str, int]:
        return {
            "samples": self.samples,
            "clamped_samples": self.clamped,
            "gap_samples": self.gap_samples,
            "gap_episodes": self.gap_episodes,
        }


__all__ = ["ChainCounts"]
