"""A rigid body's pose from its markers (5.2.3): the fit recovers the poses it was given, in
every importer; too few, collinear or missing markers are refused or left undefined."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from teleoplab.calibration.c3d_format import write_c3d
from teleoplab.calibration.csv_format import write_csv
from teleoplab.calibration.importers import load_recording
from teleoplab.calibration.recording import Recording, read_recording, write_recording
from teleoplab.calibration.rigid_body import RigidBody, fit_poses
from teleoplab.calibration.streams import MarkerStream, RobotStream
from teleoplab.errors import FileFormatError, InputError

from .fakes import fake_recording
from .xdf_writer import recording_streams, write_xdf

#: five device markers and the wrist marker (at the body origin), body frame [m] (5.2.3)
SHAPE_M = {
    "DEV1": (0.04, 0.02, 0.03),
    "DEV2": (0.07, -0.01, 0.04),
    "DEV3": (0.05, -0.03, 0.01),
    "DEV4": (0.09, 0.02, 0.02),
    "DEV5": (0.06, 0.00, 0.06),
    "RWRA": (0.0, 0.0, 0.0),
}
BODY = {"markers": list(SHAPE_M), "origin": "RWRA", "reference_m": SHAPE_M}
YAW_SHOULDER_RAD = 0.3  # fake_recording's shoulder line, about the lab's +z


def _true_rotation(t_s: np.ndarray) -> Rotation:
    """The hand turns about the vertical and tilts a little: a known lab-frame orientation."""
    return Rotation.from_euler("zy", np.column_stack((0.8 * np.sin(t_s), 0.2 * np.cos(t_s))))


@pytest.fixture(scope="module")
def posed() -> Recording:
    r = fake_recording("ch3/top-left")
    keep_r, keep_m = r.robot.t_s < 4.0, r.markers.t_s < 4.0
    robot = RobotStream(r.robot.t_s[keep_r], r.robot.q_rad[keep_r], r.robot.hand_xy_m[keep_r])
    t = r.markers.t_s[keep_m]
    positions = {k: v[keep_m] for k, v in r.markers.positions_m.items()}
    rot = _true_rotation(t)
    for name, body_xyz in SHAPE_M.items():
        if name != "RWRA":
            positions[name] = positions["RWRA"] + rot.apply(np.asarray(body_xyz))
    positions["DEV2"][10:20] = np.nan  # occluded: the other five still give a pose
    meta = replace(r.metadata, rigid_body=BODY)
    return Recording.from_markers(meta, robot, MarkerStream(t, positions))


def _expected_shoulder_quat(t_s: np.ndarray) -> np.ndarray:
    to_shoulder = Rotation.from_euler("z", -YAW_SHOULDER_RAD)  # lab -> shoulder axes
    return (to_shoulder * _true_rotation(t_s)).as_quat(canonical=True, scalar_first=True)


def test_the_fit_recovers_the_poses_it_was_given() -> None:
    rng = np.random.default_rng(3)
    shape = np.array(list(SHAPE_M.values()))
    rot = Rotation.random(50, random_state=4)
    where = rng.normal(0.0, 0.5, (50, 3))
    observed = np.stack([r.apply(shape) for r in rot]) + where[:, None]
    observed[::3, 1] = np.nan
    position, quat, rms = fit_poses(shape, observed)
    np.testing.assert_allclose(position, where, atol=1e-12)  # the origin marker is at 0
    np.testing.assert_allclose(quat, rot.as_quat(canonical=True, scalar_first=True), atol=1e-12)
    assert np.nanmax(rms) < 1e-12


def test_the_fit_is_scipys_align_vectors_for_noisy_markers() -> None:
    """With noise the weighted batch fit is the least-squares rotation scipy finds."""
    rng = np.random.default_rng(5)
    shape = np.array(list(SHAPE_M.values()))
    observed = Rotation.from_rotvec([0.3, -0.2, 1.0]).apply(shape) + rng.normal(0, 2e-3, (6, 3))
    observed[2] = np.nan
    _, quat, rms = fit_poses(shape, observed[None])
    seen = np.isfinite(observed).all(axis=1)
    a, b = observed[seen], shape[seen]
    scipy_rot, _ = Rotation.align_vectors(a - a.mean(0), b - b.mean(0))
    np.testing.assert_allclose(quat[0], scipy_rot.as_quat(canonical=True, scalar_first=True),
                               atol=1e-9)  # fmt: skip
    assert 0 < rms[0] < 5e-3


def test_too_few_or_collinear_markers_in_a_frame_give_no_orientation() -> None:
    shape = np.array(list(SHAPE_M.values()))
    observed = np.repeat(shape[None], 3, 0).copy()
    observed[0, 2:] = np.nan  # two markers left
    line = np.array([[0, 0, 0], [0.05, 0, 0], [0.1, 0, 0]], float)
    observed[1, :3], observed[1, 3:] = line, np.nan  # three, on one line
    _, quat, _ = fit_poses(np.vstack((line, shape[3:])), observed)
    assert np.isnan(quat[:2]).all() and np.isfinite(quat[2]).all()


def test_a_collinear_or_incomplete_body_is_refused() -> None:
    with pytest.raises(InputError, match="collinear"):
        RigidBody(("A", "B", "C"), "A", {"A": (0, 0, 0), "B": (0.1, 0, 0), "C": (0.2, 0, 0)})
    with pytest.raises(InputError, match="3 or more"):
        RigidBody(("A", "B"), "A")
    with pytest.raises(InputError, match="origin 'Z'"):
        RigidBody(("A", "B", "C"), "Z")
    with pytest.raises(InputError, match=r"lacks markers \['C'\]"):
        RigidBody(("A", "B", "C"), "A", {"A": (0, 0, 0), "B": (0.1, 0, 0)})


def test_a_body_whose_markers_are_not_in_the_file_names_them(posed: Recording) -> None:
    with pytest.raises(InputError, match=r"\['DEV9'\] are not in the recording"):
        RigidBody(("DEV1", "DEV3", "DEV9"), "DEV1").poses(posed.markers)


def test_the_hand_carries_its_orientation_in_the_shoulder_frame(posed: Recording) -> None:
    np.testing.assert_allclose(
        posed.hand.quat_wxyz, _expected_shoulder_quat(posed.hand.t_s), atol=1e-9
    )


def test_without_a_reference_shape_the_orientation_is_relative_to_the_first_frame(
    posed: Recording,
) -> None:
    body = RigidBody(tuple(SHAPE_M), "RWRA")  # shape from the first frame that sees them all
    poses = body.poses(posed.markers)
    rot = _true_rotation(posed.markers.t_s)
    relative = (rot * rot[0].inv()).as_quat(canonical=True, scalar_first=True)
    np.testing.assert_allclose(poses.quat_wxyz, relative, atol=1e-9)
    np.testing.assert_allclose(poses.position_m, posed.markers.positions_m["RWRA"], atol=1e-12)


@pytest.mark.parametrize("fmt", ["mcap", "csv", "csv-markers", "c3d", "xdf"])
def test_every_format_keeps_the_orientation(posed: Recording, tmp_path: Path, fmt: str) -> None:
    if fmt == "mcap":
        back = read_recording(write_recording(tmp_path / "r.mcap", posed))
    elif fmt.startswith("csv"):
        path = write_csv(tmp_path / "r.csv", posed, marker_units="m")
        if fmt == "csv-markers":  # hide the derived hand: the rigid body gives it again
            path.write_text(path.read_text().replace(",x_m,y_m,qw,qx,qy,qz", ",a,b,c,d,e,f"))
        back = load_recording(path)
    elif fmt == "c3d":
        write_csv(tmp_path / "r.robot.csv", posed, mocap=False)
        back = load_recording(write_c3d(tmp_path / "r.c3d", posed))
    else:
        meta = json.dumps(posed.metadata.to_json())
        back = load_recording(write_xdf(tmp_path / "r.xdf", recording_streams(posed),
                                        header_info={"teleoplab": meta}))  # fmt: skip
    assert back.metadata.rigid_body is not None or fmt == "csv"
    atol = 1e-9 if fmt in ("mcap", "csv") else 2e-4  # C3D: float32 mm; XDF: de-jittered
    np.testing.assert_allclose(back.hand.quat_wxyz, posed.hand.quat_wxyz, atol=atol)


def test_a_csv_orientation_that_is_not_a_unit_quaternion_is_refused(
    posed: Recording, tmp_path: Path
) -> None:
    path = write_csv(tmp_path / "r.csv", posed)
    table = path.read_text().splitlines()
    header = table.index(next(line for line in table if line.startswith("stream,")))
    cols = table[header].split(",")
    row = table[-1].split(",")
    row[cols.index("qw")] = "3.0"
    path.write_text("\n".join([*table[:-1], ",".join(row)]) + "\n")
    with pytest.raises(FileFormatError, match="unit quaternion"):
        load_recording(path)


def test_metadata_with_a_bad_rigid_body_is_named(posed: Recording, tmp_path: Path) -> None:
    path = write_csv(tmp_path / "r.csv", posed)
    text = path.read_text().replace('"origin": "RWRA"', '"origin": ""')
    path.write_text(text)
    with pytest.raises(InputError, match=r"rigid_body\.origin"):
        load_recording(path)
