"""The four validation tests of 2.5, over preprocessed recordings.

2.5: "In each test, the parameters of the three data-driven motion mappings were determined by
fitting human motion from a training set to the corresponding robot motion. The identified
mappings were then used to transform the validation set's human motion". The tests:

1. same data: train and validate on each recording;
2. first half -> second half of each recording;
3. leave one recording out within a subject (train on the subject's other recordings);
4. leave one subject out (train on the other subjects' combined data).

"The scale factor in the traditional fittings was always taken as the ratio of the length of
the PR2's arm to the length of the validation subject's arm." The error is
:func:`teleoplab.mapping.mapping_error_m` (centres aligned, median distance), computed per
validation recording, so each recording's drift is removed on its own (2.5); tests 3 and 4
therefore give one row per held-out recording, to be averaged per subject for the ANOVA.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from functools import partial
from typing import Any

import numpy as np
from tqdm import tqdm

from teleoplab.calibration.preprocess import Preprocessed
from teleoplab.errors import InputError
from teleoplab.mapping._threads import single_blas_thread

MODEL_NAMES = ("cartesian", "similarity", "affine", "variable-similarity")
#: 2.5's four and those beyond the dissertation (6.2): the nonparametric warp and the two
#: theory-based mappings; what ``teleoplab mapping compare`` runs the four tests on
ALL_MODEL_NAMES = (*MODEL_NAMES, "warp", "distance-underestimation", "inertia-anisotropy")
TESTS = {
    1: "same data",
    2: "first half -> second half",
    3: "leave one recording out",
    4: "leave one subject out",
}


@dataclass(frozen=True)
class ValidationRow:
    """One held-out evaluation: test number, model, subject and recording validated on."""

    test: int
    model: str
    subject: str
    recording: str
    error_m: float
    n_train: int
    n_validate: int


def recording_id(rec: Preprocessed) -> str:
    """``<motion>#<trial>``: unique within a subject."""
    return f"{rec.metadata.motion}#{rec.metadata.trial}"


@dataclass(frozen=True, eq=False)
class TrainingSet:
    """Training recordings stacked once for all four models: points and a recording label
    per sample (so no variable-similarity segment straddles two recordings or a hole)."""

    human_xy_m: Any
    robot_xy_m: Any
    recording_ids: Any
    rate_hz: float
    robot_arm_length_m: float

    @classmethod
    def stack(cls, train: Sequence[Preprocessed], decimate: int = 1) -> TrainingSet:
        if decimate < 1:
            raise InputError(f"decimate must be a positive integer, got {decimate}")
        if not train:
            raise InputError("no training recordings")
        human = np.vstack([r.human_xy_m[::decimate] for r in train])
        robot = np.vstack([r.robot_xy_m[::decimate] for r in train])
        ids = _piece_ids(train, decimate)
        rate = train[0].report.hand_rate_hz / decimate
        return cls(human, robot, ids, rate, train[0].metadata.robot_arm_length_m)

    def fit(self, model: str, validation_arm_length_m: float,
            settings: dict[str, Any] | None = None) -> Any:  # fmt: skip
        """Fit ``model`` (Cartesian scaling with the validation subject's arm length, 2.5), in
        the recordings' dimensions (planar, or 3-D for 3-D recordings, 6.2)."""
        import inspect

        from teleoplab.mapping import make_model, model_class

        dims = int(np.shape(self.human_xy_m)[1])
        cls = model_class(model, dims)
        takes = set(inspect.signature(cls).parameters)
        opts = dict(settings or {})
        kwargs: dict[str, Any] = {}
        if model == "cartesian":
            opts.setdefault("human_arm_length_m", validation_arm_length_m)
            opts.setdefault("robot_arm_length_m", self.robot_arm_length_m)
        if model == "variable-similarity":
            opts.setdefault("allow_fold", True)  # 2.5 compares prediction error, folded or not
        if "rate_hz" in takes:  # models that cut segments (variable similarity, warp)
            opts.setdefault("rate_hz", self.rate_hz)
        if "recording_ids" in cls.fit_keywords:  # so no segment spans two recordings
            kwargs["recording_ids"] = self.recording_ids
        return make_model(model, dims, **opts).fit(self.human_xy_m, self.robot_xy_m, **kwargs)


def _piece_ids(train: Sequence[Preprocessed], decimate: int) -> Any:
    """One label per sample, unique per recording and piece (a recording is cut at holes)."""
    ids, offset = [], 0
    for r in train:
        n = len(r.human_xy_m[::decimate])
        pieces = np.zeros(n, np.int64) if r.pieces is None else r.pieces[::decimate]
        ids.append(offset + pieces)
        offset += int(pieces.max(initial=0)) + 1
    return np.concatenate(ids)


def fit_mapping(
    model: str,
    train: Sequence[Preprocessed],
    *,
    validation_arm_length_m: float,
    settings: dict[str, Any] | None = None,
    decimate: int = 1,
) -> Any:
    """Fit ``model`` on the combined training recordings (Cartesian: validation subject's arm).

    ``decimate`` keeps every n-th training sample (rarely needed: the refined variable
    similarity thins its nonlinear stage itself where that costs no precision). The
    variable similarity gets each sample's recording, so no segment spans two recordings.
    """
    return TrainingSet.stack(train, decimate).fit(model, validation_arm_length_m, settings)


