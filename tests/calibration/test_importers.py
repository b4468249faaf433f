"""Importers read the files they (or the format's own library) wrote, and refuse bad ones."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplab.calibration.c3d_format import write_c3d
from teleoplab.calibration.csv_format import write_csv
from teleoplab.calibration.importers import load_recording
from teleoplab.calibration.recording import ROBOT_FIELDS, Recording
from teleoplab.calibration.streams import MarkerStream, RobotStream
from teleoplab.errors import FileFormatError, InputError

from .fakes import fake_recording
from .xdf_writer import write_xdf


@pytest.fixture(scope="module")
def rec() -> Recording:
    r = fake_recording("ch3/top-left")
    robot_keep, mocap_keep = r.robot.t_s < 15.0, r.markers.t_s < 15.0  # small files, fast tests
    robot = RobotStream(r.robot.t_s[robot_keep], r.robot.q_rad[robot_keep],
                        r.robot.hand_xy_m[robot_keep])  # fmt: skip
    kept = {k: v[mocap_keep] for k, v in r.markers.positions_m.items()}
    markers = MarkerStream(r.markers.t_s[mocap_keep], kept)
    markers.positions_m["RWRA"][100:105] = np.nan  # an occlusion
    return Recording.from_markers(r.metadata, robot, markers)


def _same(a: Recording, b: Recording, *, atol: float = 1e-9) -> None:
    np.testing.assert_allclose(a.robot.t_s, b.robot.t_s, atol=1e-8)
    np.testing.assert_allclose(a.robot.q_rad, b.robot.q_rad, atol=1e-8)
    np.testing.assert_allclose(a.hand.xy_m, b.hand.xy_m, atol=atol, equal_nan=True)
    assert a.metadata.subject == b.metadata.subject and a.metadata.motion == b.metadata.motion
    assert a.metadata.human_arm_length_m == b.metadata.human_arm_length_m


def test_csv_round_trip(rec: Recording, tmp_path: Path) -> None:
    back = load_recording(write_csv(tmp_path / "r.csv", rec))
    _same(rec, back)
    assert set(back.markers.positions_m) == {"LSHO", "RSHO", "RWRA"}
    assert np.isnan(back.hand.xy_m[100:105]).all()


def test_csv_with_markers_only_derives_the_hand(rec: Recording, tmp_path: Path) -> None:
    path = write_csv(tmp_path / "r.csv", rec, marker_units="m")
    text = path.read_text().replace(",x_m,y_m", ",xx,yy")  # hide the derived hand
    path.write_text(text)
    _same(rec, load_recording(path), atol=1e-8)


def test_c3d_round_trip_with_robot_sidecar(rec: Recording, tmp_path: Path) -> None:
    path = write_c3d(tmp_path / "trial.c3d", rec)
    write_csv(tmp_path / "trial.robot.csv", rec, mocap=False)
    _same(rec, load_recording(path), atol=1e-6)  # C3D stores float32 millimetres


def test_c3d_without_the_markers_lists_what_it_found(rec: Recording, tmp_path: Path) -> None:
    path = write_c3d(tmp_path / "trial.c3d", rec)
    write_csv(tmp_path / "trial.robot.csv", rec, mocap=False)
    with pytest.raises(InputError, match=r"\['HAND'\].*found \['LSHO', 'RSHO', 'RWRA'\]"):
        load_recording(path, overrides={"marker_names": {"hand": "HAND"}})


def test_c3d_without_robot_log_says_where_it_looked(rec: Recording, tmp_path: Path) -> None:
    path = write_c3d(tmp_path / "lonely.c3d", rec)
    with pytest.raises(FileFormatError, match=r"lonely\.robot\.csv"):
        load_recording(path)


def _xdf_streams(rec: Recording) -> list[dict]:
    names = list(rec.markers.positions_m)
    return [
        {"name": "Vicon mocap", "type": "MoCap", "srate": 120,
         "labels": [f"{n}_{a}" for n in names for a in "xyz"], "units": ["mm"] * 9,
         "t_s": rec.markers.t_s,
         "values": np.hstack([rec.markers.positions_m[n] for n in names]) * 1000},
        {"name": "robot", "type": "Robot", "srate": 0, "labels": list(ROBOT_FIELDS),
         "units": ["rad", "rad", "m", "m"], "t_s": rec.robot.t_s,
         "values": np.hstack((rec.robot.q_rad, rec.robot.hand_xy_m))},
    ]  # fmt: skip


def test_xdf_round_trip(rec: Recording, tmp_path: Path) -> None:
    import json

    meta = json.dumps(rec.metadata.to_json())
    path = write_xdf(tmp_path / "r.xdf", _xdf_streams(rec), header_info={"teleoplab": meta})
    back = load_recording(path)
    _same(rec, back, atol=1e-6)  # pyxdf de-jitters the regular stream's clock


def test_xdf_without_a_robot_stream_is_refused(rec: Recording, tmp_path: Path) -> None:
    path = write_xdf(tmp_path / "r.xdf", _xdf_streams(rec)[:1])
    with pytest.raises(FileFormatError, match=r"no robot stream.*Vicon mocap \(MoCap\)"):
        load_recording(path, overrides={"subject": "s1"})


@pytest.mark.parametrize("suffix", [".csv", ".c3d", ".xdf", ".mcap"])
def test_corrupt_files_are_refused(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"bad{suffix}"
    path.write_bytes(b"XDF:\x08\xff\xff\xff\xff garbage \x00\x01" * 7)
    with pytest.raises((FileFormatError, InputError)):
        load_recording(path)


def test_unknown_suffix_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such file"):
        load_recording(tmp_path / "nope.csv")
    (tmp_path / "a.txt").write_text("x")
    with pytest.raises(FileFormatError, match="unknown recording type"):
        load_recording(tmp_path / "a.txt")


def test_missing_metadata_is_named(rec: Recording, tmp_path: Path) -> None:
    path = write_csv(tmp_path / "r.csv", rec)
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("# subject")]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="does not say its subject"):
        load_recording(path)
    assert load_recording(path, overrides={"subject": "s09"}).metadata.subject == "s09"


def test_c3d_from_nexus_subject_prefixes_and_zero_gaps(rec: Recording, tmp_path: Path) -> None:
    named = {f"Subject01:{k}": v.copy() for k, v in rec.markers.positions_m.items()}
    named["Subject01:RWRA"][200:210] = 0.0  # some exporters write lost markers as zeros
    nexus = Recording(rec.metadata, rec.robot, rec.hand, MarkerStream(rec.markers.t_s, named))
    path = write_c3d(tmp_path / "nexus.c3d", nexus)
    write_csv(tmp_path / "nexus.robot.csv", rec, mocap=False)
    back = load_recording(path)
    assert set(back.markers.positions_m) == {"LSHO", "RSHO", "RWRA"}
    assert np.isnan(back.hand.xy_m[200:210]).all()
    np.testing.assert_allclose(back.hand.xy_m[:100], rec.hand.xy_m[:100], atol=1e-6)
