"""The cup's force-displacement curve against its specification (Fig. 5.3's shape), the
gripper's stall on the rigid block, and the physics guard."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from teleoplab.sim import mjcf
from teleoplab.sim.objects import CupWallSpec
from teleoplab.sim.scene import PickPlaceScene


def _grasp_pose(scene: PickPlaceScene, z: float = 0.05) -> None:
    pos = np.array([*mjcf.WHITE_XY_M, z])
    scene.data.qpos[scene.qadr_hand] = pos
    scene.data.ctrl[scene.act_hand] = pos
    scene.step(100)


def _squeeze_slowly(scene: PickPlaceScene, seconds: float, rate_m_s: float = 0.01):
    """Close at a quasi-static rate with a stiff aperture servo; record deflection and force."""
    d = scene.data
    target = scene.aperture_m()
    out = []
    for _ in range(int(seconds / 0.01)):
        target -= rate_m_s * 0.01
        for _ in range(10):
            d.ctrl[scene.act_gripper] = np.clip(
                3000.0 * (target - scene.aperture_m()), -mjcf.STALL_FORCE_N, mjcf.STALL_FORCE_N
            )
            scene.step(1)
        scene.update_cup_plasticity()
        out.append(
            (
                max(scene.wall_deflection_m()),
                float(np.mean(scene.finger_forces_n())),
                scene.wall_dent_m(),
            )
        )
    return np.array(out)


def test_cup_force_displacement_matches_its_specification() -> None:
    scene = PickPlaceScene("cup")
    _grasp_pose(scene)
    curve = _squeeze_slowly(scene, 5.0)
    touching = curve[:, 1] > 0.05
    deflection, force = curve[touching, 0], curve[touching, 1]
    spec = scene.wall.quasi_static_curve(deflection)
    # compliant, then buckling: the measured curve follows the specification within 15 % + 0.3 N
    assert np.all(np.abs(force - spec) < 0.15 * spec + 0.3)
    peak = int(np.argmax(force))
    assert force[peak] == pytest.approx(scene.wall.buckle_n, rel=0.15)
    assert deflection[peak] == pytest.approx(scene.wall.buckle_deflection_m, rel=0.3)
    assert force[-1] < 0.8 * force[peak]  # the force drops after buckling
    assert curve[-1, 2] >= scene.wall.crush_m  # squeezed this far, the cup is crushed


def test_cup_specification_has_the_buckling_shape() -> None:
    wall = CupWallSpec()
    d = np.linspace(0, 0.02, 201)
    f = wall.quasi_static_curve(d)
    rising = d < wall.buckle_deflection_m
    assert np.all(np.diff(f[rising]) > 0)
    assert f.max() == pytest.approx(wall.buckle_n + wall.k_post_n_per_m * wall.buckle_deflection_m)
    assert f[-1] < 0.8 * f.max()


def test_gripper_closed_on_the_block_stalls_at_its_force() -> None:
    scene = PickPlaceScene("block")
    _grasp_pose(scene)
    scene.data.ctrl[scene.act_gripper] = -mjcf.STALL_FORCE_N
    scene.step(2000)
    left, right = scene.finger_forces_n()
    assert left == pytest.approx(mjcf.STALL_FORCE_N, rel=0.02)
    assert right == pytest.approx(mjcf.STALL_FORCE_N, rel=0.02)
    assert scene.aperture_m() == pytest.approx(2 * scene.object.half_width_m, abs=0.001)
    rate = abs(float(scene.data.sensordata[scene.sensors.aperture_rate]))
    assert rate < 1e-4  # stalled


def test_free_gripper_closes_no_faster_than_the_pr2() -> None:
    scene = PickPlaceScene("block")
    scene.data.ctrl[scene.act_gripper] = -mjcf.STALL_FORCE_N
    scene.step(500)
    rate = -float(scene.data.sensordata[scene.sensors.aperture_rate])
    assert rate == pytest.approx(0.04, rel=0.05)


def test_physics_guard_reports_nan_and_blow_up() -> None:
    scene = PickPlaceScene("block")
    assert scene.physics_problem() is None
    scene.data.qvel[scene.vadr_object] = np.nan
    assert "non-finite" in scene.physics_problem()
    scene.reset()
    scene.data.qvel[scene.vadr_object] = 500.0
    assert "blow-up" in scene.physics_problem()


def test_physics_guard_reports_deep_penetration() -> None:
    scene = PickPlaceScene("block")
    _grasp_pose(scene, z=0.03)
    scene.data.qpos[scene.qadr_fingers] = 0.0  # jaws shut through the 5 cm block
    mujoco.mj_forward(scene.model, scene.data)
    assert "penetration" in scene.physics_problem()


def _contacts_by_masks(scene: PickPlaceScene) -> tuple[bool, bool]:
    """The question ``hand_contacts`` answers, asked of every contact with geom-id masks."""
    n, c = scene.data.ncon, scene.data.contact
    g1, g2 = c.geom1[:n], c.geom2[:n]
    hand = np.isin(g1, scene.geoms_hand) | np.isin(g2, scene.geoms_hand)
    support = np.isin(g1, scene.geoms_support) | np.isin(g2, scene.geoms_support)
    obj = np.isin(g1, scene.geoms_object) | np.isin(g2, scene.geoms_object)
    return bool((hand & support).any()), bool((hand & obj).any())


@pytest.mark.parametrize("object_name", ["block", "cup"])
def test_hand_contacts_name_what_the_hand_touches(object_name: str) -> None:
    scene = PickPlaceScene(object_name)
    seen = {scene.hand_contacts()}  # at home: the object stands alone
    _grasp_pose(scene, z=0.03)
    scene.data.ctrl[scene.act_gripper] = -mjcf.STALL_FORCE_N
    scene.step(1200)  # the jaws closed on the object (0.04 m/s at stall)
    seen.add(scene.hand_contacts())
    assert scene.hand_contacts() == _contacts_by_masks(scene)
    scene.reset()
    pose = np.array([-0.2, 0.3, -0.004])  # the palm pressed into the table, far from the object
    scene.data.qpos[scene.qadr_hand] = pose
    mujoco.mj_forward(scene.model, scene.data)
    assert scene.hand_contacts() == _contacts_by_masks(scene)
    seen.add(scene.hand_contacts())
    assert seen == {(False, False), (False, True), (True, False)}
