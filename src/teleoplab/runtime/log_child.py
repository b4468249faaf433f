"""Entry point of the session-log process (:mod:`teleoplab.runtime.log_process`).

The process is started from the loop's thread and so inherits its ``SCHED_FIFO`` priority and
its threads would too; it does bulk work (encoding, compression, disk writes), so before it
imports anything heavy (numpy starts its threads at import) it returns to ordinary
scheduling and leaves the loop's core.

``python -m teleoplab.runtime.log_child FD PATH FLUSH_S DRAIN_S AVOID_CPUS``
"""

from __future__ import annotations

import os
import signal
import sys


def ordinary_scheduling(avoid: set[int]) -> None:
    """This process: ``SCHED_OTHER`` and on every allowed CPU but ``avoid``."""
    try:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        allowed = os.sched_getaffinity(0) - avoid
        if allowed:
            os.sched_setaffinity(0, allowed)
    except (AttributeError, OSError):  # not Linux, or not permitted: nothing to undo
        pass


def main(argv: list[str]) -> None:
    fd, path, flush_s, drain_s, avoid_text = argv
    avoid = set() if avoid_text == "-" else {int(c) for c in avoid_text.split(",")}
    ordinary_scheduling(avoid)
    if hasattr(signal, "SIGXFSZ"):  # a file-size limit: an OSError the loop is told, not death
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    from multiprocessing.connection import Connection

    from teleoplab.runtime.log_process import serve_log

    serve_log(Connection(int(fd)), path, float(flush_s), float(drain_s))


if __name__ == "__main__":
    main(sys.argv[1:])
