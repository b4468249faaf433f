"""The grid on a Dask cluster: the same numbers as in this process, and a worker killed
mid-run loses only the studies it held (the scheduler reruns them elsewhere)."""

import os
import signal

import pandas as pd
import pytest

from teleoplab.errors import ConfigError
from teleoplab.studies.power import cluster
from teleoplab.studies.power.grid import run_power
from teleoplab.studies.power.plan import PowerPlan
from tests.studies.power.synthetic import STUDY

NUMBERS = ["family", "effect", "p", "p_corrected", "effect_size", "subjects", "seed"]


@pytest.mark.slow
def test_a_worker_killed_mid_run_costs_only_its_studies(tmp_path):
    distributed = pytest.importorskip("distributed")
    p = PowerPlan(STUDY, STUDY.Config(hold_s=0.5), (4, 6), 2)
    inline = run_power(p, tmp_path / "inline", workers=0, progress=False)
    killed = []
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 host="127.0.0.1", dashboard_address=None) as local,
        distributed.Client(local, set_as_default=False) as watcher,
    ):  # fmt: skip

        def kill_a_busy_worker(task, result):
            if killed:
                return
            pids = watcher.run(os.getpid)
            busy = [addr for addr, keys in watcher.processing().items() if keys]
            victim = pids[busy[0]] if busy else next(iter(pids.values()))
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

        remote = run_power(p, tmp_path / "remote", scheduler=local.scheduler_address,
                           progress=False, on_stored=kill_a_busy_worker)  # fmt: skip
    assert killed
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)
    assert len(remote) == len(inline)
    pd.testing.assert_frame_equal(remote[NUMBERS], inline[NUMBERS])


def test_an_unreachable_scheduler_and_a_bad_address_are_clear_errors(monkeypatch, tmp_path):
    pytest.importorskip("distributed")
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 0.5)
    p = PowerPlan(STUDY, STUDY.Config(), (4,), 1)
    with pytest.raises(ConfigError, match="could not reach the Dask scheduler"):
        run_power(p, tmp_path, scheduler="tcp://127.0.0.1:9", progress=False)
    with pytest.raises(ConfigError, match="address like tcp://"):
        run_power(p, tmp_path, scheduler="127.0.0.1:8786", progress=False)
