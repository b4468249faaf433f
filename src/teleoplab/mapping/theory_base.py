"""Theory-based mappings (6.2): a person's perceived hand position, then a similarity.

6.2 proposes mappings built from *why* people err. Both built here have the same shape: a
theory says how the hand's position ``x_h`` is misperceived, ``w = w_κ(x_h)``, with one shape
number κ; the person puts their perceived hand where they see the target, so the robot's
position is a similarity of the perceived one, ``x_r = s T(θ) w_κ(x_h) + γ``. For a fixed κ
the similarity is Schönemann's closed form (:mod:`.procrustes`), so the fit is a bounded
one-dimensional search over κ (:func:`scipy.optimize.minimize_scalar`): five parameters.
The search runs on at most :data:`SEARCH_SAMPLES` evenly thinned samples (120 Hz mimicry is
strongly autocorrelated, so thinning costs little precision; cf. the variable similarity's
thinned θ stage, :mod:`.vs_refine`); the similarity at the chosen κ uses every sample.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import Any, TypeVar

import numpy as np
from scipy.optimize import minimize_scalar

from teleoplab.errors import FitError
from teleoplab.mapping._base import MotionMapping
from teleoplab.mapping.procrustes import fit_similarity
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray

P = TypeVar("P", bound=MappingParams)

#: most samples the search over κ evaluates (a 57,600-sample fit is thinned 3x)
SEARCH_SAMPLES = 20_000


class PerceivedSimilarity(MotionMapping[P]):
    """``x_r = s T(θ) w_κ(x_h) + γ``; subclasses give ``w_κ``, its Jacobian and κ's bounds."""

    #: the search interval of the shape number κ
    shape_bounds: tuple[float, float] = (0.0, 1.0)

    def min_samples(self) -> int:
        return 3

    def _fit_params(self, human: FloatArray, robot: FloatArray, **_: Any) -> P:
        context = self._context(human)
        step = max(1, -(-len(human) // SEARCH_SAMPLES))
        h_thin, r_thin = np.ascontiguousarray(human[::step]), np.ascontiguousarray(robot[::step])

        def cost(kappa: float) -> float:
            w = self._shape(kappa, context, h_thin)
            fit = fit_similarity(w, r_thin, allow_reflection=False)
            gap = fit.scale * w @ fit.rotation.T + fit.offset_m - r_thin
            return float((gap**2).sum())

        lo, hi = self.shape_bounds
        best = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                               options={"xatol": 1e-6})  # fmt: skip
        if not best.success:
            raise FitError(f"{self.name}: the shape search did not converge ({best.message})")
        kappa = float(best.x)
        fit = fit_similarity(self._shape(kappa, context, human), robot, allow_reflection=False)
        sim = (fit.scale, fit.theta_rad, float(fit.offset_m[0]), float(fit.offset_m[1]))
        return self._make_params(kappa, sim, context)

    def _context(self, human: FloatArray) -> dict[str, float]:
        """Numbers the shape needs that are taken from the data, not fitted (default none)."""
        return {}

    @abstractmethod
    def _shape(self, kappa: float, context: dict[str, float], xy: FloatArray) -> FloatArray:
        """The perceived positions ``w_κ(xy)``, ``(n, 2) -> (n, 2)``."""

    @abstractmethod
    def _shape_jacobian(
        self, kappa: float, context: dict[str, float], xy: FloatArray
    ) -> FloatArray:
        """``dw/dx_h``, ``(n, 2) -> (n, 2, 2)``."""

    @abstractmethod
    def _make_params(
        self, kappa: float, sim: tuple[float, float, float, float], context: dict[str, float]
    ) -> P: ...

    @abstractmethod
    def _unpack(self, p: P) -> tuple[float, tuple[float, float, float, float], dict[str, float]]:
        """(κ, (s, θ, γx, γy), context) of a parameter record."""

    def _transform_array(self, p: P, xy: FloatArray) -> FloatArray:
        kappa, (s, theta, gx, gy), context = self._unpack(p)
        w = self._shape(kappa, context, xy)
        c, sn = s * math.cos(theta), s * math.sin(theta)
        out = np.empty_like(w)
        out[:, 0] = c * w[:, 0] - sn * w[:, 1] + gx
        out[:, 1] = sn * w[:, 0] + c * w[:, 1] + gy
        return out

    def _point(self, p: P, x: float, y: float) -> tuple[float, float]:
        out = self._transform_array(p, np.array([[x, y]]))
        return float(out[0, 0]), float(out[0, 1])

    def _jacobian_array(self, p: P, xy: FloatArray) -> FloatArray:
        kappa, (s, theta, _gx, _gy), context = self._unpack(p)
        c, sn = math.cos(theta), math.sin(theta)
        sT = s * np.array([[c, -sn], [sn, c]])
        out: FloatArray = sT @ self._shape_jacobian(kappa, context, xy)
        return out


__all__ = ["PerceivedSimilarity"]
