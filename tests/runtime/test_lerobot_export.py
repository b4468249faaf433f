"""``teleoplab export --format lerobot``: session logs become a LeRobot dataset that LeRobot's
own loader reads back frame for frame against the session log (each feature element named
``stream.field`` is that stream's latest sample at the frame's time), with the protocol's
task strings and the trial's condition in LeRobot's episode table."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.io.sessionlog import Session, read_session

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def lerobot() -> tuple[Any, str]:
    from teleoplab.errors import InputError
    from teleoplab.io.lerobot_export import lerobot_dataset_class

    try:
        return lerobot_dataset_class()  # type: ignore[no-any-return]
    except InputError:
        # CI runs this file a second time in a venv of its own with the extra installed
        # (.ci/run: LeRobot pins an older numpy); there, and only there, it must be found
        if os.environ.get("TELEOPLAB_REQUIRE_LEROBOT"):
            raise
        pytest.skip(
            "LeRobot is not installed (pip install 'teleoplab[lerobot]'; "
            "CI runs these tests in a venv of their own)"
        )


def _export(logs: list[Path], out: Path) -> None:
    result = CliRunner().invoke(
        app, ["export", "--format", "lerobot", *map(str, logs), "--out", str(out)]
    )
    assert result.exit_code == 0, result.output


def _expected(session: Session, names: list[str], t_s: float) -> np.ndarray:
    """The feature's values at ``t_s`` from the log: per element, its stream's latest sample."""
    values = []
    for name in names:
        stream_name, field = name.split(".", 1)
        stream = session.streams[stream_name]
        i = max(int(np.searchsorted(stream.t_s, t_s, "right")) - 1, 0)
        values.append(stream.column(field)[i])
    return np.asarray(values, dtype=np.float32)


def _check_frames(dataset: Any, session: Session, t0_s: list[float]) -> int:
    """Every frame of every episode against the log; returns the frames checked."""
    features = {
        k: v["names"]
        for k, v in dataset.meta.features.items()
        if k.startswith(("observation.", "action"))
    }
    fps = dataset.meta.fps
    for i in range(len(dataset)):
        item = dataset[i]
        ep, k = int(item["episode_index"]), int(item["frame_index"])
        t_s = t0_s[ep] + k / fps
        for key, names in features.items():
            np.testing.assert_array_equal(item[key].numpy(), _expected(session, names, t_s))
    return len(dataset)


def test_a_pick_and_place_log_reads_back_frame_for_frame(
    lerobot: tuple[Any, str], pick_and_place_log: Path, tmp_path: Path
) -> None:
    LeRobotDataset, version = lerobot
    out = tmp_path / "pp"
    _export([pick_and_place_log], out)
    dataset = LeRobotDataset("teleoplab/sessions", root=out)
    session = read_session(pick_and_place_log)
    assert dataset.meta.info["codebase_version"] == version
    assert {"observation.state", "action", "observation.pressure", "action.haptics"} <= set(
        dataset.meta.features
    )
    episodes = dataset.meta.episodes
    assert dataset.num_episodes == len(session.events_of("trial_end")) == 1
    assert episodes["teleoplab/condition"][0] == "grip"  # the fixture's grip-only block
    assert episodes["teleoplab/log"][0] == pick_and_place_log.name
    (start,) = session.events_of("trial_start")
    assert dataset[0]["task"] == (
        f"pick up the block on the {start.data['from']} target and place it on the "
        f"{start.data['to']} target"
    )
    assert _check_frames(dataset, session, list(episodes["teleoplab/t0_s"])) > 100


def test_a_run_log_is_one_episode(lerobot: tuple[Any, str], tmp_path: Path) -> None:
    LeRobotDataset, _ = lerobot
    log = tmp_path / "run.mcap"
    result = CliRunner().invoke(app, ["run", "--log", str(log), "--duration", "1"])
    assert result.exit_code == 0, result.output
    _export([log], tmp_path / "run")
    dataset = LeRobotDataset("teleoplab/sessions", root=tmp_path / "run")
    session = read_session(log)
    assert dataset.num_episodes == 1
    names = dataset.meta.features["observation.state"]["names"]
    assert "robot_hand.q0_rad" in names  # the planar arm's joints
    assert _check_frames(dataset, session, list(dataset.meta.episodes["teleoplab/t0_s"])) >= 99


def test_export_refuses_an_existing_folder(lerobot: tuple[Any, str], tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["export", "--format", "lerobot", str(tmp_path / "x.mcap"), "--out", str(tmp_path)]
    )
    assert result.exit_code != 0 and "exists" in result.output


def test_a_study_becomes_one_dataset_through_the_executor(
    lerobot: tuple[Any, str], pick_and_place_log: Path, tmp_path: Path
) -> None:
    """Two subjects' logs (here: the same trial twice) -> parts on the study executor ->
    LeRobot's aggregation: one dataset, episodes in subject order, metadata kept."""
    import shutil

    from teleoplab.studies.pick_and_place.dataset import export_study
    from teleoplab.studies.pick_and_place.study import PickAndPlaceStudyConfig

    LeRobotDataset, _ = lerobot
    logs = [shutil.copy(pick_and_place_log, tmp_path / f"s{i:02d}.mcap") for i in (1, 2)]
    summary = export_study([Path(p) for p in logs], tmp_path / "lerobot", workers=0)
    dataset = LeRobotDataset("teleoplab/study", root=tmp_path / "lerobot")
    assert summary.episodes == dataset.num_episodes == 2
    assert list(dataset.meta.episodes["teleoplab/log"]) == ["s01.mcap", "s02.mcap"]
    assert list(dataset.meta.episodes["teleoplab/condition"]) == ["grip", "grip"]
    assert not (tmp_path / "lerobot-parts").exists()
    session = read_session(pick_and_place_log)
    t0 = list(dataset.meta.episodes["teleoplab/t0_s"])
    assert _check_frames(dataset, session, t0) == 2 * dataset.meta.episodes["length"][0]
    assert PickAndPlaceStudyConfig(export="lerobot").export == "lerobot"


def test_the_overhead_camera_shows_each_frames_logged_state(
    lerobot: tuple[Any, str], pick_and_place_log: Path, tmp_path: Path
) -> None:
    """--camera 32: every frame has its image; a sample of them equal a fresh rendering of
    the scene posed from the log at that frame's time (PNG is lossless)."""
    from teleoplab.studies.pick_and_place.dataset import LoggedSceneCamera

    LeRobotDataset, _ = lerobot
    out = tmp_path / "cam"
    result = CliRunner().invoke(
        app,
        ["export", "--format", "lerobot", str(pick_and_place_log), "--out", str(out),
         "--camera", "32"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    dataset = LeRobotDataset("teleoplab/sessions", root=out)
    assert tuple(dataset.meta.features["observation.images.overhead"]["shape"]) == (32, 32, 3)
    session = read_session(pick_and_place_log)
    t0 = float(dataset.meta.episodes["teleoplab/t0_s"][0])
    camera = LoggedSceneCamera(32, 32)
    frames = range(0, len(dataset), 97)
    times = np.array([t0 + dataset[i]["frame_index"].item() / dataset.meta.fps for i in frames])
    expected = camera.images(session, times)
    for k, i in enumerate(frames):
        image = dataset[i]["observation.images.overhead"].numpy()  # (3, h, w) in [0, 1]
        got = np.round(image.transpose(1, 2, 0) * 255).astype(np.uint8)
        np.testing.assert_array_equal(got, expected[k])
    assert len({expected[k].tobytes() for k in range(len(frames))}) > 1  # the scene moves
