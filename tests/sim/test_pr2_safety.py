"""The PR2 safety limits on the study's arm: efforts as ``JointState::getLimits`` gives them.

Expected values are worked by hand in the PR2's own joint angles from getLimits
(``pr2_mechanism_model/src/joint.cpp``, PR2/pr2_mechanism 3b10e3e) and the description's
``<limit>`` / ``<safety_controller>`` tags (PR2/pr2_common c36a5c9): shoulder pan
``k_position`` 100, ``k_velocity`` 10, velocity limit 0.6 × 3.48 = 2.088 rad/s, soft limits
0.15 rad inside ``-pi/4 ± 1.5``; elbow flex 100, 3, 0.6 × 5.5 = 3.3 rad/s, soft limits
``-2.3213 + 0.2`` and ``0 - 0.15``; effort limit 30 N m. Planar angles: ``q1 = pan + pi/2``,
``q2 = -flex`` (so a planar elbow effort is minus the flex effort).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.sim.pr2_safety import ELBOW_SAFETY, SHOULDER_SAFETY, effort_bounds

PAN_SOFT_UPPER = -math.pi / 4 + 1.5 - 0.15
FLEX_SOFT_LOWER = -2.3213 + 0.2

# (pan, flex, pan rate, flex rate) [rad, rad/s]; the command's planar step [rad]; the planar
# efforts [N m] worked by hand:
CASES = [
    # both mid-range at rest, the pan commanded +1 rad: v_hi = V = 2.088,
    # e_hi = -10 (0 - 2.088) = 20.88 N m; the elbow held (no PD effort)
    ((-math.pi / 4, -1.0, 0.0, 0.0), (1.0, 0.0), (20.88, 0.0)),
    # pan 0.01 rad past its upper soft limit at rest, commanded further: v_hi = -100 * 0.01
    # = -1 rad/s, e_hi = -10 (0 + 1) = -10 N m: pushed back however hard the PD pulls
    ((PAN_SOFT_UPPER + 0.01, -1.0, 0.0, 0.0), (1.0, 0.0), (-10.0, 0.0)),
    # elbow 0.02 rad past its lower flex soft limit, flexing at -0.5 rad/s, commanded to
    # flex further: v_lo = -100 (-0.02) = 2 rad/s, e_lo = -3 (-0.5 - 2) = 7.5 N m (flex), so
    # planar -7.5; commanded to straighten hard: v_hi = V = 3.3, e_hi = -3 (-0.5 - 3.3)
    # = 11.4 N m (flex), planar -11.4
    ((-math.pi / 4, FLEX_SOFT_LOWER - 0.02, 0.0, -0.5), (0.0, 1.0), (0.0, -7.5)),
    ((-math.pi / 4, FLEX_SOFT_LOWER - 0.02, 0.0, -0.5), (0.0, -1.0), (0.0, -11.4)),
]


@pytest.mark.parametrize("engine", ["compiled", "mujoco"])
@pytest.mark.parametrize(("state", "step_rad", "expected_nm"), CASES)
def test_the_study_arm_clips_its_effort_as_getlimits(
    engine: str,
    state: tuple[float, float, float, float],
    step_rad: tuple[float, float],
    expected_nm: tuple[float, float],
) -> None:
    sim = create_device("robot", "sim", BackendContext(), engine=engine)._joints.sim  # type: ignore[attr-defined]
    pan, flex, pan_rate, flex_rate = state
    q, v = np.array([pan + math.pi / 2, -flex]), np.array([pan_rate, -flex_rate])
    sim.reset(q, v_rad_s=v)
    sim.follow_one(q[0] + step_rad[0], q[1] + step_rad[1], sim.timestep_s)  # one 1 ms cycle
    effort = sim.effort_nm if engine == "compiled" else sim.data.qfrc_actuator
    held = [i for i in range(2) if step_rad[i] == 0.0]  # the PD at its set-point, still
    moved = [i for i in range(2) if step_rad[i] != 0.0]
    np.testing.assert_allclose(effort[moved], np.array(expected_nm)[moved], rtol=0, atol=1e-9)
    np.testing.assert_allclose(effort[held], 0.0, atol=1e-9)


def test_the_planar_bounds_are_the_pr2_joints_mirrored() -> None:
    """The elbow's planar bounds are minus the flex joint's, with the soft limits swapped."""
    flex = (100.0, 3.0, -2.3213 + 0.2, 0.0 - 0.15, 0.6 * 5.5, 30.0)
    rng = np.random.default_rng(1)
    for q, v in zip(rng.uniform(0.0, 2.3213, 50), rng.normal(0.0, 2.0, 50), strict=True):
        lo, hi = effort_bounds(q, v, *ELBOW_SAFETY.as_args())
        flex_lo, flex_hi = effort_bounds(-q, -v, *flex)
        assert (lo, hi) == pytest.approx((-flex_hi, -flex_lo), abs=1e-12)
    # at rest inside the soft limits: k_velocity V either way
    assert effort_bounds(1.0, 0.0, *SHOULDER_SAFETY.as_args()) == pytest.approx((-20.88, 20.88))
    assert effort_bounds(1.0, 0.0, *ELBOW_SAFETY.as_args()) == pytest.approx((-9.9, 9.9))
