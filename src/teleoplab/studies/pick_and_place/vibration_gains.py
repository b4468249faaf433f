"""The four vibration gains of §5.2.2, set against a person's vibration threshold.

§5.2.2: the acceleration signal "is scaled by four different scale factors depending on
whether the platform is in contact with the operator's fingertips and whether the robot's
grip opening is changing. Each scale factor was empirically chosen so that the egovibrations
of the robot are barely perceptible" (§4.3.2: so that "a processed vibration signal containing
only robot ego-vibrations would be barely perceptible by the user"). The dissertation prints
no values. Here the experimenter's tuning is done on the simulation's own chain: the robot's
ego-vibration alone (the wrist accelerometer with no contact: sensor noise, fan line,
arm-motion noise, the gripper's gear tones; :class:`~teleoplab.sim.sensors.WristAccelerometer`)
through the study's vibrotactile pipeline (band-pass, ego-vibration subtraction), felt as the
person feels the coils (:class:`~teleoplab.studies.pick_and_place.felt.FeltCoils`), and each
gain set so that the median 10 ms percept equals the threshold: "barely perceptible", felt in
half of the windows.

The reference motions: the gripper still while the robot's hand moves at the mean speed of a
natural reach (0.4-0.8 s for 10-30 cm reaches, Fitts 1954 as usually cited: 0.2 m in 0.6 s),
and the gripper opening at the PR2's aperture rate limit (0.04 m/s, §4.2.1) with the hand
still. In and out of contact get the same gain: §4.3.2 found the vibration felt more
strongly with the magnet on the foam than with the platform on the fingertip, but the
simulated percept does not model that transmission (it feels the coil force either way), so
nothing here tells the two apart. One set for everyone, tuned to a typical person's threshold
(the population median, :class:`~teleoplab.operator.grasp_traits.GraspTraits`), as one
experimenter tuned it once in §5.2.2.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from teleoplab.haptics import VibrationGains, VibrotactilePipeline
from teleoplab.haptics.robot_gripper import PR2_APERTURE_RATE_LIMIT_M_S
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.sim.sensors import G_M_S2, WristAccelerometer
from teleoplab.studies.pick_and_place.felt import FeltCoils

REFERENCE_HAND_SPEED_M_S = 0.2 / 0.6  # a natural reach: 0.2 m in 0.6 s (Fitts 1954)
DECISION_TICKS = 10  # the person's percept is of 10 ms (operator.grasp_perception)
_REST_S, _MEASURE_S = 1.0, 2.0


def ego_percept(hand_speed_m_s: float, aperture_rate_m_s: float, *, seed: int = 0) -> np.ndarray:
    """The felt vibration (N per unit gain) of each 10 ms window of the robot's ego-vibration
    alone, after 1 s at rest (the pipeline's noise estimate learns) and 1 s of the motion
    (the moving-gripper template learns), over the next 2 s of it."""
    accel, pipeline = WristAccelerometer(seed=seed), VibrotactilePipeline()
    gravity = np.array([0.0, 0.0, G_M_S2])
    moving = aperture_rate_m_s > 0.0
    rest, motion = int(_REST_S * 1000), int((1.0 + _MEASURE_S) * 1000)
    for k in range(rest + motion):
        on = k >= rest
        accel.queue(gravity, aperture_rate_m_s if on else 0.0, hand_speed_m_s if on else 0.0)
    packets = accel.flush()
    flags = np.r_[np.zeros(rest, bool), np.full(motion, moving)]
    signal = pipeline.process_packets(packets, flags).signal_m_s2[-int(_MEASURE_S * 1000) :]
    felt, out = FeltCoils(), []
    for window in signal.reshape(-1, DECISION_TICKS, 3):
        felt.add(window, window)
        out.append(felt.take()[1][0])
    return np.asarray(out)


@lru_cache(maxsize=4)
def threshold_gains(
    threshold_n: float = GraspTraits().vibration_threshold_n,
    hand_speed_m_s: float = REFERENCE_HAND_SPEED_M_S,
    aperture_rate_m_s: float = PR2_APERTURE_RATE_LIMIT_M_S,
) -> VibrationGains:
    """Coil newtons per m/s² that put the median felt ego-vibration at ``threshold_n``, for
    the gripper still (the hand moving at ``hand_speed_m_s``) and moving (at
    ``aperture_rate_m_s``, the hand still); the same in and out of contact (module)."""
    still = threshold_n / float(np.median(ego_percept(hand_speed_m_s, 0.0)))
    moving = threshold_n / float(np.median(ego_percept(0.0, aperture_rate_m_s)))
    return VibrationGains(out_still=still, out_moving=moving, in_still=still, in_moving=moving)


__all__ = ["REFERENCE_HAND_SPEED_M_S", "ego_percept", "threshold_gains"]
