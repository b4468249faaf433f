"""The LSL hand tracker refuses a stream it cannot read coordinates from, at connect time."""

from __future__ import annotations

import os

import pytest

from teleoplab.errors import DeviceError
from teleoplab.runtime.lsl_config import LSL_API_CFG

os.environ.setdefault("LSLAPICFG", str(LSL_API_CFG))  # before pylsl is ever imported
pylsl = pytest.importorskip("pylsl")

from teleoplab.runtime.backends.lsl import LslHandTracker  # noqa: E402
from teleoplab.runtime.registry import BackendContext  # noqa: E402

pytestmark = pytest.mark.lsl


def _outlet(name: str, channels: int, fmt: str) -> object:
    info = pylsl.StreamInfo(name, "mocap", channels, 120.0, fmt, f"{name}-{os.getpid()}")
    return pylsl.StreamOutlet(info)


def _tracker(name: str) -> LslHandTracker:
    return LslHandTracker(BackendContext(), name=name, resolve_timeout_s=5.0)


def test_a_stream_of_strings_is_refused():
    name = f"teleoplab_test_strings_{os.getpid()}"
    outlet = _outlet(name, 3, "string")
    tracker = _tracker(name)
    with pytest.raises(DeviceError, match="carries strings"):
        tracker.connect()
    assert not tracker.connected
    del outlet


def test_a_stream_with_too_few_channels_is_refused():
    name = f"teleoplab_test_narrow_{os.getpid()}"
    outlet = _outlet(name, 2, "double64")  # x, y but no validity channel (the default 2)
    tracker = _tracker(name)
    with pytest.raises(DeviceError, match="has 2 channels"):
        tracker.connect()
    del outlet
