"""Every study ``teleoplab study`` knows: the three of the dissertation and any plug-in.

A lab adds a study without editing teleoplab: its package declares an entry point in the group
``teleoplab.studies`` whose object is a :class:`~teleoplab.studies.base.Study` instance::

    [project.entry-points."teleoplab.studies"]
    reach-to-grasp = "mylab.reach.study:STUDY"

and the study appears in ``teleoplab study --help`` with options generated from its Config.
"""

from __future__ import annotations

import warnings
from importlib.metadata import entry_points

from teleoplab.studies.base import AnyStudy, Study

ENTRY_POINT_GROUP = "teleoplab.studies"


def builtin_studies() -> list[AnyStudy]:
    """The dissertation's studies, in the order of its chapters."""
    from teleoplab.studies.mimicry.study import STUDY as MIMICRY
    from teleoplab.studies.pick_and_place.study import STUDY as PICK_AND_PLACE
    from teleoplab.studies.targeting.study import STUDY as TARGETING

    return [MIMICRY, TARGETING, PICK_AND_PLACE]


def load_studies() -> dict[str, AnyStudy]:
    """Name -> study: the built-in ones, then each plug-in of the entry-point group. A plug-in
    that fails to load, is not a Study or takes a name already used is left out with a warning
    that says which and why (teleoplab itself still works)."""
    studies = {s.name: s for s in builtin_studies()}
    for point in entry_points(group=ENTRY_POINT_GROUP):
        try:
            study = point.load()
        except Exception as exc:  # a broken plug-in must not take the command line down
            _skip(point.value, f"it failed to load ({type(exc).__name__}: {exc})")
            continue
        if not isinstance(study, Study):
            _skip(point.value, f"it is a {type(study).__name__}, not a teleoplab Study")
        elif study.name in studies:
            _skip(point.value, f"the study name {study.name!r} is already taken")
        else:
            studies[study.name] = study
    return studies


def _skip(where: str, why: str) -> None:
    warnings.warn(f"study plug-in {where} ({ENTRY_POINT_GROUP}) left out: {why}", stacklevel=3)


__all__ = ["ENTRY_POINT_GROUP", "builtin_studies", "load_studies"]
