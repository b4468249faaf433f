"""What makes one simulated person differ from another: frozen trait records.

:class:`PersonTraits` composes one record per behaviour, so later behaviours (reaching,
grasping) add their own record without touching this one's fields:
``PersonTraits.body`` (anthropometry), ``.mimic`` (watching and copying the robot) and
``.extra`` (named records added by other parts, e.g. ``"reach"``, ``"grasp"``).

Every field documents its unit and the source of the population it is drawn from (see
:mod:`teleoplab.operator.population`, which draws them). Positions are in the person's own
shoulder frame (x to the right, y forward, metres).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from teleoplab.errors import ConfigError


@dataclass(frozen=True)
class BodyTraits:
    """Anthropometry.

    Attributes:
        sex: ``"male"`` or ``"female"`` (2.3: seven male and two female subjects).
        arm_length_m: shoulder marker to wrist marker, arm straight (3.3.1) [m]; drawn from
            Pheasant & Haslegrave, *Bodyspace* (3rd ed., 2006), shoulder-grip length.
        shoulder_height_m: height of the shoulder above the floor [m] (marker placement only).
        shoulder_follow: how far the shoulder girdle (and the clavicle marker cluster with it)
            moves per metre of hand motion from the hand's mean position [m/m].
    """

    sex: str
    arm_length_m: float
    shoulder_height_m: float
    shoulder_follow: float

    def __post_init__(self) -> None:
        if self.sex not in ("male", "female"):
            raise ConfigError(f"sex must be 'male' or 'female', got {self.sex!r}")
        if not 0.3 < self.arm_length_m < 1.0:
            raise ConfigError(f"arm_length_m {self.arm_length_m} is not an adult arm (0.3-1 m)")
        if not 0.0 <= self.shoulder_follow < 0.3:
            raise ConfigError("shoulder_follow must be in [0, 0.3)")


@dataclass(frozen=True)
class MimicTraits:
    """How the person copies the robot's hand with their right hand.

    Comfortable mapping (what they choose; 2.3 "comfortable motions", no instruction how):
        comfort_extent: the person reproduces the robot's motion at this fraction of the size
            it has relative to the robot's reach (1 = the Cartesian-scaling assumption) [1].
        comfort_rotation_rad: rotation from the seen (screen) frame to their hand frame [rad].
        comfort_offset_xy_m: shift of their hand's working area from the scaled robot
            position, in the shoulder frame [m].
    Position-dependent directional error (Ghez et al.; Ghilardi, Gordon & Ghez 1995):
        bias_gain: ``g`` of the felt-start model (felt start = x_ref + (1 - g)(x - x_ref)).
        habitual_axis_x_m: lateral position ``x_ref`` of the habitual working axis [m].
        bias_reach_m: reach length over which the felt-start error is spread [m].
    Drift of the felt hand position (Brown, Rosenbaum & Sainburg 2003):
        drift_rate_m_s: initial drift speed while moving [m/s].
        drift_target_xy_m: the person's own point the drift saturates at (5-8 cm) [m].
    Tracking lag (Miall 1996):
        lag_initial_s / lag_learned_s: lag on an unfamiliar / learned periodic motion [s]
            (negative = a small lead).
        lag_learning_s: time constant of learning the periodic motion [s].
    Proprioceptive position correction:
        correction_time_s: time constant of pulling the felt hand onto the intended one [s].
    Signal-dependent motor noise (Harris & Wolpert 1998; Gordon et al. 1994):
        noise_gain_cv: coefficient of variation of the executed speed [1].
        noise_direction_rad: SD of the executed direction [rad].
        noise_time_s: correlation time of the noise (about one sub-movement) [s].
    Stopping:
        stop_early_s: stops copying this long before the video ends (2.3) [s].
    Ablation (:mod:`teleoplab.operator.mechanisms`):
        ablated: names of rules switched off (``"position-sense-bias"``, ``"direction-bias"``).
    """

    comfort_extent: float
    comfort_rotation_rad: float
    comfort_offset_xy_m: tuple[float, float]
    bias_gain: float
    habitual_axis_x_m: float
    bias_reach_m: float
    drift_rate_m_s: float
    drift_target_xy_m: tuple[float, float]
    lag_initial_s: float
    lag_learned_s: float
    lag_learning_s: float
    correction_time_s: float
    noise_gain_cv: float
    noise_direction_rad: float
    noise_time_s: float
    stop_early_s: float
    ablated: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        positive = ("comfort_extent", "bias_reach_m", "lag_learning_s", "correction_time_s")
        for name in (*positive, "noise_time_s"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("bias_gain", "drift_rate_m_s", "noise_gain_cv", "noise_direction_rad"):
            if getattr(self, name) < 0:
                raise ConfigError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.bias_gain < 1:
            raise ConfigError("bias_gain must be < 1 (felt start between axis and hand)")

    def without_distortion(self, *, noise: bool = False) -> MimicTraits:
        """The same person with no directional error, no drift, no lag (and no noise)."""
        quiet: dict[str, Any] = {
            "bias_gain": 0.0,
            "drift_rate_m_s": 0.0,
            "lag_learned_s": 0.0,
            "lag_initial_s": 0.0,
        }
        if not noise:
            quiet |= {"noise_gain_cv": 0.0, "noise_direction_rad": 0.0}
        return replace(self, **quiet)


@dataclass(frozen=True)
class PersonTraits:
    """One simulated person: an id, a body, mimicking traits, and room for more.

    ``extra`` holds trait records other parts add (``"reach"``, ``"grasp"``) as
    ``(name, record)`` pairs (a tuple, so a person stays hashable and picklable); read one
    with :meth:`traits`, add one with :meth:`with_traits`.
    """

    person_id: str
    body: BodyTraits
    mimic: MimicTraits
    extra: tuple[tuple[str, Any], ...] = ()

    def traits(self, name: str) -> Any:
        """The extra trait record called ``name``; a clear error if it was never drawn."""
        for key, record in self.extra:
            if key == name:
                return record
        have = ", ".join(k for k, _ in self.extra) or "none"
        raise ConfigError(f"{self.person_id} has no {name!r} traits (has: {have})")

    def with_traits(self, name: str, record: Any) -> PersonTraits:
        """A copy of this person with the extra record ``name`` added or replaced."""
        kept = tuple((k, r) for k, r in self.extra if k != name)
        return replace(self, extra=(*kept, (name, record)))

    def with_mimic(self, mimic: MimicTraits) -> PersonTraits:
        return replace(self, mimic=mimic)


__all__ = ["BodyTraits", "MimicTraits", "PersonTraits"]
