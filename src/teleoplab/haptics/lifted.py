"""Block ("lifted") state-space update: n samples of a linear filter in one matrix product.

A single-input filter ``s[k+1] = A s[k] + B u[k]``, ``y[k] = C s[k] + D u[k]`` advanced over a
block of ``n`` inputs is ``[y[0..n-1]; s[n]] = M_n [s[0]; u[0..n-1]]`` with a fixed matrix
``M_n``. At the 1 kHz tick (three 3 kHz samples) this costs one small matrix product, about a
tenth of a ``scipy.signal.sosfilt`` call, whose per-call overhead dominates for three samples.
Written by hand because scipy has no block-update filter object; the designs still come from
``scipy.signal`` and tests check the outputs equal ``sosfilt``'s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import signal

FloatArray = NDArray[np.float64]
MAX_BLOCK = 48


class LiftedStateSpace:
    """Streaming single-input, multi-output linear filter with carried state."""

    def __init__(self, A: FloatArray, B: FloatArray, C: FloatArray, D: FloatArray) -> None:
        self.A = np.atleast_2d(np.asarray(A, dtype=np.float64))
        self.B = np.asarray(B, dtype=np.float64).reshape(-1)
        self.C = np.atleast_2d(np.asarray(C, dtype=np.float64))
        self.D = np.asarray(D, dtype=np.float64).reshape(-1)
        self.n_states, self.n_outputs = self.A.shape[0], self.C.shape[0]
        self._blocks: dict[int, FloatArray] = {}
        self._inputs: dict[int, FloatArray] = {}
        self.reset()

    def reset(self) -> None:
        self.state = np.zeros(self.n_states)

    def block_matrix(self, n: int) -> FloatArray:
        """``M_n``, which maps ``[state; n inputs]`` to ``[n outputs (row-major); state]``."""
        return self._block(n)

    def _block(self, n: int) -> FloatArray:
        if n not in self._blocks:
            ns, ny = self.n_states, self.n_outputs
            powers = [np.eye(ns)]
            for _ in range(n):
                powers.append(self.A @ powers[-1])
            m = np.zeros((n * ny + ns, ns + n))
            for k in range(n):
                rows = slice(k * ny, (k + 1) * ny)
                m[rows, :ns] = self.C @ powers[k]
                m[rows, ns + k] = self.D
                for j in range(k):
                    m[rows, ns + j] = self.C @ powers[k - 1 - j] @ self.B
            m[n * ny :, :ns] = powers[n]
            for j in range(n):
                m[n * ny :, ns + j] = powers[n - 1 - j] @ self.B
            self._blocks[n] = m
        return self._blocks[n]

    def process(self, u: FloatArray) -> FloatArray:
        """Advance by ``len(u)`` samples; return outputs of shape ``(len(u), n_outputs)``."""
        n = len(u)
        if n > MAX_BLOCK:  # long inputs go in fixed chunks: the block matrix grows as n²
            return np.concatenate(
                [self.process(u[i : i + MAX_BLOCK]) for i in range(0, n, MAX_BLOCK)]
            )
        block = self._blocks.get(n)
        if block is None:
            block = self._block(n)
        ns = self.n_states
        buf = self._inputs.get(n)
        if buf is None:  # [state; inputs], reused: no concatenation per 1 kHz call
            buf = self._inputs[n] = np.empty(ns + n)
        buf[:ns] = self.state
        buf[ns:] = u
        out = block @ buf
        self.state = out[n * self.n_outputs :]
        return out[: n * self.n_outputs].reshape(n, self.n_outputs)


def sos_state_space(sos: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """State-space of a cascade of second-order sections (each section's own realisation in
    series, which stays well conditioned where one high-order ``tf2ss`` would not)."""
    A = np.zeros((0, 0))
    B, C, D = np.zeros(0), np.zeros((1, 0)), np.ones(1)
    for section in np.atleast_2d(sos):
        a_s, b_s, c_s, d_s = signal.tf2ss(section[:3], section[3:])
        A, B, C, D = _series(A, B, C, D, a_s, b_s[:, 0], c_s, d_s[:, 0])
    return A, B, C, D


def _series(
    A1: FloatArray,
    B1: FloatArray,
    C1: FloatArray,
    D1: FloatArray,
    A2: FloatArray,
    B2: FloatArray,
    C2: FloatArray,
    D2: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """System 1 then system 2 (single input, single output each)."""
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.zeros((n1 + n2, n1 + n2))
    A[:n1, :n1] = A1
    A[n1:, :n1] = np.outer(B2, C1[0])
    A[n1:, n1:] = A2
    B = np.concatenate((B1, B2 * D1[0]))
    C = np.concatenate((D2[0] * C1[0], C2[0]))[None, :]
    return A, B, C, D1 * D2


__all__ = ["LiftedStateSpace", "sos_state_space"]
