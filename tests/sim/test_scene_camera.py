"""The datasets' overhead camera: the scene posed from logged state, seen from above."""

from __future__ import annotations

import numpy as np

from teleoplab.sim.scene_camera import OverheadCamera

HOME = np.array([-0.22, 0.15, 0.12])
ON_WHITE = np.array([0.0, 0.15, 0.0005])


def _changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pixels that differ between two images, as (rows, cols)."""
    return np.argwhere(np.any(a != b, axis=2))


def test_the_image_follows_the_hand_and_the_object_and_nothing_else() -> None:
    camera = OverheadCamera("block", width_px=64, height_px=64)
    try:
        base = camera.render(HOME, 0.08, ON_WHITE)
        assert base.shape == (64, 64, 3) and base.dtype == np.uint8
        np.testing.assert_array_equal(camera.render(HOME, 0.08, ON_WHITE), base)  # a pose
        moved_hand = camera.render(HOME + np.array([0.0, -0.2, 0.0]), 0.08, ON_WHITE)
        moved_object = camera.render(HOME, 0.08, ON_WHITE + np.array([0.0, -0.3, 0.0]))
    finally:
        camera.close()
    hand_px, object_px = _changed(base, moved_hand), _changed(base, moved_object)
    assert len(hand_px) > 0 and len(object_px) > 0
    # the hand moved sideways (y), the object too: different places in the image changed
    assert not np.array_equal(hand_px.mean(axis=0).round(), object_px.mean(axis=0).round())
