# SPDX-License-Identifier: GPL-3.0-or-later
"""Headless: the defaults in FreeCAD's parameter store (freecad_rl.preferences), the
preferences page's .ui file bound to the same entries, and the help page's URLs."""

import math
import os
import re
import xml.etree.ElementTree as ET

import FreeCAD as App
import pytest

from freecad_rl import help as rl_help
from freecad_rl import preferences
from freecad_rl.mechanism_document import BED_DEFAULTS
from kinematics.bodies import JOINT_STYLES, PHYSICAL_DEFAULTS

TEST_GROUP = "RationalLinkagesTest"
REAL_PATH = preferences.PARAM_PATH


@pytest.fixture(autouse=True)
def store(monkeypatch):
    """A parameter group of its own, removed afterwards: the user's settings stay untouched."""
    parent = App.ParamGet("User parameter:BaseApp/Preferences/Mod")
    parent.RemGroup(TEST_GROUP)
    monkeypatch.setattr(preferences, "PARAM_PATH",
                        f"User parameter:BaseApp/Preferences/Mod/{TEST_GROUP}")
    yield App.ParamGet(preferences.PARAM_PATH)
    parent.RemGroup(TEST_GROUP)


def builtin():
    values = {"joint_style": "pin", "joint_length": 41.0, "margin": 1.0,
              "animation_speed": 90.0, "size_for_radii": 250.0}
    values.update((name, value) for name, value, _ in PHYSICAL_DEFAULTS + BED_DEFAULTS)
    return values


def test_defaults_without_stored_values_are_the_builtin_ones():
    assert preferences.defaults() == builtin()
    assert preferences.PARAM_PATH.endswith(TEST_GROUP)


def test_real_path_is_the_workbench_group():
    assert REAL_PATH == "User parameter:BaseApp/Preferences/Mod/RationalLinkages"
    assert os.path.isfile(preferences.PAGE_UI)


@pytest.mark.parametrize("name, value", [("hub_radius", 9.5), ("joint_length", 30),
                                         ("bed_z", 180.0), ("margin", 0.0),
                                         ("animation_speed", 45.0), ("snap_lip", 0.8)])
def test_set_default_changes_defaults_and_the_store(store, name, value):
    preferences.set_default(name, value)
    found = preferences.defaults()
    assert found[name] == value and isinstance(found[name], float)
    assert store.GetFloat(name) == value
    assert {k: v for k, v in found.items() if k != name} == \
        {k: v for k, v in builtin().items() if k != name}


def test_joint_style_is_stored_as_the_combo_box_index(store):
    for k, style in enumerate(JOINT_STYLES):
        preferences.set_default("joint_style", style)
        assert preferences.defaults()["joint_style"] == style
        assert store.GetInt("joint_style") == k


@pytest.mark.parametrize("name, value", [
    ("hub_radius", "9"), ("hub_radius", True), ("hub_radius", None), ("hub_radius", [9.0]),
    ("hub_radius", math.nan), ("hub_radius", math.inf), ("hub_radius", -1.0),
    ("hub_radius", 0.0), ("clearance", 0.01), ("hub_radius", 1e6), ("bed_x", 5.0),
    ("margin", -0.5), ("margin", 101.0), ("animation_speed", 0.0),
    ("joint_length", 0.5), ("joint_style", "M5"), ("joint_style", 1),
    ("joint_style", "PIN"), ("no_such_default", 1.0), ("Joint_Length", 41.0)])
def test_bad_values_are_refused_and_nothing_is_stored(store, name, value):
    with pytest.raises(ValueError, match="unknown default" if name not in builtin() else name):
        preferences.set_default(name, value)
    assert preferences.defaults() == builtin()
    assert store.GetFloat(name, -12345.0) == -12345.0 and store.GetInt(name, -7) == -7


