"""The compiled arm against the 1 ms MuJoCo reference on the same trials (issue 19, item 4).

One step from states across the workspace, at the effort limits, under the PR2 safety limits
(inside the soft limits and at speed) and past the joint limits, agrees with ``mj_step`` to
rounding; a block of targeting trials on the chain (same person,
seed, mapping) gives the same events, the same joint angles and hand paths within 1e-9, and the
same per-trial metrics (3.4.1) within 1e-6 relative. (The closed loop of a whole study
amplifies differences: docs/targeting-study.md, "Physics".)
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pandas as pd
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.io.sessionlog import SessionLogWriter, read_session
from teleoplab.mapping import CartesianScaling
from teleoplab.operator import draw_person
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.operator.reaching import ReachingOperator
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.sim.planar_arm import SimulatedPlanarArm, geometry_of
from teleoplab.sim.planar_arm_compiled import CompiledPlanarArm, _step, arm_parameters
from teleoplab.sim.pr2_safety import ELBOW_SAFETY, SHOULDER_SAFETY
from teleoplab.studies.targeting.metrics import score_session
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import TargetingConfig, run_block

CONFIG = TargetingConfig(n_sets=1, targets_per_set=6)
HOME_NEAR_ELBOW_LIMIT_XY_M = (0.19, 0.35)  # a flexed elbow: past its soft limit


def test_one_step_is_mujocos_within_its_solver_tolerance() -> None:
    geometry = geometry_of(PR2_RIGHT_ARM)
    mj = SimulatedPlanarArm(geometry)
    model, data = mj.model, mj.data
    p = arm_parameters(geometry, mj.timestep_s)
    (s_lo, s_hi), (e_lo, e_hi) = model.jnt_range
    rng = np.random.default_rng(4)
    soft = [(s.soft_lower_rad, s.soft_upper_rad) for s in (SHOULDER_SAFETY, ELBOW_SAFETY)]
    past_limit = clamped = safety = 0
    for k in range(400):
        near = np.array([rng.choice([s_lo, s_hi]), rng.choice([e_lo, e_hi])])
        near += rng.uniform(-3e-3, 3e-3, 2)
        inside = rng.uniform((s_lo, e_lo), (s_hi, e_hi))
        edge = [lo if n < (lo + hi) / 2 else hi for (lo, hi), n in zip(soft, near, strict=True)]
        in_soft_margin = rng.uniform(np.minimum(edge, near), np.maximum(edge, near))
        q = np.where([k % 3 == 0, k % 2 == 0], near, inside)
        q = in_soft_margin if k % 5 == 0 else q
        v = rng.normal(0.0, 0.5 if k % 7 else 2.5, 2)
        ctrl = np.r_[q + rng.normal(0.0, 0.01 if k % 4 else 0.2, 2), rng.normal(0.0, 0.5, 2)]
        mujoco.mj_resetData(model, data)
        data.qpos[:], data.qvel[:], data.ctrl[:] = q, v, ctrl
        mj.apply_safety()
        mujoco.mj_step(model, data)
        state = np.r_[q, v, np.zeros(4)]  # and the counters, the efforts
        _step(state, p, *ctrl)
        np.testing.assert_allclose(state[2:4], data.qvel, rtol=0, atol=1e-13)
        np.testing.assert_allclose(state[:2], data.qpos, rtol=0, atol=1e-15)
        past_limit += state[4] > 0
        at_bound = np.abs(data.qfrc_actuator[:, None] - model.jnt_actfrcrange) < 1e-12
        clamped += np.any(at_bound)
        safety += state[5] > 0
        np.testing.assert_allclose(state[6:], data.qfrc_actuator, rtol=0, atol=1e-12)
    # the nonlinear parts acted, and the PD's derivative unclipped too
    assert past_limit > 50 and 100 < clamped < 380 and safety > 100


def _block(engine: str, path: Path) -> tuple[object, object]:
    rng = np.random.default_rng(3)
    person = with_reach_traits(draw_person(rng, "s01"), rng)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array(HOME_NEAR_ELBOW_LIMIT_XY_M), 0.0))
    hand0 = op.hand_at(np.array([0.0]))  # mapped onto the start near the limit (the means)
    scale, spread = PR2_RIGHT_ARM.reach_m / person.body.arm_length_m, np.array([[-0.1], [0.1]])
    mapping = CartesianScaling(
        human_arm_length_m=person.body.arm_length_m, robot_arm_length_m=PR2_RIGHT_ARM.reach_m
    ).fit(hand0 + spread, np.array([HOME_NEAR_ELBOW_LIMIT_XY_M]) + scale * spread)
    robot = create_device("robot", "sim", BackendContext(), engine=engine)
    with SessionLogWriter(path, {}) as log:
        recorder = RuntimeRecorder(log, 1000.0, CONFIG.rate_hz)
        run_block(recorder, op, mapping, "cartesian", TargetGenerator(PR2_RIGHT_ARM, rng),
                  CONFIG, robot=robot)  # fmt: skip
    return robot, read_session(path)


@pytest.fixture(scope="module")
def blocks(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    folder = tmp_path_factory.mktemp("physics")
    return {engine: _block(engine, folder / f"{engine}.mcap") for engine in ("mujoco", "compiled")}


def test_a_block_of_trials_is_the_references(blocks) -> None:  # type: ignore[no-untyped-def]
    (_, ref), (robot, fast) = blocks["mujoco"], blocks["compiled"]
    assert [(e.t_s, e.kind) for e in fast.events] == [(e.t_s, e.kind) for e in ref.events]
    for name in ("hand", "robot_command", "robot_hand"):
        a, b = ref.streams[name], fast.streams[name]
        np.testing.assert_array_equal(b.t_s, a.t_s)
        np.testing.assert_allclose(b.values, a.values, rtol=0, atol=1e-9, err_msg=name)
    hand = ref.streams["robot_hand"]
    # the block works inside the elbow's soft limit, where the PR2 safety limits bind
    assert np.max(hand.column("q1_rad")) > ELBOW_SAFETY.soft_upper_rad
    sim = robot._joints.sim
    assert isinstance(sim, CompiledPlanarArm) and sim.safety_steps > 1000


def test_the_trials_metrics_are_the_references(blocks) -> None:  # type: ignore[no-untyped-def]
    ref, fast = score_session(blocks["mujoco"][1]), score_session(blocks["compiled"][1])
    assert len(ref) == CONFIG.targets_per_set
    pd.testing.assert_frame_equal(fast, ref, check_exact=False, rtol=1e-6, atol=1e-9)
