"""The PR2 gripper's messages as readings, without a transport (``gripper.ros1`` and
``gripper.ros2`` both use these): counts to newtons and back, the accelerometer's 3 kHz samples
re-cut three a tick, a command as Pr2GripperCommand's fields."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from teleoplab.haptics.renderer import SAMPLES_PER_TICK
from teleoplab.runtime.backends.pr2_gripper import (
    AccelSamples,
    command_fields,
    pressure_counts,
    pressure_n,
)
from teleoplab.runtime.devices import GripperCommand


def _message(xs: range) -> SimpleNamespace:
    """An AccelerometerState of samples (x, -x, 9.81)."""
    return SimpleNamespace(samples=[SimpleNamespace(x=x, y=-x, z=9.81) for x in xs])


def test_accelerometer_messages_of_four_and_two_samples_are_taken_three_a_tick_in_order() -> None:
    accel = AccelSamples()
    assert accel.SAMPLES_PER_TICK == SAMPLES_PER_TICK  # what the haptic renderer takes
    accel.add(_message(range(0, 4)))
    accel.add(_message(range(4, 6)))
    assert accel.take()[:, 0].tolist() == [0, 1, 2]
    assert accel.take()[:, 0].tolist() == [3, 4, 5]
    held = accel.take()  # nothing new: the last sample held, not zeros
    assert held.tolist() == [[5.0, -5.0, 9.81]] * 3
    for k in range(5):  # 20 samples while the loop stalled: the 12 newest are kept
        accel.add(_message(range(100 + 4 * k, 104 + 4 * k)))
    assert accel.take()[:, 0].tolist() == [108, 109, 110]


def test_pressure_counts_become_newtons_and_back_and_a_short_frame_is_refused() -> None:
    force = np.linspace(0.0, 2.0, 22)
    counts = pressure_counts(force, 1e-3)
    left, right, ok = pressure_n(counts, [2 * c for c in counts], 1e-3)
    assert ok and np.allclose(left, force, atol=5e-4) and np.allclose(right, 2 * left)
    assert pressure_counts(np.array([1e9, -1e9]), 1e-3) == [32767, -32767]  # int16 saturates
    left, right, ok = pressure_n(counts[:21], counts, 1e-3)
    assert not ok and not left.any() and left.shape == right.shape == (22,)


def test_a_command_is_sent_as_a_gap_and_an_effort_limit() -> None:
    assert command_fields(GripperCommand(0.03, -12.5)) == (0.03, 12.5)
