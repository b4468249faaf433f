"""Every file edge of teleoplab, with a valid seed file and one mutator, for fuzzing.

An *edge* is a reader of a file a person hands teleoplab (a mapping, a protocol, a kept
calibration, a recording in each format, a session log). :func:`mutate` turns a seed's bytes
into a damaged variant, driven by a ``random.Random`` (hypothesis's in the tests, a seeded one
in ``bench/fuzz_file_edges.py``): byte flips, cuts, insertions and repeats for every file;
for JSON documents (and a recording's session-log metadata) also a value anywhere replaced by
the wrong type, a huge integer, deep nesting, a long string or NaN. :func:`outcome` says what
reading the variant did: ``ok``, ``clear`` (a :class:`~teleoplab.errors.TeleoplabError`),
``traceback`` (anything else) or ``hang`` (over ``timeout_s``).
"""

from __future__ import annotations

import json
import random
import signal
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.errors import TeleoplabError

META = {"subject": "s01", "protocol": "mimicry-ch2", "motion": "ch2/3", "trial": 1,
        "human_arm_length_m": 0.62}  # fmt: skip


@dataclass(frozen=True)
class Edge:
    """One file edge: the file's name, a seed writer, the reader, and whether it is JSON."""

    name: str
    filename: str
    write_seed: Callable[[Path], Path]  # writes a valid file (and its side files) into a folder
    read: Callable[[Path], object]
    is_json: bool = False
    needs: tuple[str, ...] = ()  # modules the edge's seed writer imports (ROS 1's rosbag)


@cache
def _recording() -> Any:
    from teleoplab.calibration.recording import Recording
    from teleoplab.calibration.streams import MarkerStream, RobotStream

    from .calibration.fakes import fake_recording

    r = fake_recording("ch2/3")
    rk, mk = r.robot.t_s < 1.0, r.markers.t_s < 1.0  # a second: small files, fast reads
    robot = RobotStream(r.robot.t_s[rk], r.robot.q_rad[rk], r.robot.hand_xy_m[rk])
    positions = {k: v[mk] for k, v in r.markers.positions_m.items()}
    # a marker triad on the hand (5.2.3's rigid body): every recording edge carries one
    positions["DEV1"] = positions["RWRA"] + [0.05, 0.0, 0.02]
    positions["DEV2"] = positions["RWRA"] + [0.0, 0.04, 0.03]
    body = {"markers": ["RWRA", "DEV1", "DEV2"], "origin": "RWRA"}
    meta = replace(r.metadata, rigid_body=body)
    return Recording.from_markers(meta, robot, MarkerStream(r.markers.t_s[mk], positions))


def _mapping(folder: Path) -> Path:
    from teleoplab.mapping import population_mapping, save_mapping

    return save_mapping(folder / "m.json", population_mapping())


def _mapping_3d(folder: Path) -> Path:
    import numpy as np

    from teleoplab.mapping import Similarity3D, save_mapping

    rng = np.random.default_rng(0)
    human = rng.uniform(-0.3, 0.3, (50, 3))
    return save_mapping(folder / "m3.json", Similarity3D().fit(human, 1.2 * human + 0.1))


def _protocol(folder: Path) -> Path:
    path = folder / "protocol.json"
    path.write_text(json.dumps({"targeting": {"n_sets": 1, "targets_per_set": 10},
                                "calibration": {"loops": 2}}))  # fmt: skip
    return path


def _kept(folder: Path) -> Path:
    from teleoplab.mapping import CartesianScaling, save_mapping

    vs = _mapping(folder)
    xy = np.random.default_rng(0).normal(0.0, 0.1, (50, 2)) + np.array([0.0, 0.4])
    cart = CartesianScaling(human_arm_length_m=0.62, robot_arm_length_m=0.8).fit(xy, 1.3 * xy)
    save_mapping(folder / "c.json", cart)
    path = folder / "calibration.json"
    path.write_text(json.dumps({"subject": "s01", "arm_length_m": 0.62,
                                "individual_vs": vs.name, "cartesian": "c.json"}))  # fmt: skip
    return path


def _xy_csv(folder: Path) -> Path:
    from teleoplab.io.csv_xy import write_xy_csv

    t = np.arange(50) / 120.0
    return write_xy_csv(folder / "h.csv", t, np.column_stack((np.sin(t), np.cos(t))))


def _recording_csv(folder: Path) -> Path:
    from teleoplab.calibration.csv_format import write_csv

    return write_csv(folder / "r.csv", _recording())


def _c3d(folder: Path) -> Path:
    from teleoplab.calibration.c3d_format import write_c3d
    from teleoplab.calibration.csv_format import write_csv

    write_csv(folder / "r.robot.csv", _recording(), mocap=False)
    return write_c3d(folder / "r.c3d", _recording())


