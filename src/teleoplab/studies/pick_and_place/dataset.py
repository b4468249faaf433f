"""Pick-and-place trials as dataset episodes (docs/datasets.md): one per trial, from its
``trial_start`` to its ``trial_end`` event, with the protocol's task (§5.3: the object moved
from one target to the other) and the block's feedback condition (the ``block_start``
event: grip, contact, vibration and the grip controller; §5.3.2's eight conditions)."""

from __future__ import annotations

from teleoplab.errors import FileFormatError
from teleoplab.io.lerobot_frames import Episode
from teleoplab.io.sessionlog import Session


def task(object_name: str, start: str, goal: str) -> str:
    """The protocol's instruction for one trial."""
    return f"pick up the {object_name} on the {start} target and place it on the {goal} target"


def condition_name(grip: bool, contact: bool, vibration: bool) -> str:
    """``grip+contact+vibration`` ... ``none``: the feedback a block gave."""
    flags = (("grip", grip), ("contact", contact), ("vibration", vibration))
    on = [name for name, flag in flags if flag]
    return "+".join(on) or "none"


def trial_episodes(session: Session) -> list[Episode]:
    """Every completed-or-not trial of the session (a trial cut by the end of the log, with
    no ``trial_end``, is left out)."""
    object_name = str(session.metadata.get("object", "object"))
    subject = str(session.metadata.get("subject", ""))
    block: dict[str, object] = {}
    starts: dict[tuple[object, object], tuple[float, dict[str, object]]] = {}
    episodes = []
    for event in session.events:
        if event.kind == "block_start":
            block = event.data
        elif event.kind == "trial_start":
            starts[(event.data["block"], event.data["trial"])] = (event.t_s, event.data)
        elif event.kind == "trial_end":
            key = (event.data["block"], event.data["trial"])
            if key not in starts:
                raise FileFormatError(f"trial_end without trial_start for block/trial {key}")
            t0, start = starts.pop(key)
            grip, contact, vib = (bool(block.get(k)) for k in ("grip", "contact", "vibration"))
            meta = {
                "subject": subject,
                "block": int(key[0]),  # type: ignore[call-overload]
                "trial": int(key[1]),  # type: ignore[call-overload]
                "condition": condition_name(grip, contact, vib),
                "grip": grip,
                "contact": contact,
                "vibration": vib,
                "controller": str(block.get("controller", "")),
                "completed": bool(event.data.get("completed", False)),
            }
            text = task(object_name, str(start["from"]), str(start["to"]))
            episodes.append(Episode(t0, event.t_s, text, meta))
    return episodes


__all__ = ["condition_name", "task", "trial_episodes"]
