"""A person reaching for a briefly seen target by moving a teleoperated robot (§3.3.2).

The person sees only the screen: the robot's hand and, for 0.25 s, the target. What they do:

1. **Plan** (when the target disappears, after a reaction time): the goal is where their
   comfortable seen-to-hand mapping (:mod:`teleoplab.operator.comfort`, the one they use when
   mimicking) puts the remembered target. The start is where they *feel* their hand — the same
   estimate as when mimicking (:func:`~teleoplab.operator.distortion.felt_hand_m`: the
   position-sense bias of the felt-start model and the drift) — blended with
   where the seen robot hand says it should be (``visual_weight``). The planned felt
   displacement is executed from the true start (so the felt-start error turns it: the
   position-dependent directional error of blind reaching, Ghilardi, Gordon & Ghez 1995;
   Vindras et al. 1998), scaled/turned by motor noise (Gordon et al. 1994), as a
   straight minimum-jerk movement (Flash & Hogan 1985) lasting Fitts' time (Fitts 1954).
2. **Watch and correct**: every ``visual_delay_s`` the person sees the robot hand as it was one
   delay ago, predicts where it will stop (that sighting plus the rest of their own plan sent
   through their mapping) and, if the prediction misses the remembered target by more than
   ``tolerance_m`` and the last sub-movement began more than ``refractory_s`` ago, adds a
   corrective minimum-jerk sub-movement (superposition: Flash & Henis 1991).
3. **Hold** still with tremor and sway (:mod:`teleoplab.operator.tremor`).
4. **Adapt** after each trial from what they saw: the gain, rotation and offset of their
   seen-to-hand mapping move toward what the robot did (error-based learning with retention).

Nothing here knows which motion mapping the robot uses: speed comes from the seen distance,
corrections from the seen robot, adaptation from seen errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from teleoplab.operator.comfort import ComfortMapping, comfort_mapping
from teleoplab.operator.distortion import (
    drift_offset_m,
    felt_hand_m,
    position_sense_gain,
)
from teleoplab.operator.min_jerk import SubMovement, fitts_time_s
from teleoplab.operator.reach_traits import ReachTraits
from teleoplab.operator.traits import PersonTraits
from teleoplab.operator.tremor import HoldNoise

FloatArray = NDArray[np.float64]

#: Seen diameter of the target disc [m] (Fitts' W). The dissertation shows "a green circle"
#: without a size; 2 cm is assumed.
TARGET_DIAMETER_M = 0.02
#: Farthest the hand is taken from the shoulder, as a share of the arm's length.
MAX_REACH_SHARE = 0.97
#: How far the robot must be seen to move before its motion is used to correct [m]
#: (the 1 cm circle of the initial direction, §3.4.1).
SEEN_MOTION_M = 0.01
#: Below this seen robot speed the movement counts as ending: distance errors get corrected
#: [m/s] (assumed; a tenth of typical peak speeds).
SLOW_SPEED_M_S = 0.05
#: Once every sub-movement the person sent is this close to done (their efference copy), the
#: seen position predicts the end well and the distance error is corrected too, so secondary
#: sub-movements can begin before the primary ends (Meyer et al. 1988; Novak, Miller & Houk
#: 2002, Exp Brain Res 146:441).
ENDING_SHARE = 0.25
#: A correction the workspace shortened below this share of its plan means the hand is at the
#: edge of the person's reach; they stop correcting (the arm is felt straight or at the body).
AT_LIMIT_SHARE = 0.3


@dataclass
class Adaptation:
    """Learned change of the person's seen-to-hand mapping (robot frame)."""

    log_gain: float = 0.0
    rotation_rad: float = 0.0
    offset_xy_m: FloatArray = field(default_factory=lambda: np.zeros(2))

    def apply(self, base: ComfortMapping) -> ComfortMapping:
        off = np.asarray(base.offset_xy_m) + self.offset_xy_m
        return ComfortMapping(
            base.scale * math.exp(self.log_gain),
            base.rotation_rad + self.rotation_rad,
            (float(off[0]), float(off[1])),
        )

    def decay(self, factor: float) -> None:
        self.log_gain *= factor
        self.rotation_rad *= factor
        self.offset_xy_m = self.offset_xy_m * factor


@dataclass
class TrialExperience:
    """What one reach felt like to the person (inputs to the surveys)."""

    corrections: int = 0
    planned_distance_m: float = 0.0
    primary_duration_s: float = 0.0
    seen_final_error_m: float = float("nan")


@dataclass
class _Trial:
    """What the person holds in mind during one trial."""

    target: FloatArray  # remembered target (robot frame, m)
    start_robot: FloatArray  # robot hand seen at the start
    onset_s: float
    planned: bool = False
    seen_moving: bool = False
    at_limit: bool = False
    primary: SubMovement | None = None
    primary_plan: FloatArray | None = None  # felt displacement planned for the primary
    felt_start: FloatArray | None = None


