"""The PR2's own message classes, generated with genpy from their definitions (no catkin).

Debian ships rospy, genpy and the standard messages, but no PR2 packages. The six PR2 types
teleoplab speaks are defined in ``msg/`` beside this module, copied field for field from
Willow Garage's packages: ``pr2_msgs/PressureState`` and ``AccelerometerState``
(github.com/PR2/pr2_common, ``pr2_msgs/msg/``), ``pr2_controllers_msgs/Pr2GripperCommand`` and
``JointControllerState`` and ``JointTrajectoryControllerState`` (the arm controller's state,
which PR2 bags hold; github.com/PR2/pr2_controllers, ``pr2_controllers_msgs/msg/``), and
the JT Cartesian controller's ``robot_mechanism_controllers/JTCartesianControllerState``
(github.com/PR2/pr2_controllers commit 8e8dfa0c, ``robot_mechanism_controllers/msg/``: what it
publishes on ``state``, its ``x`` the tool frame's pose).
:func:`generate` runs genpy's message generator (what ``genmsg_py.py`` does in a catkin build)
into a cache folder the first time they are needed; :func:`pr2_messages` imports them, and
refuses classes whose MD5 sum is not the PR2's (:data:`PR2_MD5`, as the PR2's own generated
headers declare them): a node with another sum cannot talk to the robot.

A lab whose workspace already provides these three packages gets those.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import os
import sys
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from teleoplab.errors import DeviceError

MSG_DIR = Path(__file__).with_name("msg")

#: The MD5 sums of the PR2's message types (rosmsg md5; the same in the PR2's rosserial
#: headers), which a subscriber and a publisher must agree on.
PR2_MD5: dict[str, str] = {
    "pr2_msgs/PressureState": "756fb3b75fa8884524fd0789a78eb04b",
    "pr2_msgs/AccelerometerState": "26492e97ed8c13252c4a85592d3e93fd",
    "pr2_controllers_msgs/Pr2GripperCommand": "680acaff79486f017132a7f198d40f08",
    "pr2_controllers_msgs/JointControllerState": "c0d034a7bf20aeb1c37f3eccb7992b69",
    # the definition of control_msgs' type of that name, whose generated code declares this sum;
    # a 2010 PR2 bag holds b11d532a92ee589417fdd76559eb1d9e: JointTrajectoryPoint had no effort
    "pr2_controllers_msgs/JointTrajectoryControllerState": "10817c60c2486ef6b33e97dcd87f4474",
    # as the rosserial header of robot_mechanism_controllers declares it (getMD5)
    "robot_mechanism_controllers/JTCartesianControllerState": "6ecdaa599ea0d27643819ae4cd4c43d0",
}
#: The packages of :data:`PR2_MD5`; a workspace that provides them all is used instead.
PR2_PACKAGES = ("pr2_msgs", "pr2_controllers_msgs", "robot_mechanism_controllers")

#: Where Debian puts the standard messages' definitions (genpy resolves nested types there).
SYSTEM_MSG_ROOT = Path("/usr/share")
INSTALL_HINT = (
    "install ROS 1 from Debian (apt-get install ros-core python3-rospy python3-genpy "
    "python3-geometry-msgs python3-sensor-msgs python3-std-msgs python3-trajectory-msgs "
    "ros-std-msgs ros-geometry-msgs) and run teleoplab from a venv made with "
    "'/usr/bin/python3 -m venv --system-site-packages VENV' (docs/ros.md)"
)


def ros_missing() -> str | None:
    """Why ROS 1 cannot be used from this Python, or None if it can."""
    for module in ("rospy", "genpy", "genmsg", "std_msgs.msg", "geometry_msgs.msg"):
        try:
            importlib.import_module(module)
        except ImportError as e:
            return f"ROS 1 is not importable here ({module}: {e}); {INSTALL_HINT}"
    if not (SYSTEM_MSG_ROOT / "std_msgs" / "msg" / "Header.msg").exists():
        return f"no std_msgs .msg files under {SYSTEM_MSG_ROOT}; {INSTALL_HINT}"
    return None


def require_ros() -> None:
    """Raise :class:`DeviceError` saying how to install ROS 1 unless it can be used."""
    reason = ros_missing()
    if reason is not None:
        raise DeviceError(reason)


def generate(out_root: Path) -> Path:
    """Generate the Python classes of every package in :data:`MSG_DIR` under ``out_root``
    (``out_root/pr2_msgs/msg/_PressureState.py``, ...), as genpy's ``genmsg_py.py`` and
    ``--initpy`` do; returns ``out_root``."""
    require_ros()
    import genpy.generator
    from genpy.generate_initpy import write_modules

    search = {p.name: [str(p / "msg")] for p in SYSTEM_MSG_ROOT.glob("*_msgs") if p.is_dir()}
    search |= {p.name: [str(p)] for p in MSG_DIR.iterdir() if p.is_dir()}
    for package in sorted(p for p in MSG_DIR.iterdir() if p.is_dir()):
        out = out_root / package.name / "msg"
        out.mkdir(parents=True, exist_ok=True)
        files = [str(f) for f in sorted(package.glob("*.msg"))]
        code = genpy.generator.MsgGenerator().generate_messages(
            package.name, files, str(out), search
        )
        if code:
            raise DeviceError(f"genpy could not generate {package.name} (exit {code})")
        write_modules(str(out))
        (out.parent / "__init__.py").touch()
    return out_root


def cache_root() -> Path:
    """The generated classes' folder: one per version of the definitions."""
    digest = hashlib.sha256()
    for f in sorted(MSG_DIR.rglob("*.msg")):
        digest.update(f.relative_to(MSG_DIR).as_posix().encode() + b"\0" + f.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "teleoplab" / "ros1-msgs" / digest.hexdigest()[:16]


@dataclass(frozen=True)
class Pr2Messages:
    """The generated (or the workspace's) classes."""

    PressureState: Any
    AccelerometerState: Any
    Pr2GripperCommand: Any
    JointControllerState: Any
    JointTrajectoryControllerState: Any
    JTCartesianControllerState: Any


@cache
def pr2_messages() -> Pr2Messages:
    """Import the PR2 message classes, generating them first if no workspace has them."""
    require_ros()
    if not all(importlib.util.find_spec(p) for p in PR2_PACKAGES):
        root = cache_root()
        if not all((root / p / "msg" / "__init__.py").exists() for p in PR2_PACKAGES):
            root.parent.mkdir(parents=True, exist_ok=True)
            scratch = Path(tempfile.mkdtemp(dir=root.parent))
            generate(scratch)
            with contextlib.suppress(OSError):  # another process got there first: the same
                scratch.rename(root)
        sys.path.insert(0, str(root))
    pr2 = importlib.import_module("pr2_msgs.msg")
    ctrl = importlib.import_module("pr2_controllers_msgs.msg")
    jt = importlib.import_module("robot_mechanism_controllers.msg")
    messages = Pr2Messages(
        pr2.PressureState,
        pr2.AccelerometerState,
        ctrl.Pr2GripperCommand,
        ctrl.JointControllerState,
        ctrl.JointTrajectoryControllerState,
        jt.JTCartesianControllerState,
    )
    for cls in vars(messages).values():
        if cls._md5sum != PR2_MD5[cls._type]:
            raise DeviceError(
                f"{cls._type} has MD5 {cls._md5sum}, the PR2's is {PR2_MD5[cls._type]}: "
                f"its definition ({cls.__module__}) is not the PR2's"
            )
    return messages


__all__ = [
    "MSG_DIR",
    "PR2_MD5",
    "PR2_PACKAGES",
    "Pr2Messages",
    "cache_root",
    "generate",
    "pr2_messages",
    "require_ros",
    "ros_missing",
]
