"""``teleoplab mapping compare`` on the default simulated mimicry study (issue 20, item 6).

Simulates the default study (nine people, 2.3's design, seed 0; not timed against the
target) once into a cache folder, then times the whole comparison: reading and
preprocessing the 126 recordings, the four tests of 2.5 on all seven models, the ANOVAs
and Tukey pairs, the table and the figure (target ≤ 60 s on two cores). Prints the table.

Run: ``python bench/mapping_compare.py [--json] [--cache DIR]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import time
from pathlib import Path

from _harness import emit, parse_args
from teleoplab.studies.mimicry.compare import (
    compare_recordings,
    simulate_default_study,
    write_comparison,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cache", type=Path, default=Path("/tmp/teleoplab-bench-compare"))
    args = parse_args(__doc__ or "", parser)
    figures: dict[str, float] = {"load_average_1min": os.getloadavg()[0]}
    recordings = args.cache / "recordings"
    if not recordings.is_dir():
        t0 = time.perf_counter()
        simulate_default_study(args.cache)
        figures["simulate_s"] = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.process_time()
    comparison = compare_recordings(recordings)
    write_comparison(comparison, args.cache / "comparison")
    figures["compare_s"] = time.perf_counter() - t0
    figures["compare_parent_cpu_s"] = time.process_time() - c0
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    figures["compare_children_cpu_s"] = children.ru_utime + children.ru_stime  # the subjects
    figures["compare_cpu_per_core_s"] = (
        figures["compare_parent_cpu_s"] + figures["compare_children_cpu_s"]
    ) / (os.cpu_count() or 1)
    figures["subjects"] = float(len(comparison.results.subjects))
    print(comparison.markdown())
    emit("mapping compare, default study (issue 20)", figures, {"compare_s": "<= 60"},
         as_json=args.json)  # fmt: skip


if __name__ == "__main__":
    main()
