"""Compiled inner step of the JT Cartesian pose law (numba): one tick's joint torques.

:class:`teleoplab.sim.jt_controller.JTCartesianController` calls MuJoCo for the Jacobian
(``mj_jacSite``) and this kernel for the rest: the command filter, the pose error, ``Jᵀ F``,
the posture term through the damped ``J Jᵀ`` (a 6 x 6 Cholesky solve) and the saturation.
As numpy calls the same law costs some thirty small array operations per tick, each dearer
than its handful of numbers. No fast-math. ``cache=True``: compiled once per installation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# gains[]: the law's scalars, in this order
KP_TRANS, KD_TRANS, KP_ROT, KD_ROT, K_POSTURE, DAMPING, FILTER = range(7)


@njit(cache=True)
def _quat_mul(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    aw, ax, ay, az = a[0], a[1], a[2], a[3]
    bw, bx, by, bz = b[0], b[1], b[2], b[3]
    out[0] = aw * bw - ax * bx - ay * by - az * bz
    out[1] = aw * bx + ax * bw + ay * bz - az * by
    out[2] = aw * by - ax * bz + ay * bw + az * bx
    out[3] = aw * bz + ax * by - ay * bx + az * bw


@njit(cache=True)
def slerp_toward(quat_f: np.ndarray, quat_des: np.ndarray, fraction: float) -> None:
    """``quat_f`` moved ``fraction`` of the way to ``quat_des`` along the great circle."""
    conj = np.empty(4)
    conj[0], conj[1], conj[2], conj[3] = quat_f[0], -quat_f[1], -quat_f[2], -quat_f[3]
    d = np.empty(4)
    _quat_mul(conj, quat_des, d)
    if d[0] < 0.0:
        d[:] = -d
    s = math.sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3])
    if s < 1e-15:
        return
    half = fraction * math.atan2(s, d[0])
    e = np.empty(4)
    e[0] = math.cos(half)
    k = math.sin(half) / s
    e[1], e[2], e[3] = d[1] * k, d[2] * k, d[3] * k
    out = np.empty(4)
    _quat_mul(quat_f, e, out)
    n = math.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2 + out[3] ** 2)
    quat_f[:] = out / n


@njit(cache=True)
def quat_to_mat(q: np.ndarray, out: np.ndarray) -> None:
    """Rotation matrix (row-major 3 x 3 in a flat 9) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = 1 - 2 * (y * y + z * z)
    out[1] = 2 * (x * y - w * z)
    out[2] = 2 * (x * z + w * y)
    out[3] = 2 * (x * y + w * z)
    out[4] = 1 - 2 * (x * x + z * z)
    out[5] = 2 * (y * z - w * x)
    out[6] = 2 * (x * z - w * y)
    out[7] = 2 * (y * z + w * x)
    out[8] = 1 - 2 * (x * x + y * y)


@njit(cache=True)
def rotation_error(xmat: np.ndarray, rdes: np.ndarray, out: np.ndarray) -> None:
    """``½ Σ_i d_i × c_i``: ``d_i``, ``c_i`` the columns of the desired and the actual
    rotation (flat row-major 3 x 3); ``sin θ`` times the axis from desired to actual."""
    out[:] = 0.0
    for i in range(3):
        d0, d1, d2 = rdes[i], rdes[3 + i], rdes[6 + i]
        c0, c1, c2 = xmat[i], xmat[3 + i], xmat[6 + i]
        out[0] += 0.5 * (d1 * c2 - d2 * c1)
        out[1] += 0.5 * (d2 * c0 - d0 * c2)
        out[2] += 0.5 * (d0 * c1 - d1 * c0)


