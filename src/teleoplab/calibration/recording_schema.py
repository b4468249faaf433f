"""The schema of a mimicry recording's metadata, as every file carries it (pydantic).

A session log's metadata, a CSV's ``# key: value`` lines, a C3D's ``TELEOPLAB:METADATA`` and
an XDF header's ``<teleoplab>`` all become one JSON object; :class:`MetadataDoc` says what each
key must be (:func:`teleoplab.validation.parse_document` turns a mismatch into one message
naming the field). Keys other than these are ignored (the session log adds its own).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from teleoplab.arm import PR2_RIGHT_ARM


class RigidBodyDoc(BaseModel):
    """Markers fixed on the hand (5.2.3: the device's five and the wrist marker; or a triad):
    their names as in the file, the one whose position is the body's (``origin``), optionally
    their shape in the body frame [m] (default: the first frame that sees them all). Poses are
    lab-frame, unit quaternions scalar first (:mod:`teleoplab.calibration.rigid_body`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    markers: tuple[str, ...] = Field(min_length=3, max_length=64)
    origin: str = Field(min_length=1, max_length=200)
    reference_m: dict[str, tuple[float, float, float]] | None = None
    min_spread_m: float = Field(default=0.005, gt=0.0, lt=1.0, allow_inf_nan=False)


class MetadataDoc(BaseModel):
    """Who, what and how of one recording (the fields of ``RecordingMetadata``, 2.3, 3.3.1)."""

    model_config = ConfigDict(extra="ignore", coerce_numbers_to_str=True, frozen=True)

    subject: str = Field(min_length=1, max_length=200)
    protocol: Literal["mimicry-ch2", "calibration-ch3", "washout-ch3"]
    motion: str = Field(min_length=1, max_length=200)
    trial: int = Field(ge=0, le=1_000_000)
    human_arm_length_m: float = Field(gt=0.2, lt=2.0, allow_inf_nan=False)
    robot_arm_length_m: float = Field(
        default=PR2_RIGHT_ARM.reach_m, gt=0.2, lt=2.0, allow_inf_nan=False
    )
    robot: str = Field(default="", max_length=200)
    source: str = Field(default="", max_length=4096)
    marker_names: dict[Literal["left_shoulder", "right_shoulder", "hand"], str] = {}
    lab_up_axis: Literal["+x", "-x", "+y", "-y", "+z", "-z"] = "+z"
    extra: dict[str, Any] = {}
    import_warnings: tuple[str, ...] = ()
    rigid_body: RigidBodyDoc | None = None


__all__ = ["MetadataDoc", "RigidBodyDoc"]
