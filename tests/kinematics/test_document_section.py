# SPDX-License-Identifier: GPL-3.0-or-later
"""The optional "document" section of version-3 mechanism files: carried through to_dict,
from_dict, save and from_saved_file unchanged, checked field by field (a ValueError naming
the field), left out of older files (versions 1 and 2 still load, without one)."""

import json
import math

import pytest

from kinematics import RationalMechanism
from kinematics.bodies import JOINT_STYLES, MAX_LENGTH, PHYSICAL_DEFAULTS
from kinematics.mechanism import DOCUMENT_FIELDS, FILE_VERSION, check_document


def _copy(m):
    return RationalMechanism.from_dict(m.to_dict())


def full_section(n):
    """A document section with every field, none of them a default."""
    section = {"scale": 304.0812345678901, "joint_length": 38.5, "joint_style": "M3",
               "bed_x": 250.0, "bed_y": 210.0, "bed_z": 300.0,
               "connection_points": [[-12.345678901 + i, 7.5 - i] for i in range(n)]}
    section.update({name: value + 0.125 for name, value, _ in PHYSICAL_DEFAULTS})
    return section


def test_fields_are_the_design_cells():
    assert DOCUMENT_FIELDS == (("scale", "joint_length", "joint_style")
                               + tuple(n for n, _, _ in PHYSICAL_DEFAULTS)
                               + ("bed_x", "bed_y", "bed_z", "connection_points"))
    assert FILE_VERSION == 4


@pytest.mark.parametrize("which", ["bennett", "exact_6r"])
def test_section_survives_save_and_load(which, request, tmp_path):
    m = _copy(request.getfixturevalue(which))
    assert m.document is None and "document" not in m.to_dict()
    section = full_section(m.num_joints)
    m.set_document(section)
    assert m.document == section
    path = tmp_path / "m.json"
    m.save(path)
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["version"] == FILE_VERSION and data["document"] == section
    back = RationalMechanism.from_saved_file(path)
    assert back.document == section
    assert back.to_dict() == m.to_dict()
    assert "document" not in back.to_dict(document=False)
    again = tmp_path / "again.json"
    back.save(again)
    assert again.read_bytes() == path.read_bytes()


def test_section_fields_are_optional_and_a_copy(bennett):
    m = _copy(bennett)
    m.set_document({"scale": 200})
    got = m.document
    assert got == {"scale": 200.0} and isinstance(got["scale"], float)
    got["scale"] = 1.0
    assert m.document == {"scale": 200.0}
    m.set_document({})
    assert m.document == {}
    m.set_document(None)
    assert m.document is None and "document" not in m.to_dict()


@pytest.mark.parametrize("version", [1, 2])
def test_older_files_load_without_a_section(version, bennett, tmp_path):
    data = bennett.to_dict()
    data["version"] = version
    data["document"] = {"scale": "ignored: no such section before version 3"}
    if version == 1:
        del data["physical_model"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    back = RationalMechanism.from_saved_file(path)
    assert back.document is None
    assert back.to_dict()["version"] == FILE_VERSION


BAD_SECTIONS = {
    "not-object": ([1, 2], "'document' must be a JSON object"),
    "unknown": ({"scale": 2.0, "colour": "red"}, "unknown field 'colour'"),
    "scale-zero": ({"scale": 0}, "'scale'"),
    "scale-negative": ({"scale": -3.0}, "'scale'"),
    "scale-text": ({"scale": "200"}, "'scale'"),
    "scale-bool": ({"scale": True}, "'scale'"),
    "scale-huge": ({"scale": 1e70}, "'scale'"),
    "joint-length-zero": ({"joint_length": 0.0}, "'joint_length'"),
    "joint-length-huge": ({"joint_length": 2 * MAX_LENGTH}, "'joint_length'"),
    "style-unknown": ({"joint_style": "M5"}, "'joint_style'"),
    "style-number": ({"joint_style": 3}, "'joint_style'"),
    "style-list": ({"joint_style": ["pin"]}, "'joint_style'"),
    "hub-negative": ({"hub_radius": -1.0}, "'hub_radius'"),
    "hub-null": ({"hub_radius": None}, "'hub_radius'"),
    "snap-lip-huge": ({"snap_lip": 1e300}, "'snap_lip'"),
    "bed-zero": ({"bed_y": 0.0}, "'bed_y'"),
    "bed-text": ({"bed_z": "tall"}, "'bed_z'"),
    "cp-short": ({"connection_points": [[0.0, 1.0]]}, "'connection_points'"),
    "cp-row": ({"connection_points": [[0.0, 1.0, 2.0]] * 4}, "'connection_points'"),
    "cp-not-list": ({"connection_points": "none"}, "'connection_points'"),
    "cp-text": ({"connection_points": [[0.0, "x"]] + [[0.0, 1.0]] * 3}, "cp1_0"),
    "cp-huge": ({"connection_points": [[0.0, 1.0]] * 3 + [[2 * MAX_LENGTH, 0.0]]}, "cp0_3"),
}


@pytest.mark.parametrize("case", sorted(BAD_SECTIONS))
def test_bad_sections_are_refused_naming_the_field(case, bennett, tmp_path):
    section, match = BAD_SECTIONS[case]
    with pytest.raises(ValueError, match=match):
        check_document(section, bennett.num_joints)
    m = _copy(bennett)
    with pytest.raises(ValueError, match=match):
        m.set_document(section)
    assert m.document is None
    data = bennett.to_dict()
    data["document"] = section
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ValueError, match=match) as info:
        RationalMechanism.from_saved_file(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_fields_are_refused(value, bennett, tmp_path):
    data = bennett.to_dict()
    data["document"] = {"arm_radius": value}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data), encoding="utf-8")   # NaN / Infinity tokens
    with pytest.raises(ValueError, match="'arm_radius'.*finite"):
        RationalMechanism.from_saved_file(path)


def test_every_joint_style_is_accepted(bennett):
    for style in JOINT_STYLES:
        assert check_document({"joint_style": style}, 4) == {"joint_style": style}
