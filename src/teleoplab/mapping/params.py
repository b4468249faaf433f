"""Frozen parameter records of the four mappings, with their units and frame.

Every record lists each field's unit in its name (``_m``, ``_rad``, ``_per_m``) and in
:meth:`units`, and carries ``frame`` (``"shoulder"``: x to the right, y forward, metres; see
docs/DEVELOPING.md). Records are what is saved to JSON and what other parts read.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import ClassVar

SHOULDER_FRAME = "shoulder"

#: what a record's field may hold: a number, a flag, or (array fields) a tuple of numbers
Number = float | bool | tuple[float, ...]


_SUFFIX_UNITS = (("_rad_per_m", "rad/m"), ("_per_m", "1/m"), ("_rad", "rad"), ("_m", "m"))


def unit_of(name: str) -> str:
    """The unit a field's name declares (``theta_rad`` -> ``rad``); "1" if none."""
    return next((unit for suffix, unit in _SUFFIX_UNITS if name.endswith(suffix)), "1")


class _Record:
    """Shared helpers: the unit of each field, and the numbers as a dict."""

    frame: str
    #: fields holding a tuple of numbers (a nonparametric model's centres), not one number
    ARRAY_FIELDS: ClassVar[frozenset[str]] = frozenset()

    @classmethod
    def units(cls) -> dict[str, str]:
        """Unit of every numeric field, read from its name's suffix ("1": dimensionless)."""
        return {f.name: unit_of(f.name) for f in fields(cls) if f.name != "frame"}  # type: ignore[arg-type]

    def numbers(self) -> dict[str, Number]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "frame"}  # type: ignore[arg-type]


@dataclass(frozen=True)
class CartesianScalingParams(_Record):
    """eq. 2.4.1, ``x_r = s x_h + γ`` with ``s`` = robot arm length / human arm length."""

    scale: float
    offset_x_m: float
    offset_y_m: float
    human_arm_length_m: float
    robot_arm_length_m: float
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class SimilarityParams(_Record):
    """eq. 2.4.2–2.4.3, ``x_r = s T x_h + γ``; ``reflection`` flips y before rotating."""

    scale: float
    theta_rad: float
    offset_x_m: float
    offset_y_m: float
    reflection: bool = False
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class AffineParams(_Record):
    """eq. 2.4.4–2.4.5, ``x_r = T x_h + γ`` with ``T = [[a, b], [c, d]]``."""

    a: float
    b: float
    c: float
    d: float
    offset_x_m: float
    offset_y_m: float
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class VariableSimilarityParams(_Record):
    """eq. 2.4.6–2.4.12: s, θ, γx, γy each a plane ``a x + b y + c`` in the hand position.

    In the shoulder frame and metres: ``a_s``, ``b_s`` in 1/m; ``a_theta``, ``b_theta`` in
    rad/m, ``c_theta`` in rad; the ``a``/``b`` of γ are dimensionless, ``c_gx``/``c_gy`` in m.
    """

    a_s_per_m: float
    b_s_per_m: float
    c_s: float
    a_theta_rad_per_m: float
    b_theta_rad_per_m: float
    c_theta_rad: float
    a_gx: float
    b_gx: float
    c_gx_m: float
    a_gy: float
    b_gy: float
    c_gy_m: float
    frame: str = SHOULDER_FRAME

    def as_vector(self) -> tuple[float, ...]:
        """The twelve numbers in the order of eq. 2.4.9–2.4.12."""
        return tuple(float(getattr(self, k)) for k in self.units())

    @classmethod
    def from_vector(cls, p: object, frame: str = SHOULDER_FRAME) -> VariableSimilarityParams:
        values = [float(v) for v in p]  # type: ignore[attr-defined]
        return cls(*values, frame=frame)  # type: ignore[misc, arg-type]


@dataclass(frozen=True)
class DistanceUnderestimationParams(_Record):
    """:mod:`teleoplab.mapping.distance_underestimation`: perceived distance ``ρ^β`` (ρ in
    m from the shoulder, direction kept), then a similarity ``s``, ``θ``, ``γ``."""

    beta: float
    scale: float
    theta_rad: float
    offset_x_m: float
    offset_y_m: float
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class InertiaAnisotropyParams(_Record):
    """:mod:`teleoplab.mapping.inertia_anisotropy`: displacements from the centre of work
    ``c`` scaled by the hand's inertia shape to the power ``g``, then a similarity.
    ``centre_*`` and ``arm_length_m`` are taken from the data, not fitted."""

    g: float
    scale: float
    theta_rad: float
    offset_x_m: float
    offset_y_m: float
    centre_x_m: float
    centre_y_m: float
    arm_length_m: float
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class WarpParams(_Record):
    """The thin-plate warp (:mod:`teleoplab.mapping.warp`): its centres (human positions),
    their smoothed robot targets, the smoothing, and the grid it is tabulated on.

    The spline is rebuilt from these numbers exactly as it was fitted (same centres, targets
    and smoothing through :class:`scipy.interpolate.RBFInterpolator`), so a loaded warp
    transforms bit for bit like the saved one.
    """

    smoothing: float
    grid_step_m: float
    grid_x_min_m: float
    grid_y_min_m: float
    grid_x_max_m: float
    grid_y_max_m: float
    centres_x_m: tuple[float, ...]
    centres_y_m: tuple[float, ...]
    targets_x_m: tuple[float, ...]
    targets_y_m: tuple[float, ...]
    frame: str = SHOULDER_FRAME
    ARRAY_FIELDS: ClassVar[frozenset[str]] = frozenset(
        {"centres_x_m", "centres_y_m", "targets_x_m", "targets_y_m"}
    )

    @property
    def n_centres(self) -> int:
        return len(self.centres_x_m)


__all__ = [
    "SHOULDER_FRAME",
    "AffineParams",
    "CartesianScalingParams",
    "DistanceUnderestimationParams",
    "InertiaAnisotropyParams",
    "SimilarityParams",
    "VariableSimilarityParams",
    "WarpParams",
]
