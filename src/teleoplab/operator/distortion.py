"""The systematic errors of moving without seeing one's arm, as functions of state and time.

- :func:`direction_bias_rad`: position-dependent directional error (Ghez, Gordon & Ghilardi;
  Ghilardi, Gordon & Ghez 1995, J Neurophysiol 73:2535): movements made right of the habitual
  working axis turn clockwise, left of it counter-clockwise. The angle follows the felt-start
  model (literature: the start is felt at ``x_ref + (1 - g)(x - x_ref)``; a reach of length
  ``D`` planned from there leaves the true start at ``atan(g (x - x_ref) / D)`` off its
  intended direction), capped at the ~20 deg reported for blind reaching (2.4.4). In
  continuous tracking every movement increment is turned by the angle of where the hand is.
- :func:`felt_hand_m`: the one estimate of where the hand is that every behaviour acts on
  (mimicking and reaching alike): the real hand seen through the position-sense bias of the
  same felt-start model (distance from the habitual axis under-felt by ``g``; Ghilardi,
  Gordon & Ghez 1995; Vindras, Desmurget, Prablanc & Viviani 1998, J Neurophysiol 79:3290:
  endpoint errors of blind reaches follow from a misestimated initial hand position) minus
  the drift.
- :func:`drift_offset_m`: drift of the felt hand position (Brown, Rosenbaum & Sainburg 2003,
  J Neurophysiol 90:3105): ~1 mm per movement (0.5-0.9 mm/s here), saturating at 5-8 cm at the
  person's own point: ``d(t) = d_inf (1 - exp(-t v0 / |d_inf|))`` (initial speed ``v0``).
- :func:`tracking_lag_s`: lag behind the seen motion, shrinking from the 150-250 ms of an
  unpredictable target to near zero as the periodic motion becomes predictable (Miall 1996).

Angles are counter-clockwise positive seen from above (x right, y forward): clockwise < 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.operator.traits import MimicTraits
from teleoplab.validation import FloatArray

MAX_DIRECTION_ERROR_RAD = np.deg2rad(20.0)
"""2.4.4: directional errors "as large as 20 deg" in blind reaching [20, 21, 31]."""


def position_sense_gain(traits: MimicTraits) -> float:
    """``g`` of the position-sense bias (0 when that mechanism is ablated)."""
    return 0.0 if "position-sense-bias" in traits.ablated else traits.bias_gain


def direction_gain(traits: MimicTraits) -> float:
    """``g`` of the directional error (0 when that mechanism is ablated)."""
    return 0.0 if "direction-bias" in traits.ablated else traits.bias_gain


def direction_bias_rad(traits: MimicTraits, x_m: ArrayLike) -> FloatArray:
    """Directional error [rad] of a movement made with the hand at lateral position ``x_m``."""
    offset = np.asarray(x_m, dtype=np.float64) - traits.habitual_axis_x_m
    angle = -np.arctan(direction_gain(traits) * offset / traits.bias_reach_m)
    return np.clip(angle, -MAX_DIRECTION_ERROR_RAD, MAX_DIRECTION_ERROR_RAD)


def felt_hand_m(traits: MimicTraits, hand_xy_m: ArrayLike, drift_xy_m: ArrayLike) -> FloatArray:
    """Where the person feels the hand ``(n, 2)`` or ``(2,)`` [m] when it really is at
    ``hand_xy_m`` and the felt position has drifted by ``drift_xy_m``.

    Position sense under-estimates the hand's lateral distance from the habitual axis:
    ``x_felt = x_ref + (1 - g)(x - x_ref)`` (the felt-start model; Ghilardi et al. 1995;
    Vindras et al. 1998), the forward coordinate is felt as it is; the drift is a wander of
    the felt position away from the real one (``real = felt + drift`` while the person holds
    the felt hand still; Brown, Rosenbaum & Sainburg 2003; Smeets et al. 2006).
    Without vision of the arm this estimate is all the person has (van Beers, Sittig & Denier
    van der Gon 1998, Exp Brain Res 122:367, proprioception alone); with vision of the
    hand's proxy (the robot) it is blended with the seen one (Sober & Sabes 2003).
    """
    hand = np.asarray(hand_xy_m, dtype=np.float64)
    sensed = hand.copy()
    x_ref = traits.habitual_axis_x_m
    sensed[..., 0] = x_ref + (1.0 - position_sense_gain(traits)) * (hand[..., 0] - x_ref)
    return sensed - np.asarray(drift_xy_m, dtype=np.float64)


def drift_offset_m(traits: MimicTraits, t_s: ArrayLike) -> FloatArray:
    """Drift ``(n, 2)`` [m] of the hand from where the person feels it, ``t_s`` after the
    drift was last reset (seeing the hand resets it: Ghilardi et al. 1995)."""
    t = np.asarray(t_s, dtype=np.float64).reshape(-1, 1)
    target = np.asarray(traits.drift_target_xy_m)
    size = float(np.hypot(*target))
    if size == 0.0 or traits.drift_rate_m_s == 0.0:
        return np.zeros((len(t), 2))
    return target * (1.0 - np.exp(-np.maximum(t, 0.0) * traits.drift_rate_m_s / size))


def tracking_lag_s(
    traits: MimicTraits, t_s: ArrayLike, *, seen_before_s: float = 0.0
) -> FloatArray:
    """Lag [s] behind the seen motion at ``t_s`` into a viewing; ``seen_before_s`` is how long
    the person already watched the same motion (the second viewing starts learned)."""
    t = np.maximum(np.asarray(t_s, dtype=np.float64), 0.0) + max(seen_before_s, 0.0)
    learned, initial = traits.lag_learned_s, traits.lag_initial_s
    return learned + (initial - learned) * np.exp(-t / traits.lag_learning_s)


__all__ = [
    "MAX_DIRECTION_ERROR_RAD",
    "direction_bias_rad",
    "direction_gain",
    "drift_offset_m",
    "felt_hand_m",
    "position_sense_gain",
    "tracking_lag_s",
]
