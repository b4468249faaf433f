"""The schema of a mapping file (pydantic), and the parameter values that cannot be right.

:class:`MappingFile` is the envelope every mapping document must match (the layout of
:mod:`teleoplab.mapping.serialization`); :func:`check_plausible` refuses parameters no fit
produces: a constant scale that is not positive, a transform that folds the plane onto a
line, offsets and arm lengths far outside any person or robot (a person's arm is 0.5-0.8 m,
the PR2's 0.8 m, 3.2.1; the bounds below are an order of magnitude wider, so only nonsense
is refused). ``dims`` (version 2 on) says whether the numbers are a planar or a 3-D model's;
a version-1 document is planar.
"""

from __future__ import annotations

from collections.abc import Mapping
from math import isfinite
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from teleoplab.errors import FileFormatError

MAX_OFFSET_M = 10.0  # offsets (gamma, c_g) beyond 10 m put the robot in another room
ARM_LENGTH_M = (0.05, 5.0)  # arm lengths a Cartesian scaling may name [m]
MAX_SCALE = 100.0  # a 100x motion scale is no teleoperation mapping
MAX_SLOPE = 1000.0  # per-metre slopes of the variable similarity's planes [1/m, rad/m]
MAX_ANGLE_RAD = 100.0  # rotations (any number of turns is one angle; 100 rad is nonsense)
MAX_ARRAY = 100_000  # entries of one array parameter (a warp has a few hundred centres)


class MappingFile(BaseModel):
    """A mapping document: its format, version, model, frame, settings and numbers."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    format: str
    version: int = Field(ge=1, le=1_000_000)
    #: coordinates per point (version 2 on): 2, the planar shoulder frame; 3, with z up
    dims: int = Field(2, ge=2, le=3)
    model: str = Field(max_length=100)
    frame: str = Field(max_length=100)
    units: dict[str, str] = {}
    settings: dict[str, Any] = {}
    params: dict[str, Any]

    @field_validator("params")
    @classmethod
    def _numbers(cls, params: dict[str, Any]) -> dict[str, Any]:
        for key, value in params.items():
            if isinstance(value, bool) and key == "reflection":
                continue
            if isinstance(value, list):  # a nonparametric model's centres and targets (warp)
                if not value or len(value) > MAX_ARRAY or not all(map(_number, value)):
                    raise ValueError(
                        f"param {key!r} must be a list of 1 to {MAX_ARRAY} finite numbers"
                    )
                continue
            if not _number(value):
                shown = repr(value) if len(repr(value)) < 40 else repr(value)[:37] + "..."
                raise ValueError(f"param {key!r} must be a finite number, got {shown}")
        return params

    @model_validator(mode="after")
    def _dims_need_version_2(self) -> MappingFile:
        if self.version < 2 and "dims" in self.model_fields_set:
            raise ValueError("field 'dims' needs mapping format version 2 (this file says 1)")
        return self


def _number(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float) and _finite(value)


def _finite(value: float) -> bool:
    try:
        return isfinite(float(value))
    except OverflowError:  # an integer of hundreds of digits
        return False


def _bounds(name: str) -> tuple[float, float, bool]:
    """(low, high, low exclusive) for a parameter, by its role."""
    if name == "scale":  # a variable similarity's c_s is its plane at the shoulder, outside
        return 0.0, MAX_SCALE, True  # the workspace, and may be negative in a good fit
    if name in ("human_arm_length_m", "robot_arm_length_m"):
        return ARM_LENGTH_M[0], ARM_LENGTH_M[1], False
    if name.startswith("offset") or name in ("c_gx_m", "c_gy_m") or name.endswith("_c_m"):
        return -MAX_OFFSET_M, MAX_OFFSET_M, False
    if name.endswith("_per_m"):
        return -MAX_SLOPE, MAX_SLOPE, False
    if name.endswith("_rad"):  # θ, a rotation vector's components, their planes' constants
        return -MAX_ANGLE_RAD, MAX_ANGLE_RAD, False
    return -MAX_SCALE, MAX_SCALE, False  # affine entries, the gamma planes' slopes


def check_plausible(model: str, params: Mapping[str, float | bool | tuple[float, ...]]) -> None:
    """Refuse parameters that cannot be right (see the module docstring), naming them."""
    wrong = []
    for name, value in params.items():
        if isinstance(value, bool):
            continue
        if isinstance(value, tuple):  # a warp's centres and targets: positions [m]
            if any(abs(v) > MAX_OFFSET_M for v in value):
                wrong.append(f"{name} has positions beyond {MAX_OFFSET_M:g} m")
            continue
        low, high, open_low = _bounds(name)
        if not (value > low if open_low else value >= low) or value > high:
            bracket = "(" if open_low else "["
            wrong.append(f"{name} = {value!r} (must be in {bracket}{low:g}, {high:g}])")
    if model == "affine" and not wrong and "a" in params:
        a, b, c, d = (float(params[k]) for k in "abcd")  # type: ignore[arg-type]  # numbers
        det = a * d - b * c
        if abs(det) < 1e-9:
            wrong.append(f"the matrix [[a, b], [c, d]] has determinant {det:.3g}: it maps the "
                         "plane onto a line")  # fmt: skip
    if model == "affine" and not wrong and "t_xx" in params:
        T = [[float(params[f"t_{i}{j}"]) for j in "xyz"] for i in "xyz"]  # type: ignore[arg-type]
        det = float(np.linalg.det(np.array(T)))
        if abs(det) < 1e-9:
            wrong.append(f"the matrix T has determinant {det:.3g}: it maps space onto a plane")
    if wrong:
        raise FileFormatError(f"{model} parameters that cannot be right: {'; '.join(wrong)}")


__all__ = ["MappingFile", "check_plausible"]
