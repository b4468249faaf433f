"""The grip response to slip (issue 16: contact feedback made cups crush).

Johansson & Westling (1987) found slips sensed as microslip vibrations; a fall of the steady
fingertip pressure (a coil settling) is no slip, so it must not make the person squeeze."""

from __future__ import annotations

import numpy as np

from teleoplab.operator.grasp_perception import Stimuli
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.operator.grasping import PickAndPlaceOperator


def _holding(object_drop_m: float, pressure_n: float) -> PickAndPlaceOperator:
    op = PickAndPlaceOperator(
        GraspTraits(), np.random.default_rng(0), object_width_m=0.066,
        start_surface_m=np.zeros(3), goal_surface_m=np.array([0.0, -0.26, 0.0]),
        hand_m=np.array([0.0, 0.0, 0.13]),
    )  # fmt: skip
    op.aperture = 0.05
    for k in range(100):  # one second of holding still, 10 ms apart
        t = 1.0 + 0.01 * k
        drop = object_drop_m if k >= 40 else 0.0
        op.history.add(Stimuli(
            t_s=t, hand_m=np.array([0.0, 0.0, 0.13]),
            object_m=np.array([0.0, 0.0, 0.102 - drop]), object_tilt_rad=0.0,
            gaps_m=(-0.001, -0.001), object_lift_m=0.1 - drop, wall_deflection_m=0.0,
            own_aperture_m=0.05, felt_force_n=0.0,
            pressure_n=(1.2, 1.2) if k < 40 else (pressure_n, pressure_n),
            vibration_n=(0.0, 0.0),
        ))  # fmt: skip
        if k == 39:
            op._begin_lift(t)  # lifting with a firm, felt grip
        elif k > 39:
            op._slip_response(t)
    return op


def test_a_fall_of_felt_pressure_alone_is_not_a_slip() -> None:
    op = _holding(object_drop_m=0.0, pressure_n=0.1)  # the coils retract; nothing moves
    assert op._grip_seg is None and op.experience.problems_seen == 0


def test_an_object_seen_sliding_in_the_fingers_is_gripped_harder() -> None:
    op = _holding(object_drop_m=0.01, pressure_n=1.2)
    assert op._grip_seg is not None and op.experience.problems_seen >= 1


def test_the_hand_stops_lowering_when_the_release_begins() -> None:
    op = _holding(object_drop_m=0.0, pressure_n=1.2)
    op._move(2.0, op.hand + np.array([0.0, 0.0, -0.05]), min_s=1.0)  # lowering
    op._begin_release(2.2)
    assert op._seg is None and op.phase == "release"
