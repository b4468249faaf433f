"""What a power grid costs (issue 19, item 4): per-study CPU, a 1,000-study estimate, a real grid.

1. Per-study cost: one simulated study of each study (the full protocol and the study's own
   analysis, :func:`teleoplab.studies.power.task.run_power_task`) at small sizes, in this
   process, timed by process CPU time (``time.process_time``; not wall, which on a shared
   machine measures the other processes too). Targeting runs its full design (3 sets x 40
   targets) at two subject counts, so its cost is fitted as ``a + b * subjects``.
2. The estimate: a 1,000-study targeting grid (200 studies at each of 6, 8, 12, 16 and 24
   subjects) from that fit, in CPU hours and in wall hours on 2 and on 64 cores.
3. A real grid timed end to end: ``--grid-studies`` studies at each of ``--grid-subjects``
   (50 in all by default) of the targeting study on its --quick design (1 set x 12 targets, 3
   calibration loops: small, said so in the table) on a local Dask cluster of ``--workers``
   processes, through :func:`teleoplab.studies.power.grid.run_power` (the command's path);
   wall time, the studies' summed CPU, and their ratio per worker (the parallel efficiency).

``--skip-cost`` or ``--skip-grid`` leave a part out.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from _harness import emit, parse_args

ESTIMATE_SUBJECTS = (6, 8, 12, 16, 24)
ESTIMATE_STUDIES = 200


def _args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cost-subjects", default="2,4", help="targeting sizes for the fit")
    parser.add_argument("--grid-subjects", default="2,3")
    parser.add_argument("--grid-studies", type=int, default=25)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--skip-cost", action="store_true")
    parser.add_argument("--skip-grid", action="store_true")
    return parse_args(__doc__ or "", parser)


def _one_study_cpu_s(name: str, subjects: int, quick: bool, **design: object) -> float:
    from teleoplab.studies import STUDIES
    from teleoplab.studies.power.plan import PowerPlan
    from teleoplab.studies.power.task import run_power_task

    study = STUDIES[name]
    base = (study.Config.quick if quick else study.Config)(subjects=subjects, **design)
    task = PowerPlan(study, base, (subjects,), 1).tasks()[0]
    return run_power_task(task).cpu_s


def _cost(args: argparse.Namespace) -> dict[str, float]:
    sizes = [int(n) for n in args.cost_subjects.split(",")]
    figures: dict[str, float] = {}
    cpu = [_one_study_cpu_s("targeting", n, quick=False) for n in sizes]
    for n, c in zip(sizes, cpu, strict=True):
        figures[f"targeting_full_design_{n}_subjects_cpu_s"] = c
    b, a = np.polyfit(sizes, cpu, 1) if len(sizes) > 1 else (cpu[0] / sizes[0], 0.0)
    figures["targeting_cpu_s_per_subject"] = float(b)
    figures["targeting_cpu_s_per_study_fixed"] = float(a)
    figures["mimicry_quick_3_subjects_cpu_s"] = _one_study_cpu_s("mimicry", 3, quick=True)
    figures["pick_and_place_quick_2_subjects_cpu_s"] = _one_study_cpu_s(
        "pick-and-place", 2, quick=True
    )
    grid_cpu_s = ESTIMATE_STUDIES * sum(a + b * n for n in ESTIMATE_SUBJECTS)
    figures["estimate_1000_study_targeting_grid_cpu_h"] = grid_cpu_s / 3600
    figures["estimate_1000_study_grid_wall_h_on_2_cores"] = grid_cpu_s / 3600 / 2
    figures["estimate_1000_study_grid_wall_h_on_64_cores"] = grid_cpu_s / 3600 / 64
    return figures


def _grid(args: argparse.Namespace) -> dict[str, float]:
    from teleoplab.studies import STUDIES
    from teleoplab.studies.power.grid import run_power
    from teleoplab.studies.power.plan import PowerPlan, parse_subjects

    study = STUDIES["targeting"]
    counts = parse_subjects(args.grid_subjects)
    base = study.Config.quick(subjects=counts[0])
    plan = PowerPlan(study, base, counts, args.grid_studies)
    with tempfile.TemporaryDirectory(prefix="power-grid-bench-") as tmp:
        wall0 = time.perf_counter()
        effects = run_power(plan, Path(tmp), workers=args.workers)  # the bar: on stderr
        # (a study the study's own code refuses is stored as such: not in ``effects``)
        wall_s = time.perf_counter() - wall0
    cpu_s = float(effects.groupby("seed")["cpu_s"].first().sum())  # the analyzed studies
    n = int(effects["seed"].nunique())
    return {
        "grid_studies": float(len(plan.tasks())),
        "grid_studies_analyzed": float(n),
        "grid_wall_s": wall_s,
        "grid_study_cpu_s_sum": cpu_s,
        "grid_cpu_s_per_study": cpu_s / n,
        "grid_parallel_efficiency_analyzed": cpu_s / (wall_s * args.workers),
        "grid_workers": float(args.workers),
    }


def main() -> None:
    args = _args()
    figures: dict[str, float] = {}
    if not args.skip_cost:
        figures |= _cost(args)
    if not args.skip_grid:
        figures |= _grid(args)
    emit(
        f"power grid: per-study CPU, a 1,000-study estimate, a real grid of targeting "
        f"--quick at subjects {args.grid_subjects} x {args.grid_studies} on {args.workers} "
        "local workers",
        figures,
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
