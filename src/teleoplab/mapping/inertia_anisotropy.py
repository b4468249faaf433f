"""The inertia-anisotropy mapping (6.2): people do not fully account for the arm's inertia.

Theory: Gordon, Ghilardi, Cooper & Ghez (1994, Exp Brain Res 99:112, "Accuracy of planar
reaching movements II: systematic extent errors resulting from inertial anisotropy") found
movement extent errors that follow the arm's inertia: hypermetric in directions of low
inertia, hypometric in directions of high (literature.md: ±10-15 %), as if the planned
impulse ignored part of the inertia's direction dependence (6.2 cites it as [29]).

Form: the hand's effective mass matrix ``Λ(x)`` (Hogan 1985, J Dyn Syst Meas Control
107:1; from Winter's segment table, :mod:`.human_arm`), scaled to determinant one, is ``N``.
A planner that ignores a fraction ``g`` of the anisotropy produces the displacement
``N^(-g) Δ`` for an intended ``Δ``, so the intended displacement from the centre of work ``c``
is ``N(x_h)^g (x_h - c)``: ``w = c + N(x_h)^g (x_h - c)``, then a similarity to the robot
(:mod:`.theory_base`). ``g = 0``: a similarity; the theory predicts ``0 < g <= 1``. Five fitted
numbers (g, s, θ, γx, γy); ``c`` is the mean hand position and the arm length the farthest
hand sample from the shoulder (or the ``arm_length_m`` setting).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleoplab.mapping.human_arm import hand_inertia_shape
from teleoplab.mapping.params import InertiaAnisotropyParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.mapping.theory_base import PerceivedSimilarity
from teleoplab.validation import FloatArray, check_positive

JACOBIAN_STEP_M = 1e-6  # central differences of N(x)^g: its derivative has no short form


class InertiaAnisotropy(PerceivedSimilarity[InertiaAnisotropyParams]):
    """``x_r = s T(θ) [c + N(x_h)^g (x_h - c)] + γ``: the arm's inertia shape, partly ignored.

    Parameters
    ----------
    arm_length_m:
        The person's arm length, shoulder to mid-hand [m]; default: the farthest human sample
        from the shoulder (reached with the arm nearly straight in mimicry).
    """

    name = "inertia-anisotropy"
    params_type: ClassVar[type[MappingParams]] = InertiaAnisotropyParams
    shape_bounds = (-1.0, 2.0)
    fixed_params = frozenset({"centre_x_m", "centre_y_m", "arm_length_m"})

    def __init__(self, arm_length_m: float | None = None) -> None:
        self.arm_length_m = None if arm_length_m is None else check_positive(arm_length_m, "arm")

    def get_settings(self) -> dict[str, object]:
        return {"arm_length_m": self.arm_length_m}

    def _context(self, human: FloatArray) -> dict[str, float]:
        arm = self.arm_length_m or float(np.max(np.hypot(human[:, 0], human[:, 1])))
        return {"cx": float(human[:, 0].mean()), "cy": float(human[:, 1].mean()), "arm": arm}

    def _shape(self, kappa: float, context: dict[str, float], xy: FloatArray) -> FloatArray:
        # N^κ d = e1^κ (v1·d) v1 + e2^κ (v2·d) v2 with N's eigenpairs (e1, v1), (e2, v2)
        centre = (context["cx"], context["cy"])
        cos, sin, log1, log2 = self._eigen(xy, context["arm"])
        dx, dy = xy[:, 0] - centre[0], xy[:, 1] - centre[1]
        u = np.exp(kappa * log1) * (cos * dx + sin * dy)
        v = np.exp(kappa * log2) * (cos * dy - sin * dx)
        out = np.empty_like(xy)
        out[:, 0] = centre[0] + u * cos - v * sin
        out[:, 1] = centre[1] + u * sin + v * cos
        return out

    _last: tuple[FloatArray, float, tuple[FloatArray, ...]] | None = None

    def _eigen(self, xy: FloatArray, arm_m: float) -> tuple[FloatArray, ...]:
        """The inertia shape's first eigenvector ``(cos, sin)`` and both log-eigenvalues at
        ``xy``; the last are kept, since the search over κ asks for the same samples 20-odd
        times."""
        last = self._last
        if last is not None and last[0] is xy and last[1] == arm_m:
            return last[2]
        e, V = np.linalg.eigh(hand_inertia_shape(xy, arm_m))
        # v2 = (-sin, cos) is orthogonal to v1; an eigenvector's sign does not matter
        cos, sin = V[:, 0, 0], V[:, 1, 0]
        parts = (cos.copy(), sin.copy(), np.log(e[:, 0]), np.log(e[:, 1]))
        self._last = (xy, arm_m, parts)
        return parts

    def _shape_jacobian(
        self, kappa: float, context: dict[str, float], xy: FloatArray
    ) -> FloatArray:
        J = np.empty((len(xy), 2, 2))
        for k in range(2):
            e = np.zeros(2)
            e[k] = JACOBIAN_STEP_M
            plus, minus = self._shape(kappa, context, xy + e), self._shape(kappa, context, xy - e)
            J[:, :, k] = (plus - minus) / (2 * JACOBIAN_STEP_M)
        return J

    def _make_params(
        self, kappa: float, sim: tuple[float, float, float, float], context: dict[str, float]
    ) -> InertiaAnisotropyParams:
        return InertiaAnisotropyParams(kappa, *sim, context["cx"], context["cy"], context["arm"])

    def _unpack(
        self, p: InertiaAnisotropyParams
    ) -> tuple[float, tuple[float, float, float, float], dict[str, float]]:
        context = {"cx": p.centre_x_m, "cy": p.centre_y_m, "arm": p.arm_length_m}
        return p.g, (p.scale, p.theta_rad, p.offset_x_m, p.offset_y_m), context


__all__ = ["InertiaAnisotropy"]
