"""A nonparametric bijective warp: a smoothing thin-plate spline (beyond 2.4; 6.2).

The variable similarity (2.4.4) bends the workspace with twelve numbers, planes in the hand
position; 6.2 calls it "not the best possible". This model lets the data choose the shape:
``x_r = f(x_h)`` with each coordinate of ``f`` the smoothing thin-plate spline of the matched
positions, the minimiser of squared error plus λ times the bending energy
``∫ f_xx² + 2 f_xy² + f_yy²`` (Duchon 1977; Bookstein 1989 introduced it for warping one
set of landmarks onto another). :class:`scipy.interpolate.RBFInterpolator` does the numerics.

- **Centres** are lattice averages of half-second segment means (:mod:`.warp_fit`), a few
  hundred however long the recording.
- **Smoothing** λ is chosen by 5-fold cross-validation over whole segments.
- **Bijective by construction**: the warp is tabulated on a 1 cm grid over the workspace and
  read back bilinearly (:mod:`.warp_grid`, which is what the robot is sent); if any cell in the
  workspace semicircle folds, λ is raised tenfold until none does (large λ tends to the
  affine least-squares map). The fit says whether it had to (``fit_details_``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import RBFInterpolator

from teleoplab.errors import ConfigError, FitError
from teleoplab.mapping import warp_fit
from teleoplab.mapping._base import MotionMapping
from teleoplab.mapping.params import WarpParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.mapping.warp_grid import WarpGrid
from teleoplab.validation import FloatArray, check_positive

#: how many tenfold raises of λ are tried before a folding fit is refused
MAX_RAISES = 8


@dataclass(frozen=True)
class WarpFitDetails:
    """How the smoothing was chosen and whether it was raised to keep the warp one-to-one."""

    n_segments: int
    n_centres: int
    smoothing_cv: float
    smoothing: float
    raised_for_bijectivity: int  # tenfold raises of λ above the cross-validated one
    cv_mse_m2: dict[str, float]
    folded_cells: int  # cells of the workspace that fold at the saved λ (0 unless allowed)
    interpolation_error_bound_m: float


class ThinPlateWarp(MotionMapping[WarpParams]):
    """Smoothing thin-plate spline warp, cross-validated and bijective on the workspace.

    Parameters
    ----------
    rate_hz, segment_s:
        Sampling rate [Hz] and segment length [s] of the centres and the cross-validation.
    centre_spacing_m:
        Lattice on which segment means are averaged into centres [m].
    grid_step_m:
        Step of the tabulated grid the robot reads [m] (bilinear error ``h²/8·|f''|``).
    smoothing:
        A fixed λ instead of cross-validation (``None``: cross-validate).
    allow_fold:
        Keep the cross-validated λ even if it folds the workspace (reported, unsafe).
    workspace_radius_m:
        Semicircle on which folds are refused [m]; default the farthest human sample.
    margin_m:
        How far the tabulated grid reaches beyond the human samples and workspace [m].
    """

    name = "warp"
    fit_keywords = frozenset({"recording_ids"})
    params_type: ClassVar[type[MappingParams]] = WarpParams
    #: fitted: λ and the two smoothed targets per centre (an upper bound on the effective
    #: degrees of freedom); the grid and the centres (segment averages) are not fitted
    fixed_params = frozenset({"grid_step_m", "grid_x_min_m", "grid_y_min_m", "grid_x_max_m",
                              "grid_y_max_m", "centres_x_m", "centres_y_m"})  # fmt: skip
    _cache: tuple[WarpParams, WarpGrid] | None = None

    def __init__(
        self,
        *,
        rate_hz: float = 120.0,
        segment_s: float = 0.5,
        centre_spacing_m: float = 0.02,
        grid_step_m: float = 0.01,
        smoothing: float | None = None,
        allow_fold: bool = False,
        workspace_radius_m: float | None = None,
        margin_m: float = 0.1,
    ) -> None:
        self.rate_hz = check_positive(rate_hz, "rate_hz")
        self.segment_s = check_positive(segment_s, "segment_s")
        if self.samples_per_segment < 2:
            raise ConfigError(f"a {segment_s} s segment at {rate_hz} Hz has under 2 samples")
        self.centre_spacing_m = check_positive(centre_spacing_m, "centre_spacing_m")
        self.grid_step_m = check_positive(grid_step_m, "grid_step_m")
        self.smoothing = None if smoothing is None else check_positive(smoothing, "smoothing")
        self.allow_fold = bool(allow_fold)
        self.workspace_radius_m = (
            None if workspace_radius_m is None else check_positive(workspace_radius_m, "radius")
        )
        self.margin_m = check_positive(margin_m, "margin_m")

    @property
    def samples_per_segment(self) -> int:
        return round(self.segment_s * self.rate_hz)

    def get_settings(self) -> dict[str, object]:
        return {
            "rate_hz": self.rate_hz,
            "segment_s": self.segment_s,
            "centre_spacing_m": self.centre_spacing_m,
            "grid_step_m": self.grid_step_m,
            "smoothing": self.smoothing,
            "allow_fold": self.allow_fold,
            "workspace_radius_m": self.workspace_radius_m,
            "margin_m": self.margin_m,
        }

    def min_samples(self) -> int:
        return warp_fit.MIN_SEGMENTS * self.samples_per_segment

    # ------------------------------------------------------------------ fitting
    def _fit_params(
        self,
        human: FloatArray,
        robot: FloatArray,
        *,
        recording_ids: ArrayLike | None = None,
        **_: object,
    ) -> WarpParams:
        ids = None if recording_ids is None else np.asarray(recording_ids)
        if ids is not None and len(ids) != len(human):
            raise FitError(f"recording_ids has {len(ids)} labels for {len(human)} samples")
        segments = warp_fit.segment_means(human, robot, self.samples_per_segment, ids)
        if self.smoothing is None:
            lam_cv, cv = warp_fit.cross_validate(segments, self.centre_spacing_m)
        else:
            lam_cv, cv = self.smoothing, {}
        centres, targets = warp_fit.lattice_average(
            segments.segment_human_m, segments.segment_robot_m, self.centre_spacing_m
        )
        radius = self.workspace_radius_m or float(np.max(np.hypot(human[:, 0], human[:, 1])))
        bounds = self._bounds(human, radius)
        lam, raised = lam_cv, 0
        while True:
            params = _params(lam, self.grid_step_m, bounds, centres, targets)
            grid = _tabulate(params)
            folded = _folded(grid, radius)
            if folded == 0 or self.allow_fold:
                break
            if raised == MAX_RAISES:
                raise FitError(
                    f"the warp folds {folded} cells of the {radius:.2f} m workspace even at "
                    f"smoothing {lam:.3g} (near-affine); the data map the workspace onto "
                    "itself reversed somewhere. Record more varied motion, or pass "
                    "allow_fold=True (--allow-fold) to accept it"
                )
            lam, raised = lam * 10.0, raised + 1
        self._cache = (params, grid)
        self.fit_details_ = WarpFitDetails(
            n_segments=len(segments.segment_human_m),
            n_centres=len(centres),
            smoothing_cv=lam_cv,
            smoothing=lam,
            raised_for_bijectivity=raised,
            cv_mse_m2={f"{k:.0e}": v for k, v in cv.items()},
            folded_cells=folded,
            interpolation_error_bound_m=grid.error_bound_m(),
        )
        return params

    def _bounds(self, human: FloatArray, radius: float) -> tuple[float, float, float, float]:
        lo = np.minimum(human.min(axis=0), [-radius, 0.0]) - self.margin_m
        hi = np.maximum(human.max(axis=0), [radius, radius]) + self.margin_m
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def effective_params(self) -> float:
        """Effective number of fitted numbers: twice the smoother's trace (both coordinates
        share it) plus λ; far fewer than :meth:`n_fitted_params` once λ smooths."""
        p = self._params()
        centres = np.column_stack([p.centres_x_m, p.centres_y_m])
        return 2.0 * warp_fit.effective_dof(centres, p.smoothing) + 1.0

    def details(self) -> dict[str, object]:
        """The fit's choices as plain values (for the fit report)."""
        return asdict(self.fit_details_) if hasattr(self, "fit_details_") else {}

    # ------------------------------------------------------------------ using
    def grid(self, p: WarpParams | None = None) -> WarpGrid:
        """The tabulated warp of ``p`` (default: the fitted one), made once per parameters."""
        p = p or self._params()
        cache = self._cache
        if cache is None or cache[0] is not p:
            cache = (p, _tabulate(p))
            self._cache = cache
        return cache[1]

    def exact(self, xy: ArrayLike) -> FloatArray:
        """The spline itself, untabulated (slow: one kernel per centre per point)."""
        p = self._params()
        return np.asarray(_spline(p)(np.asarray(xy, float)))

    def _transform_array(self, p: WarpParams, xy: FloatArray) -> FloatArray:
        return self.grid(p).transform(xy)

    def _point(self, p: WarpParams, x: float, y: float) -> tuple[float, float]:
        cache = self._cache
        grid = cache[1] if cache is not None and cache[0] is p else self.grid(p)
        return grid.point(x, y)

    def _jacobian_array(self, p: WarpParams, xy: FloatArray) -> FloatArray:
        return self.grid(p).jacobian(xy)


