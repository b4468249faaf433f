"""Shared pieces of the runtime tests: one short pick-and-place session on the runtime (a
Cartesian log, reused by every test that reads one) and a log copier that tampers one value."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from teleoplab.haptics import HapticModes
from teleoplab.io.sessionlog import SessionLogWriter, read_session

if TYPE_CHECKING:
    from .ros1_world import RosWorld
    from .ros2_world import Ros2World

GRIP_ONLY = HapticModes(grip=True, contact=False, vibration=False)
# reach, grasp and lift (at 5.2 s for seed 0: the person waits to see the gripper at rest
# before each correction, operator/grasping.py), then the trial is cut short (fast)
PICK_AND_PLACE_TRIAL_S = 6.5


@pytest.fixture(scope="session")
def pick_and_place_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One grip-only pick-and-place trial of a simulated person on the runtime (5 s)."""
    from teleoplab.studies.pick_and_place.live import (
        RuntimeTrials,
        run_pick_and_place_session,
    )

    path = tmp_path_factory.mktemp("pp") / "runtime.mcap"
    spec = RuntimeTrials(modes=GRIP_ONLY, trials=1, max_trial_s=PICK_AND_PLACE_TRIAL_S, seed=0)
    result, protocol = run_pick_and_place_session(spec, path)
    # the protocol ended the run itself, at the trial's cut
    assert protocol.done and result.ticks < (PICK_AND_PLACE_TRIAL_S + 0.5) * 1000
    return path


@pytest.fixture(scope="session")
def ros1_world(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RosWorld]:
    """roscore, the PR2 twin and a mocap hand (tests/runtime/ros1_world.py); skips without ROS."""
    from .ros1_world import RosWorld

    world = RosWorld(tmp_path_factory.mktemp("ros1"))
    yield world
    world.close()


@pytest.fixture(scope="session")
def ros2_world() -> Iterator[Ros2World]:
    """A robot and a mocap hand over DDS in another process (tests/runtime/ros2_world.py)."""
    from .ros2_world import Ros2World

    world = Ros2World()
    yield world
    world.close()


def copy_log(
    src: Path,
    dst: Path,
    *,
    change: tuple[str, str, int, float] | None = None,
    drop_metadata: tuple[str, ...] = (),
    set_metadata: dict[str, Any] | None = None,
) -> Path:
    """Rewrite a session log, optionally with one value moved (``(stream, field, row,
    delta)``: a corrupted recording), metadata keys left out or set."""
    s = read_session(src)
    skip = {"format_version", "software_version", *drop_metadata}
    meta = {k: v for k, v in s.metadata.items() if k not in skip} | (set_metadata or {})
    with SessionLogWriter(dst, meta) as log:
        for stream in s.streams.values():
            log.add_stream(stream.spec)
            values = stream.values.copy()
            if change is not None and stream.name == change[0]:
                _, field, row, delta = change
                values[row, stream.fields.index(field)] += delta
            if len(stream):
                log.write_block(stream.name, stream.t_s, values)
        for e in s.events:
            log.event(e.t_s, e.kind, e.data)
    return dst