def _xdf(folder: Path) -> Path:
    from .calibration.xdf_writer import recording_streams, write_xdf

    rec = _recording()
    meta = json.dumps(rec.metadata.to_json())
    return write_xdf(folder / "r.xdf", recording_streams(rec), header_info={"teleoplab": meta})


def _session_log(folder: Path) -> Path:
    from teleoplab.calibration.recording import write_recording

    return write_recording(folder / "r.mcap", _recording())


def _bag(folder: Path) -> Path:
    from teleoplab.io.rosbag_export import export_rosbag

    return export_rosbag(_session_log(folder), folder / "r.bag")


def _read_recording(path: Path) -> object:
    from teleoplab.calibration.importers import load_recording

    return load_recording(path)


def _read_mapping(path: Path) -> object:
    from teleoplab.mapping import load_mapping

    return load_mapping(path)


def _read_any_mapping(path: Path) -> object:
    from teleoplab.mapping import load_mapping

    return load_mapping(path, dims=None)


def _read_protocol(path: Path) -> object:
    from teleoplab.console.activities.base import load_protocol

    return load_protocol(path)


def _read_kept(path: Path) -> object:
    from teleoplab.calibration.kept import load_calibration

    return load_calibration(path.parent)


def _read_xy(path: Path) -> object:
    from teleoplab.io.csv_xy import read_xy_csv

    return read_xy_csv(path)


def _read_session(path: Path) -> object:
    from teleoplab.io.sessionlog import read_session

    return read_session(path)


def _power_stored(folder: Path) -> Path:
    import pandas as pd

    path = folder / "n004-k0000-seed1.effects.parquet"
    pd.DataFrame({"family": ["factor"], "effect": ["y: shift"], "p": [0.01],
                  "p_corrected": [0.02], "effect_size": [0.4],
                  "effect_size_name": ["partial eta squared"], "not_computed": [""],
                  "subjects": [4], "study_index": [0], "seed": [1],
                  "cpu_s": [0.1]}).to_parquet(path, index=False)  # fmt: skip
    return path


def _read_power(path: Path) -> object:
    from teleoplab.studies.power.store import read_stored

    return read_stored(path)


# The console's message edge (one client frame, docs/console-protocol.md): the same damage as
# a file, read by the server's parser; a frame is either a message or a MessageError.
_CONSOLE_FRAMES = {
    "console_pointer": {"type": "pointer", "seq": 7, "canvas_px": [800, 600],
                        "samples": [[1000.0, 400.0, 300.0, 0], [1008.0, 410.5, 301.0, 1]]},
    "console_answer": {"type": "answer", "seq": 3, "screen": "tlx",
                       "data": {"ratings": {"mental": 40, "effort": 55}, "notes": ["ok"]}},
    "console_start": {"type": "start", "seq": 1, "activity": "targeting",
                      "options": {"participant": "P01", "arm_length_m": 0.65, "blocks": 3}},
}  # fmt: skip


def _frame(name: str) -> Callable[[Path], Path]:
    def write(folder: Path) -> Path:
        path = folder / f"{name}.json"
        path.write_text(json.dumps(_CONSOLE_FRAMES[name]))
        return path

    return write


def _read_frame(path: Path) -> object:
    from teleoplab.console.messages import parse_message

    return parse_message(path.read_bytes())


EDGES = {
    e.name: e
    for e in (
        Edge("mapping", "m.json", _mapping, _read_mapping, is_json=True),
        Edge("mapping_3d", "m3.json", _mapping_3d, _read_any_mapping, is_json=True),
        Edge("protocol", "protocol.json", _protocol, _read_protocol, is_json=True),
        Edge("kept_calibration", "calibration.json", _kept, _read_kept, is_json=True),
        Edge("xy_csv", "h.csv", _xy_csv, _read_xy),
        Edge("recording_csv", "r.csv", _recording_csv, _read_recording),
        Edge("recording_c3d", "r.c3d", _c3d, _read_recording),
        Edge("recording_xdf", "r.xdf", _xdf, _read_recording),
        Edge("recording_mcap", "r.mcap", _session_log, _read_recording),
        Edge("recording_bag", "r.bag", _bag, _read_recording, needs=("rosbag",)),
        Edge("session_log", "r.mcap", _session_log, _read_session),
        Edge("power_store", "n004-k0000-seed1.effects.parquet", _power_stored, _read_power),
        *(Edge(n, f"{n}.json", _frame(n), _read_frame, is_json=True) for n in _CONSOLE_FRAMES),
    )
}

