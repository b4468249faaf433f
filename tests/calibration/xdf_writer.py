"""A minimal XDF writer for tests (pyxdf only reads; the format is simple chunks).

Layout (XDF 1.0 specification, github.com/sccn/xdf/wiki/Specifications): the magic ``XDF:``,
then chunks of ``[NumLengthBytes u8][Length][Tag u16][Content]``: FileHeader (1),
StreamHeader (2), Samples (3), ClockOffset (4), StreamFooter (6).
"""

from __future__ import annotations

import struct
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np


def _chunk(tag: int, content: bytes) -> bytes:
    body = struct.pack("<H", tag) + content
    return struct.pack("<BQ", 8, len(body)) + body


def _varlen(n: int) -> bytes:
    return struct.pack("<BI", 4, n)


def write_xdf(
    path: Path,
    streams: list[dict],
    *,
    header_info: dict[str, str] | None = None,
) -> Path:
    """Each stream: name, type, srate, labels, units, t_s (n,), values (n, k) as double64;
    optionally channel_tags, one dict of more tags per channel (``{"marker": "RSHO"}``)."""
    info = "".join(f"<{k}>{escape(v)}</{k}>" for k, v in (header_info or {}).items())
    out = [b"XDF:", _chunk(1, f'<?xml version="1.0"?><info><version>1.0</version>{info}</info>'
                          .encode())]  # fmt: skip
    for sid, s in enumerate(streams, start=1):
        tags = s.get("channel_tags") or [{} for _ in s["labels"]]  # e.g. marker, type
        chans = "".join(
            f"<channel><label>{lab}</label><unit>{u}</unit>"
            + "".join(f"<{k}>{v}</{k}>" for k, v in more.items())
            + "</channel>"
            for lab, u, more in zip(s["labels"], s["units"], tags, strict=True)
        )
        xml = (f'<?xml version="1.0"?><info><name>{s["name"]}</name><type>{s["type"]}</type>'
               f'<channel_count>{len(s["labels"])}</channel_count>'
               f'<nominal_srate>{s["srate"]}</nominal_srate><channel_format>double64'
               f"</channel_format><created_at>0</created_at><desc><channels>{chans}</channels>"
               "</desc></info>")  # fmt: skip
        out.append(_chunk(2, struct.pack("<I", sid) + xml.encode()))
        t, v = np.asarray(s["t_s"], float), np.asarray(s["values"], float)
        for start in range(0, len(t), 1000):
            block = [struct.pack("<Bd", 8, t[i]) + v[i].astype("<f8").tobytes()
                     for i in range(start, min(start + 1000, len(t)))]  # fmt: skip
            out.append(_chunk(3, struct.pack("<I", sid) + _varlen(len(block)) + b"".join(block)))
        for when in (t[0], t[-1]):
            out.append(_chunk(4, struct.pack("<Idd", sid, when, 0.0)))
        footer = (f'<?xml version="1.0"?><info><first_timestamp>{t[0]}</first_timestamp>'
                  f"<last_timestamp>{t[-1]}</last_timestamp><sample_count>{len(t)}"
                  "</sample_count></info>")  # fmt: skip
        out.append(_chunk(6, struct.pack("<I", sid) + footer.encode()))
    path.write_bytes(b"".join(out))
    return path


def recording_streams(rec: object) -> list[dict]:
    """A recording's markers (mm, type MoCap) and robot (type Robot) as two XDF streams."""
    from teleoplab.calibration.recording import ROBOT_FIELDS

    markers, robot = rec.markers, rec.robot  # type: ignore[attr-defined]
    names = list(markers.positions_m)
    return [
        {"name": "Vicon mocap", "type": "MoCap", "srate": 120,
         "labels": [f"{n}_{a}" for n in names for a in "xyz"], "units": ["mm"] * 3 * len(names),
         "t_s": markers.t_s, "values": np.hstack([markers.positions_m[n] for n in names]) * 1000},
        {"name": "robot", "type": "Robot", "srate": 0, "labels": list(ROBOT_FIELDS),
         "units": ["rad", "rad", "m", "m"], "t_s": robot.t_s,
         "values": np.hstack((robot.q_rad, robot.hand_xy_m))},
    ]  # fmt: skip
