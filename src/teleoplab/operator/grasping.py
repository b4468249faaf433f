"""A simulated person doing one pick-and-place trial through the teleoperator (§5.1, §5.3).

The action phases of Johansson & Flanagan (2009, the dissertation's [46]): reach (approach
behind the object, move in, correct what the camera shows), load (close the device; stop when
contact is *sensed*; tighten until the grip feels or looks secure), lift, hold and carry,
replace (lower until contact is *sensed*), unload (open) and withdraw.

The person acts only on :class:`~teleoplab.operator.grasp_perception.Stimuli`, each channel
read with
its own latency and threshold (:mod:`teleoplab.operator.grasp_traits`): vision always (camera
frames, noisy positions, visible gaps and dents), the motor's force on the fingers, and the
coils' pressure and vibration on the fingertips. Nothing here knows the feedback condition; a
modality that is off delivers nothing, so the cue it would have given simply never arrives and
the next slowest cue (usually vision) decides. Knock-overs, failed pickups, crushes, slips,
drops, premature releases and table hits therefore come from the physics and these delays.

The hand also turns (issue 17): while it reaches, the person turns it about the vertical so
the gripper's jaws come square to the object's faces, the nearest of the headings
``object yaw + k * object_period_rad`` (the object looks the same to the jaws turned by its
period: a quarter turn for the square block, half a turn for the cup and its two soft walls).
The turn is planned with the transport and ends with it (Desmurget et al. 1996, Exp Brain Res
110:265: hand orientation and transport are one integrated, synchronised movement in
prehension), along the same minimum-jerk profile, applied to the yaw angle (Flash & Hogan
1985; a rotation about one fixed axis, so the profile runs along the rotation's geodesic). The
object's heading is read off the camera without error: no source here gives a figure for
seeing an object's heading, and none is invented; no random number is drawn for the turn, so
the person's positions and grip are those of the position-only model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.operator.grasp_motion import MinJerkSegment
from teleoplab.operator.grasp_perception import Stimuli, StimulusHistory
from teleoplab.operator.grasp_traits import GraspTraits

OPEN_APERTURE_M = 0.085  # the person opens as wide as the PR2 (0.086 m)
TIGHTEN_SPEED_M_S = 0.02  # slow squeeze once contact is sensed
#: How long the seen robot hand must look still before the person judges its position [s]
#: (a few camera frames), and the longest they wait for it (:meth:`_seen_at_rest`). Ferrell
#: (1965) gives the strategy, not these durations: they are the project's choice, and
#: ``--ablate move-and-wait`` shows what the waiting does.
REST_LOOK_S = 0.1
REST_WAIT_MAX_S = 1.0
PHASES = (
    "reach",
    "approach",
    "correct",
    "close",
    "tighten",
    "lift",
    "carry",
    "lower",
    "confirm",
    "release",
    "withdraw",
    "done",
)


@dataclass
class GraspMemory:
    """What the person learns across the trials of one block (one condition)."""

    taps_felt_on_placement: int = 0
    placements: int = 0
    extra_margin_m: float = 0.0


@dataclass
class Experience:
    """What the person noticed in one trial (for the questionnaire, §5.3.1)."""

    contact_felt_first: int = 0  # grasps where touch or force came before vision
    grasps: int = 0
    taps_felt: int = 0
    problems_seen: int = 0  # knock-overs, failed lifts, slips, drops the person saw
    hold_time_s: float = 0.0
    hold_felt_s: float = 0.0  # holding time during which force or pressure was felt
    effort: list[float] = field(default_factory=list)


@dataclass(frozen=True)
class Command:
    hand_m: np.ndarray  # where the person's hand is (the robot follows, §5.2.3)
    aperture_m: float  # the finger-thumb aperture the person intends
    yaw_rad: float = 0.0  # the hand's turn about the vertical (table frame, counterclockwise +)


def aligned_yaw_rad(hand_yaw_rad: float, object_yaw_rad: float, period_rad: float) -> float:
    """The heading nearest ``hand_yaw_rad`` at which the jaws are square to the object:
    ``object_yaw_rad + k * period_rad`` for the integer k that makes the turn smallest."""
    turn = (object_yaw_rad - hand_yaw_rad + 0.5 * period_rad) % period_rad - 0.5 * period_rad
    return hand_yaw_rad + turn


class PickAndPlaceOperator:
    """One person moving the object from ``start`` to ``goal`` (target surface centres, m).

    ``hand_yaw_rad``: the hand's heading at the start (5.2.3: the subject matched the robot's
    pose before the controller engaged); ``object_period_rad``: the turn that shows the jaws
    the same faces of the object (module docstring)."""

    def __init__(
        self,
        traits: GraspTraits,
        rng: np.random.Generator,
        *,
        object_width_m: float,
        start_surface_m: np.ndarray,
        goal_surface_m: np.ndarray,
        hand_m: np.ndarray,
        memory: GraspMemory | None = None,
        hand_yaw_rad: float = 0.0,
        object_period_rad: float = math.pi,
    ) -> None:
        if not (math.isfinite(object_period_rad) and 0.0 < object_period_rad <= 2.0 * math.pi):
            raise ConfigError(f"object_period_rad must be in (0, 2 pi], got {object_period_rad}")
        self.tr = traits
        self.rng = rng
        self.width_m = object_width_m  # learned in the practice trial with the own hand (§5.3)
        self.start_surface = np.asarray(start_surface_m, dtype=float)
        self.goal_surface = np.asarray(goal_surface_m, dtype=float)
        self.memory = memory or GraspMemory()
        self.experience = Experience()
        self.history = StimulusHistory()
        self.phase = "reach"
        self.hand = np.asarray(hand_m, dtype=float).copy()
        self.aperture = OPEN_APERTURE_M
        self.yaw_rad = float(hand_yaw_rad)
        self.object_period_rad = float(object_period_rad)
        self._yaw_seg: MinJerkSegment | None = None
        self._seg: MinJerkSegment | None = None
        self._grip_seg: MinJerkSegment | None = None
        self._mark_t = 0.0
        self._timers: dict[str, float | None] = {}
        self._belief: dict[str, float] = {}
        self._corrections = 0
        self._creeps = 0
        self._grasp_offset_z = traits.grasp_height_m
        self._contact_cue: str | None = None
        self._tighten_from = 0.0
        self._lift_rel_z = 0.0
        self._last_tighten_t = -1.0
        self._retries = 0
        self._last_relax_t = -1.0

    # -- perception helpers --------------------------------------------------------------
    def _seen(self, t: float) -> Stimuli | None:
        return self.history.seen(t, self.tr.visual_latency_s)

    def _felt(self, t: float, latency: float) -> Stimuli | None:
        return self.history.felt(t, latency)

    def _look_at_object(self, s: Stimuli) -> np.ndarray:
        """One look at where the object is (a fresh visual error per look)."""
        err = self.rng.normal(0.0, [self.tr.depth_sd_m, self.tr.lateral_sd_m, self.tr.height_sd_m])
        return s.object_m + err

    def _gaps_seen_closed(self, s: Stimuli) -> bool:
        noise = self.rng.normal(0.0, 0.0015, 2)
        return bool(np.all(np.asarray(s.gaps_m) + noise < self.tr.gap_visible_m))

    def _move(self, t: float, target: np.ndarray, min_s: float = 0.35) -> None:
        dist = float(np.linalg.norm(target - self.hand))
        noise = self.rng.normal(0.0, self.tr.motor_noise_cv * dist / np.sqrt(3), 3)
        duration = max(min_s, self.tr.movement_time_s_per_m * dist + 0.25)
        self._seg = MinJerkSegment(self.hand, target + noise, t, duration)

    def _turn_with_reach(self, t: float, s: Stimuli) -> None:
        """Turn the hand square to the object over the reach just planned (module docstring)."""
        if self._seg is None:
            return
        target = aligned_yaw_rad(self.yaw_rad, s.object_yaw_rad, self.object_period_rad)
        self._yaw_seg = MinJerkSegment(
            np.array([self.yaw_rad]), np.array([target]), t, self._seg.duration_s
        )

    def _grip_to(self, t: float, aperture_m: float, speed_m_s: float) -> None:
        delta = abs(aperture_m - self.aperture)
        self._grip_seg = MinJerkSegment(
            np.array([self.aperture]), np.array([aperture_m]), t, 1.875 * delta / speed_m_s
        )

    def _enter(self, phase: str, t: float) -> None:
        self.phase, self._mark_t = phase, t
        self._timers.clear()
        self._belief.clear()

    def _held_for(self, name: str, condition: bool, t: float, duration: float) -> bool:
        """``condition`` (named) has been true continuously for ``duration``."""
        if not condition:
            self._timers[name] = None
            return False
        since = self._timers.get(name)
        if since is None:
            self._timers[name] = since = t
        return t - since >= duration

    def _evidence(self, name: str, observation: bool, tau_s: float) -> float:
        """Leaky average of noisy looks (0..1): how consistently vision says so."""
        ev = self._belief.get(name, 0.0)
        ev += (float(observation) - ev) * min(0.01 / tau_s, 1.0)
        self._belief[name] = ev
        return ev

    # -- the step ------------------------------------------------------------------------
    def step(self, stimuli: Stimuli) -> Command:
        """One 10 ms decision; returns where the hand goes and the intended aperture."""
        t = stimuli.t_s
        self.history.add(stimuli)
        getattr(self, f"_phase_{self.phase}")(t)
        if self.phase in ("tighten", "lift", "carry", "lower", "confirm"):
            self._watch_deformation(t)
        if self._seg is not None:
            self.hand = self._seg.at(t)
        if self._grip_seg is not None:
            self.aperture = float(self._grip_seg.at(t)[0])
        if self._yaw_seg is not None:
            self.yaw_rad = float(self._yaw_seg.at(t)[0])
        if self.phase in ("lift", "carry", "lower", "confirm"):
            self.experience.hold_time_s += 0.01
            felt = (
                stimuli.felt_force_n > self.tr.force_threshold_n
                or max(stimuli.pressure_n) > self.tr.pressure_threshold_n
            )
            self.experience.hold_felt_s += 0.01 * felt
        self.experience.effort.append(abs(self.aperture - stimuli.own_aperture_m))
        return Command(self.hand.copy(), self.aperture, self.yaw_rad)

    def _watch_deformation(self, t: float) -> None:
        """Ease off when the cup is seen denting more and more (vision, §5.5.2)."""
        s = None if "visual-grasp-cues" in self.tr.ablated else self._seen(t)
        if s is None or t - self._last_relax_t < self.tr.visual_latency_s:
            return
        if s.wall_deflection_m > 2 * self.tr.deformation_visible_m:
            self._last_relax_t = t
            self._grip_seg = None
            self.aperture = max(self.aperture, s.own_aperture_m) + 0.003

    def restart(self, t: float) -> None:
        """The experimenter stood the object back up: reach for it again."""
        self.experience.problems_seen += 1
        self._grip_to(t, OPEN_APERTURE_M, self.tr.close_speed_m_s)
        self._enter("reach", t)
        self._seg = None

    # -- reach ---------------------------------------------------------------------------
    def _phase_reach(self, t: float) -> None:
        s = self._seen(t)
        if s is None:
            return
        if self._seg is None:
            self._grip_to(t, OPEN_APERTURE_M, self.tr.close_speed_m_s)
            obj = self._look_at_object(s)
            self._move(t, obj + np.array([-0.075, 0.0, self.tr.grasp_height_m + 0.01]))
            self._turn_with_reach(t, s)
        elif self._seg.done(t) and self._seen_at_rest(t):
            # the move in is planned from where the robot's hand is seen, not from where the
            # person's own hand is (the endpoint seen, Saunders & Knill 2005): a hand that the
            # robot follows with an offset comes in on the object's line all the same
            self._corrections = 0
            obj = self._look_at_object(s)
            seen_offset = self.hand - s.hand_m  # own hand minus the robot's, as seen
            self._move(
                t, obj + np.array([0.0, 0.0, self.tr.grasp_height_m]) + seen_offset, min_s=0.6
            )
            self._enter("approach", t)

    def _phase_approach(self, t: float) -> None:
        if self._seg is not None and t - self._seg.t0_s > (
            self._seg.duration_s + self.tr.visual_latency_s
        ):
            self._enter("correct", t)

    def _seen_at_rest(self, t: float) -> bool:
        """Has the person *seen* the robot's hand come to rest after their last movement?

        Move-and-wait (Ferrell 1965, IEEE Trans. Hum. Factors Electron. HFE-6:24): an operator
        whose remote hand lags behind their own makes a movement, then waits until the camera
        shows the remote hand at rest before judging its error and correcting. The camera frame
        judged must postdate the end of the movement, and the hand must look still over the last
        :data:`REST_LOOK_S` of frames (moved less than a visible gap); after
        :data:`REST_WAIT_MAX_S` the person judges what they see anyway.
        """
        seg_end = -np.inf if self._seg is None else self._seg.t0_s + self._seg.duration_s
        if t - seg_end > REST_WAIT_MAX_S or "move-and-wait" in self.tr.ablated:
            return True
        now = self._seen(t)
        before = self.history.seen(t, self.tr.visual_latency_s + REST_LOOK_S)
        if now is None or before is None or t - self.tr.visual_latency_s - REST_LOOK_S < seg_end:
            return False
        return bool(np.linalg.norm(now.hand_m - before.hand_m) < self.tr.gap_visible_m)

    def _phase_correct(self, t: float) -> None:
        """Visual correction of the hand relative to the object (Saunders & Knill 2005), judged
        on a view of the robot's hand at rest (:meth:`_seen_at_rest`)."""
        s = self._seen(t)
        if s is None or not self._seen_at_rest(t):
            return
        # hand and object side by side: a relative judgement, finer than an absolute look
        rel_sd = 0.5 * np.array([self.tr.depth_sd_m, self.tr.lateral_sd_m, self.tr.height_sd_m])
        seen_obj = s.object_m + self.rng.normal(0.0, rel_sd)
        err = seen_obj + np.array([0.0, 0.0, self.tr.grasp_height_m]) - s.hand_m
        big = abs(err[1]) > 0.004 or abs(err[0]) > 0.012 or abs(err[2]) > 0.01
        if big and self._corrections < 2 and "visual-corrections" not in self.tr.ablated:
            self._corrections += 1
            self._seg = MinJerkSegment(self.hand, self.hand + err, t, 0.4)
            self._mark_t = t + 0.4 + self.tr.visual_latency_s
            return
        if t >= self._mark_t:
            self._start_closing(t)

    # -- load ----------------------------------------------------------------------------
    def _start_closing(self, t: float) -> None:
        self.experience.grasps += 1
        self._contact_cue = None
        final = self.width_m - self.tr.squeeze_margin_m - self.memory.extra_margin_m
        self._grip_to(t, max(final, 0.0), self.tr.close_speed_m_s)
        self._force_at_contact = 0.0
        self._enter("close", t)

    def _contact_sensed(self, t: float) -> str | None:
        """The first channel on which contact has arrived, or ``None``."""
        tr = self.tr
        now = self.history.window(t, tr.kinesthetic_latency_s, 0.05)
        before = self.history.window(t, tr.kinesthetic_latency_s + 0.1, 0.05)
        if now and before and "force-cue" not in tr.ablated:
            # a step in resisting force (the gain switch, or the object), not the smooth
            # resistance of closing in free space: Weber-like relative and absolute thresholds
            f_now = sum(s.felt_force_n for s in now) / len(now)
            f_before = sum(s.felt_force_n for s in before) / len(before)
            if f_now - f_before > max(tr.force_threshold_n, 0.3 * abs(f_before)):
                return "force"
        c = None if "pressure-cue" in tr.ablated else self._felt(t, tr.touch_latency_s)
        if c is not None and min(c.pressure_n) > tr.pressure_threshold_n:
            return "pressure"
        s = None if "visual-grasp-cues" in tr.ablated else self._seen(t)
        if s is not None and s.wall_deflection_m > tr.deformation_visible_m:
            return "deformation"
        if s is not None and self._evidence("gaps", self._gaps_seen_closed(s), 0.1) > 0.7:
            return "vision"
        return None

    def _phase_close(self, t: float) -> None:
        cue = self._contact_sensed(t)
        if cue is not None:
            self._contact_cue = cue
            self.experience.contact_felt_first += cue in ("force", "pressure")
            self._tighten_from = self.aperture
            k = self._felt(t, self.tr.kinesthetic_latency_s)
            self._force_at_contact = 0.0 if k is None else max(0.5 * k.felt_force_n, 0.0)
            if cue == "deformation":  # seen denting: hold where the hand is, a little eased
                self._grip_seg = None
                k = self._felt(t, 0.0)
                if k is not None:
                    self.aperture = max(self.aperture, k.own_aperture_m) + 0.002
                self._begin_lift(t)
                return
            self._grip_to(t, 0.0, TIGHTEN_SPEED_M_S)  # squeeze on until it feels secure
            self._enter("tighten", t)
        elif self._grip_seg is not None and self._grip_seg.done(t) and t - self._mark_t > 4.0:
            self._grip_to(t, self.aperture - 0.01, TIGHTEN_SPEED_M_S)  # nothing yet: squeeze on

    def _secure(self, t: float) -> bool:
        """Does the grip feel or look secure enough to lift?"""
        tr = self.tr
        k = None if "force-cue" in tr.ablated else self._felt(t, tr.kinesthetic_latency_s)
        c = None if "pressure-cue" in tr.ablated else self._felt(t, tr.touch_latency_s)
        s = None if "visual-grasp-cues" in tr.ablated else self._seen(t)
        if k is not None and k.felt_force_n >= tr.felt_force_target_n + self._force_at_contact:
            return True
        if c is not None and float(np.mean(c.pressure_n)) >= tr.pressure_target_n:
            return True
        if s is not None and s.wall_deflection_m > tr.deformation_visible_m:
            return True
        squeezed = self._tighten_from - self.aperture
        margin = tr.squeeze_margin_m + self.memory.extra_margin_m
        return squeezed >= margin and s is not None and self._gaps_seen_closed(s)

    def _phase_tighten(self, t: float) -> None:
        if self._held_for("secure", self._secure(t), t, 0.05):
            self._grip_seg = None  # hold the grip where it is
            self._begin_lift(t)

    # -- lift, hold, carry ---------------------------------------------------------------
    def _begin_lift(self, t: float) -> None:
        self._enter("lift", t)
        seen = self._seen(t)
        self._grasp_z = float(seen.hand_m[2]) if seen is not None else float(self.hand[2])
        self._move(t, self.hand + np.array([0.0, 0.0, self.tr.lift_height_m]), min_s=0.8)
        s = self._seen(t)
        self._lift_rel_z = float(s.hand_m[2] - s.object_m[2]) if s is not None else 0.0

    def _slip_response(self, t: float) -> None:
        """Tighten when the object is seen slipping in the hand.

        People sense slip as microslips, vibrations picked up by fast-adapting afferents
        (Johansson & Westling 1987, Exp Brain Res 66:141), not as a fall of the steady
        pressure; the device's coils render the PR2's fingertip pressure, which falls for many
        reasons (a coil settling, the load shifting) without a slip. So only vision (the object
        seen moving against the fingers) triggers the response here.
        """
        if t - self._last_tighten_t < 0.5 or "slip-response" in self.tr.ablated:
            return
        s = self._seen(t)
        seen_slip = s is not None and abs((s.hand_m[2] - s.object_m[2]) - self._lift_rel_z) > 0.006
        if seen_slip:
            self._last_tighten_t = t
            self.experience.problems_seen += 1
            self._grip_to(t, self.aperture - 0.004, TIGHTEN_SPEED_M_S)
            if s is not None:
                self._lift_rel_z = float(s.hand_m[2] - s.object_m[2])

    def _object_lost(self, t: float) -> bool:
        s = self._seen(t)
        return s is not None and s.hand_m[2] - s.object_m[2] > self._lift_rel_z + 0.04

    def _phase_lift(self, t: float) -> None:
        s = self._seen(t)
        if s is not None and s.hand_m[2] - self._grasp_z > 0.03 and s.object_lift_m < 0.008:
            self._regrasp(t)  # it stayed on the table: this pickup failed
            return
        if self._object_lost(t):
            self._give_up(t)
            return
        self._slip_response(t)
        if self._seg is not None and self._seg.done(t) and s is not None:
            offset = s.hand_m - s.object_m
            target = self.goal_surface + offset
            target[2] = self.hand[2]
            self._move(t, target, min_s=0.8)
            self._enter("carry", t)

    def _regrasp(self, t: float) -> None:
        self.experience.problems_seen += 1
        self.memory.extra_margin_m = min(self.memory.extra_margin_m + 0.004, 0.02)
        self._retries += 1
        if self._retries > 2:
            self._give_up(t)
            return
        self._grip_to(t, OPEN_APERTURE_M, self.tr.close_speed_m_s)
        self._seg = MinJerkSegment(self.hand, np.array([*self.hand[:2], self._grasp_z]), t, 0.6)
        self._enter("correct", t)
        self._mark_t = t + 0.6 + self.tr.visual_latency_s

    def _give_up(self, t: float) -> None:
        self.experience.problems_seen += 1
        self._grip_to(t, OPEN_APERTURE_M, self.tr.close_speed_m_s)
        self._enter("release", t)

    def _phase_carry(self, t: float) -> None:
        if self._object_lost(t):
            self._give_up(t)
            return
        self._slip_response(t)
        s = self._seen(t)
        if self._seg is not None and self._seg.done(t) and s is not None:
            seen_surface = self.goal_surface[2] + self.rng.normal(0.0, self.tr.height_sd_m)
            rel = float(s.hand_m[2] - s.object_m[2])
            target = self.hand.copy()
            target[2] = seen_surface + rel - self.tr.place_push_m
            self._move(t, target, min_s=1.0)
            self._creeps = 0
            self._enter("lower", t)

    # -- replace, unload -----------------------------------------------------------------
    def _tap_felt(self, t: float, length_s: float) -> bool:
        if "vibration-cue" in self.tr.ablated:
            return False
        window = self.history.window(t, self.tr.vibration_latency_s, length_s)
        return any(max(w.vibration_n) > self.tr.vibration_threshold_n for w in window)

    def _phase_lower(self, t: float) -> None:
        if self._object_lost(t):
            self._give_up(t)
            return
        if self._seg is not None and self._seg.progress(t) > 0.5 and self._tap_felt(t, 0.05):
            self.experience.taps_felt += 1
            self.memory.taps_felt_on_placement += 1
            self._begin_release(t)
            return
        if self._seg is not None and self._seg.done(t):
            self._enter("confirm", t)

    def _phase_confirm(self, t: float) -> None:
        """Decide the object is on the table: a felt tap, or vision agreeing long enough."""
        if self._tap_felt(t, 0.05):
            self.experience.taps_felt += 1
            self.memory.taps_felt_on_placement += 1
            self._begin_release(t)
            return
        s = self._seen(t)
        if s is None:
            return
        looks_down = s.object_lift_m + self.rng.normal(0.0, 0.5 * self.tr.height_sd_m) < (
            self.tr.gap_visible_m
        )
        expects_tap = self.memory.taps_felt_on_placement >= 2
        wait = self.tr.patience_s * (2.0 if expects_tap else 1.0)
        if self._evidence("down", looks_down, wait) > 0.75 and not (
            expects_tap and self._creeps == 0
        ):
            self._begin_release(t)
        elif t - self._mark_t > wait + 0.3 and self._seg is not None and self._seg.done(t):
            if self._creeps >= 5:
                self._begin_release(t)
                return
            self._creeps += 1
            self._seg = MinJerkSegment(self.hand, self.hand - np.array([0, 0, 0.006]), t, 0.4)
            self._mark_t = t + 0.4

    def _begin_release(self, t: float) -> None:
        """Unload: the hand stops where it is and opens (Johansson & Flanagan 2009: the
        replace phase ends at the contact with the support; the unload phase follows with the
        hand still). The lowering movement does not carry on during the release."""
        self._seg = None
        self.memory.placements += 1
        self._grip_to(t, OPEN_APERTURE_M, self.tr.close_speed_m_s)
        self._enter("release", t)

    def _release_done(self, s: Stimuli) -> bool:
        """Fingers seen clear of the object, or the hand seen (and felt) fully open."""
        wide = s.own_aperture_m > OPEN_APERTURE_M - 0.006
        return bool(min(s.gaps_m) > self.tr.withdraw_clearance_m or wide)

    def _phase_release(self, t: float) -> None:
        s = self._seen(t)
        if s is not None and self._held_for("open", self._release_done(s), t, 0.15):
            self._move(t, self.hand + np.array([-0.10, 0.0, 0.06]), min_s=0.7)
            self._enter("withdraw", t)
        elif t - self._mark_t > 6.0:
            self._enter("done", t)

    def _phase_withdraw(self, t: float) -> None:
        if self._seg is not None and self._seg.done(t):
            self._enter("done", t)

    def _phase_done(self, t: float) -> None:
        return
