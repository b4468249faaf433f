"""The teleoperation targeting task under one motion mapping (§3.3.2).

"The green target was displayed on the screen for 0.25 seconds [...] the subject moved the
center of the robot's hand to the location the target had occupied as quickly and accurately as
possible [...] After the robot's hand remained still for more than 0.1 seconds [...] the next
target appeared [...] This process was repeated until the subject had reached to 40 targets. The
subject then rested [...] The subject completed three sets of 40 targets for each motion
mapping."

The loop runs in blocks of one visual delay: within a block the person's hand follows the plan
they already have (they cannot react faster), the chain drives the robot, and at the block's
end the person looks at the (delayed) robot and may correct. Streams and events are the ones
agreed with the analysis (:data:`STREAMS`; ``target_shown`` with index, set, mapping, x_m,
y_m), on one session clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog_format import StreamSpec
from teleoplab.operator.reaching import ReachingOperator, TrialExperience
from teleoplab.runtime.teleop_chain import ChainBlock, TeleopChain
from teleoplab.studies.targeting.targets import TargetGenerator

FloatArray = NDArray[np.float64]

RATE_HZ = 120.0

STREAMS: tuple[StreamSpec, ...] = (
    StreamSpec(
        "hand",
        ("x_m", "y_m"),
        "m",
        frame="shoulder",
        rate_hz=RATE_HZ,
        description="human hand, human shoulder frame (Vicon, 3.2.2)",
    ),
    StreamSpec(
        "robot_desired",
        ("x_m", "y_m"),
        "m",
        frame="robot_shoulder",
        rate_hz=RATE_HZ,
        description="mapping output before the workspace clamp",
    ),
    StreamSpec(
        "robot_command",
        ("x_m", "y_m"),
        "m",
        frame="robot_shoulder",
        rate_hz=RATE_HZ,
        description="commanded robot hand after the clamp (IK set-point)",
    ),
    StreamSpec(
        "robot_hand",
        ("x_m", "y_m"),
        "m",
        frame="robot_shoulder",
        rate_hz=RATE_HZ,
        description="actual robot hand (MuJoCo, PD at 1 kHz)",
    ),
)


@dataclass(frozen=True)
class TargetingConfig:
    """Settings of the task; defaults are §3.3.2's unless marked.

    still_speed_m_s: below this robot-hand speed the hand counts as still (not stated in the
    dissertation; assumed: above the hold noise, far below reaching speeds). moved_m: the
    stillness clock starts once the robot hand has left a circle this big around its start
    (assumed; otherwise the still hand before the reach would end the trial). trial_timeout_s:
    a trial that never comes to rest ends anyway, with a ``trial_timeout`` event (assumed).
    rest_s: rest between sets ("for as long as he or she desired"; assumed 30 s).
    """

    n_sets: int = 3
    targets_per_set: int = 40
    shown_s: float = 0.25
    still_s: float = 0.1
    still_speed_m_s: float = 0.01
    moved_m: float = 0.01
    trial_timeout_s: float = 6.0
    rest_s: float = 30.0
    rate_hz: float = RATE_HZ

    def __post_init__(self) -> None:
        if self.n_sets < 1 or self.targets_per_set < 1:
            raise ConfigError("a targeting block needs at least one set of one target")
        for name in ("shown_s", "still_s", "still_speed_m_s", "trial_timeout_s", "rate_hz"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"{name} must be > 0, got {getattr(self, name)}")


@dataclass
class BlockSummary:
    """What happened under one mapping: per-trial experience and the chain's counts."""

    mapping: str
    trials: list[TrialExperience] = field(default_factory=list)
    timeouts: int = 0
    duration_s: float = 0.0
    hand_path_m: float = 0.0
    counts: dict[str, int] = field(default_factory=dict)


