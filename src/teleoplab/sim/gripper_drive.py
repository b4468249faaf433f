"""The PR2 gripper's drive bandwidth: the jaw effort reaches the jaws through a first-order lag.

The PR2 gripper's drive (brushless motor, current loop, geared transmission) cannot deliver a
1 ms effort spike; a first-order lag of time constant :data:`GRIPPER_DRIVE_TAU_S` models its
bandwidth (about 10 Hz). Without it the PR2 PD's derivative of a set point that follows a
quantised device encoder (0.08 mm per count, so one count in one tick is 0.08 m/s) makes the
jaws chatter on a rigid object. The value is ours (the dissertation gives no drive bandwidth);
every 1 kHz loop that drives the simulated gripper (the pick-and-place world, the runtime's
``sim`` gripper) uses this constant and :func:`drive_lag_step`.
"""

from __future__ import annotations

#: Time constant (s) of the gripper drive's first-order lag.
GRIPPER_DRIVE_TAU_S = 0.015


def drive_lag_step(
    applied_n: float, commanded_n: float, dt_s: float, tau_s: float = GRIPPER_DRIVE_TAU_S
) -> float:
    """The effort the drive applies after one step of ``dt_s`` towards ``commanded_n`` (N).

    Forward Euler of ``tau·dF/dt = F_cmd − F`` (stable and monotone for ``dt_s < tau_s``).
    """
    return applied_n + (commanded_n - applied_n) * (dt_s / tau_s)


__all__ = ["GRIPPER_DRIVE_TAU_S", "drive_lag_step"]
