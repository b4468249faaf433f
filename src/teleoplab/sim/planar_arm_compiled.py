"""The planar PR2 arm of §3.2.1 as a compiled model: MuJoCo's physics, without MuJoCo.

The same rigid-body model as :mod:`teleoplab.sim.planar_arm` (two hinges about the vertical,
the lumped PR2 URDF inertias of :func:`~teleoplab.sim.pr2_planar_mjcf.lumped_inertial`, joint
damping, the ROS joint PD with the command's rate feed-forward, the URDF effort limits on
their sum) and the same integrator as that model's MJCF (MuJoCo's ``implicitfast`` at 1 ms):

- mass matrix and Coriolis/centrifugal forces of the 2-link arm in closed form (Spong,
  Hutchinson & Vidyasagar, *Robot Modeling and Control*, 2006, §7.4.1, with each centre of
  mass off its link's axis by the URDF's lateral offset);
- actuator force ``kp (q_d − q) − kv q̇ + kd q̇_d`` clamped to the PR2 mechanism's safety
  limits of the step's state (:mod:`teleoplab.sim.pr2_safety`, within ±effort), as the joint's
  ``actuatorfrcrange`` does in the MuJoCo arm, which sets it to them before each step;
- ``(M + h (b + kv)) q̈ = f − b q̇ − c(q, q̇)``, then ``q̇ += h q̈``, ``q += h q̇``: the velocity
  derivative of damping and of each unclamped PD (MuJoCo drops it for a clamped actuator),
  Coriolis left explicit (``implicitfast``).

- past a joint limit, MuJoCo's soft limit constraint with its default ``solref``/``solimp``
  (the arm is commanded up to its limits and the PD overshoots them, in every study subject).

Every number is the one MuJoCo reads from the MJCF
(:func:`~teleoplab.sim.pr2_planar_mjcf.as_written`: a joint limit rounded to 10 digits moves
the soft limit's force enough for ~1e-8 rad/s a step). One
step agrees with ``mj_step`` to rounding (~1e-15 rad/s), limits included; a block of trials'
joint angles agree to rounding (``tests/studies/targeting/test_compiled_physics.py``).

Each step is about 20 ns compiled against ~4.6 µs for ``mj_step`` called from Python, so a
hold of several 1 ms ticks (the virtual clock's coast between 120 Hz samples) is one call.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy.typing import NDArray

from teleoplab.errors import InputError, SimulationError
from teleoplab.sim import pr2_inertia as pr2
from teleoplab.sim.pr2_planar_mjcf import (
    PlanarArmGeometry,
    as_written,
    hand_xy_of,
    lumped_inertial,
)
from teleoplab.sim.pr2_safety import ELBOW_SAFETY, SHOULDER_SAFETY, effort_bounds_compiled

FloatArray = NDArray[np.float64]

# the parameter vector's slots (a float64 array: what the kernels read)
_A1, _A2, _B, _CX, _CY, _B1, _B2, _KP1, _KP2, _KV1, _KV2, _E1, _E2, _H = range(14)
_LO1, _HI1, _LO2, _HI2, _IW1, _IW2 = range(14, 20)
_KPOS1, _KVEL1, _SLO1, _SHI1, _V1 = range(20, 25)  # the safety limits (pr2_safety), shoulder
_KPOS2, _KVEL2, _SLO2, _SHI2, _V2 = range(25, 30)  # elbow

# MuJoCo's default soft-constraint parameters (MuJoCo documentation, "Solver parameters"):
# solref = (timeconst 0.02 s, dampratio 1), solimp = (0.9, 0.95, 0.001, 0.5, power 2)
_SOLREF_TAU_S, _SOLREF_ZETA = 0.02, 1.0
_IMP_D0, _IMP_D1, _IMP_WIDTH, _IMP_MID = 0.9, 0.95, 0.001, 0.5


def arm_parameters(geometry: PlanarArmGeometry, timestep_s: float) -> FloatArray:
    """The compiled model's constants from the same sources as the MJCF (§3.2.1, the PR2 URDF
    and controller gains of :mod:`teleoplab.sim.pr2_inertia`)."""
    up, fore = lumped_inertial(pr2.UPPER_ARM_LINKS), lumped_inertial(pr2.FOREARM_LINKS)
    l1 = as_written(geometry.upper_arm_m)  # the numbers MuJoCo reads from the MJCF
    limits = [as_written(a) for a in (*geometry.shoulder_range_rad, *geometry.elbow_range_rad)]
    a1 = up.izz_kgm2 + up.mass_kg * (up.along_m**2 + up.lateral_m**2)  # link 1 about the joint
    a2 = fore.izz_kgm2 + fore.mass_kg * (fore.along_m**2 + fore.lateral_m**2)  # link 2
    m0 = np.array(  # the mass matrix at zero angles: MuJoCo's invweight0 is its inverse's diagonal
        [[a1 + a2 + fore.mass_kg * (l1 * l1 + 2 * l1 * fore.along_m), a2 + fore.mass_kg * l1
          * fore.along_m], [a2 + fore.mass_kg * l1 * fore.along_m, a2]]
    )  # fmt: skip
    invweight0 = np.diag(np.linalg.inv(m0))
    return np.array(
        [
            a1,
            a2,
            fore.mass_kg * l1 * l1,
            fore.mass_kg * l1 * fore.along_m,
            fore.mass_kg * l1 * fore.lateral_m,
            pr2.SHOULDER_DAMPING_NMS,
            pr2.ELBOW_DAMPING_NMS,
            pr2.SHOULDER_KP,
            pr2.ELBOW_KP,
            pr2.SHOULDER_KD,
            pr2.ELBOW_KD,
            pr2.SHOULDER_EFFORT_NM,
            pr2.ELBOW_EFFORT_NM,
            timestep_s,
            *limits,
            *invweight0,
            *SHOULDER_SAFETY.as_args()[:5],
            *ELBOW_SAFETY.as_args()[:5],
        ]
    )


@njit(cache=True)
def _impedance(r: float) -> float:
    """MuJoCo's constraint impedance ``d(r)`` of the default ``solimp`` at violation ``r``."""
    x = abs(r) / _IMP_WIDTH
    if x >= 1.0:
        return _IMP_D1
    y = x * x / _IMP_MID if x <= _IMP_MID else 1.0 - (1.0 - x) * (1.0 - x) / (1.0 - _IMP_MID)
    return _IMP_D0 + y * (_IMP_D1 - _IMP_D0)


