"""Blended assistance (6.2): the ends are the two mappings, no level folds the workspace,
the level moves no faster than its rate, and a session logs and replays it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.errors import ConfigError
from teleoplab.mapping import Affine, AffineParams, population_mapping, save_mapping
from teleoplab.mapping.bijectivity import check_bijective
from teleoplab.mapping.blend import (
    AlphaSchedule,
    BlendedMapping,
    blend_from_dict,
    cartesian_base,
    check_blend,
)

ARM_M = 0.65


def _blend(corrective=None, schedule=None) -> BlendedMapping:
    corrective = corrective or population_mapping()
    base = cartesian_base(corrective, ARM_M, 1.0, (0.0, ARM_M / 2))
    return BlendedMapping(corrective, base, schedule)


def test_alpha_zero_and_one_reproduce_the_two_mappings(rng: np.random.Generator) -> None:
    blend = _blend()
    pts = rng.uniform([-0.5, 0.05], [0.5, 0.6], size=(300, 2))
    for alpha, expected in ((0.0, blend.base), (1.0, blend.corrective)):
        held = blend.at_alpha(alpha)
        np.testing.assert_array_equal(held.transform(pts), expected.transform(pts))
        np.testing.assert_array_equal(held.jacobian(pts), expected.jacobian(pts))
        for p in pts[:20]:
            assert held.transform_point(*p) == expected.transform_point(*p)
    # the base sends the workspace centre where the corrective mapping does
    centre = (0.0, ARM_M / 2)
    np.testing.assert_allclose(blend.base.transform_point(*centre),
                               blend.corrective.transform_point(*centre), atol=1e-15)  # fmt: skip


def test_no_level_folds_the_population_blend_and_the_exact_test_agrees() -> None:
    blend = _blend()
    assert check_blend(blend, ARM_M).bijective
    for alpha in np.linspace(0, 1, 11):
        assert check_bijective(blend.at_alpha(float(alpha)), ARM_M).bijective


def test_a_corrective_map_that_folds_some_blend_is_caught() -> None:
    # det > 0 but real negative eigenvalues: (1-α)sI + α diag(-1, -2) is singular at some α
    flip = Affine.from_params(AffineParams(-1.0, 0.0, 0.0, -2.0, 0.0, 0.5))
    blend = _blend(flip)
    assert check_bijective(flip, ARM_M).bijective  # each end alone is one-to-one
    assert check_bijective(blend.base, ARM_M).bijective
    check = check_blend(blend, ARM_M)
    assert not check.bijective and check.points_failing > 0
    # brute force: between α = 0.43 and 0.61 the blend mirrors the workspace, and at the
    # ends of that interval it collapses it onto a line
    pts = np.array([[0.0, 0.3]])
    dets = [np.linalg.det(blend.at_alpha(float(a)).jacobian(pts))[0] for a in np.linspace(0, 1, 41)]
    assert min(dets) < 0 < max(dets)


def test_the_level_is_rate_limited_and_follows_each_request() -> None:
    schedule = AlphaSchedule(1.0, ((2.0, 0.0), (4.0, 0.8)), max_rate_per_s=0.2)
    assert schedule.alpha_at(float("nan")) == 1.0
    assert schedule.alpha_at(1.9) == 1.0
    assert schedule.alpha_at(3.0) == pytest.approx(0.8)
    assert schedule.alpha_at(4.0) == pytest.approx(0.6)  # mid-ramp, the target changes
    assert schedule.alpha_at(5.0) == pytest.approx(0.8)
    assert schedule.alpha_at(100.0) == pytest.approx(0.8)
    t = np.arange(0, 10, 1e-3)
    levels = np.array([schedule.alpha_at(float(v)) for v in t])
    assert np.abs(np.diff(levels)).max() <= 0.2 * 1e-3 + 1e-12


def test_bad_schedules_are_refused() -> None:
    with pytest.raises(ConfigError, match=r"\[0, 1\]"):
        AlphaSchedule(1.5)
    with pytest.raises(ConfigError, match="increasing"):
        AlphaSchedule(0.5, ((3.0, 0.1), (1.0, 0.2)))


def test_blend_round_trips_through_its_log_document() -> None:
    blend = _blend(schedule=AlphaSchedule(0.5, ((1.0, 1.0),), 0.5))
    again = blend_from_dict(blend.to_dict())
    assert again.schedule == blend.schedule
    pts = np.array([[0.1, 0.3], [-0.2, 0.45]])
    for t in (0.0, 1.5, 3.0):
        blend.bind_clock(lambda t=t: t)
        again.bind_clock(lambda t=t: t)
        np.testing.assert_array_equal(again.transform(pts), blend.transform(pts))


@pytest.mark.slow
def test_a_session_changes_the_level_logs_it_and_replays_exactly(tmp_path: Path) -> None:
    from teleoplab.cli import app
    from teleoplab.io.sessionlog import read_session

    mapping = save_mapping(tmp_path / "pop.json", population_mapping())
    log = tmp_path / "s.mcap"
    args = ["run", "--log", str(log), "--duration", "1", "--haptics", "none",
            "--gripper", "none", "--haptic", "none", "--mapping", str(mapping),
            "--assist", "1", "--assist-at", "0.2:0", "--assist-rate", "2"]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    session = read_session(log)
    kinds = [e.kind for e in session.events]
    assert "assistance" in kinds and "assistance_reached" in kinds
    reached = next(e for e in session.events if e.kind == "assistance_reached")
    assert reached.t_s == pytest.approx(0.7, abs=2e-3)  # 1 -> 0 at 2/s from 0.2 s
    assert session.metadata["mapping"]["format"] == "teleoplab.mapping.blend"
    ok = CliRunner().invoke(app, ["replay", str(log)])
    assert ok.exit_code == 0 and "reproduced exactly" in ok.output
