"""A smooth warp tabulated once on a fine grid and read back by bilinear interpolation.

Evaluating a thin-plate spline costs one kernel per centre (hundreds per point); a 1 kHz
loop cannot afford that. The warp is therefore evaluated once on a regular grid covering the
workspace and read back bilinearly: a cell lookup and four multiply-adds per coordinate, in
:mod:`math` on the one-point path. Outside the grid the edge cells' bilinear functions are
extended linearly (continuous, and the Jacobian stays that of the formula used).

Error bound (bilinear interpolation, e.g. de Boor, *A Practical Guide to Splines*):
``|f - I f| <= h²/8 · (max|f_xx| + max|f_yy|)`` for a grid step ``h``.
:meth:`WarpGrid.error_bound_m` estimates the second derivatives by the tabulated values' second
differences and doubles the result: a thin-plate spline's second derivatives grow like
``log r`` near its centres, so differences at the grid's scale underestimate their peaks (on
the population field the measured error was 1.08x the undoubled estimate, bench/warp.py).

A bilinear map is one-to-one on a cell when its Jacobian determinant is positive at the
cell's four corners (the determinant is affine in each local coordinate), so
:meth:`WarpGrid.folded_cells` is an exact fold test of what the robot is sent.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from teleoplab.validation import FloatArray


@dataclass(frozen=True, eq=False)
class WarpGrid:
    """Node values ``vx, vy`` (shape ``(ny, nx)``) of a warp on ``x0 + i h``, ``y0 + j h``."""

    x0_m: float
    y0_m: float
    step_m: float
    vx: FloatArray
    vy: FloatArray
    _flat: tuple[list[float], list[float]] = field(init=False, repr=False)

    def __post_init__(self) -> None:  # Python floats for the one-point path
        object.__setattr__(self, "_flat", (self.vx.ravel().tolist(), self.vy.ravel().tolist()))

    @classmethod
    def tabulate(
        cls,
        warp: Callable[[FloatArray], FloatArray],
        bounds_m: tuple[float, float, float, float],
        step_m: float,
    ) -> WarpGrid:
        """Evaluate ``warp`` ((n, 2) -> (n, 2)) on the grid over ``bounds_m``:
        ``(x_min, y_min, x_max, y_max)``."""
        x_min, y_min, x_max, y_max = bounds_m
        nx = math.ceil((x_max - x_min) / step_m) + 1
        ny = math.ceil((y_max - y_min) / step_m) + 1
        X, Y = np.meshgrid(x_min + step_m * np.arange(nx), y_min + step_m * np.arange(ny))
        values = warp(np.column_stack([X.ravel(), Y.ravel()]))
        return cls(x_min, y_min, step_m, values[:, 0].reshape(ny, nx), values[:, 1].reshape(ny, nx))

    @property
    def shape(self) -> tuple[int, int]:
        ny, nx = self.vx.shape
        return ny, nx

    # ------------------------------------------------------------------ evaluation
    def point(self, x: float, y: float) -> tuple[float, float]:
        """One point, in :mod:`math` (no array made)."""
        ny, nx = self.vx.shape
        u, v = (x - self.x0_m) / self.step_m, (y - self.y0_m) / self.step_m
        i = min(max(math.floor(u), 0), nx - 2)
        j = min(max(math.floor(v), 0), ny - 2)
        s, t = u - i, v - j
        k = j * nx + i
        fx, fy = self._flat
        a, b, c, d = fx[k], fx[k + 1], fx[k + nx], fx[k + nx + 1]
        e, f, g, q = fy[k], fy[k + 1], fy[k + nx], fy[k + nx + 1]
        return (
            a + s * (b - a) + t * (c - a) + s * t * (a - b - c + d),
            e + s * (f - e) + t * (g - e) + s * t * (e - f - g + q),
        )

    def _cells(self, xy: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
        ny, nx = self.vx.shape
        u = (xy[:, 0] - self.x0_m) / self.step_m
        v = (xy[:, 1] - self.y0_m) / self.step_m
        i = np.clip(np.floor(u).astype(np.intp), 0, nx - 2)
        j = np.clip(np.floor(v).astype(np.intp), 0, ny - 2)
        return j * nx + i, u - i, v - j

    def transform(self, xy: FloatArray) -> FloatArray:
        """``(n, 2) -> (n, 2)``, the same formula as :meth:`point`."""
        k, s, t = self._cells(xy)
        nx = self.vx.shape[1]
        out = np.empty_like(xy)
        for axis, grid in enumerate((self.vx.ravel(), self.vy.ravel())):
            a, b, c, d = grid[k], grid[k + 1], grid[k + nx], grid[k + nx + 1]
            out[:, axis] = a + s * (b - a) + t * (c - a) + s * t * (a - b - c + d)
        return out

    def jacobian(self, xy: FloatArray) -> FloatArray:
        """``(n, 2) -> (n, 2, 2)``: the derivative of the bilinear formula in its cell."""
        k, s, t = self._cells(xy)
        nx = self.vx.shape[1]
        J = np.empty((len(xy), 2, 2))
        for axis, grid in enumerate((self.vx.ravel(), self.vy.ravel())):
            a, b, c, d = grid[k], grid[k + 1], grid[k + nx], grid[k + nx + 1]
            twist = a - b - c + d
            J[:, axis, 0] = (b - a + t * twist) / self.step_m
            J[:, axis, 1] = (c - a + s * twist) / self.step_m
        return J

    # ------------------------------------------------------------------ checks
    def corner_determinants(self) -> FloatArray:
        """Jacobian determinant at the four corners of every cell, ``(ny-1, nx-1, 4)``."""
        X, Y = self.vx, self.vy
        dets = []
        for (r0, c0), (rx, cx), (ry, cy) in (
            ((0, 0), (0, 1), (1, 0)),  # corner (i, j): edges to (i+1, j) and (i, j+1)
            ((0, 1), (0, 0), (1, 1)),  # corner (i+1, j): edges back to (i, j), up to (i+1, j+1)
            ((1, 0), (1, 1), (0, 0)),
            ((1, 1), (1, 0), (0, 1)),
        ):
            ex = (
                _shifted(X, rx, cx) - _shifted(X, r0, c0),
                _shifted(Y, rx, cx) - _shifted(Y, r0, c0),
            )
            ey = (
                _shifted(X, ry, cy) - _shifted(X, r0, c0),
                _shifted(Y, ry, cy) - _shifted(Y, r0, c0),
            )
            sign = 1.0 if (c0 == 0) == (r0 == 0) else -1.0  # left-handed corners flip
            dets.append(sign * (ex[0] * ey[1] - ex[1] * ey[0]) / self.step_m**2)
        return np.stack(dets, axis=-1)

    def folded_cells(self, inside: Callable[[FloatArray], np.ndarray], sign: float) -> int:
        """Cells (any corner) inside the workspace whose determinant lacks ``sign``."""
        ny, nx = self.vx.shape
        ii, jj = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1))
        centres = np.column_stack(
            [
                self.x0_m + (ii.ravel() + 0.5) * self.step_m,
                self.y0_m + (jj.ravel() + 0.5) * self.step_m,
            ]
        )
        keep = inside(centres).reshape(ny - 1, nx - 1)
        bad = (sign * self.corner_determinants() <= 0).any(axis=-1)
        return int((bad & keep).sum())

    def error_bound_m(self) -> float:
        """``2 · h²/8 (max|f_xx| + max|f_yy|)``, the second derivatives estimated by the
        tabulated values' second differences (over both coordinates; the factor 2: see the
        module docstring)."""
        worst = 0.0
        for grid in (self.vx, self.vy):
            fxx = np.abs(np.diff(grid, 2, axis=1)).max() / self.step_m**2
            fyy = np.abs(np.diff(grid, 2, axis=0)).max() / self.step_m**2
            worst = max(worst, float(fxx + fyy))
        return 2.0 * self.step_m**2 / 8 * worst


def _shifted(a: FloatArray, dr: int, dc: int) -> FloatArray:
    """The ``(ny-1, nx-1)`` block of ``a`` starting at row ``dr``, column ``dc``."""
    ny, nx = a.shape
    return a[dr : ny - 1 + dr, dc : nx - 1 + dc]


__all__ = ["WarpGrid"]