def test_bad_stored_values_fall_back(store):
    store.SetFloat("hub_radius", -3.0)      # e.g. typed in the parameter editor
    store.SetFloat("bed_x", math.inf)
    store.SetInt("joint_style", 7)
    store.SetFloat("arm_radius", 5.0)
    found = preferences.defaults()
    assert found["hub_radius"] == 8.0 and found["bed_x"] == 220.0
    assert found["joint_style"] == "pin" and found["arm_radius"] == 5.0


def test_reset_default(store):
    preferences.set_default("pin_radius", 2.5)
    preferences.set_default("joint_style", "M4")
    preferences.reset_default("pin_radius")
    assert preferences.defaults()["pin_radius"] == 3.0
    assert preferences.defaults()["joint_style"] == "M4"
    preferences.set_default("bed_y", 300.0)
    preferences.reset_default()
    assert preferences.defaults() == builtin()
    with pytest.raises(ValueError, match="unknown default"):
        preferences.reset_default("hub")


def test_cells_are_the_design_sheet_part(store):
    preferences.set_default("joint_style", "M3")
    preferences.set_default("bed_x", 250.0)
    found = preferences.cells()
    assert found["joint_style"] == "M3" and found["bed_x"] == 250.0
    assert set(found) == set(builtin()) - {"joint_length", "margin", "animation_speed",
                                          "size_for_radii"}


def test_limits_admit_the_builtin_defaults():
    for name, (fallback, low, high) in preferences.limits().items():
        assert low <= fallback <= high and fallback == builtin()[name], name
    assert set(preferences.limits()) | {"joint_style"} == set(builtin())


def _ui_fields():
    """prefEntry -> (widget class, prefPath, {property: value}) of the page's fields."""
    fields = {}
    for widget in ET.parse(preferences.PAGE_UI).iter("widget"):
        props = {prop.get("name"): prop[0].text for prop in widget.findall("property")}
        if "prefEntry" in props:
            items = [item.find("property/string").text for item in widget.findall("item")]
            fields[props["prefEntry"]] = (widget.get("class"), props["prefPath"], props, items)
    return fields


def test_page_fields_are_bound_to_every_default_with_its_range():
    fields = _ui_fields()
    assert set(fields) == set(builtin())
    for entry, (cls, pref_path, props, items) in fields.items():
        assert f"User parameter:BaseApp/Preferences/{pref_path}" == REAL_PATH, entry
        if entry == "joint_style":
            assert cls == "Gui::PrefComboBox" and items == list(JOINT_STYLES)
            assert props["currentIndex"] == "0"
            continue
        fallback, low, high = preferences.limits()[entry]
        assert cls == "Gui::PrefDoubleSpinBox", entry
        assert (float(props["minimum"]), float(props["maximum"]), float(props["value"])) == \
            (low, high, fallback), entry
        assert round(low, int(props["decimals"])) == low, entry   # the minimum can be typed


def test_help_urls_point_at_anchors_of_the_page():
    with open(rl_help.HELP_PAGE, encoding="utf-8") as fh:
        page = fh.read()
    anchors = set(re.findall(r'\bid="([^"]+)"', page))
    assert set(rl_help.SECTIONS) <= anchors
    assert {"polynomial", "poses", "animate", "collision", "collision-free", "physical-model",
            "export", "sheet", "conventions"} <= set(rl_help.SECTIONS)
    assert set(re.findall(r'href="#([^"]+)"', page)) <= anchors
    top = rl_help.help_url()
    assert top.startswith("file://") and top.endswith("/docs/help/index.html")
    for section in rl_help.SECTIONS:
        assert rl_help.help_url(section) == f"{top}#{section}"
    with pytest.raises(ValueError, match="unknown help section"):
        rl_help.help_url("nowhere")


def test_open_help_uses_the_opener_it_is_given():
    opened = []
    assert rl_help.open_help("sheet", opener=opened.append) == rl_help.help_url("sheet")
    assert opened == [rl_help.help_url("sheet")]


