"""The human arm as a planar two-link chain, for the inertia-anisotropy mapping (6.2).

Segment proportions and inertias are Winter's anthropometric table (D. A. Winter,
*Biomechanics and Motor Control of Human Movement*, 4th ed., 2009, Table 4.1): upper arm
0.186 H long, mass 0.028 M, centre of mass 0.436 of its length from the shoulder, radius of
gyration 0.322 of its length; forearm 0.146 H, hand 0.108 H; forearm and hand together 0.022 M,
centre of mass 0.682 of the forearm's length from the elbow, radius of gyration 0.468 of it.
The hand point is the middle of the hand, so the "forearm" link runs elbow to mid-hand
(0.146 H + 0.054 H). Body mass and height cancel: only the *shape* of the hand's inertia
ellipse is used (its determinant is normalised to one).

The right arm works with its elbow to the right of the shoulder-to-hand line (``q2 > 0`` in
the shoulder frame: x to the right, y forward).
"""

from __future__ import annotations

import numpy as np

from teleoplab.validation import FloatArray

UPPER_ARM_H = 0.186
FOREARM_H = 0.146
HAND_H = 0.108
UPPER_ARM_MASS = 0.028
FOREARM_HAND_MASS = 0.022
UPPER_ARM_COM = 0.436  # of the upper arm's length, from the shoulder
UPPER_ARM_GYRATION = 0.322  # about the centre of mass, of the upper arm's length
FOREARM_HAND_COM = 0.682  # of the forearm's length, from the elbow
FOREARM_HAND_GYRATION = 0.468  # about the centre of mass, of the forearm's length


def link_lengths_m(arm_length_m: float) -> tuple[float, float]:
    """Shoulder-elbow and elbow-mid-hand lengths [m] of an arm ``arm_length_m`` long."""
    forearm = FOREARM_H + HAND_H / 2
    total = UPPER_ARM_H + forearm
    return arm_length_m * UPPER_ARM_H / total, arm_length_m * forearm / total


def hand_inertia_shape(xy_m: FloatArray, arm_length_m: float) -> FloatArray:
    """The hand's effective mass matrix ``Λ = J⁻ᵀ M J⁻¹`` (Hogan 1985) at each hand position,
    scaled to determinant one: ``(n, 2) -> (n, 2, 2)``. Positions out of reach are pulled in."""
    l1, l2 = link_lengths_m(arm_length_m)
    forearm = FOREARM_H * l2 / (FOREARM_H + HAND_H / 2)
    m1, m2 = UPPER_ARM_MASS, FOREARM_HAND_MASS
    r1, r2 = UPPER_ARM_COM * l1, FOREARM_HAND_COM * forearm
    i1 = m1 * (UPPER_ARM_GYRATION * l1) ** 2 + m1 * r1**2  # about the shoulder
    i2 = m2 * (FOREARM_HAND_GYRATION * forearm) ** 2 + m2 * r2**2  # about the elbow
    rho = np.clip(np.hypot(xy_m[:, 0], xy_m[:, 1]), abs(l1 - l2) + 1e-3, (l1 + l2) * 0.995)
    c2 = np.clip((rho**2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    q2 = np.arccos(c2)
    q1 = np.arctan2(xy_m[:, 1], xy_m[:, 0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * c2)
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    J = np.empty((len(xy_m), 2, 2))
    J[:, 0, 0], J[:, 0, 1] = -l1 * s1 - l2 * s12, -l2 * s12
    J[:, 1, 0], J[:, 1, 1] = l1 * c1 + l2 * c12, l2 * c12
    M = np.empty_like(J)  # joint-space inertia of the two-link arm (Hollerbach & Flash 1982)
    M[:, 0, 0] = i1 + i2 + m2 * l1**2 + 2 * m2 * l1 * r2 * c2
    M[:, 0, 1] = M[:, 1, 0] = i2 + m2 * l1 * r2 * c2
    M[:, 1, 1] = i2
    Jinv = np.linalg.inv(J)
    lam = np.swapaxes(Jinv, 1, 2) @ M @ Jinv
    det = lam[:, 0, 0] * lam[:, 1, 1] - lam[:, 0, 1] * lam[:, 1, 0]
    shape: FloatArray = lam / np.sqrt(det)[:, None, None]
    return shape


def symmetric_power(A: FloatArray, g: float) -> FloatArray:
    """``A^g`` of symmetric positive-definite 2x2 matrices ``(n, 2, 2)``, by eigendecomposition."""
    w, V = np.linalg.eigh(A)
    out: FloatArray = (V * w[:, None, :] ** g) @ np.swapaxes(V, 1, 2)
    return out


__all__ = ["hand_inertia_shape", "link_lengths_m", "symmetric_power"]
