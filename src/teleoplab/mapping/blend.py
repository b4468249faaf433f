"""Blended assistance (6.2): a corrective mapping blended with one that keeps the user's motion.

6.2 proposes "methods to blend corrective motion mappings with mappings that preserve the
user's motion", so that a therapist controls the level of assistance. With the base ``C``
(Cartesian scaling, 2.4.1: the user's own motion, scaled) and the corrective ``M`` (a fitted
variable similarity, warp, ...), the blend at level α in [0, 1] is

    f_α(x) = (1 - α) C(x) + α M(x)

**Positions, not parameters.** Blending parameters is defined only within one family (a
variable similarity's planes; for the warp, whose output is linear in its targets, it *is*
this blend), and for the variable similarity it mixes a rotation angle that acts
nonlinearly on position. Blending positions works for every corrective model, gives exactly
``C`` at α = 0 and ``M`` at α = 1, and keeps the Jacobian a blend of Jacobians,
``J_α = (1-α) s I + α J_M``, so whether *every* α keeps the base's orientation (the
determinant never reaches zero: no level collapses the workspace onto a line on its way to
mirroring it) can be decided exactly:
``det J_α = (1-α)² s² + α(1-α) s tr J_M + α² det J_M`` is positive for all α in [0, 1]
iff ``det J_M > 0`` and (``tr J_M >= 0`` or ``tr² J_M < 4 det J_M``). :func:`check_blend`
tests that on a grid over the workspace and the mapped boundary's self-crossings on a grid of
α.

**No jump.** The level follows an :class:`AlphaSchedule`: requested changes at session
times, each reached at no more than ``max_rate_per_s`` (0.2/s: a full change in 5 s), so the
robot's target moves continuously, by at most ``rate · |M(x) - C(x)|`` per second from the
blend. The level is a pure function of session time, so a replay reproduces it exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import ConfigError, FileFormatError, InputError
from teleoplab.mapping.bijectivity import count_self_intersections
from teleoplab.mapping.cartesian import CartesianScaling
from teleoplab.mapping.params import CartesianScalingParams
from teleoplab.mapping.protocol import MappingModel
from teleoplab.mapping.workspace import semicircle_boundary, semicircle_grid
from teleoplab.validation import FloatArray, check_points, check_positive

BLEND_FORMAT = "teleoplab.mapping.blend"
DEFAULT_RATE_PER_S = 0.2


def _check_alpha(alpha: float, name: str = "alpha") -> float:
    alpha = float(alpha)
    if not 0.0 <= alpha <= 1.0:
        raise ConfigError(
            f"{name} must be in [0, 1] (0: the user's motion, 1: corrected), got {alpha}"
        )
    return alpha


@dataclass(frozen=True)
class AlphaSchedule:
    """Assistance level over session time: start at ``initial``, then move toward each
    requested ``(t_s, alpha)`` from its time on, at no more than ``max_rate_per_s``."""

    initial: float = 1.0
    changes: tuple[tuple[float, float], ...] = ()
    max_rate_per_s: float = DEFAULT_RATE_PER_S

    def __post_init__(self) -> None:
        _check_alpha(self.initial, "initial alpha")
        check_positive(self.max_rate_per_s, "max_rate_per_s")
        times = [t for t, _ in self.changes]
        if times != sorted(times) or not all(math.isfinite(t) for t in times):
            raise ConfigError(f"assistance changes must be at increasing finite times, got {times}")
        for _, a in self.changes:
            _check_alpha(a)

    def alpha_at(self, t_s: float) -> float:
        """The level at session time ``t_s`` (before the first tick, NaN: the initial one)."""
        if not math.isfinite(t_s):
            return self.initial
        alpha, target, since = self.initial, self.initial, None
        for t_change, new_target in self.changes:
            if t_change > t_s:
                break
            if since is not None:  # where the ramp toward the previous target had got to
                alpha = self._toward(alpha, target, t_change - since)
            target, since = new_target, t_change
        return alpha if since is None else self._toward(alpha, target, t_s - since)

    def _toward(self, alpha: float, target: float, dt_s: float) -> float:
        step = self.max_rate_per_s * dt_s
        return min(alpha + step, target) if target >= alpha else max(alpha - step, target)

    def to_dict(self) -> dict[str, object]:
        return {"initial": self.initial, "changes": [list(c) for c in self.changes],
                "max_rate_per_s": self.max_rate_per_s}  # fmt: skip


class BlendedMapping:
    """``(1 - α) base + α corrective``, with α from an :class:`AlphaSchedule` at the session
    time ``now_s()`` (bound by the runtime: :meth:`bind_clock`)."""

    dims = 2

    def __init__(
        self,
        corrective: MappingModel,
        base: CartesianScaling,
        schedule: AlphaSchedule | None = None,
        now_s: Callable[[], float] | None = None,
    ) -> None:
        if not (corrective.is_fitted and base.is_fitted):
            raise ConfigError("a blend needs a fitted corrective mapping and a fitted base")
        self.corrective, self.base = corrective, base
        self.schedule = schedule or AlphaSchedule()
        self.now_s: Callable[[], float] = now_s or (lambda: math.nan)
        p = base.params_
        assert isinstance(p, CartesianScalingParams)
        self._s, self._gx, self._gy = p.scale, p.offset_x_m, p.offset_y_m

    def bind_clock(self, now_s: Callable[[], float]) -> None:
        """The runtime gives its session clock (the time of the tick being run)."""
        self.now_s = now_s

    @property
    def alpha(self) -> float:
        return self.schedule.alpha_at(self.now_s())

    def at_alpha(self, alpha: float) -> BlendedMapping:
        """The same blend held at one level (for analysis and tests)."""
        return BlendedMapping(self.corrective, self.base, AlphaSchedule(_check_alpha(alpha)))

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        a = self.alpha
        mx, my = self.corrective.transform_point(x_m, y_m)
        s = self._s
        return ((1.0 - a) * (s * x_m + self._gx) + a * mx,
                (1.0 - a) * (s * y_m + self._gy) + a * my)  # fmt: skip

    def transform(self, xy: ArrayLike) -> FloatArray:
        a = self.alpha
        if np.shape(xy) == (2,):
            return np.array(
                self.transform_point(float(np.asarray(xy)[0]), float(np.asarray(xy)[1]))
            )
        pts = check_points(xy, "xy")
        out: FloatArray = (1.0 - a) * self.base.transform(pts) + a * self.corrective.transform(pts)
        return out

    def jacobian(self, xy: ArrayLike) -> FloatArray:
        a = self.alpha
        out: FloatArray = (1.0 - a) * self.base.jacobian(xy) + a * self.corrective.jacobian(xy)
        return out

    def to_dict(self) -> dict[str, object]:
        """What a session log's ``mapping`` metadata records: both mappings and the schedule."""
        return {"format": BLEND_FORMAT, "version": 1, "corrective": self.corrective.to_dict(),
                "base": self.base.to_dict(), "schedule": self.schedule.to_dict()}  # fmt: skip