def test_a_changed_default_is_used_by_the_next_new_mechanism(doc, bennett):
    import freecad_rl
    preferences.set_default("hub_radius", 9.0)
    preferences.set_default("joint_length", 30.0)
    preferences.set_default("joint_style", "M3")
    motion = freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    sheet = motion.Sheet
    assert sheet.get("hub_radius").Value == pytest.approx(9.0)
    assert sheet.get("joint_length").Value == pytest.approx(30.0)
    assert sheet.get("joint_style") == "M3"
    # cells given to make_mechanism win over the preferences
    other = freecad_rl.make_mechanism(bennett, doc, scale=200.0, cells={"hub_radius": 10.0})
    assert other.Sheet.get("hub_radius").Value == pytest.approx(10.0)


def _size(mechanism, scale):
    from freecad_rl.mechanism_document import home_extent
    return home_extent(mechanism) * scale


def test_a_large_linkage_gets_thicker_hubs_pins_and_arms_but_the_same_fits(doc, bennett):
    import freecad_rl
    from freecad_rl.mechanism_document import SIZE_FOLLOWING_CELLS
    scale = 1200.0                                   # about 590 mm across
    factor = _size(bennett, scale) / preferences.SIZE_FOR_RADII
    assert factor > 2
    sheet = freecad_rl.make_mechanism(bennett, doc, scale=scale).Sheet
    builtin = {name: value for name, value, _ in PHYSICAL_DEFAULTS}
    for name in SIZE_FOLLOWING_CELLS:
        assert sheet.get(name).Value == pytest.approx(builtin[name] * factor), name
    for name in ("clearance", "axial_gap", "snap_lip"):
        assert sheet.get(name).Value == pytest.approx(builtin[name]), name
    # the links are built with them: a hub is as wide as the cell says
    link = doc.getObject("Link0")
    assert link.Shape.isValid()
    assert link.HubRadius.Value == pytest.approx(builtin["hub_radius"] * factor)


def test_printable_linkages_keep_the_preferred_radii(doc, bennett):
    import freecad_rl
    assert _size(bennett, 200.0) < preferences.SIZE_FOR_RADII
    sheet = freecad_rl.make_mechanism(bennett, doc, scale=200.0).Sheet
    assert sheet.get("hub_radius").Value == pytest.approx(8.0)
    sheet = freecad_rl.make_mechanism(bennett, doc).Sheet      # automatic: about 150 mm
    assert sheet.get("hub_radius").Value == pytest.approx(8.0)


def test_radii_given_in_mm_or_a_high_threshold_stay_as_they_are(doc, bennett):
    import freecad_rl
    sheet = freecad_rl.make_mechanism(bennett, doc, scale=1200.0,
                                      cells={"hub_radius": 8.0}).Sheet
    assert sheet.get("hub_radius").Value == pytest.approx(8.0)      # given: fixed
    assert sheet.get("pin_radius").Value > 3.0 * 2                  # not given: follows
    preferences.set_default("size_for_radii", 10000.0)
    sheet = freecad_rl.make_mechanism(bennett, doc, scale=1200.0).Sheet
    assert sheet.get("hub_radius").Value == pytest.approx(8.0)
    assert sheet.get("arm_radius").Value == pytest.approx(4.0)


def test_a_saved_large_linkage_reopens_with_the_same_radii(doc, bennett, tmp_path):
    import freecad_rl
    motion = freecad_rl.make_mechanism(bennett, doc, scale=1200.0)
    path = str(tmp_path / "large.json")
    freecad_rl.save_mechanism_file(motion, path)
    preferences.set_default("size_for_radii", 10000.0)   # the file, not the preference, rules
    again = freecad_rl.open_mechanism_file(path, doc=App.newDocument("Reopened"))
    for name in ("hub_radius", "pin_radius", "arm_radius"):
        assert again.Sheet.get(name).Value == pytest.approx(motion.Sheet.get(name).Value)