@njit(cache=True)
def _limit(p: np.ndarray, q: float, v: float, acc: float, lo: int, iw: int) -> tuple[float, ...]:
    """One joint's soft limit: (sign, a_ref − a_0, R) of the side it is past, sign 0 within range.

    MuJoCo's soft constraint with the default ``solref`` and ``solimp``: reference
    acceleration ``-b v - k d r`` (``b = 2 / (d_max τ)``, ``k = 1 / (d_max τ ζ)²``, ``r`` the
    violation, ``v`` and ``a_0`` the velocity and unconstrained acceleration along it),
    regulariser ``R = (1 − d) / d · invweight0``."""
    r_lo, r_hi = q - p[lo], p[lo + 1] - q
    if r_lo < 0.0:
        r, sign = r_lo, 1.0
    elif r_hi < 0.0:
        r, sign = r_hi, -1.0
    else:
        return 0.0, 0.0, 1.0
    d = _impedance(r)
    b = 2.0 / (_IMP_D1 * _SOLREF_TAU_S)
    k = 1.0 / (_IMP_D1 * _IMP_D1 * _SOLREF_TAU_S * _SOLREF_TAU_S * _SOLREF_ZETA * _SOLREF_ZETA)
    return sign, -b * (sign * v) - k * d * r - sign * acc, (1.0 - d) / d * p[iw]