class ReachingOperator:
    """One simulated person doing the targeting task; time is the session clock [s].

    person: traits with a ``"reach"`` record; robot_arm_length_m: the robot's reach (for the
    comfortable mapping); rng: this person's generator; rate_hz: hand sampling rate;
    drift_t0_s: when the felt position was last reset by seeing the hand (session clock).
    """

    def __init__(
        self,
        person: PersonTraits,
        *,
        robot_arm_length_m: float,
        rng: np.random.Generator,
        rate_hz: float = 120.0,
        drift_t0_s: float = 0.0,
    ) -> None:
        self.person = person
        self.reach: ReachTraits = person.traits("reach")
        self.rng = rng
        self.base_comfort = comfort_mapping(person, robot_arm_length_m)
        self.robot_arm_length_m = robot_arm_length_m
        self.adaptation = Adaptation()
        self.drift_t0_s = drift_t0_s
        self._noise = HoldNoise(
            rng,
            tremor_rms_m=self.reach.tremor_rms_m,
            sway_sd_m=self.reach.sway_sd_m,
            rate_hz=rate_hz,
        )
        self._hand_base = np.zeros(2)
        self._subs: list[SubMovement] = []
        self._plans: list[FloatArray] = []  # felt displacement each sub-movement was meant to be
        self._seen_t: list[float] = []
        self._seen_xy: list[FloatArray] = []
        self._trial: _Trial | None = None
        self.experience = TrialExperience()

    # ------------------------------------------------------------------ perception
    @property
    def comfort(self) -> ComfortMapping:
        """The seen-to-hand mapping the person uses now (baseline plus adaptation)."""
        return self.adaptation.apply(self.base_comfort)

    def felt_hand(self, hand_xy_m: FloatArray, t_s: float) -> FloatArray:
        """Where the person feels the hand: the same estimate as when mimicking
        (:func:`~teleoplab.operator.distortion.felt_hand_m`: position-sense bias, drift)."""
        drift = drift_offset_m(self.person.mimic, [t_s - self.drift_t0_s])[0]
        return felt_hand_m(self.person.mimic, hand_xy_m, drift)

    def comfortable_hand(self, robot_xy_m: FloatArray, t_s: float) -> FloatArray:
        """Where the real hand goes when the person means it to match this robot position
        (the hand whose felt position, :meth:`felt_hand`, is the intended one)."""
        m = self.person.mimic
        drift = drift_offset_m(m, [t_s - self.drift_t0_s])[0]
        felt = self.comfort.to_human(np.asarray(robot_xy_m)) + drift
        felt[..., 0] = m.habitual_axis_x_m + (felt[..., 0] - m.habitual_axis_x_m) / (
            1.0 - position_sense_gain(m)
        )
        return felt

    def see_hand(self, t_s: float) -> None:
        """The person looks at their own hand (a rest): the felt position is reset, so the
        drift starts again from zero (Ghilardi, Gordon & Ghez 1995; Brown et al. 2003)."""
        self.drift_t0_s = t_s

    def adapted_person(self) -> PersonTraits:
        """This person with their comfortable mapping as the targeting has left it, for the
        mimicry that follows (the after-effect of 3.4.3 comes from here)."""
        c = self.comfort
        extent = self.robot_arm_length_m / self.person.body.arm_length_m / c.scale
        rot = np.array([[math.cos(c.rotation_rad), -math.sin(c.rotation_rad)],
                        [math.sin(c.rotation_rad), math.cos(c.rotation_rad)]])  # fmt: skip
        offset = -(rot.T @ np.asarray(c.offset_xy_m)) / c.scale
        mimic = replace(
            self.person.mimic,
            comfort_extent=float(extent),
            comfort_rotation_rad=float(c.rotation_rad),
            comfort_offset_xy_m=(float(offset[0]), float(offset[1])),
        )
        return self.person.with_mimic(mimic)

    def place_hand(self, hand_xy_m: FloatArray) -> None:
        """Put the hand at rest at ``hand_xy_m`` (start of a block of trials)."""
        self._hand_base = np.asarray(hand_xy_m, dtype=np.float64).copy()
        self._subs, self._plans = [], []

    # ------------------------------------------------------------------ a trial
    def start_trial(
        self, t_on_s: float, shown_s: float, target_xy_m: FloatArray, robot_seen_xy_m: FloatArray
    ) -> None:
        """The target appears at ``t_on_s`` for ``shown_s``; the robot hand is seen at rest."""
        self._consolidate(t_on_s)
        r = self.reach
        memory = np.asarray(target_xy_m) + self.rng.normal(0.0, r.target_memory_sd_m, 2)
        onset = t_on_s + shown_s + max(0.05, self.rng.normal(r.reaction_time_s, 0.03))
        self._trial = _Trial(memory, np.asarray(robot_seen_xy_m, dtype=np.float64).copy(), onset)
        self._seen_t, self._seen_xy = [], []
        self.experience = TrialExperience()

    def hand_at(self, t_s: FloatArray) -> FloatArray:
        """The real hand at sample times ``t_s`` (planning the primary movement when due)."""
        t = np.asarray(t_s, dtype=np.float64)
        tr = self._trial
        if tr is not None and not tr.planned and t[-1] >= tr.onset_s:
            self._plan_primary()
        hand = np.broadcast_to(self._hand_base, (t.size, 2)).copy()
        for sub in self._subs:
            if t[-1] > sub.t0_s:
                hand += sub.displacement(t)
        return self._into_workspace(hand) + self._noise.next(t.size)

    def see_robot(self, t_s: FloatArray, robot_xy_m: FloatArray) -> None:
        """Robot hand samples as they happen; the person sees each one a delay later."""
        self._seen_t.extend(np.asarray(t_s).tolist())
        self._seen_xy.extend(np.asarray(robot_xy_m))

    def decide(self, now_s: float) -> None:
        """Look at the robot (one visual delay old) and correct if it will miss.

        Only once the robot is seen to have moved (1 cm): the seen motion reveals a miss.
        While the robot is still seen moving fast, only the sideways part of the predicted miss
        is corrected (direction corrections come first, ~110 ms; distance corrections later,
        130-200 ms: Saunders & Knill 2005; Brenner & Smeets 1997); the rest waits until the robot
        is seen to slow down or the person's own movement is nearly done, as a secondary
        sub-movement (Meyer et al. 1988, Psychol Rev 95:340).
        """
        r, tr = self.reach, self._trial
        if tr is None or not tr.planned or not self._seen_t or "visual-corrections" in r.ablated:
            return
        seen_at = now_s - r.visual_delay_s
        k = int(np.searchsorted(self._seen_t, seen_at, side="right")) - 1
        if k < 1 or now_s - self._subs[-1].t0_s < r.refractory_s:
            return
        seen = self._seen_xy[k]
        if not tr.seen_moving:
            tr.seen_moving = bool(np.hypot(*(seen - tr.start_robot)) >= SEEN_MOTION_M)
            if not tr.seen_moving:
                return
        still_felt = sum(
            (p * s.share_left(seen_at) for s, p in zip(self._subs, self._plans, strict=True)),
            np.zeros(2),
        )
        comfort = self.comfort
        error = tr.target - (seen + comfort.matrix @ still_felt)
        self.experience.seen_final_error_m = float(np.hypot(*error))
        seen_speed = float(np.hypot(*(seen - self._seen_xy[k - 1]))) / (
            self._seen_t[k] - self._seen_t[k - 1]
        )
        ending = max(sub.share_left(seen_at) for sub in self._subs) < ENDING_SHARE
        if seen_speed > SLOW_SPEED_M_S and not ending:
            error = _sideways(error, tr.target - tr.start_robot)
        if float(np.hypot(*error)) > r.tolerance_m and not tr.at_limit:
            felt: FloatArray = np.linalg.solve(comfort.matrix, error).astype(np.float64)
            sub = self._add_submovement(now_s, felt, error)
            self.experience.corrections += 1
            # the arm is felt fully extended (or against the body): no use pushing further
            tr.at_limit = float(np.hypot(*sub.delta_xy_m)) < AT_LIMIT_SHARE * float(np.hypot(*felt))

    def end_trial(self, robot_t_s: FloatArray, robot_xy_m: FloatArray) -> TrialExperience:
        """Learn from the trial's primary movement (what the robot did vs what was expected)."""
        if self._trial is not None and self._trial.planned:
            self._learn(np.asarray(robot_t_s), np.asarray(robot_xy_m))
        return self.experience

    def rest(self, duration_s: float, trial_s: float = 1.5) -> None:
        """Time off the task: adaptation decays as over ``duration_s / trial_s`` trials."""
        self.adaptation.decay(self.reach.retention ** (duration_s / trial_s))

    # ------------------------------------------------------------------ internals
    def _plan_primary(self) -> None:
        tr, r = self._trial, self.reach
        assert tr is not None
        onset = tr.onset_s
        comfort = self.comfort
        hand_now = self._hand_base + sum((s.delta_xy_m for s in self._subs), np.zeros(2))
        felt_start = self.felt_hand(hand_now, onset)
        seen_start = comfort.to_human(tr.start_robot)
        start = (1.0 - r.visual_weight) * felt_start + r.visual_weight * seen_start
        planned = comfort.to_human(tr.target) - start
        tr.planned = True
        tr.primary_plan = planned
        tr.felt_start = felt_start
        seen_distance = float(np.hypot(*(tr.target - tr.start_robot)))
        self.experience.planned_distance_m = seen_distance
        sub = self._add_submovement(onset, planned, tr.target - tr.start_robot)
        tr.primary = sub
        self.experience.primary_duration_s = sub.duration_s

    def _add_submovement(
        self, t0_s: float, felt_delta_m: FloatArray, seen_delta_m: FloatArray
    ) -> SubMovement:
        """Execute a planned felt displacement from the hand's true position."""
        m, r = self.person.mimic, self.reach
        hand_end = self._hand_base + sum((s.delta_xy_m for s in self._subs), np.zeros(2))
        # Only motor noise turns the executed movement. The position-dependent directional
        # error of blind reaching *is* the felt-start error: a movement planned from the felt
        # start (x_ref + (1 - g)(x - x_ref)) and executed from the true one (Ghilardi, Gordon &
        # Ghez 1995; Vindras et al. 1998) -- and the plan above already starts from the felt
        # hand, weighted by how little the start is seen (Sober & Sabes 2003: vision of the
        # start reduces it). Turning the movement by direction_bias_rad as well counted the
        # same error twice, and kept it whole however well the start was seen (issue 16).
        turn = self.rng.normal(0.0, m.noise_direction_rad)
        gain = 1.0 + self.rng.normal(0.0, m.noise_gain_cv)
        c, s = math.cos(turn), math.sin(turn)
        delta = gain * np.array([[c, -s], [s, c]]) @ felt_delta_m
        delta = self._within_reach(hand_end, delta)
        duration = fitts_time_s(
            float(np.hypot(*seen_delta_m)), TARGET_DIAMETER_M, r.fitts_a_s, r.fitts_b_s_per_bit
        )
        sub = SubMovement(t0_s, duration, delta)
        self._subs.append(sub)
        self._plans.append(np.asarray(felt_delta_m, dtype=np.float64))
        return sub

    def _within_reach(self, hand_m: FloatArray, delta_m: FloatArray) -> FloatArray:
        """Shorten a movement that would take the hand out of the person's workspace."""
        end = hand_m + delta_m
        return self._into_workspace(end[None, :])[0] - hand_m

    def _into_workspace(self, xy_m: FloatArray) -> FloatArray:
        """Points moved into the person's workspace: the half disc in front of the shoulder
        with the arm's length as radius (Fig. 3.4), a little short of full extension."""
        out = np.array(xy_m, dtype=np.float64)
        out[:, 1] = np.maximum(out[:, 1], 0.0)
        limit = MAX_REACH_SHARE * self.person.body.arm_length_m
        r = np.hypot(out[:, 0], out[:, 1])
        far = r > limit
        out[far] *= (limit / r[far])[:, None]
        return out

    def _consolidate(self, now_s: float) -> None:
        """Fold the sub-movements finished by ``now_s`` into the hand's rest position."""
        done = [i for i, s in enumerate(self._subs) if s.t_end_s <= now_s]
        for i in done:
            self._hand_base = self._hand_base + self._subs[i].delta_xy_m
        self._subs = [s for i, s in enumerate(self._subs) if i not in done]
        self._plans = [p for i, p in enumerate(self._plans) if i not in done]

    def _learn(self, robot_t: FloatArray, robot_xy: FloatArray) -> None:
        tr, r = self._trial, self.reach
        assert tr is not None and tr.primary is not None
        assert tr.primary_plan is not None and tr.felt_start is not None
        primary = tr.primary
        comfort = self.comfort
        k = min(int(np.searchsorted(robot_t, primary.t_end_s)), len(robot_t) - 1)
        seen = robot_xy[k] - tr.start_robot
        expected = comfort.matrix @ tr.primary_plan
        a = self.adaptation
        a.decay(r.retention)
        if np.hypot(*expected) > 0.02 and np.hypot(*seen) > 0.005:
            a.log_gain += r.learn_gain * math.log(np.hypot(*seen) / np.hypot(*expected))
            turn = math.atan2(*_cross_dot(expected, seen))
            a.rotation_rad += r.learn_rotation * turn
        # the robot was seen where the felt start says it should not be: shift the mapping
        a.offset_xy_m = a.offset_xy_m + r.learn_offset * (
            tr.start_robot - comfort.to_robot(tr.felt_start)
        )


def _cross_dot(a: FloatArray, b: FloatArray) -> tuple[float, float]:
    """(sin, cos)-proportional pair of the angle from ``a`` to ``b``."""
    return float(a[0] * b[1] - a[1] * b[0]), float(a @ b)


def _sideways(error: FloatArray, direction: FloatArray) -> FloatArray:
    """The part of ``error`` perpendicular to ``direction``."""
    norm = float(np.hypot(*direction))
    if norm == 0.0:
        return error
    u = direction / norm
    return error - (error @ u) * u
