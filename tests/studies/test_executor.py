"""The executor: results in spec order, the same locally and on Dask, failures kept apart."""

from __future__ import annotations

import time

import numpy as np
import pytest

from teleoplab.studies import executor
from teleoplab.studies.executor import SubjectsFailedError, run_subjects, subject_rng
from teleoplab.studies.progress import report_progress

STUDY_SEED = 1234


def _simulate(index: int) -> np.ndarray:
    """A stand-in subject: random numbers drawn only from (study seed, index)."""
    return subject_rng(STUDY_SEED, index).normal(size=5)


def _fail_on_two(index: int) -> int:
    if index == 2:
        raise ValueError("subject two stumbled")
    return index * 10


def _reporting(index: int) -> int:
    for step in range(3):
        report_progress(step + 1, 3)
        time.sleep(0.02)
    return index


@pytest.mark.parametrize("workers", [0, 2])
def test_each_running_subject_gets_its_own_bar(workers, capsys):
    assert run_subjects(_reporting, range(2), workers=workers, desc="people") == [0, 1]
    err = capsys.readouterr().err
    assert "people #0" in err and "people #1" in err and "people: 100%" in err


def test_local_processes_match_inline_in_spec_order():
    inline = run_subjects(_simulate, range(4), workers=0, progress=False)
    pooled = run_subjects(_simulate, range(4), workers=2, progress=False)
    np.testing.assert_array_equal(np.stack(inline), np.stack(pooled))
    # Different subjects get different streams.
    assert not np.allclose(inline[0], inline[1])


@pytest.mark.slow
def test_dask_cluster_matches_local_processes():
    distributed = pytest.importorskip("distributed")
    local = run_subjects(_simulate, range(4), workers=2, progress=False)
    with distributed.LocalCluster(
        host="127.0.0.1",
        protocol="tcp",
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        dashboard_address=None,
    ) as cluster:
        remote = run_subjects(
            _simulate, range(4), scheduler=cluster.scheduler_address, progress=False
        )
    np.testing.assert_array_equal(np.stack(local), np.stack(remote))


@pytest.mark.parametrize("workers", [0, 2])
def test_a_failing_subject_is_named_and_the_rest_are_kept(workers):
    with pytest.raises(SubjectsFailedError, match="subject 2: ValueError") as info:
        run_subjects(_fail_on_two, range(4), workers=workers, progress=False)
    assert list(info.value.failures) == [2]
    assert info.value.results == [0, 10, None, 30]


def test_dask_failure_is_named_and_the_rest_are_kept():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            host="127.0.0.1", protocol="tcp", n_workers=1, processes=False, dashboard_address=None
        ) as cluster,
        pytest.raises(SubjectsFailedError) as info,
    ):
        run_subjects(_fail_on_two, range(4), scheduler=cluster.scheduler_address, progress=False)
    assert info.value.results == [0, 10, None, 30]


def test_unreachable_scheduler_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(executor, "DASK_CONNECT_TIMEOUT_S", 0.5)
    with pytest.raises(ValueError, match="could not reach the Dask scheduler"):
        run_subjects(_simulate, range(2), scheduler="tcp://127.0.0.1:9", progress=False)
