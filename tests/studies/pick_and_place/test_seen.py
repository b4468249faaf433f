"""The local implementation of what is seen of the pick-and-place scene (``seen.LocalScene``):
the scene's own ground truth, the experimenter's hands moving it (the ROS one, ``TwinScene``,
runs against the twin: tests/runtime/test_ros1_pick_and_place.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from teleoplab.errors import ConfigError
from teleoplab.sim.scene import PickPlaceScene, target_surface_m
from teleoplab.studies.pick_and_place.seen import LocalScene, SceneSeen, support_height_m


@pytest.fixture
def scene() -> PickPlaceScene:
    sc = PickPlaceScene("block")
    sc.step(50)  # at rest on the white target
    return sc


def test_a_look_is_the_scenes_state(scene: PickPlaceScene) -> None:
    seen: SceneSeen = LocalScene(scene)
    look = seen.look()
    np.testing.assert_array_equal(look.hand_m, scene.hand_pos_m())
    np.testing.assert_array_equal(look.object_m, scene.object_pos_m())
    assert look.tilt_rad == scene.object_tilt_rad() and look.yaw_rad == scene.object_yaw_rad()
    assert look.lift_m == pytest.approx(scene.object_pos_m()[2], abs=1e-12)  # on the table
    assert not look.object_m.flags.writeable  # one look is handed to person and experimenter
    assert seen.on_support() and not seen.held() and not seen.hand_hits_support()
    assert seen.aperture_m() == scene.aperture_m()
    assert seen.gaps_m(look) == (1.0, 1.0)  # the hand is home, not beside the object


def test_the_gaps_are_measured_along_the_jaw_when_the_pads_are_beside_the_object(
    scene: PickPlaceScene,
) -> None:
    seen = LocalScene(scene)
    look = seen.look()
    beside = look.object_m + np.array([0.0, 0.0, 0.03])  # the jaw's centre around the block
    moved = type(look)(beside, look.object_m, look.tilt_rad, look.deflection_m, look.lift_m)
    left, right = seen.gaps_m(moved)
    half = scene.aperture_m() / 2  # each finger's opening, the jaw open and centred
    hw = scene.object.half_width_m
    assert left == pytest.approx(right, abs=2e-3) and left == pytest.approx(half - hw, abs=2e-3)


def test_the_experimenters_hands_move_the_object_and_the_platform_needs_its_world(
    scene: PickPlaceScene,
) -> None:
    seen = LocalScene(scene)
    seen.place_object("blue")
    blue = target_surface_m("blue")
    np.testing.assert_allclose(seen.object_now_m(), blue + np.array([0.0, 0.0, 0.0005]))
    obj = seen.look().object_m
    assert support_height_m(float(obj[0]), float(obj[1])) == pytest.approx(blue[2])
    assert seen.look().lift_m == pytest.approx(0.0005) and math.isclose(seen.look().tilt_rad, 0)
    with pytest.raises(ConfigError, match="platform"):
        seen.platform_block()


def test_the_cup_is_refused_against_the_twin() -> None:
    """Its wall cannot be seen over ROS (no motion capture on it): refused before any node."""
    from teleoplab.studies.pick_and_place.seen_ros1 import TwinScene
    from teleoplab.studies.pick_and_place.world import PickPlaceWorld

    with pytest.raises(ConfigError, match="the cup's wall is not seen over ROS"):
        TwinScene(PickPlaceWorld("cup"))
