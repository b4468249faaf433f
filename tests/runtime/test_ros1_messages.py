"""The PR2's message classes, generated with genpy from teleoplab's definitions (issue 18, item 3):
their MD5 sums are the PR2's, they carry what the PR2 sends, and a definition that is not the
PR2's is refused. Needs Debian's genpy (skips without it; a failure under CI=true)."""

from __future__ import annotations

import importlib.util
import io
import shutil
import sys
from pathlib import Path

import pytest

from teleoplab.errors import DeviceError
from teleoplab.runtime.ros1 import messages
from teleoplab.runtime.ros1.messages import MSG_DIR, PR2_MD5, generate

from .ros1_world import require_ros

pytestmark = pytest.mark.ros


@pytest.fixture(autouse=True)
def _ros() -> None:
    require_ros()


def _load(root: Path, package: str, name: str) -> type:
    """One generated module, imported from ``root`` under a private name."""
    path = root / package / "msg" / f"_{name}.py"
    spec = importlib.util.spec_from_file_location(f"_gen_{package}_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    cls: type = getattr(module, name)
    return cls


def test_generated_classes_have_the_pr2s_md5_sums(tmp_path: Path) -> None:
    generate(tmp_path)
    for full_name, md5 in PR2_MD5.items():
        package, name = full_name.split("/")
        cls = _load(tmp_path, package, name)
        assert cls._type == full_name  # type: ignore[attr-defined]
        assert cls._md5sum == md5, full_name  # type: ignore[attr-defined]
    assert PR2_MD5["pr2_msgs/PressureState"] == "756fb3b75fa8884524fd0789a78eb04b"
    # the JT Cartesian controller's state (robot_mechanism_controllers' rosserial getMD5)
    jt = "robot_mechanism_controllers/JTCartesianControllerState"
    assert PR2_MD5[jt] == "6ecdaa599ea0d27643819ae4cd4c43d0"


def test_pr2_messages_are_the_classes_the_backends_use() -> None:
    m = messages.pr2_messages()
    assert m.PressureState._md5sum == PR2_MD5["pr2_msgs/PressureState"]
    assert m.AccelerometerState._type == "pr2_msgs/AccelerometerState"


def test_a_pressure_frame_and_an_accelerometer_packet_round_trip() -> None:
    """22 int16 cells per finger and up to four Vector3 samples come back as they were sent."""
    from geometry_msgs.msg import Vector3

    m = messages.pr2_messages()
    left, right = list(range(-11, 11)), [32767 - k for k in range(22)]
    sent = m.PressureState(l_finger_tip=left, r_finger_tip=right)
    buf = io.BytesIO()
    sent.serialize(buf)
    got = m.PressureState().deserialize(buf.getvalue())
    assert list(got.l_finger_tip) == left and list(got.r_finger_tip) == right
    packet = m.AccelerometerState(samples=[Vector3(k, -k, 9.81) for k in range(4)])
    buf = io.BytesIO()
    packet.serialize(buf)
    back = m.AccelerometerState().deserialize(buf.getvalue())
    assert [(s.x, s.y, s.z) for s in back.samples] == [(k, -k, 9.81) for k in range(4)]


def test_a_definition_that_is_not_the_pr2s_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """int32 cells instead of int16: another MD5 sum, which the PR2 would refuse to talk to."""
    defs = tmp_path / "msg"
    shutil.copytree(MSG_DIR, defs)
    pressure = defs / "pr2_msgs" / "PressureState.msg"
    pressure.write_text(pressure.read_text().replace("int16", "int32"))
    monkeypatch.setattr(messages, "MSG_DIR", defs)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    for name in [n for n in sys.modules if n.split(".")[0] in ("pr2_msgs", "pr2_controllers_msgs")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if "ros1-msgs" not in p])
    messages.pr2_messages.cache_clear()
    try:
        with pytest.raises(DeviceError, match="not the PR2's"):
            messages.pr2_messages()
    finally:
        messages.pr2_messages.cache_clear()
