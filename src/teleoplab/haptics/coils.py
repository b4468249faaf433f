"""The device's two voice coils: contact map, vibration gain, clipping and I²t limit (4.3.2, 5.2.2).

Per coil (index, thumb) and per 3 kHz sample: the contact command (retracted, or pressing in
proportion to the robot finger's pad force; :class:`~teleoplab.haptics.contact.ContactPressureMap`)
plus the vibration times one of the four gains (platform out/in contact × gripper
still/moving; :class:`~teleoplab.haptics.vibrotactile.VibrationGains`), clipped at the coil's
peak force and limited by its I²t budget (:func:`~teleoplab.haptics.thermal.limit_sample`).
A modality that is off still has its command computed (5.3.1): with contact feedback off the
platform stays retracted, with vibration off nothing is added.

:class:`DeviceCoils` is the one front end of both renderer paths: :meth:`HapticRenderer.step
<teleoplab.haptics.renderer.HapticRenderer.step>` renders one tick with it and
:meth:`~teleoplab.haptics.renderer.HapticRenderer.render_coils` a block of queued ticks, both
through the compiled :func:`render_ticks` (a recursion from sample to sample through the heat
budget, so numpy cannot vectorise it, and at 6000 samples a second Python's per-sample cost
would dominate a simulated trial).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from teleoplab.haptics.contact import ContactPressureMap
from teleoplab.haptics.thermal import CoilThermalLimiter, limit_sample
from teleoplab.haptics.vibrotactile import VibrationGains

FloatArray = NDArray[np.float64]

#: columns of a tick row (:meth:`DeviceCoils.render`'s ``ticks``)
PRESSURE_INDEX, PRESSURE_THUMB, STALE, MOVING = range(4)
TICK_COLUMNS = 4
#: columns of a coil's state (:attr:`DeviceCoils.state`): the heat (N²s), whether the limit
#: cut the last sample and the last force sent (N), then the last tick's contact command (N),
#: rendered vibration (N) and whether the coil's robot finger was in contact
HEAT, LIMITING, FORCE, CONTACT_CMD, VIBRATION, IN_CONTACT = range(6)
STATE_COLUMNS = 6


@njit(cache=True)
def render_ticks(
    ticks: FloatArray,
    vibration: FloatArray,
    constants: FloatArray,
    coils: FloatArray,
    state: FloatArray,
    sent: FloatArray,
) -> None:
    """Both coils over ``m`` ticks of ``s`` samples each.

    ``ticks`` ``(m, 4)``: the index and the thumb finger's pad force (N), the pressure stale
    (0/1) and the gripper moving (0/1); ``vibration`` ``(m, s)`` m/s²; ``constants`` =
    (contact threshold N, contact gain N/N, contact maximum N, retract N, the coils' peak N,
    sample period s, contact on 0/1, vibration on 0/1); ``coils`` ``(2, 7)``, index then thumb:
    (limiter peak N, continuous N, budget N²s, gains out still, out moving, in still, in
    moving). ``state`` ``(2, 6)`` is carried and updated in place (see :data:`HEAT` ...);
    writes the forces sent into ``sent`` ``(2, m, s)`` (coil, tick, sample).
    """
    threshold, c_gain, c_max, retract = constants[0], constants[1], constants[2], constants[3]
    peak, dt_s = constants[4], constants[5]
    contact_on, vibration_on = constants[6] > 0.0, constants[7] > 0.0
    last = vibration.shape[1] - 1
    for c in range(2):
        lim_peak, continuous, budget = coils[c, 0], coils[c, 1], coils[c, 2]
        fc2 = continuous * continuous
        heat, limiting = state[c, HEAT], state[c, LIMITING] > 0.0
        contact_cmd, rendered, touching = state[c, CONTACT_CMD], state[c, VIBRATION], False
        for k in range(ticks.shape[0]):
            force_n, moving = ticks[k, c], ticks[k, MOVING] > 0.0
            touching = force_n > threshold and not ticks[k, STALE] > 0.0
            contact_cmd = -retract
            if touching:
                f = c_gain * force_n
                contact_cmd = c_max if c_max < f else f
            pressed = touching and contact_on
            base = contact_cmd if pressed else -retract
            gain = coils[c, 3 + (2 if pressed else 0) + (1 if moving else 0)]
            for j in range(vibration.shape[1]):
                d = base + gain * vibration[k, j] if vibration_on else base + 0.0
                d = -peak if -peak > d else d  # the coil's peak, then its heat budget
                d = peak if peak < d else d
                sent[c, k, j], heat, limiting = limit_sample(d, lim_peak, fc2, budget, heat, dt_s)
            rendered = gain * vibration[k, last]
        state[c, HEAT], state[c, LIMITING] = heat, 1.0 if limiting else 0.0
        state[c, FORCE] = sent[c, ticks.shape[0] - 1, last]
        state[c, CONTACT_CMD], state[c, VIBRATION] = contact_cmd, rendered
        state[c, IN_CONTACT] = 1.0 if touching else 0.0


class DeviceCoils:
    """The index and the thumb coil of the device, rendered tick by tick or in blocks.

    ``limiter`` gives both coils' thermal ratings (each coil has its own heat budget);
    ``gains`` the (index, thumb) vibration gains; ``sample_dt_s`` the coil sample period.
    """

    def __init__(
        self,
        contact: ContactPressureMap,
        gains: tuple[VibrationGains, VibrationGains],
        limiter: CoilThermalLimiter,
        *,
        coil_peak_n: float,
        sample_dt_s: float,
    ) -> None:
        self.contact, self.gains, self.limiter = contact, gains, limiter
        self.budget_n2s = limiter.budget_n2s
        rating = [limiter.peak_force_n, limiter.continuous_force_n, limiter.budget_n2s]
        self._coils = np.array(
            [[*rating, g.out_still, g.out_moving, g.in_still, g.in_moving] for g in gains]
        )
        self._constants = np.array(
            [
                contact.contact_threshold_n,
                contact.gain,
                contact.max_force_n,
                contact.retract_force_n,
                coil_peak_n,
                sample_dt_s,
                1.0,
                1.0,
            ]
        )
        self.state = np.zeros((2, STATE_COLUMNS))
        self.reset()
        _warm_up()

    def set_modes(self, contact_on: bool, vibration_on: bool) -> None:
        """Which of the two modalities reach the skin (the commands are computed either way)."""
        self._constants[6], self._constants[7] = float(contact_on), float(vibration_on)

    def reset(self) -> None:
        """Cool coils, platforms retracted."""
        self.state[:] = 0.0
        self.state[:, CONTACT_CMD] = -self.contact.retract_force_n

    def render(self, ticks: FloatArray, vibration: FloatArray) -> FloatArray:
        """The forces sent for ``m`` ticks, ``(2, m, s)`` (index/thumb, tick, sample), from
        their rows ``ticks`` ``(m, 4)`` (see :data:`PRESSURE_INDEX` ...) and the contact
        vibration ``(m, s)``; :attr:`state` is then the last tick's."""
        sent = np.empty((2, ticks.shape[0], vibration.shape[1]))
        render_ticks(ticks, vibration, self._constants, self._coils, self.state, sent)
        return sent


_warmed = False


def _warm_up() -> None:
    """Run the kernel once on scratch arrays (loading it from numba's cache, or compiling it)
    so that the first tick of a loop does not; later calls return at once."""
    global _warmed
    if not _warmed:
        z = np.zeros((1, 3))
        render_ticks(
            np.zeros((1, 4)),
            z,
            np.ones(8),
            np.ones((2, 7)),
            np.zeros((2, STATE_COLUMNS)),
            np.zeros((2, 1, 3)),
        )
        _warmed = True


__all__ = ["DeviceCoils", "render_ticks"]
