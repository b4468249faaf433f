"""``teleoplab diagnose RECORDING...``: the mimicry diagnostic of 6.2, one HTML page per person.

A research tool, not a medical device (every page says so).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def diagnose(
    recordings: Annotated[
        list[Path],
        typer.Argument(
            help="One person's mimicry recordings (a folder of session logs, or CSV, C3D, XDF "
            "files to import), or folders of SUBJECT/*.mcap for several people."
        ),
    ],
    reference: Annotated[
        Path | None,
        typer.Option(
            help="Folder of SUBJECT/*.mcap reference recordings (real people); default: the "
            "simulated default mimicry study, run once into OUT/reference."
        ),
    ] = None,
    out: Annotated[Path, typer.Option(help="Folder for the pages.")] = Path("diagnose-out"),
    reference_subjects: Annotated[
        int, typer.Option(help="Simulated reference people (default reference only).", min=3)
    ] = 9,
    seed: Annotated[int, typer.Option(help="Seed of the simulated reference.")] = 0,
    loops: Annotated[
        int | None, typer.Option(help="Loops per motion of the simulated reference.", min=3)
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Processes (default: one per core; 0: inline).")
    ] = None,
) -> None:
    """Score one person's mimicry session against a reference population (6.2).

    Scores: held-out error of their own fit, size and direction of their systematic errors,
    drift, lag and workspace coverage, each as a percentile of the reference; and a map of the
    workspace regions where their errors are most unusual. Writes OUT/SUBJECT.html with its
    figures and a JSON. A research tool, not a medical device.
    """
    from teleoplab.cli.mapping import _clean_errors, _comparison_folders
    from teleoplab.studies.mimicry.diagnose import analyze_people
    from teleoplab.studies.mimicry.diagnose import diagnose as run_diagnosis
    from teleoplab.studies.mimicry.diagnostic_page import DISCLAIMER, write_page

    with _clean_errors():
        people = analyze_people(_comparison_folders(recordings, out, 2, seed, loops, workers),
                                workers=workers)  # fmt: skip
        if reference is None:
            ref_dir = out / "reference"
            folder = ref_dir / "recordings"
            if not folder.is_dir():
                folder = _comparison_folders([], ref_dir, reference_subjects, seed, loops,
                                             workers)[0]  # fmt: skip
            name = f"the simulated default mimicry study (seed {seed})"
        else:
            folder, name = reference, f"the recordings in {reference}"
        ref = analyze_people([folder], workers=workers)
        pages = [write_page(d, out) for d in run_diagnosis(people, ref, name)]
    typer.echo(DISCLAIMER)
    for page in pages:
        typer.echo(f"wrote {page}")


def register(parent: typer.Typer) -> None:
    parent.command("diagnose")(diagnose)
