"""Importers read the files they (or the format's own library) wrote, and refuse bad ones."""

from __future__ import annotations

import contextlib
import json
import re
from pathlib import Path

import numpy as np
import pytest

from teleoplab.calibration.c3d_format import write_c3d
from teleoplab.calibration.csv_format import write_csv
from teleoplab.calibration.importers import load_recording
from teleoplab.calibration.recording import Recording
from teleoplab.calibration.streams import MarkerStream, RobotStream
from teleoplab.errors import FileFormatError, InputError

from .fakes import fake_recording
from .xdf_writer import recording_streams, write_xdf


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
    return recording_streams(rec)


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


@pytest.mark.parametrize("suffix", [".csv", ".c3d", ".xdf", ".mcap", ".bag"])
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


def _unused_labels_c3d(rec: Recording, path: Path) -> Path:
    from .c3d_patch import with_unused_labels

    names = list(rec.markers.positions_m)
    frames = len(rec.markers) // 2 * 2
    mm = np.stack([rec.markers.positions_m[n][:frames] for n in names]).transpose(2, 0, 1) * 1e3
    mm = np.nan_to_num(mm)  # zeros: lost, as exporters write them
    extra = [f"*{k}" for k in range(len(names))]  # Nexus' unlabelled trajectories
    return with_unused_labels(path, names, mm, 120.0, extra)


def test_c3d_with_more_labels_than_points_imports(rec: Recording, tmp_path: Path) -> None:
    import ezc3d

    path = _unused_labels_c3d(rec, tmp_path / "nexus.c3d")
    c3d = ezc3d.c3d(str(path))  # the format's own library reads it so
    assert len(c3d["parameters"]["POINT"]["LABELS"]["value"]) == 6
    assert c3d["parameters"]["POINT"]["USED"]["value"][0] == 3
    write_csv(tmp_path / "nexus.robot.csv", rec, mocap=False)
    back = load_recording(path)
    assert set(back.markers.positions_m) == {"LSHO", "RSHO", "RWRA"}
    n = len(back.hand)
    np.testing.assert_allclose(back.hand.xy_m[:100], rec.hand.xy_m[:100], atol=1e-6)
    assert n == len(rec.markers) // 2 * 2


def test_c3d_labels_that_collide_without_the_subject_prefix_are_named(
    rec: Recording, tmp_path: Path
) -> None:
    two = {f"Alice:{k}": v for k, v in rec.markers.positions_m.items()}
    two["Bob:RWRA"] = rec.markers.positions_m["RWRA"] + 0.3  # a second person's hand
    both = Recording(rec.metadata, rec.robot, rec.hand, MarkerStream(rec.markers.t_s, two))
    path = write_c3d(tmp_path / "two.c3d", both)
    write_csv(tmp_path / "two.robot.csv", rec, mocap=False)
    with pytest.raises(FileFormatError, match=r"Alice:RWRA and Bob:RWRA -> 'RWRA'"):
        load_recording(path)


def test_c3d_without_point_units_is_read_as_mm_with_a_warning(rec: Recording, tmp_path) -> None:
    from teleoplab.calibration.preprocess import preprocess

    from .c3d_patch import without_parameter

    path = without_parameter(write_c3d(tmp_path / "t.c3d", rec), b"UNITS", b"UNITX")
    write_csv(tmp_path / "t.robot.csv", rec, mocap=False)
    back = load_recording(path)
    assert back.metadata.import_warnings == (
        "t.c3d: POINT:UNITS missing; the markers were read as mm",
    )
    np.testing.assert_allclose(back.hand.xy_m[:100], rec.hand.xy_m[:100], atol=1e-6)
    long = fake_recording("ch3/top-left")  # long enough to preprocess
    path = without_parameter(write_c3d(tmp_path / "l.c3d", long), b"UNITS", b"UNITX")
    write_csv(tmp_path / "l.robot.csv", long, mocap=False)
    lines = preprocess(load_recording(path)).report.lines()
    assert any(line.startswith("warning: l.c3d: POINT:UNITS missing") for line in lines)


def test_xdf_upper_case_axis_suffixes_are_markers(rec: Recording, tmp_path: Path) -> None:
    streams = _xdf_streams(rec)
    streams[0]["labels"] = [lab.upper() for lab in streams[0]["labels"]]  # LSHO_X, ...
    path = write_xdf(tmp_path / "r.xdf", streams)
    back = load_recording(path, overrides=_META)
    assert set(back.markers.positions_m) == {"LSHO", "RSHO", "RWRA"}
    _same(rec, back, atol=1e-6)


def test_xdf_mocap_metadata_of_the_spec_names_the_markers(rec: Recording, tmp_path) -> None:
    streams = _xdf_streams(rec)
    names = list(rec.markers.positions_m)
    streams[0]["labels"] = [f"ch{k}" for k in range(9)]  # labels that say nothing
    streams[0]["channel_tags"] = [
        {"marker": n, "type": f"Position{a}"} for n in names for a in "XYZ"
    ]
    back = load_recording(write_xdf(tmp_path / "r.xdf", streams), overrides=_META)
    assert set(back.markers.positions_m) == set(names)
    _same(rec, back, atol=1e-6)


