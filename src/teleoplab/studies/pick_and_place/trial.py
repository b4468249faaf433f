"""One pick-and-place trial (§5.3): a simulated person moves the object from one target to the
other through the teleoperator while the experimenter tallies events and the sensors record.

The pieces of a trial that run on the chain (:mod:`teleoplab.studies.pick_and_place.live`,
for the simulated study and a live session alike): every 10 ms the person receives the
stimuli of that moment (:func:`person_stimuli`, :class:`FeltCoils`: the scene as seen,
:mod:`.seen`) and decides
(:class:`~teleoplab.operator.grasping.PickAndPlaceOperator`), the experimenter watches
(:func:`world_view`, :class:`~teleoplab.studies.pick_and_place.events.EventTally`) and resets
(:func:`experimenter_resets`), the study's rows are logged (:func:`gripper_row`,
:func:`session_streams`), and between trials the experimenter tidies (:func:`tidy_after_trial`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from teleoplab.haptics import HapticModes
from teleoplab.io.sessionlog import StreamSpec
from teleoplab.operator.grasp_perception import Stimuli
from teleoplab.operator.grasping import PHASES, Experience, PickAndPlaceOperator
from teleoplab.sim import mjcf
from teleoplab.sim.scene import target_surface_m
from teleoplab.studies.pick_and_place.events import EventTally, WorldView
from teleoplab.studies.pick_and_place.felt import FeltCoils
from teleoplab.studies.pick_and_place.seen import Look, SceneSeen, support_height_m
from teleoplab.studies.pick_and_place.world import PickPlaceWorld

GRIPPER_FIELDS = (
    "robot_aperture_m",
    "human_aperture_m",
    "setpoint_m",
    "pressure_index_n",
    "pressure_thumb_n",
    "grip_force_n",
    "motor_torque_nm",
    "coil_index_n",
    "coil_thumb_n",
    "gain_high",
    "hand_x_m",
    "hand_y_m",
    "hand_z_m",
    "object_x_m",
    "object_y_m",
    "object_z_m",
    "object_lift_m",
    "wall_deflection_m",
    "phase",
)
GRIPPER_UNITS = (
    "m",
    "m",
    "m",
    "N",
    "N",
    "N",
    "N*m",
    "N",
    "N",
    "1",
    "m",
    "m",
    "m",
    "m",
    "m",
    "m",
    "m",
    "m",
    "1",
)
PLATFORM_FIELDS = ("force_n", "a_x_m_s2", "a_z_m_s2", "b_y_m_s2", "b_z_m_s2")
PLATFORM_UNITS = ("N", "m/s^2", "m/s^2", "m/s^2", "m/s^2")
_PHASE_CODE = {p: i for i, p in enumerate(PHASES)}


@dataclass(frozen=True)
class TrialSpec:
    index: int  # 0..9 within the block
    start: str  # "white" or "blue"
    goal: str
    modes: HapticModes
    max_time_s: float = 30.0


@dataclass
class TrialRecord:
    """What one trial left behind: streams (session clock), events, counts, experience."""

    spec: TrialSpec
    t0_s: float
    t1_s: float
    gripper: np.ndarray  # (n, 1 + len(GRIPPER_FIELDS)), first column t_s, 100 Hz
    platform: np.ndarray  # (n, 1 + 5), 1 kHz
    wrist: np.ndarray | None  # (n, 4): t_s, x, y, z at 3 kHz, when asked for
    events: list[tuple[float, str, dict[str, object]]]
    counts: dict[str, int]
    experience: Experience
    physics_problem: str | None = None
    completed: bool = True
    notes: list[str] = field(default_factory=list)


def session_streams(log_wrist: bool) -> list[StreamSpec]:
    """The study's own streams of a pick-and-place session log (docs/pick-and-place.md):
    ``gripper`` (100 Hz), ``platform`` (1 kHz) and, with ``log_wrist``, ``wrist_accel``
    (3 kHz). A pick-and-place session on the chain writes them beside the runtime's streams."""
    specs = [
        StreamSpec(
            "gripper",
            GRIPPER_FIELDS,
            GRIPPER_UNITS,
            frame="table",
            rate_hz=100.0,
            description="robot and device apertures, tared pad forces, commands, hand "
            "and object pose (table frame), operator phase code",
        ),
        StreamSpec(
            "platform",
            PLATFORM_FIELDS,
            PLATFORM_UNITS,
            frame="table",
            rate_hz=1000.0,
            description="blue target load cell (tared) and two ADXL321 (A: x,z; B: y,z)",
        ),
    ]
    if log_wrist:
        specs.append(
            StreamSpec(
                "wrist_accel",
                ("x_m_s2", "y_m_s2", "z_m_s2"),
                "m/s^2",
                frame="table",
                rate_hz=3000.0,
                description="BMA150 wrist accelerometer as delivered",
            )
        )
    return specs


