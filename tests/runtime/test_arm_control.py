"""The scalar IK/FK of the arm controller agree with teleoplab.arm's vectorised ones."""

from __future__ import annotations

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.runtime.arm_control import ArmController, fk


def test_scalar_ik_matches_the_arm_library_and_round_trips():
    ctl = ArmController(PR2_RIGHT_ARM)
    rng = np.random.default_rng(3)
    pts = rng.uniform([-1.0, -0.2], [1.0, 1.0], (400, 2))
    reach = PR2_RIGHT_ARM.reachable(pts)
    assert 50 < reach.sum() < 400
    for (x, y), ok in zip(pts, reach, strict=True):
        cmd = ctl.ik(float(x), float(y))
        assert (cmd is not None) == bool(ok)
        if ok:
            q = PR2_RIGHT_ARM.ik((x, y))
            assert np.allclose((cmd.q0_rad, cmd.q1_rad), q, atol=1e-12)
            assert np.allclose(fk(PR2_RIGHT_ARM, cmd.q0_rad, cmd.q1_rad), (x, y), atol=1e-12)


def test_clamp_lands_in_the_workspace_and_unreachable_commands_hold():
    ctl = ArmController(PR2_RIGHT_ARM)
    x, y = ctl.clamp(2.0, 2.0)
    assert PR2_RIGHT_ARM.reachable((x, y)) and ctl.clamp(0.1, 0.6) == (0.1, 0.6)
    first = ctl.step(0.1, 0.6)
    assert ctl.step(3.0, 0.0) == first


def test_the_one_point_workspace_paths_give_the_arm_librarys_bits():
    """The supervisor's clamp near the workspace edge: reachable_point and clamp_point are
    PlanarArm.reachable and clamp_to_workspace on one point, to the bit (the chain's samples
    must not change with the faster path)."""
    from teleoplab.arm import clamp_to_workspace
    from teleoplab.arm.workspace import workspace_boundary
    from teleoplab.runtime.arm_control import clamp_point, reachable_point

    arm, rng = PR2_RIGHT_ARM, np.random.default_rng(7)
    edge = workspace_boundary(arm, 400)[:-1]
    near = edge + rng.normal(0.0, 0.01, edge.shape)  # both sides of every edge and corner
    on = edge + rng.normal(0.0, 1e-9, edge.shape)  # within the reach tolerance
    far = rng.uniform([-1.2, -1.2], [1.2, 1.2], (1000, 2))
    pts = np.vstack((near, on, far))
    reach, clamped = arm.reachable(pts), clamp_to_workspace(arm, pts)
    assert 0 < reach.sum() < len(pts)
    for (x, y), ok, (cx, cy) in zip(pts.tolist(), reach, clamped.tolist(), strict=True):
        assert reachable_point(arm, x, y) == bool(ok)
        assert clamp_point(arm, x, y) == (cx, cy)  # float equality: the same bits
    ctl = ArmController(arm)
    assert [ctl.clamp(x, y) for x, y in pts.tolist()] == [tuple(p) for p in clamped.tolist()]
