"""``sim`` backends: the simulated operator's hand and the robot arm.

Every device advances in simulated time to the tick's time (``advance``), so a run is
deterministic for a seed. The robot arm is the MuJoCo twin of the planar PR2 arm
(:mod:`teleoplab.sim.planar_arm`), its compiled copy (:mod:`teleoplab.sim.planar_arm_compiled`),
or the analytic arm of :mod:`teleoplab.arm` with a
critically damped joint response. The gripper and the haptic device are in
:mod:`.sim_grasp` (the MuJoCo pick-and-place scene and the device plant).

For the virtual clock's blocks (:mod:`teleoplab.runtime.blocks`) the tracker says when its
next sample is due (``horizon_s``) and the arm holds a command over many ticks in one call
(``coast``), to the bit of the per-tick calls.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM, PlanarArm
from teleoplab.calibration.trajectories import CHAPTER2_MOTIONS, CHAPTER3_MOTIONS
from teleoplab.errors import ConfigError
from teleoplab.runtime.arm_control import ArmController, fk
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.blocks import ArmStates
from teleoplab.runtime.devices import (
    ArmState,
    HandSample,
    HandTracker,
    JointCommand,
    RobotArm,
)
from teleoplab.runtime.registry import BackendContext

if TYPE_CHECKING:
    from teleoplab.sim.planar_arm import SimulatedPlanarArm
    from teleoplab.sim.planar_arm_compiled import CompiledPlanarArm

#: the operator's motions: a person copying a calibration motion, or minimum-jerk reaches
MOTIONS = ("reaches", *(f"mimic:{name}" for name in {**CHAPTER2_MOTIONS, **CHAPTER3_MOTIONS}))


def minimum_jerk(s: float) -> float:
    """Flash & Hogan (1985) position profile on ``s`` in [0, 1]: 10s^3 - 15s^4 + 6s^5."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


class SimHandTracker(HandTracker):
    """A simulated operator's hand, sampled like Vicon at 120 Hz (human shoulder frame).

    ``motion="mimic:<name>"`` (default ``mimic:ch2/1``): a person drawn from the population
    (:func:`teleoplab.operator.draw_person`, seeded by the session) copies the robot playing a
    calibration motion of chapter 2 (:func:`teleoplab.operator.mimic`: tracking lag, Ghez's
    directional errors, drift, signal-dependent noise); viewings repeat as long as the run
    lasts. ``motion="reaches"``: minimum-jerk reaches (Flash & Hogan 1985) of ``reach_s``
    with ``pause_s`` rests between targets drawn in a ``span_m`` box around ``centre_m``.

    For a session whose robot works in 3-D (the ``pr2-arm``, built first, says so in the
    context) the same planar hand is given in the frame of §5.2.3: centred at the hand's
    initial position, X forward, Y left, Z up (the motion stays in the horizontal plane, and
    the tracker gives no orientation).
    """

    SPEC = BackendSpec(
        "a simulated operator: a person of the population copying a calibration motion "
        "(chapter 2), or minimum-jerk reaches; 120 Hz, shoulder frame",
        options=(
            Option("motion", str, "mimic:ch2/1", "what the operator does", choices=MOTIONS),
            Option("rate_hz", float, 120.0, "sample rate (Vicon's, 3.2.2)", "Hz", gt=0.0),
            Option(
                "centre_m",
                float,
                (0.05, 0.40),
                "reaches: centre of the targets' box",
                "m",
                length=2,
            ),
            Option("span_m", float, 0.25, "reaches: side of the targets' box", "m", gt=0.0),
            Option("reach_s", float, 0.8, "reaches: duration of one reach", "s", gt=0.0),
            Option("pause_s", float, 0.3, "reaches: rest between reaches", "s", ge=0.0),
        ),
        deterministic=True,
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        motion: str = "mimic:ch2/1",
        rate_hz: float = 120.0,
        centre_m: tuple[float, float] = (0.05, 0.40),
        span_m: float = 0.25,
        reach_s: float = 0.8,
        pause_s: float = 0.3,
    ) -> None:
        super().__init__()
        self.rate_hz = float(rate_hz)
        self._dims = 3 if context.shared.get("robot_dims") == 3 else 2
        self._origin: tuple[float, float] | None = None  # 3-D: the hand's initial position
        rng = np.random.default_rng(context.seed)
        self._next_index = 0
        self._duration_s = context.duration_s
        kind, _, name = motion.partition(":")
        self._motion: _MimicOperator | _Reaches
        if kind == "mimic":
            self._motion = _MimicOperator(name or "ch2/1", rng, self.rate_hz)
        elif kind == "reaches":
            self._motion = _Reaches(rng, centre_m, span_m, reach_s, pause_s)
        else:
            raise ConfigError(f"motion must be 'mimic:<motion name>' or 'reaches', got {motion!r}")

    def position(self, t_s: float) -> tuple[float, float]:
        """The hand at sample time ``t_s`` (a multiple of the sample period)."""
        return self._motion.position(t_s)

    def _open(self) -> None:
        # Simulate the person before the loop starts: a viewing takes ~50 ms to compute,
        # which inside the loop would stall it past the watchdog.
        self._motion.prepare((self._duration_s or 0.0) + 1.0)

    def horizon_s(self, now_s: float) -> float:
        """When the next sample is due (:meth:`read` returns None before)."""
        return self._next_index / self.rate_hz

    def read(self, now_s: float) -> HandSample | None:
        self._require_connected()
        newest = math.floor(now_s * self.rate_hz + 1e-9)
        if newest < self._next_index:
            return None
        self._next_index = newest + 1
        t = newest / self.rate_hz
        x, y = self._motion.position(t)
        if self._dims == 2:
            return HandSample(t, x, y, True)
        if self._origin is None:
            self._origin = self._motion.position(0.0)
        # shoulder frame (x right, y forward) -> §5.2.3 (X forward, Y left), from the start
        return HandSample(t, y - self._origin[1], self._origin[0] - x, True, 0.0)

    @property
    def dims(self) -> int:
        """2 (shoulder frame), or 3 for a session whose robot works in 3-D (§5.2.3 frame)."""
        return self._dims


