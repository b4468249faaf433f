"""The teleoperation chain of §3.2: hand → mapping → workspace clamp → IK → joint PD → robot.

Every hand sample (120 Hz, §3.2.2) is transformed by the motion mapping into the desired robot
hand position (§3.2.3), clamped onto the robot's reachable workspace, turned into elbow-out joint
angles by the analytic IK and held as the joint PD set-point until the next sample (§3.2.1).
Samples that are missing (NaN) hold the last command. Clamped and held samples are counted so a
study can report them. The robot's actual hand is read back after each hold, on the same clock.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from teleoplab.arm import PlanarArm, clamp_to_workspace
from teleoplab.errors import FitError, InputError
from teleoplab.sim.planar_arm import SimulatedPlanarArm

FloatArray = NDArray[np.float64]


@dataclass
class ChainCounts:
    """What the chain had to fix: samples seen, clamped onto the workspace, held over gaps."""

    samples: int = 0
    clamped: int = 0
    gap_samples: int = 0
    gap_episodes: int = 0

    def as_dict(self) -> dict[str, int]:
        return {
            "samples": self.samples,
            "clamped_samples": self.clamped,
            "gap_samples": self.gap_samples,
            "gap_episodes": self.gap_episodes,
        }


@dataclass(frozen=True)
class ChainBlock:
    """One block of samples through the chain (robot shoulder frame for robot values, m).

    ``robot_t_s`` are the times the robot's hand was read (the end of each command's hold).
    """

    t_s: FloatArray
    hand_xy_m: FloatArray
    desired_xy_m: FloatArray
    command_xy_m: FloatArray
    clamped: NDArray[np.bool_]
    held: NDArray[np.bool_]
    robot_t_s: FloatArray
    robot_xy_m: FloatArray


@dataclass
class TeleopChain:
    """Drives a simulated arm from hand samples through a motion mapping.

    mapping: any fitted motion mapping (``transform``, ``jacobian``), human shoulder frame in,
        robot shoulder frame out, metres.
    arm: the robot's kinematics (IK, workspace); sim: its MuJoCo twin.
    rate_hz: the hand tracker's rate (§3.2.2: 120 Hz); a command is held ``1/rate_hz``.
    """

    mapping: object
    arm: PlanarArm
    sim: SimulatedPlanarArm
    rate_hz: float = 120.0
    counts: ChainCounts = field(default_factory=ChainCounts)
    _last_command: FloatArray | None = None
    _in_gap: bool = False

    def reset(self, command_xy_m: FloatArray, t_s: float = 0.0) -> None:
        """Put the robot at rest with its hand at ``command_xy_m`` (clamped) at ``t_s``."""
        start = clamp_to_workspace(self.arm, np.asarray(command_xy_m, dtype=np.float64))
        self.sim.reset(self.arm.ik(start), t_s)
        self._last_command = start

    def run(self, t_s: FloatArray, hand_xy_m: FloatArray) -> ChainBlock:
        """Pass one block of hand samples (times ``t_s`` on the session clock) to the robot."""
        t = np.asarray(t_s, dtype=np.float64).reshape(-1)
        hand = np.asarray(hand_xy_m, dtype=np.float64)
        if hand.shape != (t.size, 2):
            raise InputError(f"hand_xy_m must have shape ({t.size}, 2), got {hand.shape}")
        if self._last_command is None:
            raise InputError("call reset(start_xy_m) before run(): the robot has no start")
        held = ~np.all(np.isfinite(hand), axis=1)
        if held.any():
            desired = np.full_like(hand, np.nan)
            if (~held).any():
                desired[~held] = self.mapping.transform(hand[~held])  # type: ignore[attr-defined]
            command, clamped = self._clamp_and_hold(desired, held)
            q = self.arm.ik(command)
        else:
            desired = self.mapping.transform(hand)  # type: ignore[attr-defined]
            command, clamped, q = self._reachable_or_clamped(desired)
        robot_t = t + 1.0 / self.rate_hz
        _, robot_xy = self.sim.follow(q, robot_t)
        self._count(held, clamped)
        return ChainBlock(t, hand, desired, command, clamped, held, robot_t, robot_xy)

    def hold(self, until_t_s: float) -> None:
        """Keep the last command until ``until_t_s`` (a rest: the robot waits, nothing logged)."""
        if self._last_command is None:
            raise InputError("call reset(start_xy_m) before hold()")
        q = self.arm.ik(self._last_command)
        self.sim.follow(q[None, :], np.array([until_t_s]))

    def _reachable_or_clamped(
        self, desired: FloatArray
    ) -> tuple[FloatArray, NDArray[np.bool_], FloatArray]:
        """Fast path: one IK when every desired point is reachable (the usual case)."""
        try:
            q = self.arm.ik(desired)
        except InputError:
            command, clamped = self._clamp_and_hold(desired, np.zeros(len(desired), bool))
            return command, clamped, self.arm.ik(command)
        self._last_command = desired[-1].copy()
        return desired, np.zeros(len(desired), dtype=bool), q

    def _clamp_and_hold(
        self, desired: FloatArray, held: NDArray[np.bool_]
    ) -> tuple[FloatArray, NDArray[np.bool_]]:
        clamped = np.zeros(len(desired), dtype=bool)
        command = np.empty_like(desired)
        ok = ~held
        if ok.any():
            clamped[ok] = ~self.arm.reachable(desired[ok])
            command[ok] = clamp_to_workspace(self.arm, desired[ok])
        # a missing sample holds the last command sent (a forward fill over the block)
        last = self._last_command
        for k in np.flatnonzero(held):
            command[k] = command[k - 1] if k > 0 else last
        self._last_command = command[-1].copy()
        return command, clamped

    def _count(self, held: NDArray[np.bool_], clamped: NDArray[np.bool_]) -> None:
        c = self.counts
        c.samples += held.size
        if clamped.any():
            c.clamped += int(clamped.sum())
        if held.any():
            c.gap_samples += int(held.sum())
            starts = np.flatnonzero(held & ~np.concatenate(([self._in_gap], held[:-1])))
            c.gap_episodes += starts.size
        self._in_gap = bool(held[-1]) if held.size else self._in_gap


def fold_reason(mapping: object, arm_length_m: float) -> str:
    """Why ``mapping`` folds the semicircle workspace of ``arm_length_m`` (3.5), or ``""``."""
    from teleoplab.mapping.bijectivity import check_bijective

    check = check_bijective(mapping, arm_length_m)  # type: ignore[arg-type]
    return "" if check.bijective else check.reason()


def check_mapping_one_to_one(mapping: object, arm_length_m: float, *, allow_fold: bool) -> None:
    """Refuse a mapping that folds the human workspace (3.5), unless ``allow_fold``.

    A folding mapping sends two hand positions to the same robot position, so the operator
    cannot tell which way to move; the chain would still run, hence the explicit opt-in.
    """
    reason = fold_reason(mapping, arm_length_m)
    if reason and not allow_fold:
        raise FitError(
            f"the mapping folds the {arm_length_m:.2f} m hand workspace: {reason}; "
            "refit it, or pass allow_fold=True (--allow-fold) to drive the robot anyway"
        )
