"""An unevenly sampled hand stream (the console's pointer) goes on an even clock for scoring."""

from __future__ import annotations

import numpy as np

from teleoplab.studies.targeting.metrics import MAX_BRIDGE_S, _even_clock


def _pointer_like(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    # bursts of 1 kHz events while moving, 120 Hz repeats while held, a few late messages
    t = np.concatenate([np.arange(0, 0.5, 1e-3), 0.5 + np.arange(1, 84) / 120.0])
    t = np.sort(np.concatenate([t, [1.2, 1.213, 1.23]]))
    xy = np.column_stack([np.sin(t), np.cos(t)]) + rng.normal(0, 1e-6, (t.size, 2))
    return t, xy


def test_an_uneven_stream_lands_on_the_nominal_rate_and_keeps_its_path() -> None:
    t, xy = _pointer_like(np.random.default_rng(0))
    grid, on_grid = _even_clock(t, xy, 120.0)
    assert np.allclose(np.diff(grid), 1 / 120.0)
    assert grid[0] == t[0] and grid[-1] <= t[-1]
    assert np.max(np.abs(on_grid - np.column_stack([np.sin(grid), np.cos(grid)]))) < 1e-4


def test_an_even_stream_is_used_as_it_is() -> None:
    t = np.arange(240) / 120.0
    xy = np.column_stack([t, -t])
    grid, same = _even_clock(t, xy, 120.0)
    assert grid is t and same is xy


def test_a_gap_longer_than_the_bridge_stays_a_gap() -> None:
    t = np.concatenate([np.arange(0, 0.2, 1e-3), 0.2 + MAX_BRIDGE_S * 3 + np.arange(0, 0.2, 1e-3)])
    xy = np.column_stack([t, t])
    grid, _ = _even_clock(t, xy, 120.0)
    assert np.diff(grid).max() > MAX_BRIDGE_S * 2  # the analysis's gap check then refuses it
