# ruff: noqa: RUF005  (numpy array + list is vector addition here, not list concatenation)
"""Each counted event of Table 5.2 has a scenario that produces it and one that does not.

The scenarios script the robot (hand path and gripper force) in the physics scene; the
experimenter's tally only watches, as it does in a study."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from teleoplab.sim import mjcf
from teleoplab.sim.scene import PickPlaceScene, target_surface_m
from teleoplab.studies.pick_and_place.events import EventTally
from teleoplab.studies.pick_and_place.seen import LocalScene
from teleoplab.studies.pick_and_place.trial import world_view

Path = Callable[[float], tuple[np.ndarray, float, float]]  # t -> (hand, aperture, max effort)
OPEN_M = mjcf.MAX_APERTURE_M
BLOCK_W = 0.05


def run(obj: str, path: Path, seconds: float) -> dict[str, int]:
    """Script the robot: hand target, and the PR2-style aperture PD with an effort cap."""
    scene = PickPlaceScene(obj)
    seen = LocalScene(scene)  # the experimenter sees the scene itself
    scene.data.qpos[scene.qadr_hand] = path(0.0)[0]
    tally = EventTally(goal_xy_m=target_surface_m("blue")[:2], wall=scene.wall)
    sd = scene.data.sensordata
    for k in range(int(seconds / 0.01)):
        hand, aperture, cap = path(k * 0.01)
        if max(scene.finger_forces_n()) < 0.05:
            cap = mjcf.STALL_FORCE_N  # the jaws move at full speed until they touch
        scene.data.ctrl[scene.act_hand] = hand
        for _ in range(10):
            effort = 1e4 * (aperture - scene.aperture_m()) - 1e3 * sd[scene.sensors.aperture_rate]
            if aperture == 0.0:
                effort = -cap  # a plain squeeze at the effort cap
            scene.data.ctrl[scene.act_gripper] = float(np.clip(effort, -cap, cap))
            scene.step(1)
        scene.update_cup_plasticity()
        tally.observe(world_view(seen, float(scene.data.time)))
        if tally.object_lost:
            break
    tally.finish(world_view(seen, float(scene.data.time)))  # as a trial's end does
    return tally.counts()


def _lerp(a: np.ndarray, b: np.ndarray, t: float, t0: float, t1: float) -> np.ndarray:
    s = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    s = s * s * (3 - 2 * s)
    return a + (b - a) * s


WHITE = np.array([*mjcf.WHITE_XY_M, 0.03])
BEHIND = WHITE + [-0.12, 0.0, 0.0]
LIFTED = WHITE + [0, 0, 0.07]
ABOVE_BLUE = np.array([*mjcf.BLUE_XY_M, 0.03 + 0.02 + 0.03])
ON_BLUE = np.array([*mjcf.BLUE_XY_M, 0.03 + 0.02 - 0.002])


def pick(
    aperture_m: float,
    cap_n: float = 30.0,
    *,
    at: np.ndarray = WHITE,
    then: Path | None = None,
    lift_s: float = 0.6,
) -> Path:
    """Approach ``at``, close toward ``aperture_m`` with an effort cap, lift; then ``then``."""

    def path(t: float) -> tuple[np.ndarray, float, float]:
        if then is not None and t >= 3.0:
            return then(t)
        hand = _lerp(at + [-0.12, 0, 0], at, t, 0.0, 0.7)
        if lift_s > 0:
            hand = _lerp(hand, at + [0, 0, 0.07], t, 2.2, 2.2 + lift_s)
        elif t >= 2.2:  # a jerk: the hand target ramps up at 0.35 m/s from rest
            hand = hand + [0, 0, min(0.35 * (t - 2.2), 0.07)]
        if t < 0.75:
            return hand, OPEN_M, 10.0
        if aperture_m == 0.0 and t < 1.95:  # squeeze hard first, then ease to the cap
            return hand, aperture_m, mjcf.STALL_FORCE_N
        return hand, aperture_m, cap_n

    return path


def carry_then(final: np.ndarray, release_at: float) -> Path:
    def path(t: float) -> tuple[np.ndarray, float, float]:
        hand = _lerp(LIFTED, ABOVE_BLUE, t, 3.0, 4.0)
        hand = _lerp(hand, final, t, 4.2, 4.8)
        return (hand, OPEN_M, 10.0) if t > release_at else (hand, 0.03, 30.0)

    return path


def sweep(bottom_m: float) -> Path:
    """Carry the held block toward the blue target with its base ``bottom_m`` above the table
    (the platform's top is at 2 cm): too low and its side bumps the platform's rim."""
    low = WHITE + [0.0, 0.0, bottom_m]

    def path(t: float) -> tuple[np.ndarray, float, float]:
        hand = _lerp(LIFTED, low, t, 3.0, 3.3)
        hand = _lerp(hand, low + [0.0, -0.26, 0.0], t, 3.4, 4.4)
        return hand, 0.0, 3.0

    return path


def push(to_x: float, z: float) -> Path:
    return lambda t: (_lerp(BEHIND + [0, 0, z], WHITE + [to_x, 0, z], t, 0, 1), OPEN_M, 10.0)


CUP_W = 0.066
OFF_CENTRE = WHITE + [0.0, 0.02, 0.0]  # one jaw reaches the block well before the other

SCENARIOS: dict[str, tuple[tuple[str, Path, float], tuple[str, Path, float]]] = {
    "knocked_over": (("block", push(0.08, 0.06), 2.0), ("block", push(-0.09, 0.06), 2.0)),
    "failed_pickup": (("block", pick(0.0, 0.3, at=OFF_CENTRE), 3.0), ("block", pick(0.03), 3.0)),
    "small_deformation": (("cup", pick(CUP_W - 0.012), 3.0), ("cup", pick(CUP_W - 0.002), 3.0)),
    "crush": (("cup", pick(CUP_W - 0.04), 3.0), ("cup", pick(CUP_W - 0.012), 3.0)),
    "unstable_grasp": (
        ("block", pick(0.0, 3.0, then=sweep(0.012)), 5.0),  # bumps the platform
        ("block", pick(0.0, 3.0, then=sweep(0.035)), 5.0),
    ),
    "drop": (
        ("block", pick(0.03, then=lambda t: (LIFTED, OPEN_M, 10.0)), 4.0),
        (
            "block",
            pick(
                0.03,
                then=lambda t: (
                    _lerp(LIFTED, WHITE, t, 3.0, 3.5),
                    *((OPEN_M, 10.0) if t > 3.7 else (0.03, 30.0)),
                ),
            ),
            4.5,
        ),
    ),
    "drop_on_placement": (
        ("block", pick(0.03, then=carry_then(ABOVE_BLUE, 4.3)), 5.5),
        ("block", pick(0.03, then=carry_then(ON_BLUE, 5.0)), 6.0),
    ),
    "hand_hits_table": (
        ("block", lambda t: (_lerp(BEHIND, BEHIND + [0, 0, -0.04], t, 0, 0.5), OPEN_M, 10.0), 1.0),
        ("block", lambda t: (_lerp(BEHIND, BEHIND + [0, 0, 0.02], t, 0, 0.5), OPEN_M, 10.0), 1.0),
    ),
}


@pytest.mark.parametrize("event", sorted(SCENARIOS))
def test_scenario_produces_the_event(event: str) -> None:
    obj, path, seconds = SCENARIOS[event][0]
    assert run(obj, path, seconds)[event] >= 1


@pytest.mark.parametrize("event", sorted(SCENARIOS))
def test_counter_scenario_does_not(event: str) -> None:
    obj, path, seconds = SCENARIOS[event][1]
    assert run(obj, path, seconds)[event] == 0


def test_a_release_above_the_target_is_a_drop_on_placement_never_an_unstable_grasp() -> None:
    """§5.4.2: unstable means moved in the hand without falling; the block let go 1 cm above
    the target falls, and the tally sees it where the fingers left it, not 50 ms later."""
    counts = run("block", pick(0.03, then=carry_then(ON_BLUE + [0, 0, 0.012], 5.0)), 6.0)
    assert counts["drop_on_placement"] == 1 and counts["unstable_grasp"] == 0
