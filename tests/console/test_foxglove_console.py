"""``teleoplab console --foxglove-port``: each activity's session is configured to serve the
Foxglove live view (the session side is tested in tests/runtime/test_foxglove_live.py)."""

from __future__ import annotations

from pathlib import Path

from teleoplab.console.activities.base import ActivityContext
from teleoplab.console.activities.free import FreeActivity
from teleoplab.console.hub import ConsoleHub
from teleoplab.mapping import population_mapping


def _free(tmp_path: Path) -> FreeActivity:
    return FreeActivity(
        {}, ActivityContext(tmp_path, mappings={"population": population_mapping()})
    )


def test_an_activity_is_served_live_when_the_console_is_asked(tmp_path: Path) -> None:
    config = ConsoleHub(tmp_path, foxglove_port=8766).runner._config(_free(tmp_path))
    assert config.foxglove_port == 8766 and config.foxglove_host == "127.0.0.1"
    assert config.clock == "wall" and config.view3d


def test_no_live_view_unless_asked(tmp_path: Path) -> None:
    config = ConsoleHub(tmp_path).runner._config(_free(tmp_path))
    assert config.foxglove_port is None
