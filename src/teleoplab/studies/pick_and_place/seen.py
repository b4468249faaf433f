"""What is seen of the robot's scene (§5.3): the one way the simulated person and the
experimenter perceive the pick-and-place world, and the experimenter's hands in it.

The person watches the robot's side through the camera view (hand, object, its tilt and lift,
how far each finger pad is from it, the cup's wall); the experimenter in the robot's room sees
the same and more (the fingers pressing, the object standing on a support, the hand hitting
the table, a dent), reads the load-cell platform, and puts the object back when the protocol
says so. :class:`SceneSeen` is that interface; two implementations:

* :class:`LocalScene` — the session's own MuJoCo scene (the simulated study and a ``sim``
  session): every reading is the scene's ground truth, as before this interface existed.
* :class:`~teleoplab.studies.pick_and_place.seen_ros1.TwinScene` — a robot's scene over ROS 1
  (the PR2 twin, ``teleoplab ros twin --robot pr2-arm``, or a lab): the object's pose from a
  motion-capture rigid body on it, the platform from its DAQ, the hand and the jaw from the
  robot's own state topics, the experimenter's resets as requests (docs/ros.md).

Both give the person and the experimenter one :class:`Look` per 10 ms decision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.sim import held, mjcf

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock
    from teleoplab.sim.scene import PickPlaceScene
    from teleoplab.studies.pick_and_place.world import PickPlaceWorld

#: How far a finger pad may be from the object's surface and still count as beside it, in the
#: jaw's frame [m] (the person's gap estimate, :meth:`SceneSeen.gaps_m`): larger gaps read 1 m.
BESIDE_M = 0.045


@dataclass(slots=True)
class Look:
    """The scene's state read once per 10 ms decision (the person's stimuli and the
    experimenter's view both come from it: :meth:`SceneSeen.look`). Its arrays are
    read-only, so one look can be handed to both."""

    hand_m: np.ndarray
    object_m: np.ndarray
    tilt_rad: float
    deflection_m: tuple[float, float]
    lift_m: float
    yaw_rad: float = 0.0


def support_height_m(x_m: float, y_m: float) -> float:
    """The surface under a point of the table: the blue platform's top on it, else the table."""
    dx, dy = x_m - mjcf.BLUE_XY_M[0], y_m - mjcf.BLUE_XY_M[1]
    on_blue = math.sqrt(dx * dx + dy * dy) < mjcf.TARGET_RADIUS_M + 0.02
    return mjcf.PLATFORM_TOP_M if on_blue else 0.0


class SceneSeen(Protocol):
    """What the person and the experimenter perceive of the robot's scene (table frame, SI)
    and what the experimenter does to it."""

    def look(self) -> Look:
        """Hand, object, tilt, lift, heading and the cup's wall now."""
        ...

    def hand_pos_m(self) -> np.ndarray:
        """The gripper's tool frame now."""
        ...

    def gaps_m(self, look: Look) -> tuple[float, float]:
        """Each finger pad to the object's surface along the jaw (m); 1 m when the pads are
        not beside it."""
        ...

    def aperture_m(self) -> float:
        """The robot gripper's opening."""
        ...

    def finger_forces_n(self) -> tuple[float, float]:
        """How hard each finger presses (N)."""
        ...

    def held(self) -> bool:
        """Both fingers press the object."""
        ...

    def on_support(self) -> bool:
        """The object stands on the table or the platform."""
        ...

    def hand_hits_support(self) -> bool:
        """The hand or a finger touches the table or the platform."""
        ...

    def wall_deflection_m(self) -> tuple[float, float]:
        """The cup's walls pressed in (0 for the block)."""
        ...

    def wall_dent_m(self) -> float:
        """The cup's permanent dent (0 for the block)."""
        ...

    def object_now_m(self) -> list[float]:
        """The object's position read again (after the experimenter's hands)."""
        ...

    def place_object(self, target: str) -> None:
        """The experimenter stands the object upright on a target."""
        ...

    def renew_cup(self) -> None:
        """The experimenter puts a fresh cup in (after a crush)."""
        ...

    def queue_platform(self, t_s: float) -> None:
        """This tick's platform sample, kept for :meth:`platform_block`."""
        ...

    def platform_block(self) -> tuple[np.ndarray, np.ndarray]:
        """The platform samples since the last call: session times ``(n,)`` and ``(n, 5)``
        (tared load cell N, ADXL A x, z, B y, z m/s²)."""
        ...

    def on_start(self, clock: Clock) -> None:
        """The session's clock has started (a remote scene's stamps become session times)."""
        ...

    def close(self) -> None:
        """The session is over."""
        ...