def person_stimuli(
    world: PickPlaceWorld, seen: SceneSeen, t: float, felt: FeltCoils, look: Look | None = None
) -> Stimuli:
    """What the person perceives at ``t`` (§5.3): the scene seen through the camera view
    (``seen``: hand, object, its tilt and lift, the finger-to-object gaps, the cup's wall
    deflection), their own pinch and the device's motor force on it (``world``'s device, on
    their fingers), and the coils' feel since the last decision (``felt``, emptied).
    ``look``: the scene already read at ``t``, if it was."""
    look = look or seen.look()
    pressure, vibration = felt.take()
    return Stimuli(
        t_s=t,
        hand_m=look.hand_m,
        object_m=look.object_m,
        object_tilt_rad=look.tilt_rad,
        gaps_m=seen.gaps_m(look),
        object_lift_m=look.lift_m,
        wall_deflection_m=max(look.deflection_m),
        own_aperture_m=world.device.aperture_m(),
        felt_force_n=world.device.felt_motor_force_n(),
        pressure_n=pressure,
        vibration_n=vibration,
        object_yaw_rad=look.yaw_rad,
    )


def world_view(seen: SceneSeen, t: float, look: Look | None = None) -> WorldView:
    """What the experimenter sees of the scene at ``t``."""
    look = look or seen.look()
    hits = seen.hand_hits_support()
    return WorldView(
        t_s=t,
        hand_m=look.hand_m,
        aperture_m=seen.aperture_m(),
        object_m=look.object_m,
        object_tilt_rad=look.tilt_rad,
        finger_forces_n=seen.finger_forces_n(),
        object_lift_m=look.lift_m,
        on_support=seen.on_support(),
        hand_hits_support=hits,
        wall_deflection_m=max(look.deflection_m),
        wall_dent_m=seen.wall_dent_m(),
    )


def experimenter_resets(
    seen: SceneSeen,
    person: PickAndPlaceOperator,
    tally: EventTally,
    spec: TrialSpec,
    t: float,
    lost_at: float | None,
) -> float | None:
    """The experimenter's hands during a trial (§5.3), once per 10 ms at ``t``: an object the
    tally flagged knocked over is stood back up (on the start, and the person starts the
    pick again, if they were still picking it; else on the goal); one dropped and not
    picked up again within 1 s is put on the goal. ``lost_at``: when the object was first
    seen lost (None if it is not); returns the new value."""
    if tally.reset_object:
        tally.reset_object = False
        picking = person.phase in ("reach", "approach", "correct", "close", "tighten")
        if picking and not seen.held():
            seen.place_object(spec.start)
            person.restart(t)
        else:
            seen.place_object(spec.goal)
    if tally.object_lost:
        lost_at = t if lost_at is None else lost_at
        if t - lost_at > 1.0 and not seen.held():
            tally.object_lost = False
            seen.place_object(spec.goal)
            return None
    return lost_at


def gripper_row(
    world: PickPlaceWorld,
    seen: SceneSeen,
    t: float,
    phase: str,
    hand: np.ndarray | None = None,
) -> list[float]:
    """The 100 Hz ``gripper`` log row at ``t``: ``t`` then :data:`GRIPPER_FIELDS` (the
    renderer's last output, zeros before the first; the person's ``phase`` as its code; the
    scene as ``seen``; the device's aperture ``world``'s). ``hand``: the hand position, if
    already read this tick."""
    out = world.out
    hand = seen.hand_pos_m() if hand is None else hand
    obj = seen.object_now_m()  # read again: the experimenter may have just moved it
    lift = obj[2] - support_height_m(obj[0], obj[1])
    aperture = seen.aperture_m()
    if out is None:
        return [
            t,
            aperture,
            world.device.aperture_m(),
            aperture,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            *hand.tolist(),
            *obj,
            lift,
            max(seen.wall_deflection_m()),
            _PHASE_CODE[phase],
        ]
    return [
        t,
        aperture,
        world.device.aperture_m(),
        out.robot_setpoint_m,
        out.pressure_index_n,
        out.pressure_thumb_n,
        out.grip_force_n,
        out.motor_torque_nm,
        out.coil_index_n,
        out.coil_thumb_n,
        float(out.gain_high),
        *hand.tolist(),  # Python floats: numpy fills a row from them fastest
        *obj,
        lift,
        max(seen.wall_deflection_m()),
        _PHASE_CODE[phase],
    ]


def tidy_after_trial(seen: SceneSeen, spec: TrialSpec, record: TrialRecord) -> None:
    """The experimenter between trials (§5.3): a new cup after a crush; the object set on
    the goal if it is not on it (and not in the robot's hand). Notes what was done in
    ``record.notes``."""
    if record.counts.get("crush"):
        seen.renew_cup()
        record.notes.append("cup replaced")
    look = seen.look()
    obj, goal = look.object_m, target_surface_m(spec.goal)
    off = np.linalg.norm(obj[:2] - goal[:2]) > mjcf.TARGET_RADIUS_M or look.tilt_rad > 0.3
    if off and not seen.held():
        seen.place_object(spec.goal)
        record.notes.append("object re-placed on the goal")
