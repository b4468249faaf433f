"""The 3-D variable-similarity field (eq. 2.4.6 lifted to 3-D, 6.2) and its derivatives.

``p`` is the 28-vector of :class:`~teleoplab.mapping.params.VariableSimilarity3DParams`: the
scale plane ``s``, the three planes of the rotation vector ``r`` and the three of the offset
``γ``, each as (x, y, z, constant). With ``φ = (x, y, z, 1)``, ``s = s·φ``, ``r = A φ``,
``γ = Γ φ`` and ``w = R(r) x_h`` the map is ``f = s w + γ``, the planar field of
:mod:`teleoplab.mapping.vs_field` with the rotation angle θ replaced by a rotation vector.

The rotation is applied with Rodrigues' formula written with ``sinc`` (finite and exact at
``r = 0``), and its derivative along ``r`` is ``∂(R x)/∂r = -R [x]× J_r(r)`` with the right
Jacobian of SO(3), ``J_r = I - a [r]× + b [r]×²``, ``a = (1 - cos θ)/θ²``,
``b = (θ - sin θ)/θ³`` (Gallego & Yezzi 2015, "A compact formula for the derivative of a 3-D
rotation in exponential coordinates", eq. 8 and its right-Jacobian form); a test checks it
against finite differences.
"""

from __future__ import annotations

import numpy as np

from teleoplab.validation import FloatArray

N_PARAMS = 28


def planes(p: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(s (4,), A (3, 4), Γ (3, 4))`` from the 28-vector."""
    return p[0:4], p[4:16].reshape(3, 4), p[16:28].reshape(3, 4)


def rotate(r: FloatArray, x: FloatArray) -> FloatArray:
    """``R(r_i) x_i`` for rotation vectors and points, both ``(3, n)`` (rows x, y, z)."""
    theta = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    sin_over = np.sinc(theta / np.pi)  # sin θ / θ
    half = np.sinc(theta / (2 * np.pi))
    one_minus_cos_over2 = 0.5 * half * half  # (1 - cos θ) / θ²
    cos = np.cos(theta)
    rx = _cross(r, x)
    rdotx = r[0] * x[0] + r[1] * x[1] + r[2] * x[2]
    out: FloatArray = x * cos + rx * sin_over + r * (rdotx * one_minus_cos_over2)
    return out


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


def skew(v: FloatArray) -> FloatArray:
    """``[v]×`` for ``(n, 3)`` vectors -> ``(n, 3, 3)``."""
    K = np.zeros((len(v), 3, 3))
    K[:, 0, 1], K[:, 0, 2] = -v[:, 2], v[:, 1]
    K[:, 1, 0], K[:, 1, 2] = v[:, 2], -v[:, 0]
    K[:, 2, 0], K[:, 2, 1] = -v[:, 1], v[:, 0]
    return K


def rotation_matrices(r: FloatArray) -> FloatArray:
    """``R(r)`` for ``(n, 3)`` rotation vectors -> ``(n, 3, 3)`` (Rodrigues, as :func:`rotate`)."""
    theta = np.linalg.norm(r, axis=1)
    K = skew(r)
    a = np.sinc(theta / np.pi)[:, None, None]
    half = np.sinc(theta / (2 * np.pi))
    b = (0.5 * half * half)[:, None, None]
    R: FloatArray = np.eye(3) + a * K + b * (K @ K)
    return R


def d_rotate(r: FloatArray, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(R(r) x, ∂(R(r) x)/∂r)`` for ``(n, 3)`` rotation vectors and points ->
    ``(n, 3)`` and ``(n, 3, 3)`` (row: output coordinate, column: component of r)."""
    theta = np.linalg.norm(r, axis=1)
    small = theta < 1e-4
    t = np.where(small, 1.0, theta)
    half = np.sinc(theta / (2 * np.pi))
    a = 0.5 * half * half  # (1 - cos θ)/θ²
    b = np.where(small, 1 / 6 - theta**2 / 120, (t - np.sin(t)) / t**3)  # (θ - sin θ)/θ³
    K = skew(r)
    R = rotation_matrices(r)
    Jr = np.eye(3) - a[:, None, None] * K + b[:, None, None] * (K @ K)
    D = -(R @ skew(x)) @ Jr
    w = np.einsum("nij,nj->ni", R, x)
    return w, D


def jacobian_xyz(p: FloatArray, xyz: FloatArray) -> FloatArray:
    """``df/dx_h`` -> ``(n, 3, 3)``: ``w ∇sᵀ + s (R + ∂(R x)/∂r A₃) + Γ₃``."""
    s_plane, A, G = planes(p)
    r = xyz @ A[:, :3].T + A[:, 3]
    s = xyz @ s_plane[:3] + s_plane[3]
    w, D = d_rotate(r, xyz)
    R = rotation_matrices(r)
    J = w[:, :, None] * s_plane[None, None, :3]
    J += s[:, None, None] * (R + D @ A[:, :3])
    J += G[:, :3]
    return J


__all__ = ["N_PARAMS", "d_rotate", "field", "jacobian_xyz", "planes", "rotate", "skew"]
