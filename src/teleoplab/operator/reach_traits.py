"""How a person reaches for a seen target through a teleoperator: traits and their population.

Stored on the person as ``person.traits("reach")`` (see
:meth:`teleoplab.operator.traits.PersonTraits.with_traits`). Directional bias, drift, motor
noise and the comfortable seen-to-hand mapping are the person's mimicking traits (the same
mechanisms, :mod:`teleoplab.operator.distortion`); this record adds what reaching needs.

=============================  ================================================================
trait (population)             source
=============================  ================================================================
reaction_time_s U(.17, .23)    simple visual reaction time ≈ 180-200 ms (commonly cited); the
                               movement starts after the target disappears (§3.3.2: "Once the
                               target disappeared from the screen, the subject moved ...")
fitts_a_s U(.10, .20),         Fitts 1954: T = a + b log2(2D/W), b ≈ 100-150 ms/bit, giving
fitts_b_s_per_bit U(.10, .15)  0.4-0.8 s for natural 10-30 cm reaches
visual_delay_s U(.11, .16)     Saunders & Knill 2005 (Exp Brain Res 162:250): online corrections
                               110-120 ms after a change in direction; Brenner & Smeets 1997
refractory_s U(.20, .30)       intermittent visual control: a new corrective sub-movement about
                               every 0.2-0.3 s (Navas & Stark 1968, Biophys J 8:252; Loram,
                               Gawthrop & Lakie 2011, J Physiol 589:307)
visual_weight U(.6, .9)        how much the start of the planned movement vector is taken from
                               the seen robot hand rather than the felt hand: for planning the
                               movement vector, vision of the start dominates (Sober & Sabes
                               2003, J Neurosci 23:6982; weights of roughly 0.6-0.9); vision of
                               the hand removes the start-dependent bias (Ghilardi et al. 1995)
tolerance_m U(.003, .007)      stop correcting when the predicted end is this close to the
                               target (instructed "as quickly and accurately as possible"): assumed
target_memory_sd_m U(2, 4) mm  scatter of the remembered position of a 0.25 s flash: assumed,
                               of the order of visual localisation errors
learn_gain U(.15, .30),        trial-by-trial error-based adaptation x' = A x + B e (Thoroughman
learn_rotation U(.05, .15),    & Shadmehr 2000, Nature 407:742; Cheng & Sabes 2006, Neural
learn_offset U(.10, .30),      Comput 18:760); gain adapts faster than rotation (Krakauer et al.
retention .99                  2000, J Neurosci 20:8916); retention of the slow process ≈ 0.99
                               per trial (Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4:e179)
tremor_rms_m U(5, 10) µm       physiological tremor of the held hand, 8-12 Hz, micrometres to
                               tens of micrometres (Elble & Koller 1990, *Tremor*); sized so that
                               the 0.002 m/s segmentation threshold of §3.4.1 is "just higher than
                               the noise level observed in the human's speed data"
sway_sd_m U(.10, .25) mm       slow (< 0.5 Hz) postural wander of the unsupported hand: assumed,
                               sized by the same §3.4.1 noise-level statement
=============================  ================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.operator.traits import PersonTraits


@dataclass(frozen=True)
class ReachTraits:
    """Reaching traits of one person (units in the names; sources in the module docstring)."""

    reaction_time_s: float
    fitts_a_s: float
    fitts_b_s_per_bit: float
    visual_delay_s: float
    refractory_s: float
    visual_weight: float
    tolerance_m: float
    target_memory_sd_m: float
    learn_gain: float
    learn_rotation: float
    learn_offset: float
    retention: float
    tremor_rms_m: float
    sway_sd_m: float
    ablated: tuple[str, ...] = ()  # rules switched off (operator.mechanisms)

    def __post_init__(self) -> None:
        for name in (
            "reaction_time_s",
            "fitts_a_s",
            "fitts_b_s_per_bit",
            "visual_delay_s",
            "refractory_s",
            "tolerance_m",
        ):
            if not getattr(self, name) > 0:
                raise ConfigError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("visual_weight", "learn_gain", "learn_rotation", "learn_offset", "retention"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ConfigError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        for name in ("target_memory_sd_m", "tremor_rms_m", "sway_sd_m"):
            if getattr(self, name) < 0:
                raise ConfigError(f"{name} must be >= 0, got {getattr(self, name)}")

    def without_learning(self) -> ReachTraits:
        """The same person with no trial-by-trial adaptation (for tests and ablations)."""
        from dataclasses import replace

        return replace(self, learn_gain=0.0, learn_rotation=0.0, learn_offset=0.0)


def draw_reach_traits(rng: np.random.Generator) -> ReachTraits:
    """The reaching traits of one person (a fixed order of draws; sources above)."""
    return ReachTraits(
        reaction_time_s=float(rng.uniform(0.17, 0.23)),
        fitts_a_s=float(rng.uniform(0.10, 0.20)),
        fitts_b_s_per_bit=float(rng.uniform(0.10, 0.15)),
        visual_delay_s=float(rng.uniform(0.11, 0.16)),
        refractory_s=float(rng.uniform(0.20, 0.30)),
        visual_weight=float(rng.uniform(0.6, 0.9)),
        tolerance_m=float(rng.uniform(0.003, 0.007)),
        target_memory_sd_m=float(rng.uniform(0.002, 0.004)),
        learn_gain=float(rng.uniform(0.15, 0.30)),
        learn_rotation=float(rng.uniform(0.05, 0.15)),
        learn_offset=float(rng.uniform(0.10, 0.30)),
        retention=0.99,
        tremor_rms_m=float(rng.uniform(5e-6, 10e-6)),
        sway_sd_m=float(rng.uniform(0.10e-3, 0.25e-3)),
    )


def with_reach_traits(person: PersonTraits, rng: np.random.Generator) -> PersonTraits:
    """``person`` with a ``"reach"`` record drawn from ``rng`` (kept if it already has one)."""
    if "reach" in person.extra:
        return person
    return person.with_traits("reach", draw_reach_traits(rng))
