"""The pick-and-place scene seen from above, posed from a session log's state (the datasets'
overhead camera, docs/datasets.md).

A free camera looks straight down on the table of Fig. 5.1. Each image is the scene with the
hand at its logged position, the fingers at the logged aperture and the object upright at its
logged position (the log does not hold the object's orientation, nor the cup wall's
deflection): a rendering of the logged state, not a recording of what a camera saw.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import DeviceError
from teleoplab.sim.scene import PickPlaceScene

_UPRIGHT = (1.0, 0.0, 0.0, 0.0)


class OverheadCamera:
    """``render(hand_m, aperture_m, object_m)`` -> RGB ``(height, width, 3)`` uint8."""

    def __init__(self, object_name: str = "block", *, width_px: int = 96, height_px: int = 96):
        self.scene = PickPlaceScene(object_name)
        self.scene.reset()
        try:
            self._renderer = mujoco.Renderer(self.scene.model, height=height_px, width=width_px)
        except Exception as exc:  # the GL context is created here; backends fail in many ways
            raise DeviceError(
                f"offscreen rendering is unavailable ({exc}); set MUJOCO_GL=egl or osmesa"
            ) from exc
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.lookat[:] = (-0.075, 0.0, 0.0)  # the table between targets and hand home
        self.camera.distance = 1.3
        self.camera.elevation = -90.0  # straight down
        self.camera.azimuth = 180.0  # image up: the table's +x, away from the robot's base
        self.shape = (height_px, width_px, 3)

    def render(
        self, hand_m: NDArray[np.float64], aperture_m: float, object_m: NDArray[np.float64]
    ) -> NDArray[np.uint8]:
        sc, d = self.scene, self.scene.data
        d.qpos[sc.qadr_hand] = hand_m
        d.qpos[sc.qadr_fingers] = aperture_m / 2
        q = sc.qadr_object
        d.qpos[q : q + 3] = object_m
        d.qpos[q + 3 : q + 7] = _UPRIGHT
        mujoco.mj_kinematics(sc.model, d)
        self._renderer.update_scene(d, camera=self.camera)
        return self._renderer.render().copy()

    def close(self) -> None:
        self._renderer.close()


__all__ = ["OverheadCamera"]