def cartesian_base(
    corrective: MappingModel, human_arm_m: float, robot_arm_m: float, centre_xy_m: Sequence[float]
) -> CartesianScaling:
    """Cartesian scaling (robot / human arm length, 2.4.1) offset so that it sends the
    workspace centre where the corrective mapping does: the blend changes shape, not place."""
    scale = check_positive(robot_arm_m, "robot arm [m]") / check_positive(human_arm_m, "human arm")
    cx, cy = float(centre_xy_m[0]), float(centre_xy_m[1])
    mx, my = corrective.transform_point(cx, cy)
    params = CartesianScalingParams(
        scale, mx - scale * cx, my - scale * cy, human_arm_m, robot_arm_m
    )
    return CartesianScaling.from_params(params)


@dataclass(frozen=True)
class BlendCheck:
    """Whether no level α in [0, 1] folds the workspace, and where the margin is smallest."""

    bijective: bool
    points_failing: int  # grid points where det J_α <= 0 for some α
    alphas_crossing: tuple[float, ...]  # levels whose mapped boundary crosses itself


def check_blend(blend: BlendedMapping, radius_m: float, *, n_alpha: int = 21) -> BlendCheck:
    """Exact per-point test for every α (see the module docstring) on a grid over the
    semicircle of ``radius_m``, and the boundary's self-crossings on ``n_alpha`` levels."""
    grid, _ = semicircle_grid(radius_m, radius_m / 60)
    J = blend.corrective.jacobian(np.vstack([grid, semicircle_boundary(radius_m)]))
    tr = J[:, 0, 0] + J[:, 1, 1]
    det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
    ok = (det > 0) & ((tr >= 0) | (tr * tr < 4 * det))
    boundary = semicircle_boundary(radius_m)
    crossing = tuple(
        float(a)
        for a in np.linspace(0.0, 1.0, n_alpha)
        if count_self_intersections(blend.at_alpha(float(a)).transform(boundary))
    )
    failing = int((~ok).sum())
    return BlendCheck(failing == 0 and not crossing, failing, crossing)


def blend_from_dict(doc: object) -> BlendedMapping:
    """The blend a session log's ``mapping`` metadata describes (for a replay)."""
    from teleoplab.mapping.serialization import mapping_from_dict

    if not isinstance(doc, dict) or doc.get("format") != BLEND_FORMAT:
        raise FileFormatError(f"not a blended mapping (expected format {BLEND_FORMAT!r})")
    base = mapping_from_dict(doc.get("base"))
    if not isinstance(base, CartesianScaling):
        raise FileFormatError("a blend's base must be Cartesian scaling")
    sched = doc.get("schedule")
    if not isinstance(sched, dict):
        raise FileFormatError("a blend needs its schedule")
    try:
        schedule = AlphaSchedule(
            float(sched["initial"]),
            tuple((float(t), float(a)) for t, a in sched["changes"]),
            float(sched["max_rate_per_s"]),
        )
    except (KeyError, TypeError, ValueError, InputError) as exc:
        raise FileFormatError(f"bad assistance schedule: {exc}") from None
    return BlendedMapping(mapping_from_dict(doc.get("corrective")), base, schedule)


__all__ = [
    "BLEND_FORMAT",
    "AlphaSchedule",
    "BlendCheck",
    "BlendedMapping",
    "blend_from_dict",
    "cartesian_base",
    "check_blend",
]
