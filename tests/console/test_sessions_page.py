"""The sessions index and folder pages (issue 23, case 5), and the results page's counts."""

from __future__ import annotations

import asyncio
import os
from pathlib import Path
from types import SimpleNamespace

import aiohttp
import pandas as pd
from wsclient import base_url, running_console

from teleoplab.console.participants import ParticipantRegistry, next_run_index
from teleoplab.console.results import _counts, _small_n_caveat, metric_label
from teleoplab.console.sessions import sessions_page


def _study_folder(out: Path) -> None:
    """What a participant's runs leave in --out (names as the activities write them)."""
    run = out / "P01" / "targeting-1"
    (run / "results" / "figures").mkdir(parents=True)
    (out / "P01" / "calibration-1.mcap").write_bytes(b"x")
    (out / "P01" / "targeting-1.mcap").write_bytes(b"x")
    (run / "results" / "index.html").write_text("<html></html>")
    (run / "results" / "figures" / "fig3_6.png").write_bytes(b"png")
    (run / "results" / "trials.csv").write_text("a\n1\n")
    (out / "console-20261225-010000").mkdir()  # a start with no runs: not listed
    os.utime(out / "P01" / "calibration-1.mcap", (1, 1))  # ran first


def test_the_index_lists_every_run_with_its_results_figures_tables_and_log(tmp_path: Path):
    _study_folder(tmp_path)
    page = sessions_page(tmp_path)
    assert page.index("calibration-1.mcap") < page.index("targeting-1.mcap")  # in run order
    for href in ("/files/P01/targeting-1.mcap", "/files/P01/targeting-1/results/index.html",
                 "/files/P01/targeting-1/results/figures/fig3_6.png",
                 "/files/P01/targeting-1/results/trials.csv", "/files/P01/"):  # fmt: skip
        assert f'href="{href}"' in page
    assert "console-20261225-010000" not in page and "<main>" in page and 'lang="en"' in page
    assert "No runs yet" in sessions_page(tmp_path / "empty")


def test_the_server_serves_the_index_and_folder_pages_and_nothing_outside(tmp_path: Path):
    _study_folder(tmp_path)

    async def scenario():
        async with running_console(tmp_path) as con, aiohttp.ClientSession() as http:
            base = base_url(con)
            out = {}
            for path in ("/sessions", "/files/P01/", "/files/P01", "/participant",
                         "/files/P01/../../etc/", "/files/P01/nothing/"):  # fmt: skip
                async with http.get(base + path, allow_redirects=False) as r:
                    out[path] = (r.status, await r.text(), r.headers.get("Location"))
            return out

    got = asyncio.run(scenario())
    assert got["/sessions"][0] == 200 and "targeting-1.mcap" in got["/sessions"][1]
    status, text, _ = got["/files/P01/"]
    assert status == 200 and "targeting-1/" in text and "calibration-1.mcap" in text
    assert got["/files/P01"][0] == 302 and got["/files/P01"][2] == "/files/P01/"
    assert got["/participant"][0] == 200 and "participant.js" in got["/participant"][1]
    assert got["/files/P01/../../etc/"][0] == 404 and got["/files/P01/nothing/"][0] == 404


def test_participants_get_the_next_index_and_runs_number_from_the_files(tmp_path: Path):
    registry = ParticipantRegistry(tmp_path)
    assert [registry.index_of(p) for p in ("P01", "P02", "P01", "P03")] == [0, 1, 0, 2]
    assert ParticipantRegistry(tmp_path).index_of("P02") == 1  # kept across restarts
    _study_folder(tmp_path)
    assert next_run_index(tmp_path / "P01", "targeting") == 2
    assert next_run_index(tmp_path / "P01", "free") == 1
    assert next_run_index(tmp_path / "P09", "free") == 1


def test_results_say_how_many_trials_were_scored_dropped_and_unscorable_and_why():
    error = ["", "", "", "the hand is already moving when the trial starts: its speed 0.2",
             "the hand is already moving when the trial starts: its speed 0.3",
             "the hand never stops: its speed is 0.1"]  # fmt: skip
    table = pd.DataFrame({"error": error, "mapping": ["a", "a", "b", "a", "b", "b"]})
    results = SimpleNamespace(kept_trials=table.iloc[:2], mappings=["a", "b"])
    text = _counts(table, results)
    assert "6 trials: 3 scored, of which 2 kept and 1 dropped" in text
    assert "3 could not be scored" in text
    assert "2: the hand is already moving when the trial starts" in text
    assert "1: the hand never stops" in text
    assert "Few trials" in _small_n_caveat(results)
    assert metric_label("human_mean_speed_m_s") == "hand mean speed (m/s)"
    assert metric_label("final_distance_error_m") == "final distance error (mm)"
