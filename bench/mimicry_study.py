"""Benchmark: the whole chapter 2 study, 9 subjects x 14 recordings, four tests, four models.

Times the two stages separately: simulating and writing the recordings (9 x 15 session logs
with the practice viewing), and the analysis of 2.5 (read, preprocess, tests 1-4 on four
models with the default refined variable similarity, ANOVAs, figures). The target (<= 30 s)
is for the analysis. Subjects run on local
processes (one per core); ``analysis_cpu_s`` (all processes) shows the work when the machine
is shared and wall time is not the machine's own.
Run: ``python bench/mimicry_study.py [--json] [--workers N]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

from _harness import emit, parse_args


def cpu_s() -> float:
    """CPU seconds of this process and its finished children (the subject workers)."""
    own, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--workers", type=int, default=None, help="local processes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--vs-method", default="refined", help="refined (default) or segments")
    args = parse_args(__doc__ or "", parser)

    from teleoplab.studies.mimicry.study import STUDY, MimicryStudyConfig

    config = MimicryStudyConfig(subjects=9, seed=args.seed, workers=args.workers, progress=False,
                    vs_method=args.vs_method)  # fmt: skip
    out = Path(tempfile.mkdtemp(prefix="bench-mimicry-"))
    try:
        t0, c0 = time.perf_counter(), cpu_s()
        logs = STUDY.run(config, out)
        t1, c1 = time.perf_counter(), cpu_s()
        simulate_cpu = c1 - c0
        load = os.getloadavg()[0]
        results = STUDY.analyze(logs, config)
        t2 = time.perf_counter()
        STUDY.report(results, out)
        t3, c3 = time.perf_counter(), cpu_s()
        size_mb = sum(p.stat().st_size for p in (out / "recordings").rglob("*.mcap")) / 1e6
        n_recordings = sum(len(s.recordings) for s in results.subjects)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    figures = {
        "load_average_1min": load,
        "simulate_and_write_s": t1 - t0,
        "simulate_and_write_cpu_s": simulate_cpu,
        "analysis_s": t2 - t1,
        "analysis_with_outputs_s": t3 - t1,
        "analysis_cpu_s": c3 - c1,
        "total_s": t3 - t0,
        "recordings_analysed": float(n_recordings),
        "recordings_size_mb": size_mb,
    }
    emit("chapter 2 mimicry study (issue 3)", figures,
         {"analysis_with_outputs_s": "<= 30"}, as_json=args.json)  # fmt: skip


if __name__ == "__main__":
    main()
