"""Refining the variable similarity: nonlinear least squares of all twelve parameters (2.4.4).

Started from the segment-plane fit (:mod:`teleoplab.mapping.vs_segments`), it minimises
``Σ |f(x_h) - x_r|²`` over all samples with :func:`scipy.optimize.least_squares`
(Levenberg–Marquardt), which removes the segment fit's bias.

The driver (:func:`refine_projected`: thinning, variable projection, MINPACK's equivalent
problem) does not depend on the dimension: it is handed a :class:`LinearGivenRotation`, the
planar one here (the θ plane, three numbers) or the 3-D one of
:mod:`teleoplab.mapping.vs3_refine` (the rotation-vector planes, twelve numbers).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
from scipy.optimize import least_squares

from teleoplab.errors import FitError
from teleoplab.mapping import vs_field
from teleoplab.validation import FloatArray


@dataclass(frozen=True)
class Refinement:
    params: FloatArray
    rms_m: float  # root-mean-square distance between the refined field and the robot
    evaluations: int
    converged: bool
    step: int = 1  # the θ plane was fitted on every step-th sample (1: on all of them)
    inflation: float = 1.0  # variance inflation that thinning was estimated to cost
    rejected: str = ""  # why the fit kept the segment-plane start instead ("": it did not)
    scale_at_bound: bool = False  # the scale at the motion's centre ended on its bound


MAX_SCALE_PER_GAIN = 10.0  # |s(x̄)| ≤ 10 · gain: see ScaleBound


@dataclass(frozen=True)
class ScaleBound:
    """``|dᵀc| ≤ limit`` on the linear numbers ``c``: ``dᵀc`` is the scale at the centre of
    the human's motion, ``limit`` :data:`MAX_SCALE_PER_GAIN` times the gain (the ratio of the
    robot's to the human's motion spread): ``|s(x̄)| ≤ 10 · gain``.

    Why a bound: eq. 2.4.6 reaches one family of maps only at infinity (docs/mapping.md,
    "The limit at infinity"): with ``s(x̄) → ±∞``, rotation slopes ``κ / s(x̄) → 0`` and
    offset slopes ``G' - s(x̄) T(c_θ)``, the field tends to ``G' x + T(c_θ)(ℓ_s + κ J) x + γ``
    (J the quarter turn), a multiplier affine in position with no curvature, which finite
    numbers never reach. Data that want it put the least-squares infimum at infinity, and
    Levenberg-Marquardt walks out. The scale of a similarity is its gain, robot over human
    displacement; where the fit is determined it is near the data's gain (1-2 in the
    study), so ten times it leaves an order of magnitude for a varying field, while on the
    bound the family is within the curvature term ``|μ (i ℓ_s κ - κ²/2) z|`` of the limiting
    map at ``μ = 1 / (10 · gain)``, before the other numbers absorb part of it: the bounded
    family approximates what the limit offers (at κ = 2 /m and 2 mm noise: 2.89 mm RMS
    against 2.81 mm where the unbounded walk stopped, s = 146, and 66 mm for the segment fit
    the guard fell back to; tests/mapping/test_recovery.py).
    """

    d: FloatArray
    limit: float

    @staticmethod
    def gain(human: FloatArray, robot: FloatArray) -> float:
        """The ratio of the robot's to the human's motion spread (RMS about their means)."""
        spread = [float(np.sum(np.var(a, axis=0))) for a in (robot, human)]
        return float(np.sqrt(spread[0] / spread[1])) if spread[1] > 0 else 1.0

    def holds(self, c: FloatArray) -> bool:
        """Whether the linear numbers ``c`` sit on the bound (to rounding)."""
        return abs(float(self.d @ c)) >= self.limit * (1.0 - 1e-9)

    @classmethod
    def of(cls, d: FloatArray, human: FloatArray, robot: FloatArray) -> ScaleBound:
        return cls(np.asarray(d, dtype=np.float64), MAX_SCALE_PER_GAIN * cls.gain(human, robot))


class BoundedNormal:
    """The normal matrix ``G = BᵀB`` of the linear numbers, with the scale bound when it is
    active (then ``dᵀc`` is held at ``±limit``: a convex problem whose minimiser lies on
    the bound whenever the unconstrained one is beyond it).

    :meth:`solve` applies the matrix that projects onto the design's span *within* the
    constraint (``M = G⁻¹ − G⁻¹ddᵀG⁻¹/(dᵀG⁻¹d)``, computed through the KKT system, which
    stays regular when ``G`` is near-singular along the walk): Kaufman's Jacobian with the
    bound active is ``(I − B M Bᵀ) ∂B c``, and ``Jᵀr`` still needs no projection because the
    constrained residual's ``Bᵀr = −λ d`` and ``M d = 0``.
    """

    def __init__(self, G: FloatArray, d: FloatArray | None = None) -> None:
        self.G = G
        self.d = d  # the held direction, or None when the bound is inactive
        if d is not None:
            m = len(d)
            self.kkt = np.zeros((m + 1, m + 1))
            self.kkt[:m, :m] = G
            self.kkt[:m, m] = d
            self.kkt[m, :m] = d

    @property
    def active(self) -> bool:
        return self.d is not None

    def solve(self, X: FloatArray) -> FloatArray:
        if self.d is None:
            return np.asarray(np.linalg.solve(self.G, X), dtype=np.float64)
        pad = np.zeros((1, *X.shape[1:])) if X.ndim > 1 else np.zeros(1)
        out = np.linalg.solve(self.kkt, np.concatenate([X, pad]))[: len(self.d)]
        return np.asarray(out, dtype=np.float64)

    @classmethod
    def least_squares(
        cls, G: FloatArray, rhs: FloatArray, bound: ScaleBound | None
    ) -> tuple[BoundedNormal, FloatArray]:
        """The linear numbers minimising ``|Bc − y|²`` (``G = BᵀB``, ``rhs = Bᵀy``) subject
        to ``|dᵀc| ≤ limit``."""
        try:
            c: FloatArray = np.asarray(np.linalg.solve(G, rhs), dtype=np.float64)
            beyond = bound is not None and abs(float(bound.d @ c)) > bound.limit
        except np.linalg.LinAlgError:  # exactly singular: only the walk's direction can be
            if bound is None:
                raise
            c, beyond = np.zeros_like(rhs), True
        if not beyond or bound is None:
            return cls(G), c
        held = cls(G, bound.d)
        sign = 1.0 if float(bound.d @ c) >= 0 else -1.0
        m = len(rhs)
        kkt_rhs = np.concatenate([rhs, [sign * bound.limit]])
        return held, np.asarray(np.linalg.solve(held.kkt, kkt_rhs)[:m], dtype=np.float64)


class _LinearGivenRotation:
    """For a fixed θ plane, eq. 2.4.6 is *linear* in the other nine parameters.

    With ``w = T(θ(x)) x`` and ``φ = (x, y, 1)``, ``f = (s·φ) w + (γx·φ, γy·φ)``: a design
    ``B(θ)`` of nine columns. The best nine for a θ plane are a linear least-squares solution,
    so they are eliminated (variable projection, Golub & Pereyra 1973) and Levenberg–Marquardt
    searches only the three θ-plane numbers, with Kaufman's (1975) Jacobian of the projected
    residual. Because rotations keep lengths (``|w| = |x|``), the normal matrix ``BᵀB`` needs
    only three weighted 3×3 Gram matrices, so each step costs a few passes over the samples.
    """

    def __init__(
        self, human: FloatArray, robot: FloatArray, bound: ScaleBound | None = None
    ) -> None:
        self.bound = bound  # on the scale at the motion's centre (None: unbounded)
        self.phi = np.ascontiguousarray(np.vstack([human.T, np.ones(len(human))]))  # (3, n)
        self.x, self.y = self.phi[0], self.phi[1]  # contiguous rows: every pass is strided-free
        self.ru, self.rv = np.ascontiguousarray(robot.T)
        self.gram_phi = self.phi @ self.phi.T
        self.gram_r2 = (self.phi * (self.x**2 + self.y**2)) @ self.phi.T
        self.phi_ru, self.phi_rv = self.phi @ self.ru, self.phi @ self.rv

    def rotate(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        theta = t @ self.phi
        c, sn = np.cos(theta), np.sin(theta, out=theta)
        w1, w2 = c * self.x, sn * self.x
        w1 -= sn * self.y
        w2 += c * self.y
        return w1, w2

    def normal_matrix(self, w1: FloatArray, w2: FloatArray) -> FloatArray:
        g1 = (self.phi * w1) @ self.phi.T
        g2 = (self.phi * w2) @ self.phi.T
        z = np.zeros((3, 3))
        return np.block([[self.gram_r2, g1, g2], [g1, self.gram_phi, z], [g2, z, self.gram_phi]])

    def solve(self, t: FloatArray) -> tuple[tuple[FloatArray, ...], BoundedNormal, FloatArray]:
        """((w1, w2), normal matrix, the nine linear parameters) for the θ plane ``t``."""
        w1, w2 = self.rotate(t)
        G = self.normal_matrix(w1, w2)
        rhs = np.concatenate([self.phi @ (w1 * self.ru + w2 * self.rv), self.phi_ru, self.phi_rv])
        normal, c = BoundedNormal.least_squares(G, rhs, self.bound)
        return (w1, w2), normal, c

    def residuals_from(self, w: tuple[FloatArray, ...], c: FloatArray) -> FloatArray:
        """``(2, n)`` residuals (x row, y row) of the nine parameters ``c`` with ``w = T x``."""
        w1, w2 = w
        s, gx, gy = c.reshape(3, 3) @ self.phi  # the three planes in one product
        out = np.empty((2, len(w1)))
        np.multiply(s, w1, out=out[0])
        np.multiply(s, w2, out=out[1])
        out[0] += gx - self.ru
        out[1] += gy - self.rv
        return out

    def solution(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The best nine linear parameters for the θ plane ``t`` and their ``(2, n)`` residuals."""
        w, _G, c = self.solve(t)
        return c, self.residuals_from(w, c)

    def jacobian_t(self, w: tuple[FloatArray, ...], G: BoundedNormal, c: FloatArray) -> FloatArray:
        """Kaufman's Jacobian of the projected residual, transposed: ``(3, 2n)``."""
        phi = self.phi
        n = phi.shape[1]
        w1, w2 = w
        s = c[:3] @ phi
        # ∂f/∂θ_k = s w⊥ φ_k, then projected off span(B) (Kaufman); w ⊥ w⊥ zeroes the s rows.
        Jt = np.empty((3, 2 * n))  # Jᵀ: one row per θ-plane parameter
        du, dv = Jt[:, :n], Jt[:, n:]
        np.multiply(-(s * w2), phi, out=du)
        np.multiply(s * w1, phi, out=dv)
        k = G.solve(np.vstack([np.zeros((3, 3)), phi @ du.T, phi @ dv.T]))
        ks = k[:3].T @ phi
        du -= w1 * ks
        du -= k[3:6].T @ phi
        dv -= w2 * ks
        dv -= k[6:].T @ phi
        return Jt

    def normal_equations(
        self, w: tuple[FloatArray, ...], G: BoundedNormal, c: FloatArray, r: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """``(JᵀJ, Jᵀr)`` of Kaufman's Jacobian (:meth:`jacobian_t`) and the residual ``r``
        (raveled)."""
        Jt = self.jacobian_t(w, G, c)
        return Jt @ Jt.T, Jt @ r

    @staticmethod
    def rotation_part(p: FloatArray) -> FloatArray:
        """The θ plane of the twelve-vector."""
        return p[3:6]

    @staticmethod
    def assemble(c: FloatArray, t: FloatArray) -> FloatArray:
        """The twelve-vector from the nine linear numbers and the θ plane."""
        return np.concatenate([c[:3], t, c[3:]])


class LinearGivenRotation(Protocol):
    """What :func:`refine_projected` needs of a variable similarity in some dimension: the
    model is linear in all numbers but those of its rotation field ``t``."""

    bound: ScaleBound | None  # on the linear numbers: the scale at the motion's centre

    def solve(self, t: FloatArray) -> tuple[tuple[FloatArray, ...], BoundedNormal, FloatArray]:
        """(rotated points, normal matrix, best linear numbers within the scale bound) for the
        rotation field ``t``."""
        ...

    def residuals_from(self, w: tuple[FloatArray, ...], c: FloatArray) -> FloatArray:
        """``(d, n)`` residuals of the linear numbers ``c`` with the rotated points ``w``."""
        ...

    def solution(self, t: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def normal_equations(
        self, w: tuple[FloatArray, ...], G: BoundedNormal, c: FloatArray, r: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """``(JᵀJ, Jᵀr)`` of Kaufman's projected Jacobian ``J`` (``d n × len(t)``) and the
        raveled residual ``r``."""
        ...

    def rotation_part(self, p: FloatArray) -> FloatArray: ...

    def assemble(self, c: FloatArray, t: FloatArray) -> FloatArray: ...


THINNED_RATE_HZ = 10.0
"""Rate of the samples the nonlinear stage sees first: five times the hand's < 2 Hz motion."""
MAX_INFLATION = 1.02
"""Largest variance inflation of the θ plane that thinning may cost; beyond it, all samples."""
MIN_THINNED_SAMPLES = 1000  # thinned samples at least (100 s at 10 Hz): fewer, and LM may
# settle in another of the small fits' local minima (seen on single recordings, 0.5-5 mm)


def thinning_inflation(residuals: FloatArray, step: int) -> float:
    """How much keeping every ``step``-th sample inflates an estimator's variance.

    For residuals that follow an AR(1) process with per-sample correlation ρ, the variance
    of a sample mean over every ``step``-th of ``n`` samples divided by that over all is
    ``k (1 - ρ)(1 + ρᵏ) / ((1 + ρ)(1 - ρᵏ))`` with ``k = step``: ``k`` for white noise, 1 for
    a slow drift. ρ is read from the correlation at lag ``step`` (``ρ = ρ_k^(1/k)``), the
    time scale thinning acts on (a ρ_k within chance of 0 counts as white noise); the worse of
    the two coordinates is returned.
    ``residuals``: ``(2, n)`` (x then y residuals of the full data).
    """
    if step <= 1:
        return 1.0
    worst = 1.0
    for r in residuals:
        r = r - r.mean()
        power = float(r @ r)
        rho_k = float(r[:-step] @ r[step:]) / power if power > 0 else 0.0
        if rho_k <= 3.0 / np.sqrt(len(r)):  # no correlation beyond chance at the lag: white
            return float(step)
        if rho_k >= 1.0:
            continue
        rho = rho_k ** (1.0 / step)
        worst = max(worst, step * (1 - rho) * (1 + rho_k) / ((1 + rho) * (1 - rho_k)))
    return worst


def refine(
    human: FloatArray, robot: FloatArray, start: FloatArray, *, max_step: int = 1
) -> Refinement:
    """All twelve parameters by nonlinear least squares on all samples, from ``start``.

    :func:`scipy.optimize.least_squares` (Levenberg–Marquardt) on the θ plane with the other
    nine parameters projected out (see :class:`_LinearGivenRotation`); the minimiser is that of
    the full twelve-parameter problem ``min Σ |f(x_h) - x_r|²``.

    ``max_step > 1`` lets the θ plane (three numbers) be found on every ``max_step``-th
    sample first; the nine linear parameters are then solved on all samples. If the residuals
    of that fit are so little correlated that thinning costs more than ``MAX_INFLATION`` in
    variance (:func:`thinning_inflation`: white noise), Levenberg–Marquardt continues on all
    samples from there (a few evaluations), so the result is the full-data optimum. Mimicry
    residuals are dominated by drift (correlation > 0.99 at 0.1 s), where 10 Hz loses < 0.1 %.
    """
    full_start = np.asarray(start, dtype=np.float64)
    centre = np.array([human[:, 0].mean(), human[:, 1].mean()])
    # the scale plane at the centre: (a_s, b_s, c_s) · (x̄, ȳ, 1)
    bound = ScaleBound.of(np.concatenate([centre, [1.0], np.zeros(6)]), human, robot)
    lin = _LinearGivenRotation(human, robot, bound)
    step = max_step if len(human) >= MIN_THINNED_SAMPLES * max_step else 1
    thinned = _LinearGivenRotation(human[::step], robot[::step], bound) if step > 1 else None
    result = refine_projected(lin, thinned, full_start, step)
    params = canonical(result.params, centre)
    return replace(result, params=params)  # canonical() keeps the field, so rms_m still holds


def refine_projected(
    lin: LinearGivenRotation, thinned: LinearGivenRotation | None, start: FloatArray, step: int
) -> Refinement:
    """The dimension-free driver of :func:`refine`: Levenberg–Marquardt on the rotation field
    of ``lin`` (all samples) from ``start``, first on ``thinned`` (every ``step``-th sample)
    when given, continuing on all samples when thinning costs more than ``MAX_INFLATION``."""
    evaluations, inflation = 0, 1.0
    t = lin.rotation_part(start)
    if thinned is not None and step > 1:
        t, evaluations, converged = _fit_theta(thinned, t)
        c, r = lin.solution(t)
        inflation = thinning_inflation(r, step)
    else:
        step = 1
    if step == 1 or inflation > MAX_INFLATION:
        t, more, converged = _fit_theta(lin, t)
        evaluations, step = evaluations + more, 1
        c, r = lin.solution(t)
    return Refinement(
        scale_at_bound=lin.bound is not None and lin.bound.holds(c),
        params=lin.assemble(c, t),
        rms_m=float(np.sqrt(np.sum(r * r) / r.shape[1])),
        evaluations=evaluations,
        converged=converged,
        step=step,
        inflation=inflation,
    )


def _fit_theta(lin: LinearGivenRotation, t0: FloatArray) -> tuple[FloatArray, int, bool]:
    """Levenberg–Marquardt on the rotation field with the linear parameters projected out.

    MINPACK is handed an *equivalent* (k+1)-residual problem for the k rotation numbers:
    ``r̃ = (|r|, 0, ..., 0)`` and a (k+1)×k ``J̃`` with ``J̃ᵀJ̃ = JᵀJ`` and ``J̃ᵀr̃ = Jᵀr``.
    Levenberg–Marquardt only ever uses ``|r|``, ``JᵀJ`` and ``Jᵀr`` (its steps, scaling, trust
    region and stopping tests), so the iterates are those of the (d n)-residual problem,
    without MINPACK's QR of a (d n × k) matrix per step, which took a third of the time on
    large fits.
    """
    cache: dict[bytes, tuple[object, ...]] = {}
    k = len(t0)

    def state(t: FloatArray) -> tuple[object, ...]:
        key = t.tobytes()
        if key not in cache:  # LM asks for the Jacobian where it just evaluated the residual
            cache.clear()
            w, G, c = lin.solve(t)
            cache[key] = (w, G, c, lin.residuals_from(w, c).ravel())
        return cache[key]

    def residuals(t: FloatArray) -> FloatArray:
        r = state(t)[3]
        assert isinstance(r, np.ndarray)
        out = np.zeros(k + 1)
        out[0] = np.sqrt(r @ r)
        return out

    def jac(t: FloatArray) -> FloatArray:
        w, G, c, r = state(t)
        assert isinstance(r, np.ndarray)
        assert isinstance(c, np.ndarray) and isinstance(w, tuple)
        assert isinstance(G, BoundedNormal)
        JtJ, Jtr = lin.normal_equations(w, G, c, r)
        return _equivalent_jacobian(JtJ, Jtr, float(np.sqrt(r @ r)))

    result = least_squares(residuals, np.asarray(t0, dtype=np.float64), jac=jac, method="lm")
    if not np.all(np.isfinite(result.x)):
        raise FitError("variable similarity: the refinement diverged; try method='segments'")
    return result.x, int(result.nfev), bool(result.status > 0)


def _equivalent_jacobian(JtJ: FloatArray, Jtr: FloatArray, r_norm: float) -> FloatArray:
    """(k+1)×k ``J̃`` with ``J̃ᵀJ̃ = JᵀJ`` and ``J̃ᵀ(|r|, 0, ..., 0) = Jᵀr`` (see
    :func:`_fit_theta`).

    First row ``u = Jᵀr/|r|``; the other k any square root of ``JᵀJ - uuᵀ``, which is
    positive semi-definite (it is ``Jᵀ(I - r rᵀ/|r|²)J``).
    """
    u = Jtr / r_norm if r_norm > 0 else np.zeros(len(Jtr))
    vals, vecs = np.linalg.eigh(JtJ - np.outer(u, u))
    W = (vecs * np.sqrt(np.clip(vals, 0.0, None))).T
    return np.vstack([u, W])


def canonical(p: FloatArray, centre_xy_m: FloatArray) -> FloatArray:
    """The same field with s > 0 at ``centre_xy_m`` and ``c_θ`` in (-π, π].

    Two exact symmetries of eq. 2.4.6: ``(-s) T(θ + π) = s T(θ)``, and θ is defined modulo 2π.
    """
    p = p.copy()
    if p[0] * centre_xy_m[0] + p[1] * centre_xy_m[1] + p[2] < 0:
        p[:3] = -p[:3]
        p[5] += np.pi
    p[5] = float(np.angle(np.exp(1j * p[5])))
    return p


def rms_distance_m(p: FloatArray, human: FloatArray, robot: FloatArray) -> float:
    """Root-mean-square distance [m] between the field applied to ``human`` and ``robot``."""
    gap = vs_field.field(p, human) - robot
    return float(np.sqrt((gap**2).sum(axis=1).mean()))


__all__ = [
    "MAX_INFLATION",
    "MAX_SCALE_PER_GAIN",
    "MIN_THINNED_SAMPLES",
    "THINNED_RATE_HZ",
    "BoundedNormal",
    "LinearGivenRotation",
    "Refinement",
    "ScaleBound",
    "canonical",
    "refine",
    "refine_projected",
    "rms_distance_m",
    "thinning_inflation",
]
