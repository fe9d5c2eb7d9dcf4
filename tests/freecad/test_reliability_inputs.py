# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 11, inputs: Design cells of the wrong kind (unit, text, not finite, absurd size),
angles that are not finite or beyond a turn, and scales that give no printable linkage all
give a clear error naming the cell or the value; a bad cell is one line in the report view
per part, never a traceback, and nothing hangs."""

import math
import os
import subprocess
import sys
import textwrap
import time

import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl import mechanism_document
from freecad_rl.mechanism_document import MotionDriver
from kinematics.bodies import MAX_LENGTH, LinkDimensions, PhysicalParameters, check_dimensions

BENNETT_SCALE = 200.0
FREECAD_VERSION = tuple(int(x) for x in App.Version()[:2])
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def mech(doc, bennett):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    return doc, motion, motion.Sheet


def _set(sheet, alias, content):
    sheet.set(sheet.getCellFromAlias(alias), content)


def _users(doc, motion, alias):
    """The links and pins whose properties are bound to Design cell `alias`."""
    parts = MotionDriver.links(motion) + MotionDriver.pins(motion)
    return [p for p in parts if any(expr.endswith(f".{alias}")
                                    for _, expr in p.ExpressionEngine)]


# --- Design cells of the wrong kind -----------------------------------------------------------

@pytest.mark.parametrize("alias, content, words", [
    ("cp0_0", "=5 deg", ("Design cell cp0_0", "must be a length")),
    ("a_1", "=2 s", ("Design cell a_1", "must be a length")),
    ("hub_radius", "=9 deg", ("Design cell hub_radius", "must be a length")),
    ("alpha_2", "=30 mm", ("Design cell alpha_2", "must be an angle")),
    ("cp1_3", "twelve", ("Design cell cp1_3", "not a number")),      # FreeCAD's binding
    ("a_0", "=1e15 mm", ("Design cell a_0", f"{MAX_LENGTH:g} mm")),
    ("d_1", "=-20000 mm", ("Design cell d_1", f"{MAX_LENGTH:g} mm")),
    ("arm_radius", "=12 m", ("Design cell arm_radius", f"{MAX_LENGTH:g} mm")),
], ids=["length-as-angle", "length-as-time", "radius-as-angle", "angle-as-length", "text",
        "overflow", "too-long-negative", "radius-12-m"])
def test_wrong_cell_is_named_and_nothing_is_built(mech, alias, content, words):
    doc, motion, sheet = mech
    users = _users(doc, motion, alias)
    assert users
    volumes = {p.Name: p.Shape.Volume for p in users}
    _set(sheet, alias, content)
    start = time.perf_counter()
    doc.recompute()
    assert time.perf_counter() - start < 30.0           # no OCC hang on absurd sizes
    reasons = dict(mechanism_document.invalid_objects(users))
    for part in users:
        assert "Invalid" in part.State, part.Label
        for word in words:
            assert word in reasons[part.Label], reasons
        assert part.Shape.Volume == volumes[part.Name]  # not rebuilt from the bad value
    with pytest.raises(ValueError, match=alias):
        freecad_rl.export_design_csv(doc, os.path.join(os.path.dirname(doc.FileName or "/tmp"),
                                                       "never.csv"))


def test_text_in_a_cell_is_named_in_the_report_at_recompute(mech, monkeypatch):
    """Text in a Design cell: FreeCAD's own message names only a property binding; the
    report view also gets one line (mechanism_document.report_error) that names the cell,
    what it must hold and the parts it puts in error."""
    doc, motion, sheet = mech
    users = _users(doc, motion, "hub_radius")
    reported = []
    monkeypatch.setattr(mechanism_document, "report_error", reported.append)
    _set(sheet, "hub_radius", "abc")
    doc.recompute()
    ours = [line for line in reported if "Design cell hub_radius" in line]
    assert len(ours) == 1, reported
    assert "not a number: 'abc'" in ours[0]
    assert all(p.Label in ours[0] for p in users)


@pytest.mark.parametrize("content", ["=5", "=5 mm", "=0.5 cm"])
def test_plain_numbers_are_mm_and_units_convert(mech, content):
    doc, motion, sheet = mech
    _set(sheet, "cp0_0", content)
    doc.recompute()
    link = doc.getObject(motion.LinkNames[0])
    assert link.isValid() and link.CP0.Value == pytest.approx(5.0)


def test_dimension_caps_reach_every_length():
    physical = PhysicalParameters().as_dict()
    base = dict(a=50.0, alpha=30.0, d=0.0, cp0=-20.0, cp1=20.0, cp1_prev=20.0, d_next=0.0,
                cp0_next=-20.0, **physical)
    check_dimensions(LinkDimensions(**base))
    for name in LinkDimensions.FIELDS:
        if name in ("joint_style", "alpha"):
            continue
        bad = dict(base, **{name: 2 * MAX_LENGTH})
        with pytest.raises(ValueError, match=f"^{name} is 2e\\+04 mm"):
            check_dimensions(LinkDimensions(**bad))


# --- angles ----------------------------------------------------------------------------------

@pytest.mark.parametrize("angle", [math.nan, math.inf, -math.inf, "abc"])
def test_set_angle_refuses_what_is_not_a_finite_angle(mech, angle):
    doc, motion, _ = mech
    with pytest.raises(ValueError, match="angle"):
        freecad_rl.set_angle(doc, angle)
    assert float(motion.Angle) == 0.0


def test_nan_angle_puts_the_driver_in_error(mech):
    doc, motion, _ = mech
    motion.Angle = math.nan
    doc.recompute()
    assert "Invalid" in motion.State and "finite" in motion.getStatusString()
    with pytest.raises(ValueError, match="Motion: Angle must be a finite"):
        mechanism_document.current_mechanism(doc)
    motion.Angle = 0.0
    doc.recompute()
    assert motion.isValid()


@pytest.mark.parametrize("angle, wrapped", [(450.0, 90.0), (-90.0, 270.0), (720.0, 0.0),
                                            (-450.0, 270.0), (1e6, 1e6 % 360.0)])
def test_angles_wrap_round_the_turn(mech, angle, wrapped):
    doc, motion, _ = mech
    freecad_rl.set_angle(doc, wrapped)
    expected = [App.Placement(link.Placement) for link in MotionDriver.links(motion)]
    freecad_rl.set_angle(doc, 0.0)
    freecad_rl.set_angle(doc, angle)
    assert float(motion.Angle) == pytest.approx(wrapped)
    for link, placement in zip(MotionDriver.links(motion), expected):
        assert (link.Placement.Base - placement.Base).Length < 1e-9
        dot = sum(a * b for a, b in zip(link.Placement.Rotation.Q, placement.Rotation.Q))
        assert abs(abs(dot) - 1.0) < 1e-12


# --- scale -----------------------------------------------------------------------------------

@pytest.mark.parametrize("scale, words", [
    (1e-12, ("makes the linkage", "use a scale from")),
    (1e9, ("makes the linkage", "use a scale from")),
    (0.0, ("finite positive",)), (-5.0, ("finite positive",)), (math.nan, ("finite positive",)),
    (math.inf, ("finite positive",))], ids=["tiny", "huge", "zero", "negative", "nan", "inf"])
def test_unusable_scale_is_refused_before_building(doc, bennett, scale, words):
    with pytest.raises(ValueError) as info:
        freecad_rl.make_mechanism(bennett, doc, scale=scale)
    for word in words:
        assert word in str(info.value)
    assert doc.Objects == []


def test_suggested_scales_work(doc, bennett):
    with pytest.raises(ValueError) as info:
        freecad_rl.make_mechanism(bennett, doc, scale=1e-12)
    text = str(info.value)
    low, high = (float(v) for v in text.split("use a scale from ")[1].split(" (")[0]
                 .split(" to "))
    extent = mechanism_document.home_extent(bennett)
    assert extent * low == pytest.approx(mechanism_document.MIN_SIZE_MM, rel=1e-3)
    assert extent * high == pytest.approx(mechanism_document.MAX_SIZE_MM, rel=1e-3)


# --- the report view: one line per part, no traceback --------------------------------------

SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {examples!r})
    import FreeCAD as App
    import freecad_rl
    from paper import bennett_mechanism
    doc = App.newDocument("Console")
    motion = freecad_rl.make_mechanism(bennett_mechanism(), doc, scale=200.0)
    print("=== BEGIN", flush=True)
    motion.Sheet.set(motion.Sheet.getCellFromAlias("hub_radius"), {content!r})
    doc.recompute()
    print("=== END", getattr(sys, "tracebacklimit", None), flush=True)
""")


