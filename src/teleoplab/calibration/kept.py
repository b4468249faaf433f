"""A kept calibration on disk: the summary the operator console writes when a person keeps a fit.

``calibration.json`` in a session folder names the person, their arm length and the two
mappings fitted from their mimicry (3.3.1: the individual variable similarity and the Cartesian
scaling), each saved beside it as mapping JSON. The console writes it; the study analysis of
recorded logs (``teleoplab study targeting --logs``) reads it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from teleoplab.mapping import load_mapping
from teleoplab.validation import load_json, parse_document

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
    doc = parse_document(KeptFile, load_json(path.read_bytes(), str(path)), str(path))
    return KeptCalibration(
        subject=doc.subject,
        arm_length_m=doc.arm_length_m,
        individual_vs=load_mapping(path.parent / doc.individual_vs),
        cartesian=load_mapping(path.parent / doc.cartesian),
    )


class KeptFile(BaseModel):
    """The schema of ``calibration.json`` (its other keys are the console's own)."""

    model_config = ConfigDict(extra="ignore", coerce_numbers_to_str=True)

    subject: str = Field(min_length=1, max_length=200)
    arm_length_m: float = Field(gt=0.2, lt=2.0, allow_inf_nan=False)
    individual_vs: str = Field(min_length=1, max_length=1000)  # mapping files beside it
    cartesian: str = Field(min_length=1, max_length=1000)


__all__ = ["KEPT_FILE", "KeptCalibration", "load_calibration"]
