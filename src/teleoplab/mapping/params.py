"""Frozen parameter records of the four mappings, with their units and frame.

Every record lists each field's unit in its name (``_m``, ``_rad``, ``_per_m``) and in
:meth:`units`, and carries ``frame`` (``"shoulder"``: x to the right, y forward, metres; see
docs/DEVELOPING.md). Records are what is saved to JSON and what other parts read.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import ClassVar, Self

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

    def as_vector(self) -> tuple[float, ...]:
        """The numbers in the record's order (a variable similarity's, as its fit uses them)."""
        return tuple(float(getattr(self, k)) for k in self.units())

    @classmethod
    def from_vector(cls, p: object, frame: str = SHOULDER_FRAME) -> Self:
        """The record of numbers in :meth:`as_vector`'s order."""
        values = [float(v) for v in p]  # type: ignore[attr-defined]
        return cls(*values, frame=frame)  # type: ignore[call-arg]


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

    # as_vector() and from_vector(): the twelve numbers in the order of eq. 2.4.9–2.4.12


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


# ------------------------------------------------------------------ 3-D (6.2: beyond chapter 2)
# The 3-D shoulder frame adds z up to the planar one (x to the right, y forward), so the plane
# of chapters 2-3 is z = 0 and every planar record is the special case of its 3-D record.


@dataclass(frozen=True)
class CartesianScaling3DParams(_Record):
    """eq. 2.4.1 in 3-D, ``x_r = s x_h + γ``, ``s`` = robot arm length / human arm length."""

    scale: float
    offset_x_m: float
    offset_y_m: float
    offset_z_m: float
    human_arm_length_m: float
    robot_arm_length_m: float
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class Similarity3DParams(_Record):
    """eq. 2.4.2 in 3-D, ``x_r = s T x_h + γ``; ``T`` is the rotation of the rotation vector
    ``rot_*_rad`` (axis times angle), times ``diag(1, -1, 1)`` (y flipped first, as in the
    plane) when ``reflection``. A planar similarity of angle θ is ``rot = (0, 0, θ)``."""

    scale: float
    rot_x_rad: float
    rot_y_rad: float
    rot_z_rad: float
    offset_x_m: float
    offset_y_m: float
    offset_z_m: float
    reflection: bool = False
    frame: str = SHOULDER_FRAME


@dataclass(frozen=True)
class Affine3DParams(_Record):
    """eq. 2.4.4 in 3-D, ``x_r = T x_h + γ``; ``t_ij`` is row i (robot axis), column j (human
    axis) of ``T``. A planar affine ``[[a, b], [c, d]]`` is ``t_xx, t_xy, t_yx, t_yy``."""

    t_xx: float
    t_xy: float
    t_xz: float
    t_yx: float
    t_yy: float
    t_yz: float
    t_zx: float
    t_zy: float
    t_zz: float
    offset_x_m: float
    offset_y_m: float
    offset_z_m: float
    frame: str = SHOULDER_FRAME

    def matrix_rows(self) -> tuple[tuple[float, float, float], ...]:
        return (
            (self.t_xx, self.t_xy, self.t_xz),
            (self.t_yx, self.t_yy, self.t_yz),
            (self.t_zx, self.t_zy, self.t_zz),
        )


#: the seven fields of the 3-D variable similarity, each ``a·x_h + c`` over (x, y, z)
VS3_FIELDS = ("s", "rx", "ry", "rz", "gx", "gy", "gz")


@dataclass(frozen=True)
class VariableSimilarity3DParams(_Record):
    """eq. 2.4.6 in 3-D: ``x_r = s(x_h) R(r(x_h)) x_h + γ(x_h)``, each of s, the rotation
    vector r (rad) and γ (m) an affine function of the hand position: 28 numbers.

    For every field ``F`` of :data:`VS3_FIELDS` the numbers ``F_x, F_y, F_z`` are its slopes
    along x, y, z and ``F_c`` its value at the shoulder: s in 1/m and 1; r in rad/m and rad;
    γ dimensionless and m. A planar variable similarity (2.4.4) is ``r = (0, 0, θ)`` and
    ``γ_z = 0`` with no z slopes: ``s_x = a_s``, ``rz_x = a_θ``, ``gx_c_m = c_γx``, ...
    """

    s_x_per_m: float
    s_y_per_m: float
    s_z_per_m: float
    s_c: float
    rx_x_rad_per_m: float
    rx_y_rad_per_m: float
    rx_z_rad_per_m: float
    rx_c_rad: float
    ry_x_rad_per_m: float
    ry_y_rad_per_m: float
    ry_z_rad_per_m: float
    ry_c_rad: float
    rz_x_rad_per_m: float
    rz_y_rad_per_m: float
    rz_z_rad_per_m: float
    rz_c_rad: float
    gx_x: float
    gx_y: float
    gx_z: float
    gx_c_m: float
    gy_x: float
    gy_y: float
    gy_z: float
    gy_c_m: float
    gz_x: float
    gz_y: float
    gz_z: float
    gz_c_m: float
    frame: str = SHOULDER_FRAME

    # as_vector() and from_vector(): the 28 numbers s, rx, ry, rz, gx, gy, gz, each (x, y, z, c)

    @classmethod
    def from_planar(cls, p: VariableSimilarityParams) -> VariableSimilarity3DParams:
        """The planar field of 2.4.4 as the 3-D field it is on z = 0 (no z dependence)."""
        return cls(
            p.a_s_per_m, p.b_s_per_m, 0.0, p.c_s,
            0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0,
            p.a_theta_rad_per_m, p.b_theta_rad_per_m, 0.0, p.c_theta_rad,
            p.a_gx, p.b_gx, 0.0, p.c_gx_m,
            p.a_gy, p.b_gy, 0.0, p.c_gy_m,
            0.0, 0.0, 0.0, 0.0,
            frame=p.frame,
        )  # fmt: skip


__all__ = [
    "SHOULDER_FRAME",
    "VS3_FIELDS",
    "Affine3DParams",
    "AffineParams",
    "CartesianScaling3DParams",
    "CartesianScalingParams",
    "DistanceUnderestimationParams",
    "InertiaAnisotropyParams",
    "Similarity3DParams",
    "SimilarityParams",
    "VariableSimilarity3DParams",
    "VariableSimilarityParams",
    "WarpParams",
]
