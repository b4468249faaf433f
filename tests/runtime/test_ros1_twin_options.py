"""The twin's settings are refused before anything is built (no ROS needed)."""

from __future__ import annotations

import pytest

from teleoplab.errors import ConfigError
from teleoplab.runtime.ros1.twin import PR2Twin


@pytest.mark.parametrize("priority", [0, 100])
def test_a_real_time_priority_outside_1_to_99_is_refused(priority: int) -> None:
    with pytest.raises(ConfigError, match=r"rt_priority must be None or in 1\.\.99"):
        PR2Twin(rt_priority=priority)


def test_an_unknown_arm_is_refused() -> None:
    with pytest.raises(ConfigError, match="the twin's robot is one of"):
        PR2Twin(robot="baxter")