@njit(cache=True)
def _step(s: np.ndarray, p: np.ndarray, c0: float, c1: float, r0: float, r1: float) -> None:
    """One ``implicitfast`` step of state ``s`` = (q1, q2, q̇1, q̇2, limit steps, safety
    steps, the joints' PD efforts after the limits) in place."""
    q0, q1, v0, v1 = s[0], s[1], s[2], s[3]
    h = p[_H]
    cos, sin = math.cos(q1), math.sin(q1)
    cross = p[_CX] * cos - p[_CY] * sin  # link 2's centre along link 1, times m2 l1
    hh = p[_CX] * sin + p[_CY] * cos  # -dM12/dq2: the Coriolis coefficient
    m11 = p[_A1] + p[_A2] + p[_B] + 2.0 * cross
    m12 = p[_A2] + cross
    m22 = p[_A2]
    bias0 = -hh * (2.0 * v0 * v1 + v1 * v1)
    bias1 = hh * v0 * v0
    f0 = p[_KP1] * (c0 - q0) - p[_KV1] * v0 + p[_KV1] * r0
    f1 = p[_KP2] * (c1 - q1) - p[_KV2] * v1 + p[_KV2] * r1
    lo0, hi0 = effort_bounds_compiled(
        q0, v0, p[_KPOS1], p[_KVEL1], p[_SLO1], p[_SHI1], p[_V1], p[_E1]
    )
    lo1, hi1 = effort_bounds_compiled(
        q1, v1, p[_KPOS2], p[_KVEL2], p[_SLO2], p[_SHI2], p[_V2], p[_E2]
    )
    if (
        (f0 > hi0 and hi0 < p[_E1])
        or (f0 < lo0 and lo0 > -p[_E1])
        or ((f1 > hi1 and hi1 < p[_E2]) or (f1 < lo1 and lo1 > -p[_E2]))
    ):
        s[5] += 1.0  # a safety limit below the effort limit held the PD back
    d0, d1 = p[_B1], p[_B2]
    if lo0 < f0 < hi0:
        d0 += p[_KV1]
    if lo1 < f1 < hi1:
        d1 += p[_KV2]
    f0 = min(max(f0, lo0), hi0)
    f1 = min(max(f1, lo1), hi1)
    s[6], s[7] = f0, f1
    g0 = f0 - p[_B1] * v0 - bias0
    g1 = f1 - p[_B2] * v1 - bias1
    if not (p[_LO1] <= q0 <= p[_HI1] and p[_LO2] <= q1 <= p[_HI2]):
        g0, g1 = _with_limits(p, q0, q1, v0, v1, m11, m12, m22, g0, g1)
        s[4] += 1.0
    a11, a22 = m11 + h * d0, m22 + h * d1
    det = a11 * a22 - m12 * m12
    v0 += h * ((a22 * g0 - m12 * g1) / det)
    v1 += h * ((a11 * g1 - m12 * g0) / det)
    s[0], s[1], s[2], s[3] = q0 + h * v0, q1 + h * v1, v0, v1


