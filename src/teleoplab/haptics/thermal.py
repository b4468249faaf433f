"""An I²t thermal limiter for a voice coil (4.2.2: 6.7 N for short times, 2.7 N continuously).

Coil heating goes with the square of the current, and the force is proportional to the current,
so the limiter integrates ``F² − F_cont²`` (clamped at zero: a cool coil does not bank more than
it can hold) into a heat budget ``E`` of at most ``E_max = (F_peak² − F_cont²)·peak_duration_s``,
the I²t rule of servo drives. Each sample the largest force that keeps ``E ≤ E_max`` is allowed:
``|F| ≤ min(F_peak, sqrt(F_cont² + (E_max − E)/dt))``. So a cool coil may give 6.7 N for
``peak_duration_s``; under sustained demand the force settles at exactly 2.7 N, and the mean of
``F²`` over any window ``W`` stays below ``F_cont² + E_max/W``. The datasheet duration behind
"short times" is not in the dissertation; ``peak_duration_s`` is a parameter.

The arithmetic of one sample is :func:`limit_sample`, compiled: the renderer's coils
(:mod:`~teleoplab.haptics.coils`) run it 6000 times a second, and
:meth:`CoilThermalLimiter.step` is the same function for one coil on its own.
"""

from __future__ import annotations

import math

from numba import njit

from teleoplab.errors import ConfigError


@njit(cache=True)
def limit_sample(
    demand_n: float,
    peak_n: float,
    continuous_n2: float,
    budget_n2s: float,
    heat_n2s: float,
    dt_s: float,
) -> tuple[float, float, bool]:
    """One sample of the I²t limit: returns the force sent (the demand clipped at what the
    budget allows, at most ``peak_n``), the heat afterwards and whether the budget cut the
    demand. ``continuous_n2`` is the square of the continuous force."""
    headroom = continuous_n2 + (budget_n2s - heat_n2s) / dt_s
    allowed = peak_n
    if headroom < allowed * allowed:  # the budget binds
        allowed = math.sqrt(continuous_n2 if continuous_n2 > headroom else headroom)
    force = -allowed if -allowed > demand_n else demand_n  # min/max with Python's tie rules
    force = allowed if allowed < force else force
    limiting = allowed < peak_n and abs(demand_n) > allowed
    heat = heat_n2s + (force * force - continuous_n2) * dt_s
    heat = 0.0 if heat < 0.0 else heat
    return force, (budget_n2s if budget_n2s < heat else heat), limiting


class CoilThermalLimiter:
    """Limits one coil's force command; ``load`` (0..1) and ``limiting`` are observable."""

    def __init__(
        self,
        peak_force_n: float = 6.7,
        continuous_force_n: float = 2.7,
        peak_duration_s: float = 2.0,
    ) -> None:
        if not 0 < continuous_force_n <= peak_force_n or peak_duration_s <= 0:
            raise ConfigError("need 0 < continuous_force_n <= peak_force_n, peak_duration_s > 0")
        self.peak_force_n = float(peak_force_n)
        self.continuous_force_n = float(continuous_force_n)
        self.budget_n2s = (peak_force_n**2 - continuous_force_n**2) * peak_duration_s
        self.heat_n2s = 0.0
        self.limiting = False

    @property
    def load(self) -> float:
        """Share of the heat budget used: 0 cool, 1 at the limit (force held at F_cont)."""
        return self.heat_n2s / self.budget_n2s if self.budget_n2s > 0 else 0.0

    def reset(self) -> None:
        self.heat_n2s, self.limiting = 0.0, False

    def step(self, demand_n: float, dt_s: float) -> float:
        """Return the force actually sent (same sign as the demand) and update the budget."""
        fc2 = self.continuous_force_n * self.continuous_force_n
        force, self.heat_n2s, self.limiting = limit_sample(
            float(demand_n), self.peak_force_n, fc2, self.budget_n2s, self.heat_n2s, float(dt_s)
        )
        return force


__all__ = ["CoilThermalLimiter", "limit_sample"]
