"""The human workspace of 3.4: a semicircle of radius arm length in front of the shoulder.

In the shoulder frame (x to the right, y forward) it is ``{x² + y² ≤ L², y ≥ 0}``; the
projection of the reachable space onto the horizontal plane (3.4, Fig. 3.4).
"""

from __future__ import annotations

import numpy as np

from teleoplab.validation import FloatArray, check_positive


def semicircle_boundary(radius_m: float, n_arc: int = 181, n_base: int = 61) -> FloatArray:
    """Closed boundary, counter-clockwise: the arc from (L, 0) over the front to (-L, 0), then
    the lateral axis back to (L, 0) (last point equals the first)."""
    radius_m = check_positive(radius_m, "arm length [m]")
    phi = np.linspace(0.0, np.pi, n_arc)
    arc = radius_m * np.column_stack([np.cos(phi), np.sin(phi)])
    base = np.column_stack([np.linspace(-radius_m, radius_m, n_base), np.zeros(n_base)])
    return np.vstack([arc, base[1:]])


def semicircle_grid(radius_m: float, step_m: float) -> tuple[FloatArray, float]:
    """Cell centres of a square grid covering the semicircle, and each cell's area [m²]."""
    radius_m = check_positive(radius_m, "arm length [m]")
    step_m = check_positive(step_m, "grid step [m]")
    xs = np.arange(-radius_m + step_m / 2, radius_m, step_m)
    ys = np.arange(step_m / 2, radius_m, step_m)
    X, Y = np.meshgrid(xs, ys)
    inside = radius_m**2 >= X**2 + Y**2
    return np.column_stack([X[inside], Y[inside]]), step_m**2


def lateral_axis(radius_m: float, n: int = 401) -> FloatArray:
    """The human workspace's X-axis (shoulder line) from (-L, 0) to (L, 0)."""
    xs = np.linspace(-radius_m, radius_m, n)
    return np.column_stack([xs, np.zeros(n)])


def half_ball_grid(radius_m: float, step_m: float) -> tuple[FloatArray, float]:
    """The 3-D human workspace (6.2): cell centres of a cubic grid covering the half-ball
    ``{|x| ≤ L, y ≥ 0}`` in front of the shoulder (z up), and each cell's volume [m³]. Its
    section z = 0 is the semicircle of 3.4."""
    radius_m = check_positive(radius_m, "arm length [m]")
    step_m = check_positive(step_m, "grid step [m]")
    axis = np.arange(-radius_m + step_m / 2, radius_m, step_m)
    front = np.arange(step_m / 2, radius_m, step_m)
    X, Y, Z = np.meshgrid(axis, front, axis, indexing="ij")
    inside = radius_m**2 >= X**2 + Y**2 + Z**2
    return np.column_stack([X[inside], Y[inside], Z[inside]]), step_m**3


__all__ = ["half_ball_grid", "lateral_axis", "semicircle_boundary", "semicircle_grid"]
