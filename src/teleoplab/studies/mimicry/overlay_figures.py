"""Figs. 2.4-2.7: one recording's human motion carried through each model, over the robot's.

Each figure is one validation test of 2.5 for one subject's viewing of one motion (the
dissertation shows subject 6, motion 3): per model, the validation recording's human motion
transformed by the model fitted on that test's training set (solid, coloured), translated so
its centre lies on the robot motion's centre as the error metric does (2.5), over the robot
motion (dashed), with the human motion as recorded in light grey. Test 1 trains and validates
on the recording itself; test 2 trains on its first half and validates on the second; test 3
trains on the subject's other recordings; test 4 on every other subject's.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from teleoplab.errors import InputError
from teleoplab.studies.mimicry.statistics import MimicryResults

FIGURE_OF_TEST = {1: "2.4", 2: "2.5", 3: "2.6", 4: "2.7"}
SHOWN_SUBJECT_INDEX, SHOWN_MOTION = 5, "ch2/3"  # 2.5's figures: subject 6, motion 3


def _split(results: MimicryResults, test: int, subject: str, motion: str):  # type: ignore[no-untyped-def]
    """(training recordings, validation recording) of ``test`` for the first viewing of
    ``motion`` by ``subject`` (the splits of :mod:`teleoplab.calibration.validation`)."""
    everyone = [r for s in results.subjects for r in s.recordings]
    own = [r for r in everyone if r.metadata.subject == subject]
    if not own:
        raise InputError(f"no recording of subject {subject!r}")
    shown = [r for r in own if r.metadata.motion == motion]
    shown = shown or own  # a short study without that motion: the subject's first recording
    val = shown[0]
    if test == 1:
        return [val], val
    if test == 2:
        first, second = val.halves()
        return [first], second
    if test == 3:
        return [r for r in own if r is not val], val
    return [r for r in everyone if r.metadata.subject != subject], val


def plot_test_overlay(
    results: MimicryResults,
    test: int,
    path: Path,
    *,
    subject: str | None = None,
    motion: str = SHOWN_MOTION,
    models: Sequence[str] | None = None,
    errors_m: dict[str, float] | None = None,
) -> Path:
    """Fig. 2.4 (test 1) to Fig. 2.7 (test 4) for ``subject`` (default: the sixth, or the last
    when fewer) and ``motion`` (when the subject has no recording of it, their first); one
    panel per model, titled with the error the validation test scores for it (also written
    into ``errors_m``, model -> m, when given)."""
    from teleoplab.calibration.validation import fit_mapping
    from teleoplab.mapping.evaluation import mapping_error_m
    from teleoplab.studies.mimicry.figures import MODEL_COLOURS, MODEL_LABELS
    from teleoplab.studies.mimicry.metrics import model_settings

    if test not in FIGURE_OF_TEST:
        raise InputError(f"unknown validation test {test}; the tests of 2.5 are 1-4")
    names = [s.subject for s in results.subjects]
    subject = subject or names[min(SHOWN_SUBJECT_INDEX, len(names) - 1)]
    models = list(models or results.models)
    train, val = _split(results, test, subject, motion)
    settings = model_settings(results.settings.get("vs_method", "refined"))
    arm = val.metadata.human_arm_length_m
    fig = Figure(figsize=(3.3 * len(models), 3.6), layout="constrained")
    FigureCanvasAgg(fig)
    for k, model in enumerate(models):
        mapping = fit_mapping(model, train, validation_arm_length_m=arm,
                              settings=settings.get(model))  # fmt: skip
        mapped = mapping.transform(val.human_xy_m)
        mapped = mapped + (val.robot_xy_m.mean(axis=0) - mapped.mean(axis=0))
        error_m = mapping_error_m(mapping, val.human_xy_m, val.robot_xy_m)
        error_mm = 1000 * error_m
        if errors_m is not None:
            errors_m[model] = error_m
        ax = fig.add_subplot(1, len(models), k + 1)
        ax.plot(*val.human_xy_m.T, color="0.8", lw=0.8, label="human, as recorded")
        ax.plot(*val.robot_xy_m.T, "k--", lw=1.0, label="robot")
        ax.plot(*mapped.T, color=MODEL_COLOURS.get(model, "C0"), lw=1.0, label="human, mapped")
        ax.set_title(f"{MODEL_LABELS.get(model, model)}: {error_mm:.0f} mm", fontsize=9)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        if k == 0:
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(
        f"Fig. {FIGURE_OF_TEST[test]} (test {test}): subject {subject}, motion {motion} "
        "(shoulder frame, m; mapped motion's centre on the robot's)",
        fontsize=10,
    )
    fig.savefig(path, dpi=110)
    return path


def overlay_paths(out_dir: Path) -> dict[str, Path]:
    """The four figures' files by role (``fig_2_4`` ... ``fig_2_7``)."""
    return {
        f"fig_{n.replace('.', '_')}": Path(out_dir) / f"fig_{n.replace('.', '_')}_test{t}.png"
        for t, n in FIGURE_OF_TEST.items()
    }


def plot_overlays(results: MimicryResults, out_dir: Path) -> dict[str, Path]:
    """Figs. 2.4-2.7; test 4 only with two or more subjects."""
    paths = overlay_paths(out_dir)
    out = {}
    for (role, path), test in zip(paths.items(), FIGURE_OF_TEST, strict=True):
        if test == 4 and len(results.subjects) < 2:
            continue
        out[role] = plot_test_overlay(results, test, path)
    return out


__all__ = ["FIGURE_OF_TEST", "overlay_paths", "plot_overlays", "plot_test_overlay"]
