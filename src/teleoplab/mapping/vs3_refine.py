"""Refining the 3-D variable similarity: nonlinear least squares of all its numbers (2.4.4).

The same method as in the plane (:mod:`teleoplab.mapping.vs_refine`, whose dimension-free
driver :func:`~teleoplab.mapping.vs_refine.refine_projected` runs it): for a fixed rotation
field the model is linear in s and γ, which are projected out (variable projection, Golub &
Pereyra 1973, with Kaufman's Jacobian), so Levenberg–Marquardt searches only the rotation
vector's planes. Because rotations keep lengths (``|w| = |x|``) the normal matrix needs only
four weighted Gram matrices of the features, and ``w · ∂w/∂r = 0`` zeroes the s rows of
Kaufman's correction, as ``w ⊥ w⊥`` does in the plane.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from teleoplab.mapping import vs3_field
from teleoplab.mapping.vs3_segments import N_FIELDS, Features
from teleoplab.mapping.vs_refine import (
    MIN_THINNED_SAMPLES,
    BoundedNormal,
    Refinement,
    ScaleBound,
    refine_projected,
)
from teleoplab.validation import FloatArray

#: the (j, k) pairs of rotation-vector components with j ≤ k: the blocks of JᵀJ
_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


class LinearGivenRotation3D:
    """For a fixed rotation field ``r = A φ`` the 3-D field is linear in s and γ.

    ``φ`` are the ``q`` :class:`~teleoplab.mapping.vs3_segments.Features`; the linear numbers
    ``c`` are s's plane then γx's, γy's, γz's (``4 q``), the rotation numbers ``t`` are ``A``
    row by row (``3 q``).
    """

    def __init__(
        self,
        human: FloatArray,
        robot: FloatArray,
        features: Features,
        bound: ScaleBound | None = None,
    ) -> None:
        self.bound = bound  # on the scale at the motion's centre (None: unbounded)
        self.phi = np.ascontiguousarray(features.phi(human))  # (q, n)
        self.q = self.phi.shape[0]
        # the q(q+1)/2 distinct products φ_a φ_b: every weighted Gram matrix Σ w φ φᵀ is then
        # one product (weights @ pairsᵀ), with no (q, n) temporary per weight
        self._upper = np.triu_indices(self.q)
        self.pairs = np.ascontiguousarray(self.phi[self._upper[0]] * self.phi[self._upper[1]])
        self.x = np.ascontiguousarray(human.T)  # (3, n): rotations act about the shoulder
        self.robot = np.ascontiguousarray(robot.T)
        self.gram_phi = self.phi @ self.phi.T
        self.gram_r2 = (self.phi * (self.x * self.x).sum(axis=0)) @ self.phi.T
        self.phi_r = self.robot @ self.phi.T  # (3, q)

    def solve(self, t: FloatArray) -> tuple[tuple[FloatArray, ...], BoundedNormal, FloatArray]:
        """((w, r, and r's half-angle terms), normal matrix, the linear numbers) for the
        rotation field ``t``."""
        q = self.q
        r = t.reshape(3, q) @ self.phi
        half = vs3_field.half_angle(r)
        w = vs3_field.rotate(r, self.x, half)
        g = self.grams(w)
        Z = np.zeros((q, q))
        G = np.block(
            [
                [self.gram_r2, g[0], g[1], g[2]],
                [g[0], self.gram_phi, Z, Z],
                [g[1], Z, self.gram_phi, Z],
                [g[2], Z, Z, self.gram_phi],
            ]
        )
        wr = (w * self.robot).sum(axis=0)
        rhs = np.concatenate([self.phi @ wr, self.phi_r.ravel()])
        normal, c = BoundedNormal.least_squares(G, rhs, self.bound)
        return (w, r, *half), normal, c

    def grams(self, weights: FloatArray) -> FloatArray:
        """``Σ_n w_k φ φᵀ`` for each row ``w_k`` of ``(m, n)`` weights -> ``(m, q, q)``."""
        upper = weights @ self.pairs.T
        out = np.empty((len(weights), self.q, self.q))
        out[:, self._upper[0], self._upper[1]] = upper
        out[:, self._upper[1], self._upper[0]] = upper
        return out

    def residuals_from(self, w: tuple[FloatArray, ...], c: FloatArray) -> FloatArray:
        """``(3, n)`` residuals of the linear numbers ``c`` with ``w = R(r) x``."""
        planes = c.reshape(4, self.q) @ self.phi  # s, γx, γy, γz
        out: FloatArray = planes[0] * w[0] + planes[1:] - self.robot
        return out

    def solution(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        w, _G, c = self.solve(t)
        return c, self.residuals_from(w, c)

    def normal_equations(
        self, w: tuple[FloatArray, ...], G: BoundedNormal, c: FloatArray, r: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """``(JᵀJ, Jᵀr)`` of Kaufman's projected Jacobian, from weighted Gram matrices of the
        features: the ``3 n × 3 q`` Jacobian itself is never formed.

        ``J`` has entries ``s D_ij φ_l`` (row: coordinate i of sample n; column: component j
        of r and feature l), so ``JᵀJ`` has blocks ``Σ s² (Σ_i D_ij D_ij') φ φᵀ``; Kaufman's
        projection subtracts ``(BᵀJ)ᵀ G⁻¹ (BᵀJ)``, whose γ_i rows are ``Σ s D_ij φ φᵀ`` and
        whose s rows vanish (``w · ∂w/∂r = 0``); ``Jᵀr`` needs no projection, because the
        residual of the linear optimum is orthogonal to ``B``.
        """
        q, phi = self.q, self.phi
        n = phi.shape[1]
        rotated, rv, *half = w
        s = c[:q] @ phi
        _w, D = vs3_field.d_rotate(rv, self.x, rotated, tuple(half))
        res = r.reshape(3, -1)
        sD = D * s  # (3 out, 3 components of r, n)
        # the 15 weights: Σ_i sD_ij sD_ik (j ≤ k) for JᵀJ, then sD_ij for BᵀJ
        weights = np.empty((15, n))
        for row, (j, k) in enumerate(_PAIRS):
            np.multiply(sD[0, j], sD[0, k], out=weights[row])
            weights[row] += sD[1, j] * sD[1, k]
            weights[row] += sD[2, j] * sD[2, k]
        weights[6:] = sD.reshape(9, n)
        grams = self.grams(weights)
        JtJ = np.empty((3 * q, 3 * q))
        for row, (j, k) in enumerate(_PAIRS):
            JtJ[j * q : (j + 1) * q, k * q : (k + 1) * q] = grams[row]
            JtJ[k * q : (k + 1) * q, j * q : (j + 1) * q] = grams[row].T
        BtJ = np.zeros((4 * q, 3 * q))
        for i in range(3):
            for j in range(3):
                BtJ[(1 + i) * q : (2 + i) * q, j * q : (j + 1) * q] = grams[6 + 3 * i + j]
        JtJ -= BtJ.T @ G.solve(BtJ)
        Jtr = np.concatenate(
            [phi @ (sD[0, j] * res[0] + sD[1, j] * res[1] + sD[2, j] * res[2]) for j in range(3)]
        )
        return JtJ, Jtr

    def rotation_part(self, p: FloatArray) -> FloatArray:
        return p[self.q : 4 * self.q]

    def assemble(self, c: FloatArray, t: FloatArray) -> FloatArray:
        return np.concatenate([c[: self.q], t, c[self.q :]])


def refine3(
    human: FloatArray,
    robot: FloatArray,
    start: FloatArray,
    features: Features,
    *,
    max_step: int = 1,
) -> Refinement:
    """All numbers by nonlinear least squares from the segment fit ``start`` (planes over the
    features, ``7 q``); thinning as in :func:`teleoplab.mapping.vs_refine.refine`. The result's
    ``params`` are the 28 numbers over (x, y, z, 1)."""
    q = features.n
    # the scale at the centre: the s plane's constant over the centred features
    bound = ScaleBound.of(np.eye(4 * q)[q - 1], human, robot)
    lin = LinearGivenRotation3D(human, robot, features, bound)
    step = max_step if len(human) >= MIN_THINNED_SAMPLES * max_step else 1
    thinned = (
        LinearGivenRotation3D(human[::step], robot[::step], features, bound) if step > 1 else None
    )
    result = refine_projected(lin, thinned, np.asarray(start, dtype=np.float64), step)
    xyz = features.to_xyz(result.params.reshape(N_FIELDS, features.n)).ravel()
    return replace(result, params=xyz)


__all__ = ["LinearGivenRotation3D", "refine3"]
