"""The console's backends declare their options: a session's are checked before any device is
built, with the same message as every backend's."""

from __future__ import annotations

import pytest

import teleoplab.console.haptic_device  # noqa: F401  (registers haptic.console)
from teleoplab.console.pointer import PointerFeed
from teleoplab.errors import ConfigError
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.session_config import SessionConfig


def test_the_pointer_tracker_refuses_what_it_does_not_take() -> None:
    with pytest.raises(
        ConfigError, match=r"console hand tracker has no option rate; it takes: feed"
    ):
        create_device("tracker", "console", BackendContext(), feed=PointerFeed(), rate=60.0)
    with pytest.raises(ConfigError, match="option hold_s must be > 0"):
        SessionConfig(tracker="console", clock="wall", options={"tracker": {"hold_s": 0.0}})
    with pytest.raises(ConfigError, match="option feed must be"):
        create_device("tracker", "console", BackendContext(), feed="the page")
    tracker = create_device(
        "tracker", "console", BackendContext(), feed=PointerFeed(), rate_hz=60.0
    )
    assert tracker.rate_hz == 60.0  # type: ignore[attr-defined]


def test_the_haptic_device_checks_its_span() -> None:
    with pytest.raises(ConfigError, match=r"option span_m must be > 0, got -0\.01"):
        create_device("haptic", "console", BackendContext(), span_m=-0.01)
    device = create_device("haptic", "console", BackendContext(), span_m=0.05)
    assert device.span_m == 0.05  # type: ignore[attr-defined]
