"""Which stretches of a session log are dataset episodes, by the log's protocol.

A protocol that runs trials splits its logs into one episode per trial (pick-and-place:
:func:`teleoplab.studies.pick_and_place.dataset.trial_episodes`); any other log — a
``teleoplab run`` session — is one episode from its first to its last robot sample, with the
log's ``task`` metadata as its task, if it has one.
"""

from __future__ import annotations

from collections.abc import Callable

from teleoplab.io.lerobot_frames import Episode
from teleoplab.io.sessionlog import Session
from teleoplab.studies.pick_and_place.dataset import trial_episodes

#: protocol (the log's ``protocol`` metadata) -> its episodes
SPLITTERS: dict[str, Callable[[Session], list[Episode]]] = {"pick_and_place": trial_episodes}
SESSION_TASK = "move the robot's hand with your own and open and close its gripper"


def session_episodes(session: Session) -> list[Episode]:
    split = SPLITTERS.get(str(session.metadata.get("protocol")))
    if split is not None:
        return split(session)
    robot = session.streams.get("robot_hand")
    if robot is None or len(robot) == 0:
        return []
    meta: dict[str, object] = {
        k: session.metadata[k] for k in ("protocol", "subject") if k in session.metadata
    }
    task = str(session.metadata.get("task", SESSION_TASK))
    return [Episode(float(robot.t_s[0]), float(robot.t_s[-1]), task, meta)]


__all__ = ["SPLITTERS", "session_episodes"]
