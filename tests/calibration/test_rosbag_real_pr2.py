"""Bags recorded on real PR2s through teleoplab's bag importer (issue 18: "a real PR2 bag
calibrates a mapping").

The bags are public recordings that this repository does not ship (data from other projects
stays out of its commits): they are looked for in the folder ``TELEOPLAB_REAL_PR2_BAGS`` names,
else in ``shared/data/real-pr2-bags`` beside the checkout; without them these tests skip.
Their provenance (repository, path, commit, licence) is in that folder's README:

- ``pr1012_joint_states.bag``: 3 s of ``/joint_states`` (45 joints, 100 Hz) and
  ``/pressure/r_gripper_motor`` recorded on the PR2 "pr1012" (jsk_pr2eus, BSD); its right arm
  holds still;
- ``gt_arm_froo_froo2.bag``: 10 s of ``r_arm_controller/state`` (the arm controller's measured
  joint positions, 100 Hz) recorded on Georgia Tech's PR2 while its right arm moved (gt-ros-pkg
  hrl, BSD).

What is real and what is not: the joint messages, their stamps and their recorder's times are
the robots' own, copied unchanged into the bags written here. No PR2 bag has a human tracker
topic, so the hand is a simulated person (:func:`teleoplab.operator.mimic`, the chapter 2
mimicry model) watching the planar hand of the real shoulder-pan and elbow-flex angles, written
on a tracker topic stamped on the robot's clock.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.arm import PR2_RIGHT_ARM, fk
from teleoplab.arm import pr2_topics as topics
from teleoplab.arm.pr2 import from_pr2_joints
from teleoplab.calibration.importers import load_recording
from teleoplab.cli import app
from teleoplab.operator import mimic
from teleoplab.operator.population import draw_person

from .test_rosbag import require_rosbag

pytestmark = pytest.mark.ros
DATA = Path(
    os.environ.get("TELEOPLAB_REAL_PR2_BAGS")
    or Path(__file__).resolve().parents[3] / "shared" / "data" / "real-pr2-bags"
)
JSK, GT = DATA / "pr1012_joint_states.bag", DATA / "gt_arm_froo_froo2.bag"
ARM_STATE = "r_arm_controller/state"
HAND = "/" + topics.HAND_POSE
META = {"subject": "sim01", "motion": "ch3/top-right", "trial": 1, "human_arm_length_m": 0.62,
        "protocol": "calibration-ch3"}  # fmt: skip


def _need(path: Path) -> None:
    require_rosbag()
    if not path.is_file():
        pytest.skip(f"no real PR2 bag at {path} (see this module's docstring)")


def _real(path: Path, topic: str) -> list[tuple[str, Any, Any, Any]]:
    """The topic's messages as recorded: (topic, raw message, record time, connection header)."""
    import rosbag

    with rosbag.Bag(str(path)) as bag:
        return list(bag.read_messages(topics=[topic], raw=True, return_connection_header=True))


def _decoded(path: Path, topic: str) -> list[Any]:
    import rosbag

    with rosbag.Bag(str(path)) as bag:
        return [m for _, m, _ in bag.read_messages(topics=[topic])]


def _merge(out: Path, path: Path, topic: str, hand_t_ns: np.ndarray, hand_xy: np.ndarray) -> Path:
    """The real messages, unchanged, and a simulated tracker topic, into one bag."""
    import genpy
    import rosbag
    from geometry_msgs.msg import PoseStamped

    with rosbag.Bag(str(out), "w") as bag:
        for name, raw, t, header in _real(path, topic):
            bag.write(name, raw, t, raw=True, connection_header=header)
        for seq, (t_ns, (x, y)) in enumerate(zip(hand_t_ns, hand_xy, strict=True)):
            msg = PoseStamped()
            msg.header.seq, msg.header.frame_id = seq, "r_shoulder"
            msg.header.stamp = genpy.Time(*divmod(int(t_ns), 1_000_000_000))
            msg.pose.position.x, msg.pose.position.y = float(x), float(y)
            msg.pose.orientation.w = 1.0
            bag.write(HAND, msg, msg.header.stamp)
    return out