def test_xdf_without_marker_channels_lists_the_labels_found(rec: Recording, tmp_path) -> None:
    streams = _xdf_streams(rec)
    streams[0]["labels"] = [f"ch{k}" for k in range(9)]
    path = write_xdf(tmp_path / "r.xdf", streams)
    with pytest.raises(FileFormatError, match=r"labels are \['ch0', 'ch1'"):
        load_recording(path, overrides=_META)


_META = {"subject": "s01", "protocol": "calibration-ch3", "motion": "ch3/top-left", "trial": 1,
         "human_arm_length_m": 0.62}  # fmt: skip


# -- clear errors, never tracebacks (issue 15): each case that once gave one --------------


@pytest.mark.parametrize(
    ("line", "words"),
    [
        ("# trial: [1]", "trial: input should be a valid integer (got [1])"),
        ('# human_arm_length_m: "long"', "human_arm_length_m: input should be a valid number"),
        ('# subject: {"a": 1}', "subject: input should be a valid string"),
        ("# trial: " + "9" * 500, "trial: input should be less than or equal to 1000000"),
        ('# marker_names: "RWRA"', "marker_names: input should be a valid dictionary"),
    ],
)
def test_csv_metadata_of_the_wrong_json_type_is_named(rec, tmp_path, line, words) -> None:
    path = write_csv(tmp_path / "r.csv", rec)
    key = line[2:].partition(":")[0]
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith(f"# {key}:")]
    path.write_text("\n".join([lines[0], line, *lines[1:]]) + "\n")
    with pytest.raises(InputError, match=re.escape(words)):
        load_recording(path)


def test_session_log_metadata_of_the_wrong_type_is_named(rec, tmp_path) -> None:
    from teleoplab.calibration.recording import write_recording
    from teleoplab.io.sessionlog import SessionLogWriter, read_session

    good = write_recording(tmp_path / "good.mcap", rec)
    s = read_session(good)
    meta = {k: v for k, v in s.metadata.items() if k not in ("format_version", "software_version")}
    with SessionLogWriter(tmp_path / "bad.mcap", {**meta, "human_arm_length_m": [0.62]}) as log:
        for stream in s.streams.values():
            log.add_stream(stream.spec)
            log.write_block(stream.name, stream.t_s, stream.values)
    with pytest.raises(FileFormatError, match="human_arm_length_m: input should be a valid number"):
        load_recording(tmp_path / "bad.mcap")
    with SessionLogWriter(tmp_path / "names.mcap", {**meta, "marker_stream_names": [1, 2]}) as log:
        for stream in s.streams.values():
            log.add_stream(stream.spec)
            log.write_block(stream.name, stream.t_s, stream.values)
    with pytest.raises(FileFormatError, match="must be a list of marker names"):
        load_recording(tmp_path / "names.mcap")


@pytest.mark.parametrize("header", ["[1, 2]", '"a string"', "3", "{not json"])
def test_xdf_header_metadata_that_is_not_an_object(rec, tmp_path, header) -> None:
    path = write_xdf(tmp_path / "r.xdf", _xdf_streams(rec), header_info={"teleoplab": header})
    with pytest.raises(FileFormatError, match="header <teleoplab> metadata"):
        load_recording(path)


def test_xdf_unknown_chunk_tag_is_read_past_or_refused(rec, tmp_path) -> None:
    import struct

    meta = json.dumps(rec.metadata.to_json())
    path = write_xdf(tmp_path / "r.xdf", _xdf_streams(rec), header_info={"teleoplab": meta})
    body = struct.pack("<H", 99) + b"a chunk of a future XDF version"
    path.write_bytes(path.read_bytes() + struct.pack("<BQ", 8, len(body)) + body)
    back = load_recording(path)  # the spec says readers skip chunks they do not know
    _same(rec, back, atol=1e-6)
    body = struct.pack("<H", 99) + b"cut short"
    path.write_bytes(path.read_bytes() + struct.pack("<BQ", 8, 1000) + body)
    with contextlib.suppress(FileFormatError):  # refused with a reason is as good as read past
        load_recording(path)


def test_xdf_stream_with_zero_channels_is_refused(rec, tmp_path) -> None:
    streams = _xdf_streams(rec)
    streams[0].update(labels=[], units=[], values=np.empty((len(rec.markers), 0)))
    path = write_xdf(tmp_path / "r.xdf", streams)
    with pytest.raises(FileFormatError, match=r"labels are \[\]|no channels"):
        load_recording(path, overrides=_META)
    streams = _xdf_streams(rec)
    streams[1].update(labels=[], units=[], values=np.empty((len(rec.robot), 0)))
    with pytest.raises(FileFormatError, match="lacks channels"):
        load_recording(write_xdf(tmp_path / "r2.xdf", streams), overrides=_META)


def test_a_csv_field_over_the_csv_modules_limit_is_one_error(tmp_path) -> None:
    import csv

    from teleoplab.io.csv_xy import read_xy_csv

    path = tmp_path / "h.csv"
    path.write_text("t,x,y\n0.0,0.1," + "1" * (csv.field_size_limit() + 10) + "\n")
    with pytest.raises(FileFormatError, match="line 2: not a t,x,y CSV"):
        read_xy_csv(path)