@njit(cache=True)
def _with_limits(
    p: np.ndarray, q0: float, q1: float, v0: float, v1: float,
    m11: float, m12: float, m22: float, g0: float, g1: float,
) -> tuple[float, float]:  # fmt: skip
    """The joint forces ``g`` plus the soft limits' (MuJoCo's constraint solve, on the plain
    mass matrix; the implicit step then takes the sum): ``(A + R) f = a_ref − a_0`` with
    ``f ≥ 0``, ``A`` the inverse inertia along the active limits: with both joints past a
    limit, the active set whose forces push and whose idle limit is not pressed further."""
    det = m11 * m22 - m12 * m12
    i11, i12, i22 = m22 / det, -m12 / det, m11 / det  # inverse mass matrix
    s0, b0, r0 = _limit(p, q0, v0, i11 * g0 + i12 * g1, _LO1, _IW1)
    s1, b1, r1 = _limit(p, q1, v1, i12 * g0 + i22 * g1, _LO2, _IW2)
    c11, c12, c22 = i11 + r0, s0 * s1 * i12, i22 + r1
    f0, f1 = 0.0, 0.0
    if s0 != 0.0 and s1 != 0.0:  # both active: the pair, if both push
        dd = c11 * c22 - c12 * c12
        f0, f1 = (c22 * b0 - c12 * b1) / dd, (c11 * b1 - c12 * b0) / dd
        if not (f0 >= 0.0 and f1 >= 0.0):
            f0, f1 = 0.0, 0.0
    if f0 == 0.0 and f1 == 0.0:  # one alone, the other then not pushed into its limit
        if s0 != 0.0 and b0 > 0.0 and (s1 == 0.0 or b1 - c12 * b0 / c11 <= 0.0):
            f0 = b0 / c11
        elif s1 != 0.0 and b1 > 0.0 and (s0 == 0.0 or b0 - c12 * b1 / c22 <= 0.0):
            f1 = b1 / c22
    return g0 + s0 * f0, g1 + s1 * f1


@njit(cache=True)
def _hold(
    s: np.ndarray, p: np.ndarray, cmd: np.ndarray, until_t_s: np.ndarray, step: int,
    out: np.ndarray,
) -> int:  # fmt: skip
    """Hold the set-points ``cmd[:2]`` (the last ones were ``cmd[2:]``) to each tick of
    ``until_t_s`` (rising) from physics step ``step``; the angles at each go to ``out[k]``.
    The set-points' rate (their change over the first hold, as
    :func:`teleoplab.sim.planar_arm._command_rates`) acts over the first hold only, the ROS
    PID's error derivative. Returns the step reached."""
    h = p[_H]
    first = np.rint(until_t_s[0] / h)
    hold_s = max(first - step, 1.0) * h
    r0, r1 = (cmd[0] - cmd[2]) / hold_s, (cmd[1] - cmd[3]) / hold_s
    for k in range(until_t_s.shape[0]):
        end = np.rint(until_t_s[k] / h)
        while step < end:
            _step(s, p, cmd[0], cmd[1], r0, r1)
            step += 1
        out[k, 0], out[k, 1] = s[0], s[1]
        r0, r1 = 0.0, 0.0
    return step


