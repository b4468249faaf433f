"""The Foxglove 3-D view of session logs, decoded with an independent reader (the MCAP
library and its protobuf decoder, not the SDK that wrote them): the transforms put the arm,
gripper, hand and object where the columnar streams say they were, and the scene and plots
are there. A log of ``teleoplab run`` (planar PR2 arm) and of a pick-and-place trial."""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from typer.testing import CliRunner

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.cli import app
from teleoplab.io.foxglove_figure import frames_at, pose_in_root, save_top_view
from teleoplab.io.foxglove_layout import layout_text
from teleoplab.io.foxglove_view import FoxgloveView, ViewSpec
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec, read_session
from teleoplab.runtime.view3d import planar_view


def _decode(path: Path) -> dict[str, list[tuple[int, str, Any]]]:
    """topic -> [(log time ns, schema name, decoded message)] for the non-stream channels."""
    out: dict[str, list[tuple[int, str, Any]]] = defaultdict(list)
    factory = DecoderFactory()
    with path.open("rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.message_encoding == "protobuf":
                decode = factory.decoder_for("protobuf", schema)
                assert decode is not None and schema is not None
                out[channel.topic].append((message.log_time, schema.name, decode(message.data)))
            elif channel.topic.startswith("/plot/"):
                out[channel.topic].append((message.log_time, "", json.loads(message.data)))
    return out


def _tf_at(msgs: list[tuple[int, str, Any]], child: str) -> dict[int, Any]:
    """child frame's transforms by their timestamp (ns)."""
    found = {}
    for _, _, m in msgs:
        for tf in m.transforms:
            if tf.child_frame_id == child:
                found[tf.timestamp.seconds * 1_000_000_000 + tf.timestamp.nanos] = tf
    return found


def _row_at(t_s: np.ndarray, t_ns: int) -> int:
    i = int(np.argmin(np.abs(t_s * 1e9 - t_ns)))
    assert abs(t_s[i] * 1e9 - t_ns) < 1.0  # a logged sample's own time
    return i


def _yaw(q: Any) -> float:
    return 2.0 * np.arctan2(q.z, q.w)


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("fx") / "run.mcap"
    result = CliRunner().invoke(app, ["run", "--log", str(path), "--duration", "2"])
    assert result.exit_code == 0, result.output
    return path


def test_a_run_log_shows_the_planar_arm_where_its_joints_put_it(run_log: Path) -> None:
    """Composing the logged link transforms (upper arm by q0, forearm by q1 at l1, hand at
    l2) lands on the robot_hand stream's measured x, y: FK in the view matches the log."""
    msgs = _decode(run_log)
    assert {"foxglove.FrameTransforms"} == {s for _, s, _ in msgs["/tf"]}
    robot = read_session(run_log).streams["robot_hand"]
    upper, fore, hand = (_tf_at(msgs["/tf"], c) for c in ("upper_arm", "forearm", "robot_hand"))
    assert len(hand) >= 100  # 60 Hz over 2 s, less the start
    l1, l2 = PR2_RIGHT_ARM.upper_arm_m, PR2_RIGHT_ARM.forearm_m
    for t_ns in list(hand)[::10]:
        a0, a1 = _yaw(upper[t_ns].rotation), _yaw(fore[t_ns].rotation)
        assert fore[t_ns].translation.x == pytest.approx(l1)
        xy = l1 * np.array([np.cos(a0), np.sin(a0)]) + l2 * np.array(
            [np.cos(a0 + a1), np.sin(a0 + a1)]
        )
        i = _row_at(robot.t_s, t_ns)
        assert xy == pytest.approx(robot.values[i, :2], abs=1e-9)


def test_a_run_log_has_the_scene_fingers_and_haptic_plots(run_log: Path) -> None:
    msgs = _decode(run_log)
    (scene,) = msgs["/scene"]
    ids = {e.id for e in scene[2].entities}
    assert {"upper_arm", "forearm", "finger_left", "workspace", "tracked_hand"} <= ids
    session = read_session(run_log)
    grip = session.streams["gripper_state"]
    left, right = _tf_at(msgs["/tf"], "finger_left"), _tf_at(msgs["/tf"], "finger_right")
    for t_ns in list(left)[::20]:
        gap = left[t_ns].translation.y - right[t_ns].translation.y
        assert gap == pytest.approx(grip.column("aperture_m")[_row_at(grip.t_s, t_ns)])
    command = session.streams["haptic_command"]
    plots = msgs["/plot/haptic_command"]
    assert len(plots) >= 150  # 100 Hz over 2 s
    for t_ns, _, doc in plots[::25]:
        i = _row_at(command.t_s, t_ns)
        assert doc["thumb_n"] == command.column("thumb_n")[i]
    assert "/plot/pressure" in msgs and "/plot/gripper_state" in msgs


def test_a_pick_and_place_log_shows_the_table_hand_and_object(pick_and_place_log: Path) -> None:
    msgs = _decode(pick_and_place_log)
    session = read_session(pick_and_place_log)
    (scene,) = msgs["/scene"]
    ids = {e.id for e in scene[2].entities}
    assert {"table", "white_target", "blue_target", "object", "workspace", "palm"} <= ids
    robot, study = session.streams["robot_hand"], session.streams["gripper"]
    hand, obj = _tf_at(msgs["/tf"], "robot_hand"), _tf_at(msgs["/tf"], "object")
    assert len(hand) > 100 and len(obj) > 100
    for t_ns in list(hand)[::15]:
        p = hand[t_ns].translation
        assert [p.x, p.y, p.z] == pytest.approx(robot.values[_row_at(robot.t_s, t_ns), :3])
    cols = [study.fields.index(f"object_{a}_m") for a in "xyz"]
    for t_ns in list(obj)[::15]:
        p = obj[t_ns].translation
        assert [p.x, p.y, p.z] == pytest.approx(study.values[_row_at(study.t_s, t_ns), cols])


def test_transforms_are_decimated_to_the_view_rate(tmp_path: Path) -> None:
    """1 kHz samples in blocks of any size give one transform per 1/60 s."""
    spec = StreamSpec("robot_hand", ("x_m", "y_m", "z_m", "valid"), "m", "table", 1000.0)
    path = tmp_path / "v.mcap"
    t = np.arange(3000) * 1e-3
    with SessionLogWriter(path, {}, block_samples=37) as log:
        log.add_stream(spec)
        FoxgloveView.on_writer(log, ViewSpec(dims=3))
        log.write_block("robot_hand", t, np.column_stack([t, -t, 0 * t, 1 + 0 * t]))
    hand = _tf_at(_decode(path)["/tf"], "robot_hand")
    assert len(hand) == pytest.approx(3.0 * 60, abs=2)
    gaps = np.diff(sorted(hand)) / 1e9
    assert gaps.min() >= 1 / 60 - 1e-3 and gaps.max() <= 1 / 60 + 1e-3
    assert read_session(path).streams["robot_hand"].values.shape == (3000, 4)  # unchanged


def test_the_shipped_layout_names_the_views_topics() -> None:
    layout = json.loads(layout_text())
    paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
    assert paths and all(p.startswith("/plot/") for p in paths)
    assert "3D!teleoplab" in layout["configById"]


def test_the_log_says_which_view_it_holds_and_draws_it(run_log: Path, tmp_path: Path) -> None:
    """The ViewSpec round-trips through the log's metadata; the top view drawn from it puts
    the robot hand where the FK of the logged joints does (the same frame functions)."""
    session = read_session(run_log)
    spec = ViewSpec.from_json(session.metadata["view3d"])
    assert spec == planar_view()
    robot = session.streams["robot_hand"]
    t = float(robot.t_s[len(robot) // 2])
    pose = pose_in_root(frames_at(session, spec, t), "robot_hand")
    assert pose is not None
    i = _row_at(robot.t_s, round(t * 1e9))
    assert pose[0][:2] == pytest.approx(PR2_RIGHT_ARM.fk(robot.values[i, 2:4]), abs=1e-9)
    assert save_top_view(session, tmp_path / "top.png").stat().st_size > 10_000