class LocalScene:
    """The session's own MuJoCo scene, read as ground truth (the simulated study); the
    platform's sensor models are ``world``'s (a scene without a world has no platform)."""

    def __init__(self, scene: PickPlaceScene, world: PickPlaceWorld | None = None) -> None:
        self.scene = scene
        self.world = world

    def look(self) -> Look:
        sc = self.scene
        obj, hand = sc.object_pos_m(), sc.hand_pos_m()
        obj.flags.writeable = hand.flags.writeable = False
        lift = float(obj[2] - support_height_m(float(obj[0]), float(obj[1])))
        return Look(
            hand, obj, sc.object_tilt_rad(), sc.wall_deflection_m(), lift, sc.object_yaw_rad()
        )

    def hand_pos_m(self) -> np.ndarray:
        return self.scene.hand_pos_m()

    def gaps_m(self, look: Look) -> tuple[float, float]:
        """Along the jaw (:meth:`PickPlaceScene.jaw_axis`: on the arm the wrist may be
        turned), from each finger joint's opening."""
        sc = self.scene
        q = sc.data.qpos
        ql, qr = float(q[sc.qadr_fingers[0]]), float(q[sc.qadr_fingers[1]])
        return jaw_gaps_m(look, ql, qr, sc.jaw_axis(), sc.object.half_width_m, sc.object.height_m)

    def aperture_m(self) -> float:
        return self.scene.aperture_m()

    def finger_forces_n(self) -> tuple[float, float]:
        return self.scene.finger_forces_n()

    def held(self) -> bool:
        return held(self.scene)

    def on_support(self) -> bool:
        sc = self.scene
        return bool(sc.data.sensordata[sc.sensors.object_base] > 0.0)

    def hand_hits_support(self) -> bool:
        return self.scene.hand_contacts()[0]

    def wall_deflection_m(self) -> tuple[float, float]:
        return self.scene.wall_deflection_m()

    def wall_dent_m(self) -> float:
        return self.scene.wall_dent_m()

    def object_now_m(self) -> list[float]:
        sc = self.scene
        values: list[float] = sc.data.qpos[sc.qadr_object : sc.qadr_object + 3].tolist()
        return values

    def place_object(self, target: str) -> None:
        self.scene.place_object(target)

    def renew_cup(self) -> None:
        self.scene.renew_cup()

    def queue_platform(self, t_s: float) -> None:
        self._world().queue_platform(t_s)

    def platform_block(self) -> tuple[np.ndarray, np.ndarray]:
        return self._world().platform_block()

    def on_start(self, clock: Clock) -> None:
        pass  # the scene steps on the session's clock

    def close(self) -> None:
        pass

    def _world(self) -> PickPlaceWorld:
        if self.world is None:
            raise ConfigError("this scene has no platform sensors: build it with its world")
        return self.world


def jaw_gaps_m(
    look: Look,
    left_m: float,
    right_m: float,
    jaw_axis: np.ndarray,
    half_width_m: float,
    height_m: float,
) -> tuple[float, float]:
    """Finger pad to object surface on each side (m) from the fingers' openings from the
    jaw's centre (``left_m``, ``right_m``) and the unit vector across the jaw toward the left
    finger; (1, 1) when the pads are not beside the object (or it lies tilted)."""
    hand, obj = look.hand_m, look.object_m
    beside = abs(hand[0] - obj[0]) < BESIDE_M and 0.0 < hand[2] - obj[2] < height_m
    if not beside or look.tilt_rad > 0.5:
        return (1.0, 1.0)
    dl, dr = look.deflection_m
    hw = half_width_m
    across = float(np.dot(hand - obj, jaw_axis))  # the tool's offset from the object
    return (across + left_m - (hw - dl), -hw + dr - (across - right_m))


__all__ = ["LocalScene", "Look", "SceneSeen", "jaw_gaps_m", "support_height_m"]