class CompiledPlanarArm:
    """The planar PR2 arm, compiled: the methods of
    :class:`~teleoplab.sim.planar_arm.SimulatedPlanarArm` that a chain steps, without MuJoCo.

    geometry: link lengths, joint limits and angles of :mod:`teleoplab.arm`; timestep_s:
    physics and PD period [s] (1 ms: the 1 kHz loop of §3.2.1).
    """

    def __init__(self, geometry: PlanarArmGeometry, *, timestep_s: float = 0.001) -> None:
        if not 0.0 < timestep_s <= 0.01:
            raise InputError(f"timestep_s must be in (0, 0.01] s, got {timestep_s}")
        self.geometry = geometry
        self.timestep_s = float(timestep_s)
        self._p = arm_parameters(geometry, self.timestep_s)
        self._s = np.zeros(8)  # q1, q2, q̇1, q̇2, limit steps, safety steps, efforts
        self._cmd = np.zeros(4)  # the set-points being held, then the last ones [rad]
        self._one_t, self._one = np.zeros(1), np.zeros((1, 2))  # a single tick's buffers
        self._step = 0

    @property
    def t_s(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._step * self.timestep_s

    @property
    def limit_steps(self) -> int:
        """Physics steps since the last reset that began past a joint limit (the soft limit
        acted)."""
        return int(self._s[4])

    @property
    def safety_steps(self) -> int:
        """Physics steps since the last reset in which a PR2 safety limit tighter than the
        effort limit clipped a joint's PD effort (:mod:`teleoplab.sim.pr2_safety`)."""
        return int(self._s[5])

    @property
    def effort_nm(self) -> FloatArray:
        """The joints' PD efforts of the last step after the limits [N m] (MuJoCo's
        ``qfrc_actuator``)."""
        return self._s[6:8].copy()

    def reset(self, q_rad: FloatArray, t_s: float = 0.0, v_rad_s: FloatArray | None = None) -> None:
        """Put the arm at joint angles ``q_rad`` (shoulder, elbow), at rest or moving at
        ``v_rad_s``; clock at ``t_s``."""
        q = np.asarray(q_rad, dtype=np.float64).reshape(2)
        v = np.zeros(2) if v_rad_s is None else np.asarray(v_rad_s, dtype=np.float64).reshape(2)
        self._s[:] = (q[0], q[1], v[0], v[1], 0.0, 0.0, 0.0, 0.0)
        self._step = round(t_s / self.timestep_s)
        self._cmd[:] = (q[0], q[1], q[0], q[1])

    def joint_angles_rad(self) -> FloatArray:
        return self._s[:2].copy()

    def hand_xy_m(self) -> FloatArray:
        """The hand (gripper tool point) in the robot shoulder frame [m]."""
        return self.fk(self._s[None, :2])[0]

    def follow(self, q_cmd_rad: FloatArray, until_t_s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Hold each command ``q_cmd_rad[k]`` until ``until_t_s[k]``; the angles and hand
        positions reached at each (:meth:`SimulatedPlanarArm.follow`)."""
        q_cmd = np.asarray(q_cmd_rad, dtype=np.float64)
        times = np.asarray(until_t_s, dtype=np.float64)
        if q_cmd.shape != (times.size, 2):
            raise InputError(f"expected commands of shape ({times.size}, 2), got {q_cmd.shape}")
        q_out = np.empty((times.size, 2))
        for k in range(times.size):
            q_out[k] = self.follow_one(float(q_cmd[k, 0]), float(q_cmd[k, 1]), float(times[k]))
        return q_out, self.fk(q_out)

    def follow_one(self, q0_rad: float, q1_rad: float, until_t_s: float) -> FloatArray:
        """One command held until ``until_t_s`` (a 1 kHz tick); the joint angles reached."""
        self._one_t[0] = until_t_s
        self._run(q0_rad, q1_rad, self._one_t, self._one)
        return self._one[0].copy()

    def hold_ticks(
        self, q0_rad: float, q1_rad: float, until_t_s: Sequence[float]
    ) -> list[list[float]]:
        """One command held over the ticks ``until_t_s`` (rising), its rate feed-forward over
        the first hold only; the angles ``[q0, q1]`` at each (the MuJoCo arm's semantics)."""
        out = np.empty((len(until_t_s), 2))
        self._run(q0_rad, q1_rad, np.asarray(until_t_s, dtype=np.float64), out)
        q: list[list[float]] = out.tolist()
        return q

    def _run(self, q0_rad: float, q1_rad: float, until_t_s: FloatArray, out: FloatArray) -> None:
        cmd = self._cmd  # this command, then the last one
        cmd[0], cmd[1] = q0_rad, q1_rad
        self._step = _hold(self._s, self._p, cmd, until_t_s, self._step, out)
        cmd[2], cmd[3] = q0_rad, q1_rad
        if not (math.isfinite(out[-1, 0]) and math.isfinite(out[-1, 1])):
            raise SimulationError("the arm's physics diverged (non-finite joint angles)")

    def fk(self, q_rad: FloatArray) -> FloatArray:
        """Hand positions ``(n, 2)`` [m] of joint angles ``(n, 2)`` (the MJCF's hand site)."""
        return hand_xy_of(self.geometry, q_rad)


__all__ = ["CompiledPlanarArm", "arm_parameters"]
