"""The targeting task (3.3.2) as a runtime session of its own: one person, one mapping, one log.

The chain and the task's stages are those of :mod:`teleoplab.studies.targeting.trial`
(:class:`~teleoplab.studies.targeting.trial.TargetingProtocol`, and the simulated person as
the hand tracker, :class:`~teleoplab.studies.targeting.trial.OperatorTracker`), run through
:func:`teleoplab.runtime.session.run_session`, so the log is a complete runtime session log:
its configuration and mapping in the metadata, and it replays bit for bit
(:func:`teleoplab.runtime.replay.replay_log`). What a simulated person does here is what a real
operator streaming over LSL does with ``tracker="lsl"``: both logs are scored by
:func:`teleoplab.studies.targeting.metrics.score_session`.

The log keeps the study's layout: the streams the analysis reads (``hand``, ``robot_command``,
``robot_hand``: ``x_m, y_m`` in metres, human and robot shoulder frames), the protocol's events
and the metadata keys ``subject``, ``mapping_order`` and the arm lengths (docs/session-log.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import OperatorTracker, TargetingConfig, TargetingProtocol

if TYPE_CHECKING:
    from teleoplab.operator import PersonTraits
    from teleoplab.runtime.seams import PlanarMapping


def run_targeting(
    person: PersonTraits,
    mapping: PlanarMapping,
    log_path: str | Path,
    *,
    mapping_name: str = "mapping",
    config: TargetingConfig | None = None,
    seed: int = 0,
    max_duration_s: float = 3600.0,
    robot: str = "sim",
    robot_options: dict[str, Any] | None = None,
    rt_priority: int | None = None,
) -> Path:
    """One person, one mapping, ``config``'s sets of targets on the runtime (virtual clock).

    ``person`` must carry reach traits (:func:`teleoplab.operator.reach_traits.with_reach_traits`).
    ``robot``: the planar robot backend (``sim``: the MuJoCo arm, placed at the mapped start;
    ``ros1``: a PR2 or its twin over ROS, on the wall clock, where the arm is) and its options;
    ``rt_priority``: the wall-clock loop's SCHED_FIFO priority.
    Returns the session log, ready for :func:`teleoplab.studies.targeting.metrics.score_session`.
    """
    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.operator.reaching import ReachingOperator
    from teleoplab.runtime.loop import Devices
    from teleoplab.runtime.registry import BackendContext, create_device
    from teleoplab.runtime.session import SessionConfig, run_session
    from teleoplab.studies.targeting.protocol import HOME_XY_M

    cfg = config or TargetingConfig()
    rng = np.random.default_rng(seed)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array(HOME_XY_M), 0.0))
    start = mapping.transform_point(*op.hand_at(np.array([0.0]))[0])
    session = SessionConfig(
        duration_s=max_duration_s,
        robot=robot,
        rt_priority=rt_priority,
        gripper="none",
        haptic="none",
        seed=seed,
        metadata={
            "subject": person.person_id,
            "protocol": "targeting",
            "task_on": "runtime",
            "mapping_order": [mapping_name],
            "human_arm_length_m": person.body.arm_length_m,
            "robot_arm_length_m": PR2_RIGHT_ARM.reach_m,
        },
    )
    context = BackendContext(seed=seed)
    options = dict(robot_options or {})
    if robot == "sim":
        options.setdefault("home_xy_m", tuple(start))
    arm = create_device("robot", robot, context, **options)
    tracker = OperatorTracker(op, cfg.rate_hz)
    devices = Devices(tracker=tracker, robot=arm)
    protocol = TargetingProtocol(
        tracker, TargetGenerator(PR2_RIGHT_ARM, rng), cfg, mapping_name, stop_when_done=True
    )
    run_session(session, log_path, mapping=mapping, devices=devices, on_tick=protocol)
    return Path(log_path)


__all__ = ["run_targeting"]
