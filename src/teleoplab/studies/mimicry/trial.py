"""One viewing of the chapter 2 mimicry study (2.2, 2.3): the robot traces a motion (its
stream "with time stamps at an irregular rate of approximately 1000 Hz"), the person mimics it,
and the motion capture records their markers at 120 Hz; the viewing becomes one mimicry
recording. The targeting study's calibration and washout (3.3.1, 3.3.4) record viewings too.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.calibration.recording import Recording, RecordingMetadata
from teleoplab.calibration.robot import robot_stream
from teleoplab.calibration.streams import MarkerStream
from teleoplab.calibration.trajectories import Motion
from teleoplab.operator import PersonTraits, mimic
from teleoplab.operator.capture import capture_markers

if TYPE_CHECKING:
    from teleoplab.studies.mimicry.protocol import SubjectPlan

PROTOCOL = "mimicry-ch2"
PLAYBACK_DELAY_S = (0.05, 0.30)  # video start after the nominal start (found by alignment)


def record_viewing(
    plan: SubjectPlan,
    motion: Motion,
    trial: int,
    rng: np.random.Generator,
    *,
    seen_before_s: float = 0.0,
    arm_length_m: float | None = None,
) -> Recording:
    """One viewing: the robot stream, the person mimicking it, the markers captured.

    ``arm_length_m``: the subject's arm length as measured once at the start of the session
    (default: the true length)."""
    lead = plan.capture.lead_s
    robot = robot_stream(motion, seed=rng, t0_s=lead)
    shown_at = lead + rng.uniform(*PLAYBACK_DELAY_S)
    track = mimic(
        plan.person,
        robot.t_s - robot.t_s[0],
        robot.hand_xy_m,
        robot_arm_length_m=PR2_RIGHT_ARM.reach_m,
        rng=rng,
        seen_before_s=seen_before_s,
    )
    cap = capture_markers(plan.person, track, rng, plan.capture, video_start_s=shown_at)
    meta = RecordingMetadata(
        subject=plan.person.person_id,
        protocol=PROTOCOL,
        motion=motion.name,
        trial=trial,
        human_arm_length_m=arm_length_m or plan.person.body.arm_length_m,
        extra={"study_seed": plan.study_seed, "subject_index": plan.index},
    )
    return Recording.from_markers(meta, robot, MarkerStream(cap.t_s, cap.positions_m))


def measured_arm_length_m(person: PersonTraits, rng: np.random.Generator) -> float:
    """3.3.1: shoulder marker to hand marker, arm straight, measured once per subject; a
    marker-placement error of ~5 mm (assumed) on the person's true arm length."""
    return float(person.body.arm_length_m + rng.normal(0.0, 0.005))


__all__ = ["PROTOCOL", "measured_arm_length_m", "record_viewing"]