def _params(
    lam: float,
    step_m: float,
    bounds: tuple[float, float, float, float],
    centres: FloatArray,
    targets: FloatArray,
) -> WarpParams:
    cx, cy, tx, ty = (tuple(float(v) for v in col) for col in (*centres.T, *targets.T))
    x_min, y_min, x_max, y_max = bounds
    return WarpParams(lam, step_m, x_min, y_min, x_max, y_max, cx, cy, tx, ty)


def _spline(p: WarpParams) -> RBFInterpolator:
    centres = np.column_stack([p.centres_x_m, p.centres_y_m])
    targets = np.column_stack([p.targets_x_m, p.targets_y_m])
    return warp_fit.spline(centres, targets, p.smoothing)


def _tabulate(p: WarpParams) -> WarpGrid:
    bounds = (p.grid_x_min_m, p.grid_y_min_m, p.grid_x_max_m, p.grid_y_max_m)
    return WarpGrid.tabulate(_spline(p), bounds, p.grid_step_m)


def _folded(grid: WarpGrid, radius_m: float) -> int:
    """Cells of the workspace semicircle (plus one cell) that fold, against the typical sign."""
    sign = math.copysign(1.0, float(np.median(grid.corner_determinants())))
    reach = radius_m + grid.step_m

    def inside(xy: FloatArray) -> np.ndarray:
        return (np.hypot(xy[:, 0], xy[:, 1]) <= reach) & (xy[:, 1] >= -grid.step_m)

    return grid.folded_cells(inside, sign)


__all__ = ["MAX_RAISES", "ThinPlateWarp", "WarpFitDetails"]
