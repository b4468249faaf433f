"""Participants of a console study: their IDs, their place in the balanced design, run numbers.

The experimenter types a participant ID in the console; every run of that person goes to
``--out/<ID>/``. The first time an ID is seen it gets the next free index of the design
(``--out/participants.json``: ID -> index, kept across restarts of the server), and the
targeting study gives index ``i`` the mapping order ``i mod 6`` of the six orders
(:func:`teleoplab.studies.targeting.mapping_order.order_for_subject`, 3.3.2: "Each of the six
possible motion mapping orders was tested by two subjects"), so the first six participants
see all six orders, the next six again. Run numbers come from the files on disk (the next
``<activity>-<n>.mcap`` after the largest there), so a restart of the server, a reload or a
start that failed before its log was opened renumbers nothing.
"""

from __future__ import annotations

import json
import re
import threading
from pathlib import Path

from teleoplab.errors import InputError

REGISTRY = "participants.json"
ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,31}$")
_RUN = re.compile(r"^(?P<name>[a-z_]+)-(?P<n>\d+)\.mcap$")


def check_participant_id(text: object) -> str:
    """A participant ID: 1-32 letters, digits, ``-`` or ``_``, starting with a letter or digit
    (it names a folder)."""
    if not isinstance(text, str) or not ID_PATTERN.match(text):
        raise InputError(
            f"a participant ID is 1 to 32 letters, digits, - or _ (such as P07), got {text!r}"
        )
    return text


class ParticipantRegistry:
    """ID -> index of the balanced design, saved in ``out_dir/participants.json``."""

    def __init__(self, out_dir: Path) -> None:
        self.path = Path(out_dir) / REGISTRY
        self._lock = threading.Lock()

    def _read(self) -> dict[str, int]:
        try:
            doc = json.loads(self.path.read_text())
        except FileNotFoundError:
            return {}
        except (OSError, ValueError) as exc:
            raise InputError(f"cannot read {self.path}: {exc}; fix or remove it") from None
        if not isinstance(doc, dict) or not all(isinstance(v, int) for v in doc.values()):
            raise InputError(f"{self.path} must map participant IDs to indices")
        return doc

    def index_of(self, participant: str) -> int:
        """The participant's index, given the next free one the first time."""
        participant = check_participant_id(participant)
        with self._lock:
            known = self._read()
            if participant not in known:
                known[participant] = max(known.values(), default=-1) + 1
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self.path.write_text(json.dumps(known, indent=1, sort_keys=True) + "\n")
            return known[participant]

    def all(self) -> dict[str, int]:
        with self._lock:
            return self._read()


def next_run_index(session_dir: Path, activity: str) -> int:
    """1 + the largest n of ``<activity>-<n>.mcap`` in ``session_dir`` (1 if none)."""
    largest = 0
    if Path(session_dir).is_dir():
        for path in Path(session_dir).iterdir():
            match = _RUN.match(path.name)
            if match and match["name"] == activity:
                largest = max(largest, int(match["n"]))
    return largest + 1


__all__ = ["ParticipantRegistry", "check_participant_id", "next_run_index"]
