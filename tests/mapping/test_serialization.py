"""Saved mappings: exact, versioned, and clear about bad files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mapping_cases import MODEL_NAMES, known_mapping

from teleoplab.errors import FileFormatError
from teleoplab.mapping import load_mapping, population_mapping, save_mapping
from teleoplab.mapping.serialization import mapping_from_dict


def _saved(tmp_path, mapping=None) -> tuple[dict, object]:
    path = save_mapping(tmp_path / "m.json", mapping or population_mapping())
    return json.loads(path.read_text()), path


def test_file_records_format_version_frame_and_units(tmp_path) -> None:
    doc, _ = _saved(tmp_path)
    assert doc["format"] == "teleoplab.mapping"
    assert doc["version"] == 1
    assert doc["model"] == "variable-similarity"
    assert doc["frame"] == "shoulder"
    assert doc["units"]["c_gx_m"] == "m"
    assert doc["units"]["a_theta_rad_per_m"] == "rad/m"


def test_floats_round_trip_bit_for_bit(tmp_path) -> None:
    model = known_mapping("similarity")
    _, path = _saved(tmp_path, model)
    assert load_mapping(path).params_ == model.params_
    pts = np.random.default_rng(0).uniform(-1, 1, size=(1000, 2))
    assert np.array_equal(load_mapping(path).transform(pts), model.transform(pts))


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_to_dict_is_the_file_and_reads_back(tmp_path, name: str) -> None:
    model = known_mapping(name)
    doc, _ = _saved(tmp_path, model)
    assert model.to_dict() == doc  # what a session log's ``mapping`` metadata records
    again = mapping_from_dict(model.to_dict())
    assert type(again) is type(model) and again.params_ == model.params_


def _nested(depth: int) -> list:
    doc: list = []
    for _ in range(depth):
        doc = [doc]
    return doc


def test_cartesian_and_affine_params_that_cannot_be_right(tmp_path) -> None:
    from teleoplab.mapping.serialization import mapping_to_dict

    for name, change, message in [
        ("cartesian", {"scale": -1.6}, "scale = -1.6"),
        ("cartesian", {"human_arm_length_m": 0.0}, "human_arm_length_m = 0.0"),
        ("similarity", {"scale": 0.0}, "scale = 0.0"),
        ("affine", {"a": 1.0, "b": 2.0, "c": 2.0, "d": 4.0}, "onto a line"),
    ]:
        doc = mapping_to_dict(known_mapping(name))
        doc["params"].update(change)
        with pytest.raises(FileFormatError, match=message):
            mapping_from_dict(doc)


def test_a_json_too_deep_for_python_is_refused(tmp_path) -> None:
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(FileFormatError, match="not a mapping file"):
        load_mapping(path)
    path.write_text('{"version": ' + "9" * 5000 + "}")  # over Python's int digit limit
    with pytest.raises(FileFormatError, match="not a mapping file"):
        load_mapping(path)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(version=3), "newer teleoplab"),
        (lambda d: d.update(version="one"), "version: input should be a valid integer"),
        (lambda d: d.update(format="something"), "not a teleoplab mapping"),
        (lambda d: d.update(model="spline"), "unknown model 'spline'"),
        (lambda d: d["params"].pop("c_s"), "params must be exactly"),
        (lambda d: d["params"].update(extra=1.0), "params must be exactly"),
        (lambda d: d["params"].update(c_s="1.2"), "finite number"),
        (lambda d: d["params"].update(c_s=float("nan")), "finite number"),
        (lambda d: d.update(frame="shoulder_forward_left"), "convert the mapping"),
        (lambda d: d["settings"].update(method="magic"), "bad settings"),
        # wrong JSON types, huge integers, deep nesting: one message, never a traceback
        (lambda d: d.update(params=[1.0, 2.0]), "params: input should be a valid dictionary"),
        (lambda d: d.update(settings="fast"), "settings: input should be a valid dictionary"),
        (lambda d: d.update(version=10**400), "newer teleoplab"),
        (lambda d: d["params"].update(c_s=10**400), "'c_s' must be a finite number"),
        (lambda d: d["settings"].update(deep=_nested(200)), "nested deeper than 64"),
        (lambda d: d.update(model=["variable-similarity"]), "model: input should be a valid str"),
        # parameters that cannot be right
        (lambda d: d["params"].update(c_s=1e6), r"c_s = 1000000.0 \(must be in \[-100, 100\]\)"),
        (
            lambda d: d["params"].update(a_s_per_m=-1e9),
            "cannot be right: a_s_per_m = -1000000000.0",
        ),
        (lambda d: d["params"].update(c_gx_m=1e6), r"c_gx_m = 1000000.0 \(must be in \[-10"),
    ],
)
def test_bad_files_are_refused_with_a_reason(tmp_path, edit, message) -> None:
    doc, path = _saved(tmp_path)
    edit(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(FileFormatError, match=message):
        load_mapping(path)


def test_corrupt_and_missing_files(tmp_path) -> None:
    _, path = _saved(tmp_path)
    path.write_text(path.read_text()[:40])  # truncated
    with pytest.raises(FileFormatError, match="invalid JSON"):
        load_mapping(path)
    with pytest.raises(FileFormatError, match="no such mapping file"):
        load_mapping(tmp_path / "absent.json")
