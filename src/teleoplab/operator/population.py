"""Draw a population of simulated people; the same seed gives the same people.

Person ``i`` of a population drawn with ``seed`` is drawn from its own generator,
``SeedSequence([seed, i, 0x9E0])`` (:func:`person_rng`), in a fixed order of draws, so a person
does not change when the population grows, nor with where or when it is drawn.

Where each distribution comes from (values in :func:`draw_mimic_traits`):

=========================  ===================================================================
trait                      source
=========================  ===================================================================
arm length, sex            Pheasant & Haslegrave 2006 (see :mod:`.anthropometry`); 2.3 (7 M, 2 F)
bias_gain g ~ U(.10, .25)  felt-start model of the position-dependent directional error
                           (Ghilardi, Gordon & Ghez 1995, J Neurophysiol 73:2535; Vindras et
                           al. 1998, J Neurophysiol 79:3290): g = 0.15 gives ~10 deg for a
                           10 cm reach 12 cm off the axis; errors up to ~20 deg (2.4.4)
habitual axis x_ref        "reaching is accurate when the hand is aligned with the shoulder"
~ N(0, 3 cm)               (2.4.4, citing Ghez et al.); the spread between people is assumed
drift: 0.5-0.9 mm/s        Brown, Rosenbaum & Sainburg 2003, J Neurophysiol 90:3105: ~1 mm per
toward a point 5-8 cm      movement, 5-8 cm after 45-70 movements; each person drifts toward
away, random direction     their own point (Smeets et al. 2006, PNAS 103:18781)
lag 150-250 ms -> -50..+30 Miall 1996 (and Ishida & Sawada 2004): 150-250 ms for unpredictable
ms, learned in 4-8 s       targets, near zero or a small lead for predictable periodic motion;
                           learning within the first loop: 2.3 drops the first 20 s for it
noise CV 3-7 %,            Harris & Wolpert 1998 (SD proportional to the command); Gordon et
direction SD 2-4 deg       al. 1994, Exp Brain Res 99:97 (extent SD 0.5-1.5 cm over 10-25 cm,
                           direction SD 2-4 deg); correlation ~ one 0.4-0.8 s movement (Fitts)
stop 0.5-2 s early         2.3: "subjects often stopped mimicking the robot just before the end"
comfortable extent u:      INPUTS, not the outcomes under test (issue 16): the person copies
log u ~ N(0, 0.10),        the robot's motion in proportion to their arm (Cartesian scaling's
within 2 SD (u in          assumption, u = 1), with a personal gain error of the size of the
0.82-1.22)                 extent errors of reaching without vision of the arm, +-10-15 %
                           (Gordon, Ghilardi & Ghez 1994, Exp Brain Res 99:97). The scale
                           s = (L_robot / L_human) / u robot metres per hand metre. (This
                           replaces a log-normal fitted to 3.5's area scale 1.51 +- 0.70, a
                           result of chapter 3, which is now a check in reproduction.csv.)
rotation N(0, 3 deg)       INPUT: a personal turn of the hand frame against the screen frame of
                           the size of the directional errors of reaching, 2-4 deg (Gordon et
                           al. 1994); no mean turn is assumed. (This replaces 3.5's measured
                           overall rotation -3.18 +- 11.30 deg, now a check.)
working centre             MEASURED mean: Table 3.1's population fit puts the hand at
N((3.9, 40.3) cm, 2.5 cm)  (3.9, 40.3) cm in the shoulder frame when the robot is at the centre
                           of its calibration motions (ROBOT_WORKSPACE_CENTRE_M, 2.3/3.3.1);
                           the spread between people is assumed. The offset follows from it:
                           o = centre - R^T c_robot / s. The reach is a hard limit (the arm
                           cannot stretch further)
correction 1.5-4 s         assumed: without vision of the arm the felt position is pulled onto
                           the intended one only slowly; shapes keep their size while their
                           centre wanders (2.5, citing [102, 111])
shoulder_follow 0.02-0.05  assumed: the shoulder girdle protracts a few cm as the hand moves
                           across the workspace
=========================  ===================================================================
"""

from __future__ import annotations

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import ConfigError
from teleoplab.operator.anthropometry import (
    draw_arm_length_m,
    draw_sex,
    draw_shoulder_height_m,
)
from teleoplab.operator.traits import BodyTraits, MimicTraits, PersonTraits