@njit(cache=True)
def jt_step(
    jac: np.ndarray,  # (6, nv): mj_jacSite's translational then rotational rows
    qpos: np.ndarray,
    qvel: np.ndarray,
    qadr: int,
    dadr: int,
    xpos: np.ndarray,  # (3,) the tool site
    xmat: np.ndarray,  # (9,) its rotation, row-major
    pos_des: np.ndarray,
    quat_des: np.ndarray,
    pos_f: np.ndarray,
    quat_f: np.ndarray,
    q_posture: np.ndarray,
    continuous: np.ndarray,
    gains: np.ndarray,
    ff: np.ndarray,
    saturation: np.ndarray,
    tau: np.ndarray,  # (7,) out
) -> float:
    """One tick of the JT law (see :mod:`teleoplab.sim.jt_controller`); writes ``tau`` [N m]
    after saturation, updates the filtered target, returns the largest ``|τ_i| / sat_i``
    before saturation (> 1: saturated)."""
    c = gains[FILTER]
    for i in range(3):
        pos_f[i] += c * (pos_des[i] - pos_f[i])
    slerp_toward(quat_f, quat_des, c)
    rdes = np.empty(9)
    quat_to_mat(quat_f, rdes)
    err = np.empty(6)
    for i in range(3):
        err[i] = xpos[i] - pos_f[i]
    rot = np.empty(3)
    rotation_error(xmat, rdes, rot)
    err[3:] = rot
    force = np.empty(6)
    for r in range(6):
        xdot = 0.0
        for j in range(7):
            xdot += jac[r, dadr + j] * qvel[dadr + j]
        kp = gains[KP_TRANS] if r < 3 else gains[KP_ROT]
        kd = gains[KD_TRANS] if r < 3 else gains[KD_ROT]
        force[r] = -kp * err[r] - kd * xdot
    for j in range(7):
        t = 0.0
        for r in range(6):
            t += jac[r, dadr + j] * force[r]
        tau[j] = t
    k = gains[K_POSTURE]
    if k > 0.0:
        _add_posture(jac, qpos, qadr, dadr, q_posture, continuous, k, gains[DAMPING], ff, tau)
    peak = 0.0
    for j in range(7):
        peak = max(peak, abs(tau[j]) / saturation[j])
    if peak > 1.0:
        for j in range(7):
            tau[j] /= peak
    return peak


@njit(cache=True)
def _add_posture(
    jac: np.ndarray,
    qpos: np.ndarray,
    qadr: int,
    dadr: int,
    q_posture: np.ndarray,
    continuous: np.ndarray,
    k: float,
    damping: float,
    ff: np.ndarray,
    tau: np.ndarray,
) -> None:
    """``tau += f ∘ (e − Jᵀ (J Jᵀ + λ I)⁻¹ J e)``, ``e = k (q_posture − q)`` (wrapped for the
    continuous joints): the posture torque in the Jacobian's (damped) null space."""
    e = np.empty(7)
    for j in range(7):
        v = q_posture[j] - qpos[qadr + j]
        if continuous[j]:
            v = (v + math.pi) % (2 * math.pi) - math.pi
        e[j] = k * v
    a = np.empty((6, 6))
    b = np.empty(6)
    for r in range(6):
        s = 0.0
        for j in range(7):
            s += jac[r, dadr + j] * e[j]
        b[r] = s
        for c in range(r + 1):
            s = 0.0
            for j in range(7):
                s += jac[r, dadr + j] * jac[c, dadr + j]
            a[r, c] = s
        a[r, r] += damping
    # Cholesky a = L Lᵀ in place (lower triangle), then L Lᵀ y = b
    for r in range(6):
        for c in range(r + 1):
            s = a[r, c]
            for m in range(c):
                s -= a[r, m] * a[c, m]
            a[r, c] = math.sqrt(s) if r == c else s / a[c, c]
    for r in range(6):
        s = b[r]
        for m in range(r):
            s -= a[r, m] * b[m]
        b[r] = s / a[r, r]
    for r in range(5, -1, -1):
        s = b[r]
        for m in range(r + 1, 6):
            s -= a[m, r] * b[m]
        b[r] = s / a[r, r]
    for j in range(7):
        s = 0.0
        for r in range(6):
            s += jac[r, dadr + j] * b[r]
        tau[j] += ff[j] * (e[j] - s)


__all__ = ["jt_step", "quat_to_mat", "rotation_error", "slerp_toward"]
