"""Contact transients at the wrist accelerometer: which contact onsets start one, how strong.

Each physics step the scene's touch sensors say whether the left pad, the right pad and the
object's base touch something. At an *onset* (not touching at the previous step, touching now)
the wrist accelerometer starts a decaying-sinusoid transient whose amplitude grows with the
impact speed (Okamura, Cutkosky & Dennerlein 2001, IEEE/ASME T-Mech; the model is
:class:`~teleoplab.sim.sensors.WristAccelerometer`):

* a pad touching the object: the impact speed is one jaw's closing speed, half the aperture
  rate, sideways (y);
* the object's base touching the table or the platform while the object is held (both
  fingers' pad forces above :data:`HELD_FORCE_N`): its vertical speed, along z. An object
  that merely stands, tips or is dropped gives no wrist transient (it is not in the hand).

Every loop that simulates the PR2's wrist (the pick-and-place world, the runtime's ``sim``
gripper) uses :func:`start_contact_transients`, so the rule lives in one place.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleoplab.sim.sensors import WristAccelerometer

if TYPE_CHECKING:  # the scene imports mujoco; the rule itself needs only its readings
    from teleoplab.sim.scene import PickPlaceScene

#: Both fingers' pad forces (N) above which the object counts as held (in the hand).
HELD_FORCE_N = 0.3
#: Contact flags ``(left pad, right pad, object base)``.
Touching = tuple[bool, bool, bool]
NOT_TOUCHING: Touching = (False, False, False)
SIDEWAYS = np.array([0.0, 1.0, 0.0])
UP = np.array([0.0, 0.0, 1.0])


def touching(scene: PickPlaceScene) -> Touching:
    """``(left pad, right pad, object base)``: in contact at this physics step."""
    # count_nonzero on the scene's live views: the cheapest test at 1 kHz (NaN counts, as any)
    return (
        bool(np.count_nonzero(scene.pads_left_n)),
        bool(np.count_nonzero(scene.pads_right_n)),
        bool(scene.data.sensordata[scene.sensors.object_base] > 0.0),
    )


def held(scene: PickPlaceScene) -> bool:
    """Whether both fingers press the object (its pad forces above :data:`HELD_FORCE_N`)."""
    left, right = scene.finger_forces_n()
    return min(left, right) > HELD_FORCE_N


def start_contact_transients(
    scene: PickPlaceScene, wrist: WristAccelerometer, was: Touching
) -> tuple[Touching, tuple[float, ...]]:
    """Start ``wrist``'s transients for the contact onsets since ``was`` (the flags this
    function returned at the previous physics step; :data:`NOT_TOUCHING` at the start).

    Returns the flags now and the amplitude (m/s², before saturation) of each transient
    started, usually none. Call once per physics step, after the step.
    """
    now = touching(scene)
    if now == was:
        return now, ()
    sd, ss = scene.data.sensordata, scene.sensors
    coupling = scene.object.transient_coupling
    started: list[float] = []
    if (now[0] and not was[0]) or (now[1] and not was[1]):
        speed_m_s = abs(float(sd[ss.aperture_rate])) / 2
        started.append(wrist.impact(speed_m_s, SIDEWAYS, coupling))
    if now[2] and not was[2] and held(scene):
        started.append(wrist.impact(float(scene.object_velocity()[2]), UP, coupling))
    return now, tuple(started)


__all__ = [
    "HELD_FORCE_N",
    "NOT_TOUCHING",
    "SIDEWAYS",
    "UP",
    "Touching",
    "held",
    "start_contact_transients",
    "touching",
]