def test_a_real_pr2s_joint_states_read_by_name_at_their_own_stamps(tmp_path: Path) -> None:
    """The importer picks the planar arm's two joints out of the PR2's 45 by name and keeps
    the robot's stamps; the real PressureState decodes with teleoplab's generated class."""
    _need(JSK)
    from teleoplab.runtime.ros1.messages import PR2_MD5, pr2_messages

    real = _decoded(JSK, "/joint_states")
    names = tuple(real[0].name)
    pan, flex = names.index("r_shoulder_pan_joint"), names.index("r_elbow_flex_joint")
    assert len(names) == 45 and (pan, flex) == (18, 21)  # the mechanism's order, not the arm's
    stamps = np.array([m.header.stamp.to_nsec() for m in real])
    t0 = int(stamps[0])
    hand_t = np.arange(t0, int(stamps[-1]), round(1e9 / 120))  # a still simulated hand
    bag = _merge(
        tmp_path / "pr1012.bag", JSK, "/joint_states", hand_t, np.full((len(hand_t), 2), 0.3)
    )
    rec = load_recording(bag, overrides=META)
    q = from_pr2_joints([m.position[pan] for m in real], [m.position[flex] for m in real])
    np.testing.assert_array_equal(rec.robot.q_rad, q)
    np.testing.assert_allclose(rec.robot.t_s, (stamps - t0) * 1e-9, atol=1e-9)
    assert np.median(np.diff(rec.robot.t_s)) == pytest.approx(1 / topics.JOINT_STATES_HZ, abs=1e-4)

    (_, (_, data, md5, _, _), _, _), *_ = _real(JSK, "/pressure/r_gripper_motor")
    assert md5 == PR2_MD5["pr2_msgs/PressureState"]  # the robot's sum is teleoplab's
    frame = pr2_messages().PressureState().deserialize(data)
    assert len(frame.l_finger_tip) == len(frame.r_finger_tip) == 22


def test_a_real_pr2_arm_motion_and_a_simulated_mimic_calibrate_a_mapping(tmp_path: Path) -> None:
    """The real arm's motion, a simulated person copying it (labelled, see the docstring):
    ``teleoplab calibrate`` fits a mapping from the merged bag and judges it. The recording is
    a 10 s gesture over a narrow arc, so the verdict is NO-GO (too little of the workspace, too
    few seconds): the chain runs end to end on real PR2 data, the mapping is not one to use."""
    _need(GT)
    real = _decoded(GT, ARM_STATE)
    names = tuple(real[0].joint_names)
    pan, flex = names.index("r_shoulder_pan_joint"), names.index("r_elbow_flex_joint")
    stamps = np.array([m.header.stamp.to_nsec() for m in real])
    q = from_pr2_joints([m.actual.positions[pan] for m in real],
                        [m.actual.positions[flex] for m in real])  # fmt: skip
    t_s = (stamps - stamps[0]) * 1e-9
    person = draw_person(np.random.default_rng(7), "sim01")
    track = mimic(person, t_s, fk(q, PR2_RIGHT_ARM), robot_arm_length_m=PR2_RIGHT_ARM.reach_m,
                  rng=np.random.default_rng(8))  # fmt: skip
    hand_t = stamps[0] + np.round(track.t_s * 1e9).astype(np.int64)
    bag = _merge(tmp_path / "gt.bag", GT, ARM_STATE, hand_t, track.hand_xy_m)
    out = tmp_path / "mapping.json"
    args = ["calibrate", "--recording", str(bag), "--bag-joint-states", ARM_STATE,
            "--subject", "sim01", "--arm-length-m", f"{person.body.arm_length_m:.3f}",
            "--motion", META["motion"], "--protocol", META["protocol"], "--model", "similarity",
            "--trim-start-s", "1", "--trim-end-s", "0.5", "--out", str(out), "--force"]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert "rates: hand 120.0 Hz, robot 100 Hz" in result.output  # the PR2's own 100 Hz
    assert "held-out error" in result.output
    # a 10 s gesture, not a chapter 2 motion: fitted, and refused for use, with the reasons
    assert result.exit_code == 1, result.output
    assert "NO-GO: the mapped workspace covers only" in result.output
    assert "of usable data (minimum 20 s)" in result.output
    assert json.loads(out.read_text())["model"] == "similarity"  # --force: written all the same
