"""The experimenter in the robot's room: tallies the counted events of Table 5.2 (§5.3.1) from
what can be seen of the physical scene, and resets the object when the protocol needs it.

Definitions (what the experimenter watches for; thresholds are ours, documented here):

* ``knocked_over`` — the object tilts past 45° (it is stood back up on its target).
* ``failed_pickup`` — the fingers touched the object, then the hand rose 3 cm above where it
  closed while the object stayed on its support: a lift begun before the object was secured.
* ``small_deformation`` — (cup) a wall deflection of at least 3 mm, once per grasp.
* ``crush`` — (cup) a permanent dent of at least 4 mm (the cup is replaced after the trial).
* ``unstable_grasp`` — while lifted (and not standing on a support), the object moves in the
  hand by more than 6 mm or turns by more than 10° without falling (§5.4.2: "rotated or
  translated in the robot's hand without falling"): counted only while a finger still
  touches it, so the fall after the fingers let go is never an unstable grasp.
* ``drop`` — a lifted object leaves both fingers and falls, outside the replace phase.
* ``drop_on_placement`` — in the replace phase (held object within 6 cm of the goal target),
  the fingers let go while the object is still more than 4 mm above the surface (its height
  when the fingers leave it; the release is recognised after 50 ms without touch).
* ``hand_hits_table`` — the hand or a finger touches the table or the platform (a new hit once
  0.3 s have passed without one).
* ``object_off_table`` — the object falls below the table top (scored as a drop too).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from teleoplab.sim.objects import CupWallSpec

COUNTED_EVENTS = (
    "knocked_over",
    "failed_pickup",
    "small_deformation",
    "crush",
    "unstable_grasp",
    "drop",
    "drop_on_placement",
    "hand_hits_table",
)


@dataclass(frozen=True)
class WorldView:
    """The ground truth the experimenter can see at one instant (table frame, SI)."""

    t_s: float
    hand_m: np.ndarray
    aperture_m: float
    object_m: np.ndarray
    object_tilt_rad: float
    finger_forces_n: tuple[float, float]
    object_lift_m: float
    on_support: bool
    hand_hits_support: bool
    wall_deflection_m: float
    wall_dent_m: float


@dataclass
class EventTally:
    """Feed :meth:`observe` every 10 ms; read ``events`` and the requests it raises."""

    goal_xy_m: np.ndarray
    wall: CupWallSpec | None
    events: list[tuple[float, str, dict[str, object]]] = field(default_factory=list)
    reset_object: bool = False  # the experimenter wants the object stood up on its start
    object_lost: bool = False  # dropped or off the table: placed on the goal, trial goes on
    _touched: bool = False
    _close_z: float | None = None
    _pickup_counted: bool = False
    _deform_counted: bool = False
    _crushed: bool = False
    _lifted: bool = False
    _lift_rel: np.ndarray | None = None
    _lift_tilt: float = 0.0
    _unstable: bool = False
    _last_hit_t: float = -1.0
    _open_ticks: int = 0
    _let_go_lift_m: float = 0.0
    _let_go_on_support: bool = True
    _touch_aperture: float = 0.0

    def _add(self, t: float, kind: str, **data: object) -> None:
        self.events.append((t, kind, data))

    def observe(self, w: WorldView) -> None:
        touching = min(w.finger_forces_n) > 0.3
        self._grasp(w, touching)
        self._cup(w)
        self._hold(w, touching)
        if w.hand_hits_support:
            if w.t_s - self._last_hit_t > 0.3:
                self._add(w.t_s, "hand_hits_table")
            self._last_hit_t = w.t_s
        if w.object_tilt_rad > np.pi / 4 and not self._lifted:
            self._add(w.t_s, "knocked_over", tilt_deg=float(np.degrees(w.object_tilt_rad)))
            self.reset_object = True
            self._new_grasp()
            self._deform_counted = False
        if w.object_m[2] < -0.05:
            self._add(w.t_s, "object_off_table")
            self._add(w.t_s, "drop", off_table=True)
            self.object_lost = True

    def _new_grasp(self) -> None:
        self._touched = self._pickup_counted = False
        self._close_z = None

    def _grasp(self, w: WorldView, touching: bool) -> None:
        if max(w.finger_forces_n) > 0.3 and w.on_support and not self._lifted:
            if not self._touched:
                self._touched, self._close_z = True, float(w.hand_m[2])
                self._touch_aperture = w.aperture_m
        elif (
            max(w.finger_forces_n) < 0.05
            and w.on_support
            and self._touched
            and w.aperture_m > self._touch_aperture + 0.005
        ):
            self._new_grasp()  # let go on the support: a new grasp may follow
            self._deform_counted = False
        if (
            self._touched
            and not self._pickup_counted
            and self._close_z is not None
            and w.hand_m[2] - self._close_z > 0.03
            and w.object_lift_m < 0.01
        ):
            self._pickup_counted = True
            self._add(w.t_s, "failed_pickup")

    def _cup(self, w: WorldView) -> None:
        if self.wall is None:
            return
        if w.wall_deflection_m >= self.wall.visible_m and not self._deform_counted:
            self._deform_counted = True
            self._add(w.t_s, "small_deformation", deflection_m=w.wall_deflection_m)
        if w.wall_dent_m >= self.wall.crush_m and not self._crushed:
            self._crushed = True
            self._add(w.t_s, "crush", dent_m=w.wall_dent_m)

    def _in_replace(self, w: WorldView) -> bool:
        return bool(np.linalg.norm(w.object_m[:2] - self.goal_xy_m) < 0.06)

    def _hold(self, w: WorldView, touching: bool) -> None:
        held = touching and w.object_lift_m > 0.01
        if held and not self._lifted:
            self._new_grasp()  # the pickup succeeded
            self._lifted, self._unstable = True, False
            self._lift_rel, self._lift_tilt = w.object_m - w.hand_m, w.object_tilt_rad
        if not self._lifted:
            return
        letting_go = max(w.finger_forces_n) < 0.05
        if letting_go and self._open_ticks == 0:  # the fingers leave it: where is it now?
            self._let_go_lift_m, self._let_go_on_support = w.object_lift_m, w.on_support
        self._open_ticks = self._open_ticks + 1 if letting_go else 0
        released = self._open_ticks >= 5  # 50 ms without touch: not a contact chatter
        # moved "in the robot's hand" (5.4.2): only while a finger still holds it; a fall
        # after the fingers let go is a drop, not an unstable grasp
        in_hand = not letting_go
        if in_hand and not w.on_support and self._lift_rel is not None and not self._unstable:
            moved = np.linalg.norm(w.object_m - w.hand_m - self._lift_rel) > 0.006
            turned = abs(w.object_tilt_rad - self._lift_tilt) > np.radians(10)
            if moved or turned:
                self._unstable = True
        if released:
            self._lifted = False
            # judged where the object was when the fingers let go, not 50 ms later
            if self._let_go_on_support or self._let_go_lift_m <= 0.004:
                self._finish_hold(w, dropped=False)
            elif self._in_replace(w):
                self._add(w.t_s, "drop_on_placement", height_m=self._let_go_lift_m)
                self._finish_hold(w, dropped=True)
            else:
                self._add(w.t_s, "drop", height_m=self._let_go_lift_m)
                self.object_lost = True
                self._finish_hold(w, dropped=True)

    def _finish_hold(self, w: WorldView, *, dropped: bool) -> None:
        if self._unstable and not dropped:
            self._add(w.t_s, "unstable_grasp")
        self._unstable = False
        self._new_grasp()
        self._deform_counted = False

    def finish(self, w: WorldView) -> None:
        """End of trial: a still-held unstable grasp counts."""
        if self._lifted and self._unstable:
            self._add(w.t_s, "unstable_grasp")

    def counts(self) -> dict[str, int]:
        out = dict.fromkeys(COUNTED_EVENTS, 0)
        for _, kind, _ in self.events:
            if kind in out:
                out[kind] += 1
        return out
