"""A person watching the robot's hand and copying it with their own (chapter 2, 2.3).

What the person does, sample by sample (120 Hz, the capture rate of 2.3):

1. sees the robot hand, ``lag(t)`` late (:func:`~.distortion.tracking_lag_s`, Miall 1996);
2. means their hand to be where their comfortable mapping puts it
   (:mod:`~.comfort`): the intended position ``h(t)``;
3. moves: each intended increment ``dh`` is executed turned by the position-dependent
   directional error of where the hand is (:func:`~.distortion.direction_bias_rad`) and
   scaled and turned by signal-dependent noise (:mod:`~.noise`), while proprioception slowly
   pulls the *felt* hand onto the intended one (``correction_time_s``);
4. the felt hand (:func:`~.distortion.felt_hand_m`, the same estimate the reaching operator
   plans from) is off the real one by the position-sense bias and the drift
   (:func:`~.distortion.drift_offset_m`), so the real hand ends up where the person *feels*
   the intended position to be: stretched sideways from the habitual axis and wandering
   (Vindras et al. 1998; Brown et al. 2003);
5. stops copying ``stop_early_s`` before the video ends (2.3);
6. cannot reach beyond the straight arm (:data:`REACH_SHARE`).

Nothing here knows which mapping model will be fitted: the study's outcomes come only from
these mechanisms meeting the robot's motions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import InputError
from teleoplab.operator.comfort import comfort_mapping
from teleoplab.operator.distortion import (
    MAX_DIRECTION_ERROR_RAD,
    direction_gain,
    drift_offset_m,
    position_sense_gain,
    tracking_lag_s,
)
from teleoplab.operator.noise import ou_process
from teleoplab.operator.traits import MimicTraits, PersonTraits
from teleoplab.validation import FloatArray, check_points, check_positive

CAPTURE_RATE_HZ = 120.0
"""2.3: "the subject's motion data was recorded at a constant rate of 120 Hz"."""
REACH_SHARE = 0.98
"""The hand marker stays within this share of the straight arm's length (3.3.1's measure)."""


@dataclass(frozen=True)
class HandTrack:
    """The hand's path on the video's clock, in the person's (trunk-fixed) shoulder frame.

    Attributes:
        t_s: sample times [s], 0 = the video's first frame.
        hand_xy_m: where the hand really was ``(n, 2)`` [m].
        intended_xy_m: where the person meant it to be ``(n, 2)`` [m] (for diagnostics).
    """

    t_s: FloatArray
    hand_xy_m: FloatArray
    intended_xy_m: FloatArray


def mimic(
    person: PersonTraits,
    robot_t_s: ArrayLike,
    robot_xy_m: ArrayLike,
    *,
    robot_arm_length_m: float,
    rng: np.random.Generator,
    seen_before_s: float = 0.0,
    rate_hz: float = CAPTURE_RATE_HZ,
) -> HandTrack:
    """Copy one viewing of a robot motion; ``seen_before_s``: time already spent watching it."""
    t_robot = np.asarray(robot_t_s, dtype=np.float64)
    r = check_points(robot_xy_m, "robot_xy_m", min_samples=2)
    if t_robot.shape != (len(r),) or np.any(np.diff(t_robot) <= 0):
        raise InputError("robot_t_s must be increasing, one time per robot position")
    dt = 1.0 / check_positive(rate_hz, "rate_hz")
    t = np.arange(0.0, t_robot[-1] - t_robot[0], dt)
    intended = _intended(person, t, t_robot - t_robot[0], r, robot_arm_length_m, seen_before_s)
    drift = drift_offset_m(person.mimic, t)
    hand = _execute(person.mimic, intended, drift, dt, rng)
    hand = _within_reach(hand, REACH_SHARE * person.body.arm_length_m)
    return HandTrack(t_s=t, hand_xy_m=hand, intended_xy_m=intended)


def _within_reach(xy: FloatArray, reach_m: float) -> FloatArray:
    """The hand cannot get farther from the shoulder than the straight arm reaches."""
    r = np.hypot(xy[:, 0], xy[:, 1])
    return xy * np.minimum(1.0, reach_m / np.maximum(r, 1e-12))[:, None]


def _intended(
    person: PersonTraits,
    t: FloatArray,
    t_robot: FloatArray,
    r: FloatArray,
    robot_arm_length_m: float,
    seen_before_s: float,
) -> FloatArray:
    """Where the person means their hand to be: the late-seen robot through their mapping."""
    m = person.mimic
    t_seen = t - tracking_lag_s(m, t, seen_before_s=seen_before_s)
    t_seen = np.minimum(t_seen, t[-1] - m.stop_early_s)  # stopped copying: holds still
    t_seen = np.clip(t_seen, 0.0, t_robot[-1])
    seen = np.column_stack([np.interp(t_seen, t_robot, r[:, i]) for i in range(2)])
    return comfort_mapping(person, robot_arm_length_m).to_human(seen)


def _execute(
    m: MimicTraits, intended: FloatArray, drift: FloatArray, dt: float, rng: np.random.Generator
) -> FloatArray:
    """Integrate the real hand: turned, noisy increments plus a slow pull of the *felt* hand
    (:func:`~.distortion.felt_hand_m`, the same estimate reaching plans from) onto the
    intended one. Without vision of the arm the pull can only null what proprioception
    reports, so the position-sense bias and the drift stay in the real hand (Vindras et al.
    1998; Brown et al. 2003) while the pull stops increment errors from piling up.

    A plain-Python loop: each step's turn depends on where the hand has got to, which no
    vectorised numpy or scipy routine expresses; floats keep it ~1 us per step.
    """
    n = len(intended)
    gain = (1.0 + ou_process(rng, n, dt, m.noise_gain_cv, m.noise_time_s)).tolist()
    turn_noise = ou_process(rng, n, dt, m.noise_direction_rad, m.noise_time_s).tolist()
    steps = np.diff(intended, axis=0, prepend=intended[:1])
    sx, sy = steps[:, 0].tolist(), steps[:, 1].tolist()
    hx, hy = intended[:, 0].tolist(), intended[:, 1].tolist()
    drift_x, drift_y = drift[:, 0].tolist(), drift[:, 1].tolist()
    pull = dt / m.correction_time_s
    x_ref, k, cap = m.habitual_axis_x_m, direction_gain(m) / m.bias_reach_m, MAX_DIRECTION_ERROR_RAD
    felt_share = 1.0 - position_sense_gain(m)  # felt_hand_m inlined: lateral distance felt
    out = np.empty_like(intended)
    # the hand starts where it is felt at the intended start
    x, y = x_ref + (hx[0] + drift_x[0] - x_ref) / felt_share, hy[0] + drift_y[0]
    for i in range(n):
        # direction_bias_rad inlined: the angle at the real hand's lateral position
        bias = min(max(-math.atan(k * (x - x_ref)), -cap), cap)
        c, s = math.cos(bias + turn_noise[i]), math.sin(bias + turn_noise[i])
        x += gain[i] * (c * sx[i] - s * sy[i])
        y += gain[i] * (s * sx[i] + c * sy[i])
        felt_x = x_ref + felt_share * (x - x_ref) - drift_x[i]
        x += pull * (hx[i] - felt_x)  # the slow pull acts on what is left after the step
        y += pull * (hy[i] - (y - drift_y[i]))
        out[i, 0], out[i, 1] = x, y
    return out


__all__ = ["CAPTURE_RATE_HZ", "HandTrack", "mimic"]
