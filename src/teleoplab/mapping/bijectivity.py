"""Does a mapping fold the workspace? (3.5: a mapping must be one-to-one on the workspace.)

A smooth map of a disc-like region is one-to-one when its Jacobian determinant keeps one sign
everywhere *and* the image of the boundary does not cross itself (a local diffeomorphism that
is injective on the boundary of a simply connected domain is injective on the whole domain).
Both are checked here, on a grid and on a sampled boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplab.mapping.protocol import Mapping
from teleoplab.mapping.workspace import semicircle_boundary, semicircle_grid
from teleoplab.validation import FloatArray


@dataclass(frozen=True)
class FoldCheck:
    bijective: bool
    det_min: float
    det_max: float
    boundary_self_intersections: int

    def reason(self) -> str:
        if self.bijective:
            return "one-to-one on the workspace"
        parts = []
        if self.det_min * self.det_max <= 0:
            parts.append(
                f"the Jacobian determinant changes sign ({self.det_min:.3g} .. {self.det_max:.3g})"
            )
        if self.boundary_self_intersections:
            parts.append(f"the mapped boundary crosses itself {self.boundary_self_intersections}x")
        return "; ".join(parts)


def check_bijective(mapping: Mapping, radius_m: float, *, step_m: float | None = None) -> FoldCheck:
    """Fold check over the semicircle workspace of ``radius_m``."""
    step = step_m or radius_m / 60
    grid, _ = semicircle_grid(radius_m, step)
    det = np.linalg.det(mapping.jacobian(np.vstack([grid, semicircle_boundary(radius_m)])))
    crossings = count_self_intersections(mapping.transform(semicircle_boundary(radius_m)))
    det_min, det_max = float(det.min()), float(det.max())
    ok = (det_min > 0 or det_max < 0) and crossings == 0
    return FoldCheck(ok, det_min, det_max, crossings)


def count_self_intersections(closed: FloatArray) -> int:
    """Proper crossings between non-adjacent edges of a closed polyline (last point = first)."""
    a, b = closed[:-1], closed[1:]
    n = len(a)
    d = b - a
    # segment i: a_i + t d_i; segment j: a_j + u d_j; solve for all pairs at once
    denom = _cross(d[:, None, :], d[None, :, :])
    diff = a[None, :, :] - a[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross(diff, d[None, :, :]) / denom
        u = _cross(diff, d[:, None, :]) / denom
    hit = (t > 0) & (t < 1) & (u > 0) & (u < 1) & (denom != 0)
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))  # first and last edges share the closing point
    return int(hit[i[keep], j[keep]].sum())


def _cross(p: FloatArray, q: FloatArray) -> FloatArray:
    """z-component of the cross product of 2-vectors (numpy 2 deprecates np.cross for 2-D)."""
    return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]


__all__ = ["FoldCheck", "check_bijective", "count_self_intersections"]
