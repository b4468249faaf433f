"""Gain-scheduled grip-force feedback with an energy tank (the dissertation's 6.2 future work).

6.2: with a deformable object the aperture error stays small while the robot squeezes hard, so
a position-position PD with fixed gains renders almost no force; "the value of the proportional
gain is continually updated so that the force applied to the user's hand matches the measured
force at the robot's fingertips". The target gain is ``kp* = s·F_robot / max(e, e_min)``
(``e = a_robot − a_device``, ``s`` the force scale), clipped to ``[kp_min, kp_max]``.

Stability argument. A spring whose stiffness changes is not passive: raising ``kp`` while the
spring is stretched adds ``½·Δkp·e²`` of energy that nobody put in, and the sampled spring also
generates ``½·kp·Δe²`` per tick (the Colgate & Schenkel ``K·T/2`` effect). The controller keeps
an energy tank (Ferraguti, Secchi & Fantuzzi 2013, "A tank-based approach to impedance control
with variable stiffness", ICRA) filled by a time-domain passivity observer (Hannaford & Ryu 2002,
"Time-domain passivity control of haptic interfaces", IEEE T-RA 18(1)):

    tank_k = tank_{k-1} + F_{k-1}·(e_k − e_{k-1}) − [H(kp_k, e_k) − H(kp_{k-1}, e_{k-1})],
    H(kp, e) = ½·kp·e²,

using the force actually sent over the last tick (zero-order hold, so the product is the exact
energy absorbed through the port). Raising ``kp`` is allowed only as far as the tank can pay for
it; lowering it refunds the tank; if the tank would go negative the gain is lowered until it
does not. The tank is capped at ``tank_max_j``. Hence, whenever ``tank_k ≥ 0``, the energy the
controller has delivered to the operator and robot is
``−Σ F·Δe = tank_0 − tank_k − H_k − discarded ≤ tank_0``: the loop is passive with a bounded,
known energy budget, whatever the schedule does. Only the sampled damper can drive the tank
below zero (on a velocity reversal); the spring is then off (``kp = 0``) until the damper's
dissipation has refilled it, so the overdraft is bounded by one tick of damper energy.
``passivity_tank=False`` gives the naive scheduler, kept so tests can show what the tank prevents.
"""

from __future__ import annotations

from teleoplab.errors import ConfigError
from teleoplab.haptics.device import PAPER_DEVICE, DeviceSpec
from teleoplab.haptics.grip import DeviceGripController, GripCommand, GripState


class GainScheduledGripController(DeviceGripController):
    """Position-position PD whose ``kp`` is scheduled so felt force tracks robot force (6.2)."""

    def __init__(
        self,
        kp_min: float = 60.0,
        kp_max: float = 15000.0,
        kd: float = 20.0,
        force_scale: float = 0.2,
        *,
        min_error_m: float = 2e-4,
        tank_initial_j: float = 0.01,
        tank_max_j: float = 0.05,
        passivity_tank: bool = True,
        device: DeviceSpec = PAPER_DEVICE,
        rate_hz: float = 1000.0,
        delay_samples: int = 0,
        velocity_cutoff_hz: float = 20.0,
    ) -> None:
        super().__init__(
            kd,
            device=device,
            rate_hz=rate_hz,
            delay_samples=delay_samples,
            velocity_cutoff_hz=velocity_cutoff_hz,
        )
        if not 0 <= kp_min <= kp_max:
            raise ConfigError(f"need 0 <= kp_min <= kp_max, got {kp_min}, {kp_max}")
        if force_scale <= 0 or min_error_m <= 0:
            raise ConfigError("force_scale and min_error_m must be positive")
        if not 0 <= tank_initial_j <= tank_max_j:
            raise ConfigError("need 0 <= tank_initial_j <= tank_max_j")
        self._check(kp_max, "kp_max")
        self.kp_min, self.kp_max, self.force_scale = (
            float(kp_min),
            float(kp_max),
            float(force_scale),
        )
        self.min_error_m = float(min_error_m)
        self.tank_initial_j, self.tank_max_j = float(tank_initial_j), float(tank_max_j)
        self.passivity_tank = passivity_tank
        self.reset()

    def reset(self) -> None:
        self.tank_j = self.tank_initial_j
        self.kp_n_per_m = self.kp_min
        self._e_prev: float | None = None
        self._f_prev = 0.0

    def target_kp(self, state: GripState) -> float:
        """``s·F_robot / max(e, e_min)`` clipped to [kp_min, kp_max]; kp_min when not closed in."""
        e = state.robot_aperture_m - state.device_aperture_m
        if e <= 0.0 or state.grip_force_n <= 0.0:
            return self.kp_min
        kp = self.force_scale * state.grip_force_n / max(e, self.min_error_m)
        return min(max(kp, self.kp_min), self.kp_max)

    def step(self, state: GripState, dt_s: float) -> GripCommand:
        e = state.robot_aperture_m - state.device_aperture_m
        if self._e_prev is None:
            self._e_prev = e
        absorbed = self._f_prev * (e - self._e_prev)
        kp_old = self.kp_n_per_m
        tank = self.tank_j + absorbed - 0.5 * kp_old * (e * e - self._e_prev * self._e_prev)
        kp = self.target_kp(state)
        if self.passivity_tank:
            kp, tank = _affordable_gain(kp, kp_old, tank, e)
            tank = min(tank, self.tank_max_j)
        self.kp_n_per_m, self.tank_j, self._e_prev = kp, tank, e
        cmd = self._pd(state, kp, kp > self.kp_min)
        self._f_prev = cmd.torque_nm / self.device.radius_m
        return cmd

    def _choose_kp(self, state: GripState, dt_s: float) -> tuple[float, bool]:
        kp = self.target_kp(state)
        return kp, kp > self.kp_min


def _affordable_gain(kp: float, kp_old: float, tank: float, e: float) -> tuple[float, float]:
    """Limit the new gain to what the tank pays for; return (kp, tank after the change)."""
    half_e2 = 0.5 * e * e
    cost = (kp - kp_old) * half_e2
    if cost > tank:
        kp = kp_old + tank / half_e2 if half_e2 > 0.0 else kp
        kp = max(kp, 0.0)
        cost = (kp - kp_old) * half_e2
    return kp, tank - cost


__all__ = ["GainScheduledGripController"]