_ODD_VALUES: list[Callable[[random.Random], Any]] = [
    lambda r: 10 ** r.randint(20, 400),  # huge integers
    lambda r: -(10 ** r.randint(20, 400)),
    lambda r: r.choice([0, -1, 1, True, False, None, 1e308, -1e308, 5e-324]),
    lambda r: r.choice(["", "x" * r.randint(1, 5000), "NaN", "1.5", "\u0000", "🤖"]),
    lambda r: [],
    lambda r: {},
    lambda r: [1, "a", None],
    lambda r: {"a": {"b": [1]}},
    lambda r: _nested(r.randint(30, 3000)),
]


def _nested(depth: int) -> Any:
    doc: Any = 0
    for _ in range(depth):
        doc = [doc]
    return doc


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:5]):
            out += _paths(v, (*prefix, i))
    return out


def _mutate_json(doc: Any, r: random.Random) -> Any:
    where = r.choice(_paths(doc))
    value = r.choice(_ODD_VALUES)(r)
    if not where:
        return value
    parent = doc
    for key in where[:-1]:
        parent = parent[key]
    if isinstance(parent, dict) and r.random() < 0.2:
        del parent[where[-1]]
    else:
        parent[where[-1]] = value
    return doc


def _mutate_bytes(data: bytes, r: random.Random) -> bytes:
    b = bytearray(data)
    for _ in range(r.randint(1, 4)):
        if not b:
            break
        i = r.randrange(len(b))
        kind = r.randrange(6)
        if kind == 0:
            b[i] = r.randrange(256)  # flip a byte
        elif kind == 1:
            del b[i:]  # cut short
        elif kind == 2:
            b[i:i] = bytes(r.randrange(256) for _ in range(r.randint(1, 16)))
        elif kind == 3:
            j = min(len(b), i + r.randint(1, 64))
            b[i:i] = b[i:j] * r.randint(1, 4)  # repeat a slice
        elif kind == 4:
            j = min(len(b), i + r.randint(1, 64))
            b[i:j] = bytes(j - i)  # zero a slice
        else:
            b[i : i + 1] = b"\xff\xff\xff\xff\xff\xff\xff\x7f"  # a huge length field
    return bytes(b)


def mutate(edge: Edge, seed: bytes, r: random.Random) -> bytes:
    """A damaged variant of ``seed`` (the file of ``edge``)."""
    if edge.is_json and r.random() < 0.7:
        doc = _mutate_json(json.loads(seed), r)
        try:
            return json.dumps(doc).encode()
        except (ValueError, RecursionError):
            return seed
    if edge.name == "recording_csv" and r.random() < 0.5:
        lines = seed.decode().splitlines(keepends=True)  # a metadata line of the wrong type
        i = r.randrange(min(7, len(lines)))
        key = lines[i][2:].partition(":")[0] if lines[i].startswith("# ") else "trial"
        try:
            value = json.dumps(r.choice(_ODD_VALUES)(r))
        except (ValueError, RecursionError):
            value = "[]"
        lines[i] = f"# {key}: {value}\n"
        return "".join(lines).encode()
    if edge.name == "recording_mcap" and r.random() < 0.5:
        return _mutate_log_metadata(seed, r)
    return _mutate_bytes(seed, r)


def _mutate_log_metadata(seed: bytes, r: random.Random) -> bytes:
    """The session log rewritten with one metadata value of the wrong type (valid MCAP)."""
    import tempfile

    from teleoplab.io.sessionlog import SessionLogWriter, read_session

    with tempfile.TemporaryDirectory() as folder:
        src, dst = Path(folder) / "a.mcap", Path(folder) / "b.mcap"
        src.write_bytes(seed)
        s = read_session(src)
        meta = {k: v for k, v in s.metadata.items() if k not in ("format_version",
                                                                 "software_version")}  # fmt: skip
        key = r.choice(sorted(meta))
        try:
            meta[key] = _mutate_json({key: meta[key]}, r).get(key, None)
            json.dumps(meta)
        except (ValueError, RecursionError, AttributeError):
            meta[key] = []
        with SessionLogWriter(dst, meta) as log:
            for stream in s.streams.values():
                log.add_stream(stream.spec)
                log.write_block(stream.name, stream.t_s, stream.values)
        return dst.read_bytes()


class HangError(Exception):
    """Reading took longer than the fuzz harness allows."""


def outcome(edge: Edge, path: Path, timeout_s: float = 10.0) -> tuple[str, BaseException | None]:
    """What reading ``path`` with ``edge`` did: ok, clear, traceback or hang (and the error)."""

    def alarm(signum: int, frame: object) -> None:
        raise HangError(f"{edge.name}: over {timeout_s} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        edge.read(path)
        return "ok", None
    except HangError as exc:
        return "hang", exc
    except TeleoplabError as exc:
        return "clear", exc
    except Exception as exc:  # a traceback is what the fuzzing looks for
        return "traceback", exc
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
