"""Fuzz every file and console-message edge: inputs tried, clear errors, tracebacks, hangs.

Each edge of ``tests/file_edges.py`` (mapping, protocol and kept-calibration JSON, the t,x,y
CSV, recordings in CSV, C3D, XDF and MCAP, session logs) starts from a valid file written by
teleoplab; each round writes one damaged variant (``tests.file_edges.mutate``, a seeded
``random.Random``) and reads it. A reader may accept the variant or refuse it with one
teleoplab error; anything else is counted as a traceback (printed with where it came from),
and a read over ``--timeout-s`` as a hang. Goal: 0 tracebacks, 0 hangs.

    python bench/fuzz_file_edges.py --inputs 200 [--seed 0] [--json]
"""

from __future__ import annotations

import argparse
import importlib.util
import random
import sys
import tempfile
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.file_edges import EDGES, mutate, outcome

from _harness import emit, parse_args


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=200, help="damaged files per edge")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout-s", type=float, default=30.0)
    args = parse_args(__doc__.splitlines()[0], parser)
    rng = random.Random(args.seed)
    totals = {"ok": 0, "clear": 0, "traceback": 0, "hang": 0}
    figures: dict[str, float] = {}
    start = time.perf_counter()
    for name, edge in EDGES.items():
        if any(importlib.util.find_spec(m) is None for m in edge.needs):
            print(f"{name}: skipped, needs {', '.join(edge.needs)}")
            continue
        counts = dict.fromkeys(totals, 0)
        with tempfile.TemporaryDirectory() as folder:
            path = edge.write_seed(Path(folder))
            seed = path.read_bytes()
            for _ in range(args.inputs):
                path.write_bytes(mutate(edge, seed, rng))
                kind, exc = outcome(edge, path, args.timeout_s)
                counts[kind] += 1
                if kind in ("traceback", "hang") and exc is not None:
                    where = traceback.extract_tb(exc.__traceback__)[-1]
                    print(f"{name}: {kind} {type(exc).__name__}: {str(exc)[:160]} "
                          f"({where.filename}:{where.lineno})", file=sys.stderr)  # fmt: skip
        for kind, n in counts.items():
            totals[kind] += n
        figures[f"{name}_clear_errors"] = counts["clear"]
        figures[f"{name}_tracebacks"] = counts["traceback"] + counts["hang"]
    figures = {
        "inputs_tried": sum(totals.values()),
        "accepted": totals["ok"],
        "clear_errors": totals["clear"],
        "tracebacks": totals["traceback"],
        "hangs": totals["hang"],
        "wall_s": time.perf_counter() - start,
        **figures,
    }
    targets = {"tracebacks": "<= 0", "hangs": "<= 0"}
    emit(f"fuzzing {len(EDGES)} file edges, seed {args.seed}", figures, targets, as_json=args.json)


if __name__ == "__main__":
    main()
