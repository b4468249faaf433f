"""Fuzzing every file and message edge with hypothesis: read or refused, never a crash.

Each edge of :mod:`tests.file_edges` reads damaged variants of a valid file (byte flips, cuts,
repeats; JSON values of the wrong type, huge integers, deep nesting) and must either read it
or raise one :class:`~teleoplab.errors.TeleoplabError`, within a time limit. Derandomized and
bounded, so every run tries the same inputs. ``bench/fuzz_file_edges.py`` runs the same
mutations at length and counts the outcomes.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .file_edges import EDGES, mutate, outcome

FAST = ["mapping", "mapping_3d", "protocol", "kept_calibration", "xy_csv", "recording_csv",
        "session_log", "console_pointer", "console_answer", "console_start",
        "power_store"]  # fmt: skip
SLOW = ["recording_mcap", "recording_xdf", "recording_c3d"]  # a child process per C3D read
ROS = ["recording_bag"]  # ROS 1 bags: Debian's rosbag (the ROS test run)


def _fuzz(name: str, tmp_path_factory: pytest.TempPathFactory, examples: int) -> None:
    edge = EDGES[name]
    path = edge.write_seed(tmp_path_factory.mktemp(name))
    seed = path.read_bytes()
    assert outcome(edge, path)[0] == "ok"  # the seed itself is a good file

    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
    @given(st.randoms(use_true_random=False))
    def read_damaged(r: random.Random) -> None:
        path.write_bytes(mutate(edge, seed, r))
        kind, exc = outcome(edge, path, timeout_s=60.0)
        assert kind in ("ok", "clear"), f"{name}: {kind} {type(exc).__name__}: {exc}"

    read_damaged()


@pytest.mark.parametrize("name", FAST)
def test_a_damaged_file_is_read_or_refused(name: str, tmp_path_factory) -> None:
    _fuzz(name, tmp_path_factory, examples=25)


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_a_damaged_recording_is_read_or_refused(name: str, tmp_path_factory) -> None:
    _fuzz(name, tmp_path_factory, examples=12)


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize("name", ROS)
def test_a_damaged_bag_is_read_or_refused(name: str, tmp_path_factory) -> None:
    from .calibration.test_rosbag import require_rosbag

    require_rosbag()
    _fuzz(name, tmp_path_factory, examples=8)


def test_every_edge_is_fuzzed() -> None:
    assert sorted(FAST + SLOW + ROS) == sorted(EDGES)


def test_the_mutations_are_damage(tmp_path: Path) -> None:
    edge = EDGES["mapping"]
    seed = edge.write_seed(tmp_path).read_bytes()
    r = random.Random(0)
    assert sum(mutate(edge, seed, r) != seed for _ in range(20)) >= 18
