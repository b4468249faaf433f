"""Publish a hand as an LSL stream, the way a motion-capture system does.

``python -m teleoplab.runtime.lsl_source --name teleoplab_hand --rate 120 --duration 30``
streams minimum-jerk reaches (the ``sim`` tracker's operator) as three double channels
``x_m, y_m, valid`` plus the sample index, in the human shoulder frame, on loopback only.
Point ``teleoplab run --tracker lsl`` at it to try the real-time path without a Vicon.

``--from-log LOG`` streams a recorded session's ``hand`` stream instead, at the times it was
measured: ``x_m, y_m, valid, index``, or ``x_m, y_m, z_m, valid, index`` when the log is a
Cartesian (3-D) session's — a real recording, or a runtime pick-and-place session, as a live
tracker (``teleoplab run --robot cartesian --tracker lsl -o tracker.z_channel=2
-o tracker.valid_channel=3``). A log whose hand has an orientation adds ``qw, qx, qy, qz``
after them, labelled so: the ``lsl`` tracker finds them by their labels.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from teleoplab.errors import InputError, TeleoplabError
from teleoplab.runtime.lsl_config import ensure_lsl_config
from teleoplab.runtime.orientation import QUAT_FIELDS
from teleoplab.validation import FloatArray

CHANNELS = ("x_m", "y_m", "valid", "index")
CHANNELS_3D = ("x_m", "y_m", "z_m", "valid", "index")


def publish_hand(
    name: str = "teleoplab_hand", rate_hz: float = 120.0, duration_s: float = 30.0, seed: int = 0
) -> int:
    """Stream for ``duration_s``; returns the number of samples sent."""
    ensure_lsl_config()
    import pylsl

    from teleoplab.runtime.backends.sim import SimHandTracker
    from teleoplab.runtime.registry import BackendContext

    operator = SimHandTracker(BackendContext(seed=seed), rate_hz=rate_hz)
    outlet = _mocap_outlet(pylsl, name, CHANNELS, rate_hz, f"{name}-{seed}")
    t0 = time.perf_counter()
    n = 0
    while n / rate_hz < duration_s:
        deadline = t0 + n / rate_hz
        time.sleep(max(0.0, deadline - time.perf_counter()))
        x, y = operator.position(n / rate_hz)
        outlet.push_sample([x, y, 1.0, float(n)], pylsl.local_clock())
        n += 1
    return n


def _mocap_outlet(
    pylsl: ModuleType, name: str, labels: tuple[str, ...], rate_hz: float, source_id: str
) -> Any:  # a pylsl.StreamOutlet (pylsl is untyped)
    """A ``Mocap`` outlet of double channels, each labelled as a mocap system labels them."""
    info = pylsl.StreamInfo(name, "Mocap", len(labels), rate_hz, "double64", source_id)
    chans = info.desc().append_child("channels")
    for label in labels:
        chans.append_child("channel").append_child_value("label", label)
    return pylsl.StreamOutlet(info)


def recorded_hand(log_path: str | Path) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
    """A log's hand samples as (times from the first [s], rows, channel labels): the
    measurement times (``source_t_s``) where the log has them, else the stream's own."""
    from teleoplab.io.sessionlog import read_session

    session = read_session(log_path)
    if "hand" not in session.streams:
        raise InputError(f"{log_path}: no 'hand' stream to publish")
    hand = session.streams["hand"]
    if len(hand) < 2:
        raise InputError(f"{log_path}: the hand stream has {len(hand)} sample(s); need 2 or more")
    dims = 3 if "z_m" in hand.fields else 2
    labels: tuple[str, ...] = CHANNELS_3D if dims == 3 else CHANNELS
    cols = [hand.column(c) for c in labels[:dims]]
    valid = hand.column("valid") if "valid" in hand.fields else np.ones(len(hand))
    times = hand.column("source_t_s") if "source_t_s" in hand.fields else hand.t_s
    rows = np.column_stack([*cols, valid, np.arange(len(hand), dtype=float)])
    if set(QUAT_FIELDS) <= set(hand.fields):  # an oriented tracker's log
        rows = np.column_stack([rows, *(hand.column(q) for q in QUAT_FIELDS)])
        labels = (*labels, *QUAT_FIELDS)
    return times - times[0], rows, labels


def publish_log(log_path: str | Path, name: str = "teleoplab_hand") -> int:
    """Stream a recorded hand (:func:`recorded_hand`) once, at its own timing; returns the
    number of samples sent."""
    times, rows, labels = recorded_hand(log_path)
    ensure_lsl_config()
    import pylsl

    rate_hz = 1.0 / float(np.median(np.diff(times)))
    outlet = _mocap_outlet(pylsl, name, labels, rate_hz, f"{name}-log")
    t0 = time.perf_counter()
    for t, row in zip(times, rows, strict=True):
        time.sleep(max(0.0, t0 + t - time.perf_counter()))
        outlet.push_sample(row.tolist(), pylsl.local_clock())
    return len(rows)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--name", default="teleoplab_hand")
    parser.add_argument("--rate", type=float, default=120.0, help="samples per second")
    parser.add_argument("--duration", type=float, default=30.0, help="seconds to stream")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--from-log",
        type=Path,
        default=None,
        help="stream this session log's recorded hand (2-D or 3-D) instead, once, at its timing",
    )
    parser.add_argument(
        "--rt-priority",
        type=int,
        default=0,
        help="SCHED_FIFO priority (Linux, root), as a mocap PC would stream",
    )
    args = parser.parse_args(argv)
    if args.rt_priority:
        import os

        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.rt_priority))
    if args.from_log is not None:
        try:
            times, _, labels = recorded_hand(args.from_log)
        except TeleoplabError as exc:
            raise SystemExit(f"error: {exc}") from exc
        print(f"streaming {args.name!r}: {args.from_log}'s hand, {', '.join(labels)}, "
              f"{times[-1]:.1f} s", flush=True)  # fmt: skip
        publish_log(args.from_log, args.name)
        return
    print(f"streaming {args.name!r} at {args.rate} Hz for {args.duration} s", flush=True)
    publish_hand(args.name, args.rate, args.duration, args.seed)


if __name__ == "__main__":
    main()
