"""The 3-D variable-similarity field (eq. 2.4.6 lifted to 3-D, 6.2) and its derivatives.

``p`` is the 28-vector of :class:`~teleoplab.mapping.params.VariableSimilarity3DParams`: the
scale plane ``s``, the three planes of the rotation vector ``r`` and the three of the offset
``γ``, each as (x, y, z, constant). With ``φ = (x, y, z, 1)``, ``s = s·φ``, ``r = A φ``,
``γ = Γ φ`` and ``w = R(r) x_h`` the map is ``f = s w + γ``, the planar field of
:mod:`teleoplab.mapping.vs_field` with the rotation angle θ replaced by a rotation vector.

The rotation is applied with Rodrigues' formula written with ``sinc`` (finite and exact at
``r = 0``), and its derivative along ``r`` is ``∂(R x)/∂r = -R [x]× J_r(r) = -[R x]× J_l(r)``
with the right and left Jacobians of SO(3), ``J_l = I + β [r]× + γ [r]×²``,
``β = (1 - cos θ)/θ²``, ``γ = (θ - sin θ)/θ³`` (Gallego & Yezzi 2015, "A compact formula for
the derivative of a 3-D rotation in exponential coordinates"; Barfoot 2017, *State Estimation
for Robotics*, §7.1.3); a test checks it against finite differences. Arrays are ``(3, n)`` and
``(3, 3, n)`` (coordinates first), so every product is elementwise over contiguous rows:
stacks of 3x3 ``matmul`` were ten times slower.
"""

from __future__ import annotations

import numpy as np

from teleoplab.validation import FloatArray

N_PARAMS = 28


