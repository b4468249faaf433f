"""A kept calibration on disk: the summary the operator console writes when a person keeps a fit.

``calibration.json`` in a session folder names the person, their arm length and the two
mappings fitted from their mimicry (3.3.1: the individual variable similarity and the Cartesian
scaling), each saved beside it as mapping JSON. The console writes it; the study analysis of
recorded logs (``teleoplab study targeting --logs``) reads it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from teleoplab.mapping import load_mapping

KEPT_FILE = "calibration.json"  # in the session folder: the kept calibration's summary


@dataclass(frozen=True)
class KeptCalibration:
    """A kept calibration of a session: the person's two fitted mappings and arm length."""

    subject: str
    arm_length_m: float
    individual_vs: Any
    cartesian: Any


def load_calibration(session_dir: Path) -> KeptCalibration | None:
    """The calibration kept in ``session_dir`` (the last one), or ``None`` if none was."""
    path = Path(session_dir) / KEPT_FILE
    if not path.exists():
        return None
    doc = json.loads(path.read_text())
    return KeptCalibration(
        subject=str(doc["subject"]),
        arm_length_m=float(doc["arm_length_m"]),
        individual_vs=load_mapping(path.parent / doc["individual_vs"]),
        cartesian=load_mapping(path.parent / doc["cartesian"]),
    )


__all__ = ["KEPT_FILE", "KeptCalibration", "load_calibration"]
