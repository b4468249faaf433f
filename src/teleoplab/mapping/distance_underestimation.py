"""The distance-underestimation mapping (6.2): people misjudge how far the hand is from the body.

Theory: subjects "systematically underestimate the distance of their hand from their body,
causing them to produce systematic directional errors" (6.2, citing Ghilardi, Gordon & Ghez
1995, J Neurophysiol 73:2535; Vindras, Desmurget, Prablanc & Viviani 1998, J Neurophysiol
79:3290, found pointing errors explained by a biased perceived initial hand position).

Form: the perceived distance from the shoulder is a power of the true one, ``ρ̂ = ρ^β``
(ρ in metres, 1 m the unit; Stevens' power law of perceived magnitude, Stevens 1957, Psychol
Rev 64:153), along the true direction: ``w = ρ^β û``. ``β < 1``: far positions are felt nearer
than they are, the more so the farther, which is the theory's prediction; ``β = 1``: a
similarity. The robot is a similarity of the perceived position (:mod:`.theory_base`). Five
fitted numbers: β, s, θ, γx, γy.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleoplab.mapping.params import DistanceUnderestimationParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.mapping.theory_base import PerceivedSimilarity
from teleoplab.validation import FloatArray

MIN_RADIUS_M = 1e-3  # the hand is never at the shoulder; keeps ρ^(β-1) finite


class DistanceUnderestimation(PerceivedSimilarity[DistanceUnderestimationParams]):
    """``x_r = s T(θ) ρ^β û + γ``: hand distance felt as a power of the true distance."""

    name = "distance-underestimation"
    params_type: ClassVar[type[MappingParams]] = DistanceUnderestimationParams
    shape_bounds = (0.2, 2.0)

    def _shape(self, kappa: float, context: dict[str, float], xy: FloatArray) -> FloatArray:
        rho = np.maximum(np.hypot(xy[:, 0], xy[:, 1]), MIN_RADIUS_M)
        out: FloatArray = xy * (rho ** (kappa - 1.0))[:, None]
        return out

    def _shape_jacobian(
        self, kappa: float, context: dict[str, float], xy: FloatArray
    ) -> FloatArray:
        # w = ρ^(β-1) x  =>  dw/dx = ρ^(β-1) I + (β-1) ρ^(β-3) x xᵀ
        rho = np.maximum(np.hypot(xy[:, 0], xy[:, 1]), MIN_RADIUS_M)
        a, b = rho ** (kappa - 1.0), (kappa - 1.0) * rho ** (kappa - 3.0)
        J = b[:, None, None] * xy[:, :, None] * xy[:, None, :]
        J[:, 0, 0] += a
        J[:, 1, 1] += a
        return J

    def _make_params(
        self, kappa: float, sim: tuple[float, float, float, float], context: dict[str, float]
    ) -> DistanceUnderestimationParams:
        return DistanceUnderestimationParams(kappa, *sim)

    def _unpack(
        self, p: DistanceUnderestimationParams
    ) -> tuple[float, tuple[float, float, float, float], dict[str, float]]:
        return p.beta, (p.scale, p.theta_rad, p.offset_x_m, p.offset_y_m), {}


__all__ = ["DistanceUnderestimation"]
