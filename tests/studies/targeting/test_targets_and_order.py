"""Targets of §3.3.2 are always reachable; the six mapping orders are balanced."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import ConfigError, InputError
from teleoplab.studies.targeting.mapping_order import (
    MAPPINGS,
    ORDERS,
    order_for_subject,
    parse_order,
)
from teleoplab.studies.targeting.targets import TARGET_DISTANCES_M, TargetGenerator


@settings(max_examples=40, deadline=None)
@given(
    q1=st.floats(*PR2_RIGHT_ARM.shoulder_limits_rad),
    q2=st.floats(*PR2_RIGHT_ARM.elbow_limits_rad),
    seed=st.integers(0, 2**32 - 1),
)
def test_generator_never_emits_an_unreachable_target(q1: float, q2: float, seed: int) -> None:
    gen = TargetGenerator(PR2_RIGHT_ARM, np.random.default_rng(seed))
    start = PR2_RIGHT_ARM.fk([q1, q2])
    if not gen.reachable_mask(start + _candidates()).any():
        with pytest.raises(InputError, match="none of the 80"):
            gen.next(start)
        return
    for _ in range(20):
        target = gen.next(start)
        assert PR2_RIGHT_ARM.reachable(target.xy_m)
        assert np.hypot(*(target.xy_m - start)) == pytest.approx(target.distance_m)
        assert target.distance_m in TARGET_DISTANCES_M
        k = target.direction_rad / (np.pi / 8)
        assert k == pytest.approx(round(k)) and 0 <= round(k) < 16
        start = target.xy_m


def _candidates() -> np.ndarray:
    return np.array(
        [
            d * np.array([np.cos(k * np.pi / 8), np.sin(k * np.pi / 8)])
            for d in TARGET_DISTANCES_M
            for k in range(16)
        ]
    )


def test_a_random_walk_of_targets_covers_the_set() -> None:
    gen = TargetGenerator(PR2_RIGHT_ARM, np.random.default_rng(3))
    start, seen = np.array([0.3, 0.55]), Counter()
    for _ in range(600):
        t = gen.next(start)
        seen[(t.distance_m, round(t.direction_rad / (np.pi / 8)))] += 1
        start = t.xy_m
    assert len(seen) > 70  # nearly all 80 distance x direction pairs occur


def test_twelve_subjects_see_each_order_twice_and_each_mapping_in_each_position() -> None:
    orders = [order_for_subject(i) for i in range(12)]
    assert Counter(orders) == {order: 2 for order in ORDERS}
    for position in range(3):
        assert Counter(o[position] for o in orders) == {m: 4 for m in MAPPINGS}


def test_orders_parse_and_refuse_unknown_names() -> None:
    assert parse_order("individual_vs, cartesian,population_vs")[0] == "individual_vs"
    with pytest.raises(ConfigError, match="unknown: polar"):
        parse_order("cartesian,polar,population_vs")
    with pytest.raises(ConfigError):
        parse_order("cartesian,cartesian,population_vs")
