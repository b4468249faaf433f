"""The visual correction before a grasp is judged on a view of the robot's hand at rest
(move-and-wait, Ferrell 1965): a compliant arm still catching up with the person's hand must
not be corrected from a camera frame taken while it moved (issue 17, the PR2 arm)."""

from __future__ import annotations

import numpy as np

from teleoplab.operator import draw_population
from teleoplab.operator.grasp_motion import MinJerkSegment
from teleoplab.operator.grasp_perception import Stimuli
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.operator.grasping import PickAndPlaceOperator
from teleoplab.operator.mechanisms import ablate

OBJECT_M = np.array([0.0, 0.15, 0.0])


def _look(t: float, hand_m: np.ndarray) -> Stimuli:
    return Stimuli(
        t_s=t, hand_m=hand_m, object_m=OBJECT_M, object_tilt_rad=0.0, gaps_m=(0.02, 0.02),
        object_lift_m=0.0, wall_deflection_m=0.0, own_aperture_m=0.085, felt_force_n=0.0,
        pressure_n=(0.0, 0.0), vibration_n=(0.0, 0.0),
    )  # fmt: skip


def _correct_a_lagging_robot_hand(traits: GraspTraits) -> tuple[bool, str]:
    """(whether the person corrected from a view of the robot hand still moving, the phase
    after 1.5 s) for a robot hand that arrives 0.6 s after the person's hand stopped."""
    goal = OBJECT_M + np.array([0.0, 0.0, traits.grasp_height_m])
    op = PickAndPlaceOperator(
        traits, np.random.default_rng(0), object_width_m=0.045, start_surface_m=OBJECT_M,
        goal_surface_m=np.array([0.0, -0.15, 0.0]), hand_m=goal,
    )  # fmt: skip
    op._enter("correct", 0.0)
    op._seg = MinJerkSegment(goal, goal, -0.4, 0.4)  # the person's hand is at the goal
    start = goal + np.array([-0.06, -0.03, 0.0])  # the robot's hand 6.7 cm behind, catching up
    corrected_while_moving = False
    for k in range(150):
        t = 0.01 * k
        lag = max(0.0, 1.0 - t / 0.6)  # it arrives 0.6 s after the person's hand stopped
        op.history.add(_look(t, goal + (start - goal) * lag))
        op._phase_correct(t)
        seen = op._seen(t)
        if seen is not None and t - traits.visual_latency_s < 0.6:
            corrected_while_moving |= op._corrections > 0
    return corrected_while_moving, op.phase


def test_no_correction_from_a_view_of_the_robot_hand_still_moving() -> None:
    corrected_while_moving, phase = _correct_a_lagging_robot_hand(GraspTraits())
    assert not corrected_while_moving
    assert phase == "close"  # it came to rest where it should: the person closes the hand


def test_without_move_and_wait_the_person_corrects_a_hand_still_moving() -> None:
    """``--ablate move-and-wait``: the person judges the first view they get."""
    person = draw_population(1, seed=3)[0].with_traits("grasp", GraspTraits())
    traits = ablate(person, ["move-and-wait"]).traits("grasp")
    assert "move-and-wait" in traits.ablated
    corrected_while_moving, _ = _correct_a_lagging_robot_hand(traits)
    assert corrected_while_moving
