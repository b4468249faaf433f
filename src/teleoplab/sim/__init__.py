"""MuJoCo physics and sensor models: the simulated PR2 gripper, the pick-and-place scene and the
wearable device plant (chapters 4-5), the planar PR2 arm of the targeting study (chapter 3,
:mod:`.planar_arm`), and the PR2's seven-joint right arm under Jacobian-transpose pose control
(§5.2.3: :mod:`.pr2_description`, :mod:`.pr2_arm_mjcf`, :mod:`.jt_controller`). This is the
only package that imports ``mujoco``.

Frame of chapters 4-5: the *table frame* of §5.2.3 (x forward away from the robot, y to the
left, z up), with its origin on the table surface between the two targets. The planar arm uses
the robot shoulder frame (x right, y forward). Metres, SI units throughout.

Offscreen rendering needs an OpenGL backend without a display: ``MUJOCO_GL=egl`` is used when
the variable is unset (it works on this machine; ``osmesa`` is the software fallback). MuJoCo
reads it when first imported, hence here.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

# The shared gripper rules (pure numpy; importing them does not import mujoco).
from teleoplab.sim.contact_transients import (
    HELD_FORCE_N,
    NOT_TOUCHING,
    Touching,
    held,
    start_contact_transients,
    touching,
)
from teleoplab.sim.gripper_drive import GRIPPER_DRIVE_TAU_S, drive_lag_step

__all__ = [
    "GRIPPER_DRIVE_TAU_S",
    "HELD_FORCE_N",
    "NOT_TOUCHING",
    "Touching",
    "drive_lag_step",
    "held",
    "start_contact_transients",
    "touching",
]