def _splits(
    test: int, recs: Sequence[Preprocessed]
) -> Iterable[tuple[tuple[Any, ...], list[Preprocessed], Preprocessed]]:
    """(training-set key, training set, validation recording) for one test.

    Recordings held out of the same training set share a key, so the fit is made once.
    """
    if test == 1:
        yield from (((i,), [r], r) for i, r in enumerate(recs))
    elif test == 2:
        for i, r in enumerate(recs):
            first, second = r.halves()
            yield (i,), [first], second
    elif test == 3:
        for i, r in enumerate(recs):
            same = [o for o in recs if o.metadata.subject == r.metadata.subject and o is not r]
            if not same:
                raise InputError(
                    f"test 3 needs two or more recordings of subject {r.metadata.subject!r}"
                )
            yield (i,), same, r
    elif test == 4:
        for r in recs:
            others = [o for o in recs if o.metadata.subject != r.metadata.subject]
            if not others:
                raise InputError("test 4 needs recordings of two or more subjects")
            yield (r.metadata.subject,), others, r
    else:
        raise InputError(f"unknown validation test {test}; the tests of 2.5 are {sorted(TESTS)}")


def validation_test(
    test: int,
    recs: Sequence[Preprocessed],
    models: Sequence[str] = MODEL_NAMES,
    *,
    settings: dict[str, dict[str, Any]] | None = None,
    decimate: int = 1,
    progress: bool = False,
    threads: int = 1,
) -> list[ValidationRow]:
    """Rows of one test (1-4) for every model and validation recording.

    ``settings`` maps a model name to its constructor settings (e.g.
    ``{"variable-similarity": {"method": "segments"}}``); ``decimate`` thins the training
    data (:func:`fit_mapping`); validation always uses every sample. ``progress`` shows a
    progress bar over the training sets. ``threads`` fits that many training sets at once
    (numpy and the fits release the GIL for most of their time; the rows do not depend on
    it): test 4's nine large fits are the one stage of 2.5 that runs in one process.
    """
    _check_unique(recs)
    folds: dict[tuple[Any, ...], tuple[list[Preprocessed], list[tuple[int, Preprocessed]]]] = {}
    for index, (key, train, val) in enumerate(_splits(test, recs)):
        folds.setdefault(key, (train, []))[1].append((index, val))
    job = partial(_fold_rows, test, models, settings or {}, decimate)
    with single_blas_thread(), ThreadPoolExecutor(max(1, threads)) as pool:
        done = tqdm(pool.map(job, folds.values()), total=len(folds), desc=f"2.5 test {test}",
                    disable=not progress, leave=False)  # fmt: skip
        indexed = sorted((i, rows) for fold in done for i, rows in fold)
    return [row for _i, rows in indexed for row in rows]


def _fold_rows(
    test: int,
    models: Sequence[str],
    settings: dict[str, dict[str, Any]],
    decimate: int,
    fold: tuple[list[Preprocessed], list[tuple[int, Preprocessed]]],
) -> list[tuple[int, list[ValidationRow]]]:
    """Fit every model once on one training set (per validation arm length for Cartesian
    scaling) and evaluate it on each held-out recording: ``(split index, rows)`` pairs."""
    from teleoplab.mapping import mapping_error_m

    train, vals = fold
    stacked = TrainingSet.stack(train, decimate)
    n_train = sum(len(r) for r in train)
    fits: dict[tuple[str, float], Any] = {}
    out = []
    for index, val in vals:
        arm = val.metadata.human_arm_length_m
        rows = []
        for model in models:
            key = (model, arm if model == "cartesian" else 0.0)
            if key not in fits:
                fits[key] = stacked.fit(model, arm, settings.get(model))
            error = mapping_error_m(fits[key], val.human_xy_m, val.robot_xy_m)
            rows.append(ValidationRow(test, model, val.metadata.subject, recording_id(val),
                                      error, n_train, len(val)))  # fmt: skip
        out.append((index, rows))
    return out


def run_validation(
    recs: Sequence[Preprocessed],
    tests: Sequence[int] = (1, 2, 3, 4),
    models: Sequence[str] = MODEL_NAMES,
    *,
    settings: dict[str, dict[str, Any]] | None = None,
    decimate: int = 1,
) -> list[ValidationRow]:
    """All rows of the requested tests; ``rows_to_frame`` makes a DataFrame of them."""
    return [
        row
        for t in tests
        for row in validation_test(t, recs, models, settings=settings, decimate=decimate)
    ]


def rows_to_frame(rows: Sequence[ValidationRow]) -> Any:
    """A pandas DataFrame with one column per :class:`ValidationRow` field."""
    import pandas as pd

    return pd.DataFrame([asdict(r) for r in rows])


def _check_unique(recs: Sequence[Preprocessed]) -> None:
    if not recs:
        raise InputError("no recordings to validate on")
    keys = [(r.metadata.subject, recording_id(r)) for r in recs]
    if len(set(keys)) != len(keys):
        raise InputError(
            "two recordings share a subject, motion and trial; give each a trial number"
        )


__all__ = [
    "ALL_MODEL_NAMES",
    "MODEL_NAMES",
    "TESTS",
    "TrainingSet",
    "ValidationRow",
    "fit_mapping",
    "recording_id",
    "rows_to_frame",
    "run_validation",
    "validation_test",
]