def planes(p: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(s (4,), A (3, 4), Γ (3, 4))`` from the 28-vector."""
    return p[0:4], p[4:16].reshape(3, 4), p[16:28].reshape(3, 4)


def rotate(r: FloatArray, x: FloatArray, half: tuple[FloatArray, ...] | None = None) -> FloatArray:
    """``R(r_i) x_i`` for rotation vectors and points, both ``(3, n)`` (rows x, y, z):
    ``x cos θ + (r × x) α + r (r·x) β`` (Rodrigues; ``half``: :func:`half_angle` of ``r`` if
    already known)."""
    _theta2, alpha, beta, cos = half_angle(r) if half is None else half
    rdotx = r[0] * x[0] + r[1] * x[1] + r[2] * x[2]
    rdotx *= beta
    out = _cross(r, x)
    out *= alpha
    out += x * cos
    out += r * rdotx
    return out


def half_angle(r: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """θ², ``α = sin θ/θ``, ``β = (1 - cos θ)/θ²`` and ``cos θ`` from the half angle, with
    two transcendental calls and no cancellation near θ = 0:
    ``h = sin(θ/2)/(θ/2)``, ``β = h²/2``, ``α = h cos(θ/2)``, ``cos θ = 1 - θ² β``."""
    theta2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    half = 0.5 * np.sqrt(theta2)
    tiny = half < 1e-8
    h = np.sin(half)
    safe = np.where(tiny, 1.0, half)
    h /= safe
    h[tiny] = 1.0
    beta = 0.5 * h * h
    alpha = h * np.cos(half)
    return theta2, alpha, beta, 1.0 - theta2 * beta


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross product of ``(3, n)`` arrays (``np.cross`` over rows is slower)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def field(p: FloatArray, xyz: FloatArray) -> FloatArray:
    """``f(x_h)`` for ``(n, 3)`` hand positions -> ``(n, 3)`` robot positions."""
    s_plane, A, G = planes(p)
    x = np.ascontiguousarray(xyz.T)
    lin = A[:, :3] @ x
    r = lin + A[:, 3:4]
    s = s_plane[:3] @ x + s_plane[3]
    out = rotate(r, x)
    out *= s
    out += G[:, :3] @ x
    out += G[:, 3:4]
    return out.T


def _coefficients(
    r: FloatArray, half: tuple[FloatArray, ...] | None = None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """θ², ``α = sin θ/θ``, ``β = (1 - cos θ)/θ²`` and ``γ = (θ - sin θ)/θ³`` for ``(3, n)``
    vectors, finite and exact to double precision at θ = 0 (γ by its series below 1e-3, where
    the next term, θ⁴/5040, is below 2e-16)."""
    theta2, alpha, beta, _cos = half_angle(r) if half is None else half
    theta = np.sqrt(theta2)
    small = theta < 1e-3
    t2 = np.where(small, 1.0, theta2)
    gamma = np.where(small, 1 / 6 - theta2 / 120, (1.0 - alpha) / t2)
    return theta2, alpha, beta, gamma


def rotation_matrices(r: FloatArray) -> FloatArray:
    """``R(r)`` for ``(3, n)`` rotation vectors -> ``(3, 3, n)``:
    ``R = (1 - β θ²) I + α [r]× + β r rᵀ`` (Rodrigues, with ``[r]×² = r rᵀ - θ² I``)."""
    theta2, alpha, beta, _gamma = _coefficients(r)
    R = beta * r[:, None, :] * r[None, :, :]
    diag = 1.0 - beta * theta2
    for i in range(3):
        R[i, i] += diag
    _add_skew(R, alpha * r)
    return R


def _add_skew(M: FloatArray, v: FloatArray) -> None:
    """``M += [v]×`` for ``(3, 3, n)`` ``M`` and ``(3, n)`` ``v``."""
    M[0, 1] -= v[2]
    M[0, 2] += v[1]
    M[1, 0] += v[2]
    M[1, 2] -= v[0]
    M[2, 0] -= v[1]
    M[2, 1] += v[0]


def d_rotate(
    r: FloatArray,
    x: FloatArray,
    w: FloatArray | None = None,
    half: tuple[FloatArray, ...] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """``(w, D)``: ``w = R(r) x`` ``(3, n)`` and ``D = ∂w/∂r`` ``(3, 3, n)`` (row: coordinate
    of w, column: component of r), for ``(3, n)`` rotation vectors and points.

    ``D = -R [x]× J_r = -[w]× J_l`` with the left Jacobian ``J_l = (1 - γ θ²) I + β [r]× +
    γ r rᵀ``; expanding ``[w]×[r]× = r wᵀ - (w·r) I`` gives
    ``D = -(1 - γ θ²) [w]× - β (r wᵀ - (w·r) I) - γ (w × r) rᵀ``, all elementwise. ``w``
    and ``half``: the rotated points and :func:`half_angle` of ``r``, if already known.
    """
    half = half_angle(r) if half is None else half
    theta2, _alpha, beta, gamma = _coefficients(r, half)
    w = rotate(r, x, half) if w is None else w
    wr = w[0] * r[0] + w[1] * r[1] + w[2] * r[2]
    D = -beta * r[:, None, :] * w[None, :, :]
    D -= (gamma * _cross(w, r))[:, None, :] * r[None, :, :]
    for i in range(3):
        D[i, i] += beta * wr
    _add_skew(D, -(1.0 - gamma * theta2) * w)
    return w, D


def jacobian_xyz(p: FloatArray, xyz: FloatArray) -> FloatArray:
    """``df/dx_h`` -> ``(n, 3, 3)``: ``w ∇sᵀ + s (R + ∂(R x)/∂r A₃) + Γ₃``."""
    s_plane, A, G = planes(p)
    x = np.ascontiguousarray(xyz.T)
    r = A[:, :3] @ x + A[:, 3:4]
    s = s_plane[:3] @ x + s_plane[3]
    w, D = d_rotate(r, x)
    J = rotation_matrices(r)
    for i in range(3):  # (D A₃)_ik = Σ_j D_ij A_jk, row by row on contiguous arrays
        for k in range(3):
            J[i, k] += D[i, 0] * A[0, k] + D[i, 1] * A[1, k] + D[i, 2] * A[2, k]
    J *= s
    J += w[:, None, :] * s_plane[None, :3, None]
    J += G[:, :3, None]
    return np.moveaxis(J, 2, 0)


__all__ = [
    "N_PARAMS",
    "d_rotate",
    "field",
    "half_angle",
    "jacobian_xyz",
    "planes",
    "rotate",
    "rotation_matrices",
]