@pytest.mark.parametrize("content", ["=0 mm", "=9 deg"])
def test_a_bad_cell_is_one_line_per_part_without_traceback(tmp_path, content):
    script = tmp_path / "console.py"
    script.write_text(SCRIPT.format(examples=os.path.join(ROOT, "examples"), content=content))
    run = subprocess.run(["freecadcmd", str(script)], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True,
                         timeout=600, env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    out = run.stdout
    assert "=== END None" in out, out[-3000:]
    between = out.split("=== BEGIN", 1)[1].split("=== END", 1)[0]
    lines = [line for line in between.splitlines() if "hub_radius" in line]
    assert "Traceback" not in between and 'File "' not in between, between
    ours = [line for line in lines if "DesignError" in line]
    assert len(ours) == 8, between                  # 4 links and 4 pins, one line each
    assert all(line.split(": ", 1)[1].startswith(("Link", "Pin")) for line in ours), lines
    # FreeCAD 1.0 adds its own one-line summary per failed object ("Link0: <message>")
    summaries = [line for line in lines if line not in ours]
    assert len(summaries) == (8 if FREECAD_VERSION >= (1, 0) else 0), between
    assert all(line.startswith(("Link", "Pin")) for line in summaries), summaries


def test_design_error_restores_the_traceback_limit(mech):
    doc, motion, sheet = mech
    _set(sheet, "hub_radius", "=0 mm")
    doc.recompute()
    assert getattr(sys, "tracebacklimit", None) is None
    assert not doc.getObject(motion.LinkNames[0]).isValid()


def test_a_unit_change_that_keeps_the_number_is_refused_at_export(mech, tmp_path):
    """cp0_0 = "=<same number> deg": the link need not be rebuilt, but the mechanism is not
    exported, checked or saved with a cell of the wrong kind."""
    doc, motion, sheet = mech
    value = sheet.get("cp0_0").Value
    _set(sheet, "cp0_0", f"={value:.9f} deg")
    doc.recompute()
    with pytest.raises(ValueError, match="Design cell cp0_0 .*must be a length"):
        freecad_rl.export_design_csv(doc, str(tmp_path / "design.csv"))
    with pytest.raises(ValueError, match="Design cell cp0_0"):
        freecad_rl.save_mechanism_file(motion, str(tmp_path / "m.json"))
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("text, words", [
    ("1e400", "too large"), ("1e-400", "too small"), ("1" * 5000, "digits"),
    ("1/0", "division by zero"), ("nan", "not a number"), ("inf", "not a number"),
    ("1 000", "not a number"), ("1.5.2", "not a number"),
])
def test_typed_numbers_are_refused_not_rounded(text, words):
    from freecad_rl.workflow import parse_number
    with pytest.raises(ValueError, match=words):
        parse_number(text)


def test_typed_poses_and_polynomials_refuse_garbage_with_a_message():
    from freecad_rl.workflow import check_motion_polynomial, parse_poses
    with pytest.raises(ValueError, match="too large"):
        parse_poses("1e400 0 0 0 0 0 0 0\n1 0 0 0 0 0 0 0\n0 1 0 0 0 0 0 0")
    for text in ["(" * 300 + "t" + ")" * 300, "-" * 5000 + "t", "((t+1)^64)^64", "1 000*t"]:
        check = check_motion_polynomial([text] + ["0"] * 7)
        assert not check.ok and check.curve is None and check.error, text
