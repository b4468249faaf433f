"""The chain's guard on a motion mapping: it must not fold the operator's workspace (3.5).

A folding mapping sends two hand positions to the same robot position, so the operator cannot
tell which way to move. The chain would still run; a study or session that drives the robot
with such a mapping says so explicitly (``allow_fold``), and reports the fold.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from teleoplab.errors import FitError

if TYPE_CHECKING:
    from teleoplab.mapping import Mapping


def fold_reason(mapping: Mapping, arm_length_m: float) -> str:
    """Why ``mapping`` folds the semicircle workspace of ``arm_length_m`` (3.5), or ``""``."""
    from teleoplab.mapping.bijectivity import check_bijective

    check = check_bijective(mapping, arm_length_m)
    return "" if check.bijective else check.reason()


def check_mapping_one_to_one(mapping: Mapping, arm_length_m: float, *, allow_fold: bool) -> None:
    """Refuse a mapping that folds the human workspace (3.5), unless ``allow_fold``.

    A folding mapping sends two hand positions to the same robot position, so the operator
    cannot tell which way to move; the chain would still run, hence the explicit opt-in.
    """
    reason = fold_reason(mapping, arm_length_m)
    if reason and not allow_fold:
        raise FitError(
            f"the mapping folds the {arm_length_m:.2f} m hand workspace: {reason}; "
            "refit it, or pass allow_fold=True (--allow-fold) to drive the robot anyway"
        )


__all__ = ["check_mapping_one_to_one", "fold_reason"]
