"""The four vibration gains set against the threshold (§5.2.2: ego-vibrations barely
perceptible): the robot's ego-vibration alone, through the study's pipeline and felt as the
person feels the coils, is felt at the threshold in half the windows, and a world the study
builds renders with those gains."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.studies.pick_and_place.vibration_gains import (
    REFERENCE_HAND_SPEED_M_S,
    ego_percept,
    threshold_gains,
)
from teleoplab.studies.pick_and_place.world import PickPlaceWorld


def test_the_ego_vibration_alone_is_barely_perceptible_under_the_gains() -> None:
    threshold = GraspTraits().vibration_threshold_n
    gains = threshold_gains()
    felt = gains.gain(False, False) * ego_percept(REFERENCE_HAND_SPEED_M_S, 0.0)
    assert np.median(felt) == pytest.approx(threshold, rel=1e-9)
    assert 0.2 < np.mean(felt > threshold) < 0.8  # felt in some windows, not in all
    assert gains.gain(True, True) == gains.gain(False, True)  # no transmission model


def test_the_study_world_renders_with_the_threshold_gains() -> None:
    world = PickPlaceWorld("block", seed=1)
    assert world.renderer.vibration_gains == (threshold_gains(), threshold_gains())