class _Reaches:
    """Minimum-jerk reaches between targets drawn in a box, one after the other."""

    def __init__(
        self,
        rng: np.random.Generator,
        centre_m: tuple[float, float],
        span_m: float,
        reach_s: float,
        pause_s: float,
    ) -> None:
        self._rng = rng
        self._centre = np.asarray(centre_m, dtype=float)
        self._span = float(span_m)
        self._segment_s = reach_s + pause_s
        self._reach_s = reach_s
        self._targets = [self._centre.copy()]

    def prepare(self, until_s: float) -> None:
        """Nothing to compute ahead: targets are drawn as the hand gets to them."""

    def position(self, t_s: float) -> tuple[float, float]:
        k = int(t_s // self._segment_s)
        while len(self._targets) < k + 2:
            self._targets.append(self._centre + self._rng.uniform(-0.5, 0.5, 2) * self._span)
        a, b = self._targets[k], self._targets[k + 1]
        s = minimum_jerk((t_s - k * self._segment_s) / self._reach_s)
        return (float(a[0] + (b[0] - a[0]) * s), float(a[1] + (b[1] - a[1]) * s))


class _MimicOperator:
    """Successive viewings of one calibration motion copied by one simulated person."""

    def __init__(self, motion_name: str, rng: np.random.Generator, rate_hz: float) -> None:
        from teleoplab.calibration.trajectories import get_motion
        from teleoplab.operator import draw_person

        self.motion = get_motion(motion_name)
        self.person = draw_person(rng, "sim-operator")
        self.rng = rng
        self.rate_hz = rate_hz
        self.reach_m = PR2_RIGHT_ARM.reach_m
        self.hand = np.empty((0, 2))

    def prepare(self, until_s: float) -> None:
        """Compute the viewings the hand needs until ``until_s``."""
        self.position(until_s)

    def position(self, t_s: float) -> tuple[float, float]:
        n = round(t_s * self.rate_hz)
        while n >= len(self.hand):
            self._view_again()
        return (float(self.hand[n, 0]), float(self.hand[n, 1]))

    def _view_again(self) -> None:
        from teleoplab.operator import mimic

        t = np.arange(0.0, self.motion.duration_s, 1e-3)
        seen = len(self.hand) / self.rate_hz
        track = mimic(
            self.person,
            t,
            self.motion.position(t),
            robot_arm_length_m=self.reach_m,
            rng=self.rng,
            seen_before_s=seen,
            rate_hz=self.rate_hz,
        )
        self.hand = np.vstack((self.hand, track.hand_xy_m))


class SimRobotArm(RobotArm[JointCommand, ArmState]):
    """The planar PR2 arm under its joint PD (3.2.1).

    ``engine="mujoco"`` (default): the MuJoCo twin of :mod:`teleoplab.sim.planar_arm` (PR2
    link inertias, the ROS joint PD with the command's rate, effort limits), stepped in C to
    each tick's time. ``engine="compiled"``: the same model and integrator compiled with numba
    (:mod:`teleoplab.sim.planar_arm_compiled`; agrees with MuJoCo to rounding, no MuJoCo
    needed; the simulated studies' default). ``engine="analytic"``: the arm of
    :mod:`teleoplab.arm` with each joint a critically damped second-order follower of natural
    frequency ``omega_rad_s`` (no mujoco needed). Joint targets are clipped to the joint
    limits either way.
    """

    SPEC = BackendSpec(
        "the planar PR2 arm of chapter 3 under its joint PD (MuJoCo twin, or an analytic "
        "follower), elbow-out IK; robot shoulder frame",
        options=(
            Option("arm", PlanarArm, None, "the arm's geometry (default: the PR2 right arm)"),
            Option(
                "engine",
                str,
                "mujoco",
                "the joint dynamics",
                choices=("mujoco", "compiled", "analytic"),
            ),
            Option("home_xy_m", float, (0.15, 0.60), "the hand at the start", "m", length=2),
            Option(
                "omega_rad_s",
                float,
                40.0,
                "analytic: the joints' natural frequency",
                "rad/s",
                gt=0.0,
            ),
            Option("dt_s", float, 1e-3, "the physics time step", "s", gt=0.0, le=0.01),
        ),
        deterministic=True,
    )
    dims = 2

    def __init__(
        self,
        context: BackendContext,
        *,
        arm: PlanarArm | None = None,
        engine: str = "mujoco",
        home_xy_m: tuple[float, float] = (0.15, 0.60),
        omega_rad_s: float = 40.0,
        dt_s: float = 1e-3,
    ) -> None:
        super().__init__()
        self.arm = arm or PR2_RIGHT_ARM
        q0 = np.array(self.arm.ik(home_xy_m), dtype=np.float64)
        engines: dict[str, type[_MujocoJoints] | type[_AnalyticJoints]] = {
            "mujoco": _MujocoJoints,
            "compiled": _CompiledJoints,
            "analytic": _AnalyticJoints,
        }
        if engine not in engines:
            raise ConfigError(f"engine must be one of {sorted(engines)}, got {engine!r}")
        self._joints = engines[engine](self.arm, q0, omega_rad_s, dt_s)
        self._target = (float(q0[0]), float(q0[1]))
        self._xy = fk(self.arm, float(q0[0]), float(q0[1]))
        self._t = 0.0
        self.hand_speed_m_s = 0.0
        context.shared["sim_robot"] = self
        self._lo = (self.arm.shoulder_limits_rad[0], self.arm.elbow_limits_rad[0])
        self._hi = (self.arm.shoulder_limits_rad[1], self.arm.elbow_limits_rad[1])

    def controller(self) -> ArmController:
        """The elbow-out IK of this arm (3.2.1)."""
        return ArmController(self.arm)

    def reset(self, home_xy_m: tuple[float, float], t_s: float = 0.0) -> None:
        """Put the arm at rest with its hand at ``home_xy_m`` at session time ``t_s`` (a
        simulated study starts each block of trials there, at the block's time)."""
        q0 = np.array(self.arm.ik(home_xy_m), dtype=np.float64)
        self._joints.reset(q0, t_s)
        self._target = (float(q0[0]), float(q0[1]))
        self._xy = fk(self.arm, float(q0[0]), float(q0[1]))
        self._t = float(t_s)
        self.hand_speed_m_s = 0.0

    def advance(self, now_s: float) -> None:
        if now_s <= self._t:
            return
        q = self._joints.follow(self._target, now_s)
        xy = fk(self.arm, float(q[0]), float(q[1]))
        self.hand_speed_m_s = math.dist(xy, self._xy) / (now_s - self._t)
        self._xy, self._t = xy, now_s

    def coast(self, t_s: Sequence[float], next_s: float | None = None) -> ArmStates:
        """:meth:`advance` and :meth:`read` at each tick of ``t_s`` under the last command,
        then :meth:`advance` to ``next_s`` if given (:class:`teleoplab.runtime.blocks.Coasting`):
        the hold in one call to the joints, the hand the per-tick :func:`fk`'s arithmetic."""
        times = list(t_s) if next_s is None else [*t_s, next_s]
        if times[0] <= self._t:  # a tick not after the last: the per-tick way
            return self._coast_ticks(t_s, next_s)
        q = self._joints.hold(self._target, times)
        l1, l2 = self.arm.upper_arm_m, self.arm.forearm_m
        cos, sin = math.cos, math.sin
        rows = [  # robot_hand's (x, y, q0, q1, valid), the hand by fk's arithmetic, to the bit
            (l1 * cos(q0) + l2 * cos(q0 + q1), l1 * sin(q0) + l2 * sin(q0 + q1), q0, q1, 1.0)
            for q0, q1 in q
        ]
        x, y = rows[-1][0], rows[-1][1]
        prev_xy, prev_t = (rows[-2][:2], times[-2]) if len(times) > 1 else (self._xy, self._t)
        self.hand_speed_m_s = math.dist((x, y), prev_xy) / (times[-1] - prev_t)
        self._xy, self._t = (x, y), times[-1]
        if next_s is not None:  # the next tick's state is the robot's, not the block's
            del rows[-1]
        return ArmStates(t_s, rows)

    def _coast_ticks(self, t_s: Sequence[float], next_s: float | None) -> ArmStates:
        states = []
        for t in t_s:
            self.advance(t)
            states.append(self.read(t))
        if next_s is not None:
            self.advance(next_s)
        rows = [(s.x_m, s.y_m, s.q0_rad, s.q1_rad, float(s.valid)) for s in states]
        return ArmStates([s.t_s for s in states], rows)

    def read(self, now_s: float) -> ArmState:
        self._require_connected()
        q = self._joints.q
        return ArmState(now_s, float(q[0]), float(q[1]), self._xy[0], self._xy[1])

    def command(self, cmd: JointCommand, now_s: float) -> JointCommand:
        self._require_connected()
        q0 = min(max(cmd.q0_rad, self._lo[0]), self._hi[0])
        q1 = min(max(cmd.q1_rad, self._lo[1]), self._hi[1])
        self._target = (q0, q1)  # a tuple: the engines read it as floats or as an array
        return JointCommand(q0, q1)


class _MujocoJoints:
    def __init__(self, arm: PlanarArm, q0: np.ndarray, omega_rad_s: float, dt_s: float) -> None:
        self.sim = self._physics(arm, dt_s)
        self.reset(q0, 0.0)

    @staticmethod
    def _physics(arm: PlanarArm, dt_s: float) -> SimulatedPlanarArm | CompiledPlanarArm:
        from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of

        return SimulatedPlanarArm(geometry_of(arm), timestep_s=dt_s)

    def reset(self, q0: np.ndarray, t_s: float) -> None:
        self.sim.reset(q0, t_s)
        self.q = q0.copy()

    def follow(self, target: tuple[float, float], now_s: float) -> np.ndarray:
        self.q = self.sim.follow_one(target[0], target[1], now_s)
        return self.q

    def hold(self, target: tuple[float, float], times: list[float]) -> list[list[float]]:
        q = self.sim.hold_ticks(target[0], target[1], times)
        self.q = np.array(q[-1])
        return q


class _CompiledJoints(_MujocoJoints):
    """The MuJoCo arm's model and integrator, compiled (same methods, same semantics)."""

    @staticmethod
    def _physics(arm: PlanarArm, dt_s: float) -> SimulatedPlanarArm | CompiledPlanarArm:
        from teleoplab.sim.planar_arm import geometry_of
        from teleoplab.sim.planar_arm_compiled import CompiledPlanarArm

        return CompiledPlanarArm(geometry_of(arm), timestep_s=dt_s)


class _AnalyticJoints:
    def __init__(self, arm: PlanarArm, q0: np.ndarray, omega_rad_s: float, dt_s: float) -> None:
        self.w, self.dt = float(omega_rad_s), float(dt_s)
        self.reset(q0, 0.0)

    def reset(self, q0: np.ndarray, t_s: float) -> None:
        self.q, self.dq, self.t = q0.copy(), np.zeros(2), float(t_s)

    def hold(self, target: tuple[float, float], times: list[float]) -> list[list[float]]:
        return [self.follow(target, t).tolist() for t in times]

    def follow(self, target: tuple[float, float], now_s: float) -> np.ndarray:
        w, dt = self.w, self.dt
        while self.t + dt / 2 <= now_s:
            # q'' = -2w q' - w^2 (q - target), semi-implicit Euler (stable for w*dt << 1)
            self.dq += (-2.0 * w * self.dq - w * w * (self.q - target)) * dt
            self.q += self.dq * dt
            self.t += dt
        return self.q


__all__ = ["MOTIONS", "SimHandTracker", "SimRobotArm", "minimum_jerk"]