class TargetingSession:
    """Runs targeting blocks for one person into one session log (one clock).

    writer: a :class:`teleoplab.io.sessionlog.SessionLogWriter` (anything with its
    ``add_stream``, ``write_block`` and ``event``).
    """

    def __init__(self, writer: Any, operator: ReachingOperator, config: TargetingConfig) -> None:
        self.writer = writer
        self.op = operator
        self.cfg = config
        self.k = 0  # sample counter of the session clock (t = k / rate)
        self.trial_index = 0
        self._next_on: float | None = None
        for spec in STREAMS:
            writer.add_stream(spec)

    @property
    def t_s(self) -> float:
        return self.k / self.cfg.rate_hz

    def advance(self, duration_s: float) -> None:
        """Move the session clock on (calibration, surveys, washout happen meanwhile)."""
        self.k += round(duration_s * self.cfg.rate_hz)

    def run_block(
        self, mapping_name: str, chain: TeleopChain, targets: TargetGenerator
    ) -> BlockSummary:
        """Three sets of 40 targets under one mapping, with rests between the sets."""
        cfg, op = self.cfg, self.op
        summary = BlockSummary(mapping_name)
        t_start = self.t_s
        hand0 = op.hand_at(np.array([self.t_s]))[0]
        chain.reset(chain.mapping.transform(hand0), t_s=self.t_s)  # type: ignore[attr-defined]
        self.writer.event(self.t_s, "mapping_start", {"mapping": mapping_name})
        for set_index in range(cfg.n_sets):
            if set_index:
                self.writer.event(self.t_s, "rest", {"duration_s": cfg.rest_s})
                self.advance(cfg.rest_s)
                chain.hold(self.t_s)
                op.rest(cfg.rest_s)
            op.see_hand(self.t_s)  # hands seen while resting: the felt position resets
            self._next_on = None
            self.writer.event(
                self.t_s, "set_start", {"set": set_index + 1, "mapping": mapping_name}
            )
            for _ in range(cfg.targets_per_set):
                self._trial(mapping_name, set_index + 1, chain, targets, summary)
            self.writer.event(self.t_s, "set_end", {"set": set_index + 1})
        self.writer.event(
            self.t_s, "mapping_end", {"mapping": mapping_name, **chain.counts.as_dict()}
        )
        summary.duration_s = self.t_s - t_start
        summary.counts = chain.counts.as_dict()
        return summary

    def _trial(
        self,
        mapping: str,
        set_number: int,
        chain: TeleopChain,
        targets: TargetGenerator,
        summary: BlockSummary,
    ) -> None:
        cfg, op, log = self.cfg, self.op, self.writer
        # the target appears the moment the last one's stillness rule was met (within a block)
        t_on = min(self._next_on, self.t_s) if self._next_on is not None else self.t_s
        start = chain.sim.hand_xy_m()
        target = targets.next(start)
        log.event(
            t_on,
            "target_shown",
            target.shown_event(index=self.trial_index, set_number=set_number, mapping=mapping),
        )
        chain.sim.show_target(target.xy_m)
        op.start_trial(t_on, cfg.shown_s, target.xy_m, start)
        watch = StillnessWatch(cfg, start, t_on)
        n_block = max(1, round(op.reach.visual_delay_s * cfg.rate_hz))
        robot_t_s: list[FloatArray] = []
        robot_xy_m: list[FloatArray] = []
        blocks: list[ChainBlock] = []
        hidden = False
        while True:
            t = (self.k + np.arange(n_block)) / cfg.rate_hz
            block = chain.run(t, op.hand_at(t))
            blocks.append(block)
            summary.hand_path_m += _path_length(block.hand_xy_m)
            robot_t_s.append(block.robot_t_s)
            robot_xy_m.append(block.robot_xy_m)
            op.see_robot(block.robot_t_s, block.robot_xy_m)
            self.k += n_block
            if not hidden and self.t_s >= t_on + cfg.shown_s:
                chain.sim.show_target(None)
                log.event(t_on + cfg.shown_s, "target_hidden", {"index": self.trial_index})
                hidden = True
            end = watch.update(block.robot_t_s, block.robot_xy_m)
            if end is not None or self.t_s - t_on > cfg.trial_timeout_s:
                break
            op.decide(self.t_s)
        self._log(blocks)
        if end is None:
            summary.timeouts += 1
            log.event(self.t_s, "trial_timeout", {"index": self.trial_index})
        experience = op.end_trial(np.concatenate(robot_t_s), np.concatenate(robot_xy_m))
        self._next_on = end if end is not None else self.t_s
        log.event(
            self._next_on,
            "trial_end",
            {
                "index": self.trial_index,
                "still_since_s": end,
                "corrections": experience.corrections,
            },
        )
        summary.trials.append(experience)
        self.trial_index += 1

    def _log(self, blocks: list[ChainBlock]) -> None:
        """Write a trial's samples, one block per stream (fewer, larger messages)."""
        log = self.writer

        def cat(name: str) -> FloatArray:
            return np.concatenate([getattr(b, name) for b in blocks])

        t = cat("t_s")
        log.write_block("hand", t, cat("hand_xy_m"))
        log.write_block("robot_desired", t, np.nan_to_num(cat("desired_xy_m")))
        log.write_block("robot_command", t, cat("command_xy_m"))
        log.write_block("robot_hand", cat("robot_t_s"), cat("robot_xy_m"))


class StillnessWatch:
    """The rule that brings the next target: the robot hand still for ``still_s`` (§3.3.2)."""

    def __init__(self, cfg: TargetingConfig, start_xy_m: FloatArray, t_on_s: float) -> None:
        self.cfg = cfg
        self.start = np.asarray(start_xy_m, dtype=np.float64)
        self.earliest = t_on_s + cfg.shown_s
        self.moved = False
        self.still_since: float | None = None
        self.last = self.start

    def update(self, t_s: FloatArray, xy_m: FloatArray) -> float | None:
        """Feed robot samples; returns the time the stillness rule was met, else ``None``."""
        cfg = self.cfg
        # a plain loop over one block (~16 samples) of Python floats: cheaper than numpy here
        px, py = float(self.last[0]), float(self.last[1])
        sx, sy = float(self.start[0]), float(self.start[1])
        limit = cfg.still_speed_m_s / cfg.rate_hz  # largest still step [m]
        for t, (x, y) in zip(t_s.tolist(), xy_m.tolist(), strict=True):
            step = math.hypot(x - px, y - py)
            px, py = x, y
            if not self.moved:
                self.moved = math.hypot(x - sx, y - sy) >= cfg.moved_m
            if not self.moved or t < self.earliest or step >= limit:
                self.still_since = None
                continue
            if self.still_since is None:
                self.still_since = t
            if t - self.still_since >= cfg.still_s - 1e-9:
                self.last = xy_m[-1]
                return t
        self.last = xy_m[-1]
        return None


def _path_length(xy: FloatArray) -> float:
    steps = np.diff(xy, axis=0)
    return float(np.hypot(steps[:, 0], steps[:, 1]).sum())
