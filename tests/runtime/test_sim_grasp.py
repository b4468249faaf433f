"""The ``sim`` gripper and haptic device: the MuJoCo PR2 jaw closing on the block through the
real renderer, the simulated operator's finger on the MuJoCo device, exact replay, limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import Session, read_session
from teleoplab.runtime.backends import limits
from teleoplab.runtime.backends.grasp_station import GraspStation
from teleoplab.runtime.backends.sim_grasp import PinchCycle, SimGripper, SimHapticDevice
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.replay import replay_log
from teleoplab.runtime.session import SessionConfig, run_session

BLOCK_WIDTH_M = 0.05
CONTACT_THRESHOLD_N = 2.0  # teleoplab.haptics.ContactPressureMap (5.2.2)


def _session(path: Path, modalities: tuple[str, ...]) -> Session:
    run_session(SessionConfig(duration_s=3.0, modalities=modalities), path)
    return read_session(path)


@pytest.fixture(scope="module")
def grasp_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("grasp") / "grasp.mcap"
    _session(path, ("accel", "contact", "grip"))
    return path


@pytest.fixture(scope="module")
def no_grip(tmp_path_factory) -> Session:
    return _session(tmp_path_factory.mktemp("nogrip") / "g.mcap", ("accel", "contact"))


def _held(s: Session) -> np.ndarray:
    """Ticks of the hold phase: the pinch is closed from 1.5 s to 3.0 s (PinchCycle)."""
    t = s.streams["renderer"].t_s
    return (t > 2.0) & (t < 2.9)


def test_the_mujoco_jaw_closes_on_the_block_and_the_renderer_sees_contact(grasp_log: Path):
    s = read_session(grasp_log)
    r, g = s.streams["renderer"], s.streams["gripper_state"]
    held = _held(s)
    # the jaws stop at the block's faces: the rigid block is 5 cm wide
    assert np.abs(g.column("aperture_m")[held] - BLOCK_WIDTH_M).max() < 0.001
    # the pressure arrays (drift, hysteresis, right array 15 % low) read well above threshold
    assert r.column("pressure_index_n")[held].min() > CONTACT_THRESHOLD_N
    assert np.all(r.column("contact_index")[held] == 1)
    assert np.all(r.column("contact_thumb")[held] == 1)
    assert np.all(r.column("gain_high")[held] == 1)  # grip controller switched to its high gain
    # before the jaws reach the block nothing is in contact and the coils hold off
    early = r.t_s < 0.5
    assert np.all(r.column("contact_index")[early] == 0)
    contact_coil = r.column("contact_index_rendered_n")
    assert np.all(contact_coil[early] < 0) and np.all(contact_coil[held] > 0)
    assert np.all(s.streams["haptic_command"].column("index_n")[held] > 0)  # pressing
    units = dict(zip(r.fields, r.units, strict=True))  # units from the names' suffixes
    assert (units["pressure_index_n"], units["motor_torque_nm"], units["gain_high"]) == (
        "N",
        "N m",
        "1",
    )
    # the jaw effort is what the scene's motor can give (stall 30 N per finger)
    assert np.abs(s.streams["gripper_command"].column("effort_n")).max() <= 30.0


def test_grip_feedback_holds_the_operators_fingers_open(grasp_log: Path, no_grip: Session):
    """Same operator, same pinch: with grip feedback the device's motor pushes back on the
    finger (positive torque opens), so the fingers close less far than without it."""
    with_grip = read_session(grasp_log)
    a_grip = with_grip.streams["renderer"].column("device_aperture_m")[_held(with_grip)]
    a_free = no_grip.streams["renderer"].column("device_aperture_m")[_held(no_grip)]
    torque = with_grip.streams["haptic_command"].column("torque_nm")[_held(with_grip)]
    assert torque.min() > 0.05
    assert np.all(no_grip.streams["haptic_command"].column("torque_nm") == 0.0)
    assert np.median(a_grip) > np.median(a_free) + 0.005
    assert np.median(a_free) == pytest.approx(PinchCycle().closed_m, abs=0.003)


def test_touching_the_block_starts_an_accelerometer_transient():
    """The first pad contact starts a transient (Okamura et al. 2001) whose amplitude is the
    model's 150 m/s^2 per m/s of each finger's closing speed (half the aperture rate)."""
    station = GraspStation(seed=0)
    station.effort_n = -30.0  # close at stall force: ~0.04 m/s (the PR2's gearing)
    t = 0.0
    while station.impacts == 0 and t < 1.0:
        t += 1e-3
        station.advance(t)
    left, right = station.scene.finger_forces_n()
    assert station.impacts == 1 and max(left, right) > 0
    assert station.aperture_m() == pytest.approx(BLOCK_WIDTH_M, abs=0.002)
    assert station.last_impact[1] == pytest.approx(150.0 * 0.04 / 2, rel=0.25)
    # (that the accelerometer then carries it is tests/sim/test_sensors.py's business)


def test_a_mujoco_session_replays_bit_for_bit(grasp_log: Path, tmp_path):
    report = replay_log(grasp_log, tmp_path / "replay.mcap")
    assert report.reproduced, report.comparisons
    assert all(c.samples == 3000 for c in report.comparisons)


def test_the_gripper_and_device_share_one_scene_and_refuse_two_objects():
    context = BackendContext(seed=3)
    gripper = create_device("gripper", "sim", context, object_name="cup")
    device = create_device("haptic", "sim", context)
    assert isinstance(gripper, SimGripper) and isinstance(device, SimHapticDevice)
    assert gripper.station is device.station and gripper.station.object_name == "cup"
    with pytest.raises(ConfigError, match="one scene with a cup"):
        create_device("gripper", "sim", context, object_name="block")


def test_pinch_options_reach_the_device_and_the_logged_configuration():
    options = {"haptic": {"pinch": {"closed_m": 0.045, "hold_s": 2.0}}}
    device = create_device("haptic", "sim", BackendContext(), **options["haptic"])
    assert device.pinch == PinchCycle(closed_m=0.045, hold_s=2.0)  # type: ignore[attr-defined]
    logged = SessionConfig(options=options).to_json()["options"]
    assert logged == {"haptic": {"pinch": {"closed_m": 0.045, "hold_s": 2.0}}}


def test_the_physics_guard_marks_the_gripper_invalid(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to ./MUJOCO_LOG.TXT
    context = BackendContext()
    gripper = create_device("gripper", "sim", context)
    with gripper:
        gripper.advance(0.02)
        assert gripper.read(0.02).valid
        station = gripper.station  # type: ignore[attr-defined]
        station.scene.data.qvel[station.scene.vadr_object] = np.nan  # the fault
        gripper.advance(0.04)
        assert not gripper.read(0.04).valid
        assert "unstable" in station.physics_problem  # MuJoCo reset it: caught all the same
        assert station.time_s == pytest.approx(0.04)  # the session clock went on


def test_stepping_is_idempotent_per_tick_time():
    station = GraspStation(seed=0)
    station.advance(0.010)
    station.advance(0.010)  # the device after the gripper: no second step
    assert station.time_s == pytest.approx(0.010)
    station.advance(0.0125)  # rounds to whole 1 ms physics steps
    assert station.time_s == pytest.approx(0.012)


def test_the_replay_limits_are_the_simulated_hardwares():
    from teleoplab.sim import device, mjcf

    assert limits.GRIPPER_STALL_FORCE_N == mjcf.STALL_FORCE_N
    assert limits.DEVICE_TORQUE_NM == device.MOTOR_CONTINUOUS_NM
    assert limits.COIL_PEAK_N == device.COIL_PEAK_N
    assert limits.GRIPPER_MAX_APERTURE_M >= mjcf.MAX_APERTURE_M


def test_the_pinch_cycle_closes_holds_opens_and_rests():
    p = PinchCycle(open_m=0.08, closed_m=0.03, start_s=0.5, move_s=1.0, hold_s=1.0, rest_s=0.5)
    assert p.aperture_m(0.2) == 0.08
    assert p.aperture_m(1.0) == pytest.approx(0.055)  # halfway through a minimum-jerk move
    assert p.aperture_m(2.0) == 0.03
    assert p.aperture_m(3.0) == pytest.approx(0.055)
    assert p.aperture_m(3.8) == pytest.approx(0.08)
    assert p.aperture_m(0.5 + p.period_s + 1.2) == 0.03  # it repeats
    t = np.arange(0.0, 8.0, 1e-3)
    a = np.array([p.aperture_m(x) for x in t])
    assert np.abs(np.diff(a)).max() < 2e-4  # smooth, no jumps
    with pytest.raises(ConfigError, match="closed_m < open_m"):
        PinchCycle(open_m=0.03, closed_m=0.05)
    with pytest.raises(ConfigError, match="durations"):
        PinchCycle(move_s=0.0)


#: pick-and-place ``gripper`` field -> (runtime stream, field); docs/runtime.md's table
PICK_AND_PLACE_TO_RUNTIME = {
    "robot_aperture_m": ("gripper_state", "aperture_m"),
    "human_aperture_m": ("renderer", "device_aperture_m"),
    "setpoint_m": ("renderer", "robot_setpoint_m"),
    "pressure_index_n": ("renderer", "pressure_index_n"),
    "pressure_thumb_n": ("renderer", "pressure_thumb_n"),
    "grip_force_n": ("renderer", "grip_force_n"),
    "motor_torque_nm": ("haptic_command", "torque_nm"),
    "coil_index_n": ("haptic_command", "index_n"),
    "coil_thumb_n": ("haptic_command", "thumb_n"),
    "gain_high": ("renderer", "gain_high"),
}


def test_the_grasp_quantities_of_a_pick_and_place_log_are_in_a_runtime_log(grasp_log: Path):
    """What docs/runtime.md's table promises: each grasp field of the study's ``gripper``
    stream has a runtime counterpart with the same unit (torque spelled 'N*m' vs 'N m')."""
    from teleoplab.studies.pick_and_place.trial import GRIPPER_FIELDS, GRIPPER_UNITS

    study_units = dict(zip(GRIPPER_FIELDS, GRIPPER_UNITS, strict=True))
    s = read_session(grasp_log)
    for field, (stream, runtime_field) in PICK_AND_PLACE_TO_RUNTIME.items():
        st = s.streams[stream]
        unit = st.units[st.fields.index(runtime_field)]
        assert unit.replace(" ", "*") == study_units[field], (field, unit)
    # and they mean the same: the renderer's set point is what the gripper was sent
    r, gc = s.streams["renderer"], s.streams["gripper_command"]
    assert np.array_equal(r.column("robot_setpoint_m"), gc.column("setpoint_m"))