COMFORT_LOG_EXTENT_SD = 0.10
"""SD of ``log u``, the comfortable extent against Cartesian scaling's: the +-10-15 % extent
errors of reaching without vision of the arm (Gordon, Ghilardi & Ghez 1994)."""
COMFORT_ROTATION_SD_DEG = 3.0
"""SD of the personal rotation [deg]: the 2-4 deg directional errors of Gordon et al. 1994."""
COMFORT_CENTRE_XY_M = (0.039, 0.403)
"""Where Table 3.1's population fit puts the hand when the robot is at
:data:`ROBOT_WORKSPACE_CENTRE_M` (shoulder frame; solved from ``population_mapping()``,
checked by ``tests/operator/test_population.py``)."""
ROBOT_WORKSPACE_CENTRE_M = (0.05, 0.69)
"""Centre of the robot's calibration motions (chapters 2 and 3; robot shoulder frame)."""


def person_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of person ``index`` of the population drawn with ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(index), 0x9E0]))


def draw_population(n: int, seed: int) -> list[PersonTraits]:
    """``n`` people, ``S01`` ... ``Snn``; the same ``(n, seed)`` gives the same people."""
    if n < 1:
        raise ConfigError(f"a population needs at least one person, got n={n}")
    return [draw_person(person_rng(seed, i), f"S{i + 1:02d}") for i in range(n)]


def draw_person(rng: np.random.Generator, person_id: str) -> PersonTraits:
    """One person: body first, then mimicking traits (a fixed order of draws)."""
    sex = draw_sex(rng)
    body = BodyTraits(
        sex=sex,
        arm_length_m=draw_arm_length_m(rng, sex),
        shoulder_height_m=draw_shoulder_height_m(rng, sex),
        shoulder_follow=float(rng.uniform(0.02, 0.05)),
    )
    mimic = draw_mimic_traits(rng, arm_length_m=body.arm_length_m)
    return PersonTraits(person_id=person_id, body=body, mimic=mimic)


def draw_comfort(
    rng: np.random.Generator, arm_length_m: float
) -> tuple[float, float, tuple[float, float]]:
    """``(comfort_extent, rotation_rad, offset_xy_m)`` of one person (see the module table)."""
    extent = float(np.exp(COMFORT_LOG_EXTENT_SD * np.clip(rng.standard_normal(), -2.0, 2.0)))
    scale = PR2_RIGHT_ARM.reach_m / arm_length_m / extent
    rotation = float(np.deg2rad(rng.normal(0.0, COMFORT_ROTATION_SD_DEG)))
    centre = np.asarray(COMFORT_CENTRE_XY_M) + rng.normal(0.0, 0.025, 2)
    c, s = np.cos(rotation), np.sin(rotation)
    seen = np.array([[c, s], [-s, c]]) @ np.asarray(ROBOT_WORKSPACE_CENTRE_M) / scale
    offset = centre - seen
    return float(extent), rotation, (float(offset[0]), float(offset[1]))


def draw_mimic_traits(rng: np.random.Generator, *, arm_length_m: float) -> MimicTraits:
    """The mimicking traits of one person (sources in this module's docstring)."""
    drift_angle = rng.uniform(-np.pi, np.pi)
    drift_size_m = rng.uniform(0.05, 0.08)
    extent, rotation, offset = draw_comfort(rng, arm_length_m)
    return MimicTraits(
        comfort_extent=extent,
        comfort_rotation_rad=rotation,
        comfort_offset_xy_m=offset,
        bias_gain=float(rng.uniform(0.10, 0.25)),
        habitual_axis_x_m=float(rng.normal(0.0, 0.03)),
        bias_reach_m=0.10,
        drift_rate_m_s=float(rng.uniform(0.5e-3, 0.9e-3)),
        drift_target_xy_m=(
            float(drift_size_m * np.cos(drift_angle)),
            float(drift_size_m * np.sin(drift_angle)),
        ),
        lag_initial_s=float(rng.uniform(0.15, 0.25)),
        lag_learned_s=float(rng.uniform(-0.05, 0.03)),
        lag_learning_s=float(rng.uniform(4.0, 8.0)),
        correction_time_s=float(rng.uniform(1.5, 4.0)),
        noise_gain_cv=float(rng.uniform(0.03, 0.07)),
        noise_direction_rad=float(np.deg2rad(rng.uniform(2.0, 4.0))),
        noise_time_s=0.5,
        stop_early_s=float(rng.uniform(0.5, 2.0)),
    )


__all__ = [
    "COMFORT_CENTRE_XY_M",
    "COMFORT_LOG_EXTENT_SD",
    "COMFORT_ROTATION_SD_DEG",
    "ROBOT_WORKSPACE_CENTRE_M",
    "draw_comfort",
    "draw_mimic_traits",
    "draw_person",
    "draw_population",
    "person_rng",
]
