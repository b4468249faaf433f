"""The ``pr2-arm`` robot on the chain: the gripper follows a 3-D hand and its orientation in
the frame of §5.2.3; a target out of reach does not blow up, the arm says why, the
supervisor stops the command and logs the reason."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.backends.sim import SimHandTracker
from teleoplab.runtime.backends.sim_pr2_arm import SimPR2Arm
from teleoplab.runtime.devices import CartesianCommand, HandSample, HandTracker
from teleoplab.runtime.loop import Devices
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.session import SessionConfig, run_session


class _Line(HandTracker):
    """A 120 Hz hand moving along ``direction`` at ``speed_m_s`` from the start (the frame of
    §5.2.3), turning about Z at ``yaw_rad_s``."""

    dims = 3

    def __init__(self, direction: tuple[float, float, float], speed_m_s: float, yaw_rad_s: float):
        super().__init__()
        self.direction, self.speed, self.yaw = np.asarray(direction), speed_m_s, yaw_rad_s
        self._next = 0

    def read(self, now_s: float) -> HandSample | None:
        k = math.floor(now_s * 120 + 1e-9)
        if k < self._next:
            return None
        self._next = k + 1
        t = k / 120
        x, y, z = (float(v) for v in self.direction * self.speed * t)
        quat = Rotation.from_rotvec((0.0, 0.0, self.yaw * t)).as_quat(scalar_first=True)
        return HandSample(t, x, y, True, z, tuple(float(v) for v in quat))  # type: ignore[arg-type]


def _session(tmp_path: Path, tracker: HandTracker, duration_s: float):
    config = SessionConfig(
        tracker="sim", robot="pr2-arm", gripper="none", haptic="none", clock="sim",
        duration_s=duration_s, view3d=False,
    )  # fmt: skip
    context = BackendContext(duration_s=duration_s)
    robot = SimPR2Arm(context)
    devices = Devices(tracker=tracker, robot=robot, gripper=None, haptic=None)
    log = tmp_path / "arm.mcap"
    run_session(config, log, devices=devices)
    return read_session(log), robot


def test_the_gripper_follows_the_hands_position_and_orientation(tmp_path: Path) -> None:
    session, robot = _session(tmp_path, _Line((1.0, 0.5, 0.2), 0.1, 0.3), 1.5)
    hand, cmd = session.streams["robot_hand"], session.streams["robot_command"]
    # after 1.5 s the hand is 0.15 m along the line: the gripper within the filter's lag of it
    np.testing.assert_allclose(cmd.values[-1, :3], 0.1 * 1.5 * np.array([1.0, 0.5, 0.2]), atol=2e-3)
    assert np.linalg.norm(hand.values[-1, :3] - cmd.values[-1, :3]) < 0.03
    yaw = Rotation.from_matrix(robot.station.scene.data.site_xmat[robot.jt.site].reshape(3, 3))
    assert abs(yaw.as_rotvec()[2] - 0.3 * 1.5) < 0.15  # turning with the hand, lagging a little
    assert hand.values[:, 3].all()  # valid throughout


def test_a_target_out_of_reach_stops_the_arm_with_the_reason(tmp_path: Path) -> None:
    # forward 0.4 m/s: the supervisor's box lets the target reach x = 0.3 m on the table,
    # past the arm's reach (the shoulder is 1.05 m behind it)
    session, robot = _session(tmp_path, _Line((1.0, 0.0, 0.0), 0.4, 0.0), 3.0)
    faults = [e for e in session.events if e.data.get("input") == "device_fault"]
    assert faults, [e.kind for e in session.events]
    reason = str(faults[0].data["reason"])
    assert "from its target" in reason and ("limit" in reason or "reach" in reason), reason
    states = session.streams["robot_command"].column("state")
    assert states[-1] >= 2  # stopping or stopped: the command no longer follows the hand
    assert robot.station.physics_problem is None
    assert np.all(np.abs(robot.jt.tau) <= np.array([30, 30, 30, 30, 30, 10, 10]) + 1e-9)


def test_a_command_without_orientation_keeps_the_initial_one() -> None:
    robot = SimPR2Arm(BackendContext())
    with robot:
        robot.command(CartesianCommand(0.05, 0.0, 0.0), 0.0)
        robot.advance(1.0)
        state = robot.read(1.0)
        _, angle = robot.jt.pose_error()
    assert state.valid and abs(state.x_m - 0.05) < 0.01
    assert angle < math.radians(2)


def test_the_sim_operator_gives_a_3d_robot_its_hand_in_the_frame_of_5_2_3(tmp_path: Path) -> None:
    """``--robot pr2-arm --tracker sim``: the registry's backends, the planar person's hand
    re-expressed from its start (X forward = shoulder-frame y, Y left = -x, Z = 0)."""
    config = SessionConfig(
        tracker="sim", robot="pr2-arm", gripper="none", haptic="none", clock="sim",
        duration_s=0.5, view3d=False,
    )  # fmt: skip
    run_session(config, tmp_path / "sim.mcap")
    session = read_session(tmp_path / "sim.mcap")
    hand = session.streams["hand"]
    assert "z_m" in hand.fields and hand.values[0, :3].tolist() == [0.0, 0.0, 0.0]
    planar = SimHandTracker(BackendContext(duration_s=0.5))  # the same person, 2-D
    with planar:
        first = planar.read(0.0)
        later = planar.read(0.4)
    assert first is not None and later is not None
    k = int(np.searchsorted(hand.t_s, later.t_s))
    expected = (later.y_m - first.y_m, first.x_m - later.x_m, 0.0)
    np.testing.assert_allclose(hand.values[k, :3], expected, atol=1e-12)


def test_a_gripper_lagging_a_fast_hand_is_not_stuck(tmp_path: Path) -> None:
    # 0.3 m/s to the right, within reach: the compliant arm lags the command by more than
    # STUCK_M for more than STUCK_S, but it is on its way, so no fault stops the session
    session, _ = _session(tmp_path, _Line((0.0, -1.0, 0.0), 0.3, 0.0), 1.5)
    hand, cmd = session.streams["robot_hand"], session.streams["robot_command"]
    assert np.linalg.norm(hand.values[:, :3] - cmd.values[:, :3], axis=1).max() > 0.05
    assert not [e for e in session.events if e.data.get("input") == "device_fault"]
    assert hand.values[:, 3].all()  # valid throughout
