"""The mechanisms of a simulated person, each of which can be switched off (an ablation).

A study's headline effect is explained by the mechanisms that produce it: run the study with
one mechanism off (``teleoplab study NAME --ablate MECHANISM``) and see whether the effect
stays. Each mechanism here is one function of the person's traits that returns the same person
without it: a rate or spread set to zero where the mechanism is a number (drift, noise,
adaptation), or its name added to the trait record's ``ablated`` names where it is a rule the
behaviour checks (the position-sense bias and the directional error share ``bias_gain``, so
each is switched off by name).

Nothing here changes a person who is not ablated: the draws and the traits are the same.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from typing import Any

from teleoplab.errors import ConfigError
from teleoplab.operator.grasp_traits import GraspTraits
from teleoplab.operator.reach_traits import ReachTraits
from teleoplab.operator.traits import PersonTraits

MIMICRY, TARGETING, PICK_AND_PLACE = "mimicry", "targeting", "pick-and-place"


@dataclass(frozen=True)
class Mechanism:
    """One mechanism: what it is, the studies whose people have it, and how to remove it."""

    name: str
    summary: str
    studies: tuple[str, ...]
    switch_off: Callable[[PersonTraits], PersonTraits]


def _mimic(**changes: Any) -> Callable[[PersonTraits], PersonTraits]:
    return lambda p: p.with_mimic(replace(p.mimic, **changes))


def _mimic_rule(name: str) -> Callable[[PersonTraits], PersonTraits]:
    return lambda p: p.with_mimic(replace(p.mimic, ablated=(*p.mimic.ablated, name)))


def _record(key: str, kind: type, **changes: Any) -> Callable[[PersonTraits], PersonTraits]:
    def off(p: PersonTraits) -> PersonTraits:
        record = _find(p, key, kind)
        return p if record is None else p.with_traits(key, replace(record, **changes))

    return off


def _record_rule(key: str, kind: type, name: str) -> Callable[[PersonTraits], PersonTraits]:
    def off(p: PersonTraits) -> PersonTraits:
        record = _find(p, key, kind)
        if record is None:
            return p
        return p.with_traits(key, replace(record, ablated=(*record.ablated, name)))

    return off


def _find(p: PersonTraits, key: str, kind: type) -> Any:
    record = dict(p.extra).get(key)
    return record if isinstance(record, kind) else None


def _both(*offs: Callable[[PersonTraits], PersonTraits]) -> Callable[[PersonTraits], PersonTraits]:
    def off(p: PersonTraits) -> PersonTraits:
        for f in offs:
            p = f(p)
        return p

    return off


_ARM = (MIMICRY, TARGETING)
_REACH = ("reach", ReachTraits)
_GRASP = ("grasp", GraspTraits)

MECHANISMS: dict[str, Mechanism] = {
    m.name: m
    for m in (
        Mechanism("position-sense-bias", "the felt hand is pulled toward the habitual axis "
                  "(felt_hand_m; Vindras et al. 1998)", _ARM, _mimic_rule("position-sense-bias")),
        Mechanism("direction-bias", "mimicked movements turn with the hand's lateral position "
                  "(direction_bias_rad; Ghilardi, Gordon & Ghez 1995)", _ARM,
                  _mimic_rule("direction-bias")),
        Mechanism("drift", "the felt hand position drifts (Brown, Rosenbaum & Sainburg 2003)",
                  _ARM, _mimic(drift_rate_m_s=0.0)),
        Mechanism("tracking-lag", "lag behind the seen motion (Miall 1996)", (MIMICRY,),
                  _mimic(lag_initial_s=0.0, lag_learned_s=0.0)),
        Mechanism("motor-noise", "signal-dependent noise of executed movements (Harris & "
                  "Wolpert 1998; Gordon et al. 1994)", (*_ARM, PICK_AND_PLACE),
                  _both(_mimic(noise_gain_cv=0.0, noise_direction_rad=0.0),
                        _record(*_GRASP, motor_noise_cv=0.0))),
        Mechanism("tremor", "tremor and sway of the held hand (Elble & Koller 1990)",
                  (TARGETING,), _record(*_REACH, tremor_rms_m=0.0, sway_sd_m=0.0)),
        Mechanism("target-memory", "scatter of the remembered target", (TARGETING,),
                  _record(*_REACH, target_memory_sd_m=0.0)),
        Mechanism("visual-start", "the start of a reach is partly taken from the seen robot "
                  "hand (Sober & Sabes 2003)", (TARGETING,), _record(*_REACH, visual_weight=0.0)),
        Mechanism("visual-corrections", "corrective sub-movements from what is seen (Saunders "
                  "& Knill 2005; in pick-and-place, the reach's corrections)",
                  (TARGETING, PICK_AND_PLACE),
                  _both(_record_rule(*_REACH, "visual-corrections"),
                        _record_rule(*_GRASP, "visual-corrections"))),
        Mechanism("adaptation", "trial-by-trial adaptation of the seen-to-hand mapping "
                  "(Thoroughman & Shadmehr 2000)", (TARGETING,),
                  _record(*_REACH, learn_gain=0.0, learn_rotation=0.0, learn_offset=0.0)),
        Mechanism("force-cue", "contact and a secure grip sensed from the motor's force on the "
                  "fingers (kinesthetic)", (PICK_AND_PLACE,), _record_rule(*_GRASP, "force-cue")),
        Mechanism("pressure-cue", "contact and a secure grip sensed from fingertip pressure "
                  "(SA-I, the coils)", (PICK_AND_PLACE,), _record_rule(*_GRASP, "pressure-cue")),
        Mechanism("vibration-cue", "placement sensed as a felt tap (FA-II, the coils)",
                  (PICK_AND_PLACE,), _record_rule(*_GRASP, "vibration-cue")),
        Mechanism("visual-grasp-cues", "contact, dents and placement judged from the camera "
                  "image", (PICK_AND_PLACE,), _record_rule(*_GRASP, "visual-grasp-cues")),
        Mechanism("move-and-wait", "corrections judged only once the robot's hand is seen at "
                  "rest (Ferrell 1965)", (PICK_AND_PLACE,), _record_rule(*_GRASP, "move-and-wait")),
        Mechanism("slip-response", "tightening when the object is seen or felt slipping",
                  (PICK_AND_PLACE,), _record_rule(*_GRASP, "slip-response")),
    )
}  # fmt: skip
"""Every mechanism by name (``teleoplab study NAME --list-mechanisms``)."""


def mechanisms_of(study: str) -> tuple[str, ...]:
    """The names of the mechanisms the people of ``study`` have."""
    return tuple(n for n, m in MECHANISMS.items() if study in m.studies)


def check_ablation(study: str, names: Iterable[str]) -> tuple[str, ...]:
    """``names`` as a tuple, each a mechanism of ``study`` (ConfigError otherwise)."""
    names = tuple(names)
    known = mechanisms_of(study)
    for name in names:
        if name not in known:
            raise ConfigError(
                f"{study} has no mechanism {name!r}; its mechanisms: {', '.join(known)}"
            )
    return names


def ablate(person: PersonTraits, names: Iterable[str]) -> PersonTraits:
    """``person`` with each named mechanism switched off."""
    for name in names:
        if name not in MECHANISMS:
            raise ConfigError(f"no mechanism {name!r}; known: {', '.join(MECHANISMS)}")
        person = MECHANISMS[name].switch_off(person)
    return person


__all__ = ["MECHANISMS", "Mechanism", "ablate", "check_ablation", "mechanisms_of"]
