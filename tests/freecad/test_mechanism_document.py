# SPDX-License-Identifier: GPL-3.0-or-later
"""Headless FreeCAD: the parametric mechanism document built by make_mechanism.

Design sheet, link features bound to its cells, Assembly, Motion driver; the links' hub
cylinders follow the kinematic joint axes at every angle (read from the real solids); Table 1
measured on the CAD geometry; spreadsheet edits, bad cells, fast frames, save/reopen, undo,
and the print export (STL, STEP, CSV)."""

import csv
import json
import math
import os
import time

import numpy as np
import pytest

import FreeCAD as App
import Mesh
import Part

import freecad_rl
from print_labels import print_labels
from freecad_rl import mechanism_document
from freecad_rl.mechanism_document import LINK_TYPE, MOTION_TYPE, PHYSICAL_DEFAULTS, PIN_TYPE
from kinematics import (DualQuaternion, FactorizationProvider, MotionInterpolation,
                        RationalMechanism)
from kinematics.lines import line_angle, line_distance, line_from_point_direction

TABLE1_A = [48.517961, 83.708761, 48.517961, 83.708761]
BENNETT_SCALE = 200.0
#: 52 angles (degrees) over the full cycle, home included
CYCLE = np.linspace(0.0, 360.0, 52, endpoint=False)
DIST_TOL = 1e-6   # mm
ANGLE_TOL = 1e-9  # rad
LINK_PROPS = ("NormalLength", "Twist", "Offset", "OffsetNext", "CP0", "CP1", "CP1Prev",
              "CP0Next", "HubRadius", "PinRadius", "Clearance", "AxialGap", "ArmRadius")
MOTION_PROPS = ("Angle", "MechanismData", "Scale", "LinkNames", "ToolFrameName")


@pytest.fixture(scope="module")
def sixr():
    """The paper's 6R: the four poses of Eq. 4 -> cubic -> two factorizations."""
    from paper import load_examples
    poses = [DualQuaternion(p) for p in load_examples()["poses_eq4"]["poses"]]
    curve = MotionInterpolation.interpolate(poses)
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))


# --- helpers ------------------------------------------------------------------------------

def _links(doc, n):
    links = [doc.getObject(f"Link{i}") for i in range(n)]
    assert all(link is not None for link in links)
    return links


def _sheet(doc):
    sheets = doc.getObjectsByLabel("Design")
    assert len(sheets) == 1
    return sheets[0]


def _value(sheet, alias):
    v = sheet.get(alias)
    return float(getattr(v, "Value", v))


def _set_cell(doc, alias, content):
    """Set the cell behind an alias; returns its previous content."""
    sheet = _sheet(doc)
    cell = sheet.getCellFromAlias(alias)
    assert cell, alias
    old = sheet.getContents(cell)
    sheet.set(cell, content)
    return old


def _cylinders(shape):
    """[(radius, Pluecker line)] of the cylindrical faces of a (placed) shape."""
    out = []
    for face in shape.Faces:
        surface = face.Surface
        if isinstance(surface, Part.Cylinder):
            line = line_from_point_direction(np.array(tuple(surface.Center)),
                                             np.array(tuple(surface.Axis)))
            out.append((surface.Radius, line))
    return out


def _same_line(l0, l1):
    angle = float(line_angle(l0, l1))
    return (float(line_distance(l0, l1)) < DIST_TOL
            and min(angle, math.pi - angle) < ANGLE_TOL)


def _radii_on(cylinders, line):
    return sorted({round(r, 6) for r, l in cylinders if _same_line(l, line)})


def _kinematic_axes_mm(mechanism, angle_deg, scale):
    axes = mechanism.joint_axes(mechanism.t_from_angle(math.radians(angle_deg)))
    return np.concatenate([axes[:, :3], axes[:, 3:] * scale], axis=1)


def _physical(doc):
    sheet = _sheet(doc)
    return {name: _value(sheet, name) for name, _, _ in PHYSICAL_DEFAULTS}


def _check_hubs_on_axes(doc, mechanism, angle_deg, scale):
    """Both links of every joint j have cylinders on the kinematic axis j, its hub and the
    bore, and pin j has its shaft and head there."""
    n = mechanism.num_joints
    phys = _physical(doc)
    hub, pin = round(phys["hub_radius"], 6), round(phys["pin_radius"], 6)
    head = round(phys["pin_head_radius"], 6)
    bore = round(phys["pin_radius"] + phys["clearance"], 6)
    kin = _kinematic_axes_mm(mechanism, angle_deg, scale)
    cyl = [_cylinders(link.Shape) for link in _links(doc, n)]
    pins = freecad_rl.joint_pins(doc)
    for j in range(n):
        for link in (j, (j - 1) % n):
            radii = _radii_on(cyl[link], kin[j])
            assert {hub, bore} <= set(radii), (angle_deg, j, link, radii)
        radii = _radii_on(_cylinders(pins[j].Shape), kin[j])
        assert {pin, head} <= set(radii), (angle_deg, j, radii)


def _same_placement(p, q, tol):
    """Equal placements: translations within tol mm, rotations (as quaternions) within tol."""
    dot = sum(a * b for a, b in zip(p.Rotation.Q, q.Rotation.Q))
    return (p.Base - q.Base).Length <= tol and abs(abs(dot) - 1.0) <= tol


def _check_solid(shape):
    assert shape.isValid()
    assert len(shape.Solids) == 1
    assert shape.Volume > 0
    assert all(shell.isClosed() for shell in shape.Solids[0].Shells)


def _shape_key(shape):
    bb = shape.BoundBox
    return (round(shape.Volume, 6), round(bb.XMin, 6), round(bb.XMax, 6), round(bb.YMin, 6),
            round(bb.YMax, 6), round(bb.ZMin, 6), round(bb.ZMax, 6))


def _faces_signature(shape):
    """Sorted (surface kind, radius) of the faces."""
    return sorted((type(f.Surface).__name__, round(getattr(f.Surface, "Radius", 0.0), 6))
                  for f in shape.Faces)


def _tight_box(shape):
    """(xmin, xmax, ymin, ymax, zmin, zmax) of a 0.005 mm tessellation of a copy."""
    points = np.array([[v.x, v.y, v.z] for v in shape.copy().tessellate(0.005)[0]])
    lo, hi = points.min(axis=0), points.max(axis=0)
    return (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])


def _count_link_solid(monkeypatch):
    calls = []
    real = mechanism_document.link_solid

    def counting(dim):
        calls.append(dim)
        return real(dim)

    monkeypatch.setattr(mechanism_document, "link_solid", counting)
    return calls


# --- document model -----------------------------------------------------------------------

def test_make_mechanism_builds_the_document_model(doc, bennett):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    n = bennett.num_joints
    design = bennett.get_design(BENNETT_SCALE, 41.0)
    # Design sheet: a row of aliases per link, with units
    sheet = _sheet(doc)
    assert sheet.TypeId == "Spreadsheet::Sheet"
    for i in range(n):
        d, a, alpha = design.dh[i]
        cp0, cp1 = design.connection_points[i]
        for key, expected, unit in (("d", d, "mm"), ("a", a, "mm"),
                                    ("alpha", math.degrees(alpha), "deg"),
                                    ("cp0", cp0, "mm"), ("cp1", cp1, "mm")):
            q = sheet.get(f"{key}_{i}")
            assert isinstance(q, App.Units.Quantity), (key, i, q)
            assert q.Unit == App.Units.Quantity(f"1 {unit}").Unit, (key, i)
            assert q.Value == pytest.approx(expected, abs=1e-8)
    assert [round(_value(sheet, f"a_{i}"), 6) for i in range(n)] == TABLE1_A
    for name, default, _ in PHYSICAL_DEFAULTS:
        q = sheet.get(name)
        assert isinstance(q, App.Units.Quantity) and q.Unit == App.Units.Quantity("1 mm").Unit
        assert q.Value == pytest.approx(default)
    assert sheet.get("joint_length").Value == pytest.approx(41.0)
    assert sheet.get("joint_length").Unit == App.Units.Quantity("1 mm").Unit
    assert _value(sheet, "scale") == pytest.approx(BENNETT_SCALE)

    # links: Part::FeaturePython with the proxy type, expressions bound to the Design cells
    links = _links(doc, n)
    for i, link in enumerate(links):
        assert link.Label == f"Link{i}"
        assert link.TypeId == "Part::FeaturePython"
        assert link.Proxy.Type == LINK_TYPE
        assert link.LinkIndex == i
        bound = dict(link.ExpressionEngine)
        p, nx = (i - 1) % n, (i + 1) % n
        expected = {"NormalLength": f"a_{i}", "Twist": f"alpha_{i}", "Offset": f"d_{i}",
                    "OffsetNext": f"d_{nx}", "CP0": f"cp0_{i}", "CP1": f"cp1_{i}",
                    "CP1Prev": f"cp1_{p}", "CP0Next": f"cp0_{nx}",
                    "HubRadius": "hub_radius", "PinRadius": "pin_radius",
                    "Clearance": "clearance", "AxialGap": "axial_gap",
                    "ArmRadius": "arm_radius", "PinHeadRadius": "pin_head_radius",
                    "PinHeadHeight": "pin_head_height", "SnapLip": "snap_lip"}
        assert bound == {prop: f"{sheet.Name}.{cell}" for prop, cell in expected.items()} | {
            "JointStyle": f"{sheet.Name}.joint_style"}
        for prop, cell in expected.items():
            assert getattr(link, prop).Value == pytest.approx(_value(sheet, cell), abs=1e-9)
        assert link.JointStyle == sheet.get("joint_style") == "pin"
        _check_solid(link.Shape)
        assert link.isValid()

    # pins: pin j holds joint j, bound to the cells of link j-1 that carries it
    pins = freecad_rl.joint_pins(doc)
    assert [pin.Label for pin in pins] == [f"Pin{j}" for j in range(n)]
    for j, pin in enumerate(pins):
        carrier = links[(j - 1) % n]
        assert pin.Proxy.Type == PIN_TYPE and pin.JointIndex == j
        assert pin.LinkIndex == carrier.LinkIndex
        assert dict(pin.ExpressionEngine) == dict(carrier.ExpressionEngine)
        assert pin.HomeFrame.Matrix == carrier.HomeFrame.Matrix
        _check_solid(pin.Shape)

    # Assembly holds the links and the helpers
    assemblies = doc.getObjectsByLabel("Assembly")
    assert len(assemblies) == 1 and assemblies[0].TypeId == "App::Part"
    members = {o.Label for o in assemblies[0].Group}
    assert members >= ({f"Link{i}" for i in range(n)} | {f"Pin{j}" for j in range(n)}
                       | {"ToolPath", "ToolFrame", "JointAxes"})
    for label in ("ToolPath", "ToolFrame", "JointAxes"):
        helper = doc.getObjectsByLabel(label)[0]
        assert helper.isValid() and not helper.Shape.isNull()

    # Motion driver
    assert motion.Label == "Motion" and doc.getObjectsByLabel("Motion") == [motion]
    assert motion.Proxy.Type == MOTION_TYPE
    assert motion.Angle.Value == 0.0
    assert motion.Angle.Unit == App.Units.Quantity("1 deg").Unit
    assert motion.Scale == pytest.approx(BENNETT_SCALE)
    assert list(motion.LinkNames) == [link.Name for link in links]
    assert list(motion.PinNames) == [pin.Name for pin in pins]
    assert all(o.isValid() for o in doc.Objects)


def test_default_scale_6r_is_printable(doc, sixr):
    motion = freecad_rl.make_mechanism(sixr, doc)
    assert motion.Scale == pytest.approx(freecad_rl.printable_scale(sixr))
    links = _links(doc, 6)
    for link in links:
        assert link.isValid(), (link.Label, link.getStatusString())
        _check_solid(link.Shape)
    bb = App.BoundBox()
    for link in links:
        bb.add(link.Shape.BoundBox)
    assert 50.0 < max(bb.XLength, bb.YLength, bb.ZLength) < 400.0


# --- kinematics of the assembly -----------------------------------------------------------

@pytest.mark.parametrize("example", ["bennett", "sixr"])
def test_hubs_are_coaxial_with_the_joint_axes_over_the_cycle(doc, example, request):
    mechanism = request.getfixturevalue(example)
    scale = BENNETT_SCALE if example == "bennett" else None
    motion = freecad_rl.make_mechanism(mechanism, doc, scale=scale)
    scale = motion.Scale
    n = mechanism.num_joints
    links = _links(doc, n)
    base = links[n - 1]
    base_home = App.Placement(base.Placement)
    base_key = _shape_key(base.Shape)
    home_centres = [link.Shape.BoundBox.Center for link in links]
    moved = [0.0] * n
    for angle in CYCLE:
        motion.Angle = float(angle)
        doc.recompute()
        assert all(link.isValid() for link in links), angle
        _check_hubs_on_axes(doc, mechanism, angle, scale)
        assert _same_placement(base.Placement, base_home, 1e-12), angle
        assert _shape_key(base.Shape) == base_key, angle
        moved = [max(m, (link.Shape.BoundBox.Center - c).Length)
                 for m, link, c in zip(moved, links, home_centres)]
    assert min(moved[:n - 1]) > 1.0, moved  # every other link does move


def test_bennett_cad_axis_distances_are_table1(doc, bennett):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    motion.Angle = 123.4
    doc.recompute()
    hub = _physical(doc)["hub_radius"]
    measured = []
    for link in _links(doc, 4):
        lines = []
        for radius, line in _cylinders(link.Shape):
            if abs(radius - hub) < 1e-9 and not any(_same_line(line, m) for m in lines):
                lines.append(line)
        assert len(lines) == 2, link.Label  # one hub per joint of the link
        measured.append(round(float(line_distance(lines[0], lines[1])), 6))
    assert measured == TABLE1_A


# --- spreadsheet edits ----------------------------------------------------------------------

def test_hub_radius_cell_changes_every_link(doc, bennett):
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    links = _links(doc, 4)
    volumes = [link.Shape.Volume for link in links]
    _set_cell(doc, "hub_radius", "=10 mm")
    doc.recompute()
    kin = _kinematic_axes_mm(bennett, 0.0, BENNETT_SCALE)
    for i, link in enumerate(links):
        assert link.isValid()
        _check_solid(link.Shape)
        assert link.HubRadius.Value == pytest.approx(10.0)
        assert link.Shape.Volume > volumes[i] * 1.05
        cyl = _cylinders(link.Shape)
        assert 8.0 not in {round(r, 6) for r, _ in cyl}
        for j in (i, (i + 1) % 4):
            assert 10.0 in _radii_on(cyl, kin[j]), (link.Label, j)
    _check_hubs_on_axes(doc, bennett, 0.0, BENNETT_SCALE)


def test_connection_point_cell_changes_only_its_links(doc, sixr, monkeypatch):
    freecad_rl.make_mechanism(sixr, doc)
    n = sixr.num_joints
    links = _links(doc, n)
    keys = [_shape_key(link.Shape) for link in links]
    calls = _count_link_solid(monkeypatch)
    old = _value(_sheet(doc), "cp0_0")
    _set_cell(doc, "cp0_0", f"={old + 2.0:.9f} mm")
    doc.recompute()
    assert len(calls) == 2  # Link0 (CP0) and Link{N-1} (CP0Next) only
    changed = [link.Label for link, key in zip(links, keys) if _shape_key(link.Shape) != key]
    assert changed == ["Link0", f"Link{n - 1}"]
    assert links[0].CP0.Value == pytest.approx(old + 2.0)
    assert links[n - 1].CP0Next.Value == pytest.approx(old + 2.0)
    for link in links:
        assert link.isValid()
        _check_solid(link.Shape)
    _check_hubs_on_axes(doc, sixr, 0.0, doc.getObject("Motion").Scale)


BAD_CELLS = [
    ("hub_radius", "=0 mm", "hub_radius"),
    ("hub_radius", "=-2 mm", "hub_radius"),
    ("hub_radius", "eight", "HubRadius"),
    ("pin_radius", "=9 mm", "pin_radius"),
]


@pytest.mark.parametrize("alias, content, message", BAD_CELLS,
                         ids=["zero", "negative", "text", "pin-larger-than-hub"])
def test_bad_physical_cell_puts_the_links_in_error(doc, bennett, alias, content, message):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    links = _links(doc, 4)
    volumes = [link.Shape.Volume for link in links]
    old = _set_cell(doc, alias, content)
    doc.recompute()
    for link in links:  # every link uses the physical parameters
        assert "Invalid" in link.State, link.Label
        status = link.getStatusString()
        assert message in status, status
        if "radius" in message:  # our ValueError: names the link and the numbers
            assert status.startswith(f"{link.Label}: ") and "must exceed" in status
    # the rest of the document stays usable
    for name in ("Motion", "JointAxes", "ToolPath", "ToolFrame", "Design"):
        assert "Invalid" not in doc.getObject(name).State, name
    axes_before = [tuple(v.Point) for v in doc.getObject("JointAxes").Shape.Vertexes]
    motion.Angle = 40.0
    doc.recompute()
    assert doc.getObject("JointAxes").isValid()
    assert [tuple(v.Point) for v in doc.getObject("JointAxes").Shape.Vertexes] != axes_before
    motion.Angle = 0.0
    # restoring the cell brings everything back, nothing lost
    _set_cell(doc, alias, old)
    doc.recompute()
    for link, volume in zip(links, volumes):
        assert link.isValid(), (link.Label, link.getStatusString())
        _check_solid(link.Shape)
        assert link.Shape.Volume == pytest.approx(volume, rel=1e-12)
    _check_hubs_on_axes(doc, bennett, 0.0, BENNETT_SCALE)


def test_bad_connection_point_cell_affects_only_its_links(doc, sixr):
    freecad_rl.make_mechanism(sixr, doc)
    n = sixr.num_joints
    links = _links(doc, n)
    volumes = [link.Shape.Volume for link in links]
    old = _set_cell(doc, "cp0_0", "somewhere")
    doc.recompute()
    invalid = [link.Label for link in links if "Invalid" in link.State]
    assert invalid == ["Link0", f"Link{n - 1}"]
    assert "CP0" in links[0].getStatusString()
    assert all(link.isValid() for link in links[1:n - 1])
    # a number that leaves no room for the two hubs of joint 0: our message, on both links
    sheet = _sheet(doc)
    other_end = _value(sheet, f"cp1_{n - 1}") - _value(sheet, "d_0")  # link N-1's end on axis 0
    _set_cell(doc, "cp0_0", f"={other_end:.9f} mm")
    doc.recompute()
    assert [link.Label for link in links if "Invalid" in link.State] == ["Link0", f"Link{n - 1}"]
    assert "too short" in links[0].getStatusString()
    assert links[0].getStatusString().startswith("Link0: ")
    assert "too short" in links[n - 1].getStatusString()
    _set_cell(doc, "cp0_0", old)
    doc.recompute()
    for link, volume in zip(links, volumes):
        assert link.isValid(), (link.Label, link.getStatusString())
        assert link.Shape.Volume == pytest.approx(volume, rel=1e-12)


# --- frames --------------------------------------------------------------------------------

def test_angle_changes_do_not_rebuild_shapes(doc, sixr, monkeypatch, capsys):
    motion = freecad_rl.make_mechanism(sixr, doc)
    links = _links(doc, 6)
    volumes = [link.Shape.Volume for link in links]
    calls = _count_link_solid(monkeypatch)
    start = time.perf_counter()
    for k in range(36):
        motion.Angle = 10.0 * k + 5.0
        doc.recompute()
    per_frame = (time.perf_counter() - start) / 36
    assert calls == []
    assert all(link.isValid() for link in links)
    assert [link.Shape.Volume for link in links] == pytest.approx(volumes, rel=1e-12)
    assert not _same_placement(links[0].Placement, links[0].HomeFrame, 1e-6)
    with capsys.disabled():
        print(f"\n[frame cost] 6R, 36 angle steps: {per_frame * 1000:.2f} ms per frame "
              f"({1 / per_frame:.0f} frames/s, set Angle + recompute, headless)")


# --- save / reopen ----------------------------------------------------------------------------

def test_save_and_reopen(tmp_path, bennett, monkeypatch):
    doc = App.newDocument("RLMechSave")
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    motion.Angle = 45.0
    doc.recompute()
    volumes = [link.Shape.Volume for link in _links(doc, 4)]
    path = str(tmp_path / "bennett_mechanism.FCStd")
    doc.saveAs(path)
    App.closeDocument(doc.Name)
    doc = App.openDocument(path)
    try:
        motion = doc.getObjectsByLabel("Motion")[0]
        assert motion.Proxy.Type == MOTION_TYPE
        assert all(hasattr(motion, p) for p in MOTION_PROPS)
        assert motion.Angle.Value == pytest.approx(45.0)
        links = _links(doc, 4)
        for link, volume in zip(links, volumes):
            assert link.Proxy.Type == LINK_TYPE
            assert all(hasattr(link, p) for p in LINK_PROPS + ("LinkIndex", "HomeFrame"))
            assert link.Motion == motion
            assert link.Shape.Volume == pytest.approx(volume, rel=1e-9)
        restored = RationalMechanism.from_dict(json.loads(motion.MechanismData))
        assert restored.to_dict() == bennett.to_dict()
        # moving after the reopen places the file's solids: no link or pin is rebuilt
        calls = _count_link_solid(monkeypatch)
        pin_calls = []
        real_pin = mechanism_document.pin_solid
        monkeypatch.setattr(mechanism_document, "pin_solid",
                            lambda dim: pin_calls.append(dim) or real_pin(dim))
        for angle in (200.0, 317.5):
            motion.Angle = angle
            doc.recompute()
            assert all(link.isValid() for link in links)
            _check_hubs_on_axes(doc, bennett, angle, BENNETT_SCALE)
        assert calls == [] and pin_calls == []
        _set_cell(doc, "hub_radius", "=10 mm")
        doc.recompute()
        assert len(calls) == 4 and len(pin_calls) == 4   # a cell changed: all rebuilt
        for link, volume in zip(links, volumes):
            assert link.isValid()
            assert link.Shape.Volume > volume * 1.05
        _check_hubs_on_axes(doc, bennett, 317.5, BENNETT_SCALE)
    finally:
        App.closeDocument(doc.Name)


# --- undo and bad input ----------------------------------------------------------------------

def test_make_mechanism_is_one_undo_step(doc, bennett):
    doc.UndoMode = 1
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    names = sorted(o.Name for o in doc.Objects)
    assert {"Design", "Motion", "Assembly", "Link0", "Link3", "ToolPath", "ToolFrame",
            "JointAxes"} <= set(names)
    assert doc.UndoCount == 1
    doc.undo()
    assert doc.Objects == []
    doc.redo()
    assert sorted(o.Name for o in doc.Objects) == names
    assert doc.getObject("Motion").Proxy.Type == MOTION_TYPE
    doc.getObject("Motion").Angle = 60.0
    doc.recompute()
    for link in _links(doc, 4):
        assert link.Proxy.Type == LINK_TYPE
        assert link.isValid(), link.getStatusString()
        _check_solid(link.Shape)
    _check_hubs_on_axes(doc, bennett, 60.0, BENNETT_SCALE)


@pytest.mark.parametrize("kwargs", [{"scale": 0.0}, {"scale": -3.0}, {"scale": float("nan")},
                                    {"joint_length": 0.0}, {"joint_length": -41.0}],
                         ids=["scale0", "scale-neg", "scale-nan", "joint0", "joint-neg"])
def test_bad_input_raises_and_leaves_the_document_unchanged(doc, bennett, kwargs):
    doc.UndoMode = 1
    box = doc.addObject("Part::Box", "Existing")
    doc.recompute()
    before = [o.Name for o in doc.Objects]
    undo_count = doc.UndoCount
    with pytest.raises(ValueError):
        freecad_rl.make_mechanism(bennett, doc, **kwargs)
    assert [o.Name for o in doc.Objects] == before
    assert doc.UndoCount == undo_count
    assert box.isValid()


# --- export ---------------------------------------------------------------------------------

def test_export_stl_step_csv(doc, bennett, tmp_path, capsys):
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    job = freecad_rl.prepare_print(doc)
    labels = print_labels(freecad_rl.printed_parts(doc))
    assert labels[:2] == ["Link0a", "Link0b"] and labels[-1] == "Pin3"
    assert [part.label for part in job.parts] == labels
    sizes = {}
    stl_paths = freecad_rl.export_stl(doc, str(tmp_path / "stl"))
    assert [os.path.basename(p) for p in stl_paths] == [f"{label}.stl" for label in labels]
    for part, path in zip(job.parts, stl_paths):
        mesh = Mesh.Mesh(path)
        assert mesh.CountFacets > 0
        assert mesh.isSolid()
        assert not mesh.hasNonManifolds()
        assert mesh.Volume == pytest.approx(part.shape.Volume, rel=0.01)
        # what is printed is the part, less at most the flat cut under it; a link's two
        # halves are the link (it is their union)
        if not part.half:
            assert part.source.Shape.Volume * 0.97 < part.shape.Volume <= \
                part.source.Shape.Volume * (1 + 1e-9)
        sizes[os.path.basename(path)] = os.path.getsize(path)
    for source in {part.source for part in job.parts if part.half}:
        halves = [part.shape.Volume for part in job.parts if part.source is source]
        assert len(halves) == 2
        assert sum(halves) == pytest.approx(source.Shape.Volume, rel=1e-6)
    step_paths = freecad_rl.export_step(doc, str(tmp_path / "step"))
    assert [os.path.basename(p) for p in step_paths] == [f"{label}.step" for label in labels]
    for part, path in zip(job.parts, step_paths):
        shape = Part.read(path)
        assert len(shape.Solids) == 1
        solid = shape.Solids[0]
        assert solid.isValid()
        assert all(shell.isClosed() for shell in solid.Shells)
        # the exact geometry comes back: the same faces (kind, radius) and extent (measured on
        # fine tessellations: OCC's BoundBox of a turned curved face is loose, by up to
        # 0.6 mm after the round trip); the volume agrees up to OCC's numerical integration
        # (1.7e-6 relative seen on FreeCAD 1.0)
        original = part.shape
        assert _faces_signature(solid) == _faces_signature(original)
        for a, b in zip(_tight_box(solid), _tight_box(original)):
            assert a == pytest.approx(b, abs=0.02)
        assert solid.Volume == pytest.approx(original.Volume, rel=1e-5)
        sizes[os.path.basename(path)] = os.path.getsize(path)
    csv_path = freecad_rl.export_design_csv(doc, str(tmp_path / "design.csv"))
    with open(csv_path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[:3] == ["i", "d_mm", "a_mm"]
    table = [r for r in rows[1:] if r[0].isdigit()]
    assert [int(r[0]) for r in table] == [0, 1, 2, 3]
    assert [round(float(r[header.index("a_mm")]), 6) for r in table] == TABLE1_A
    assert ["joint_style", "pin"] in rows
    params = {r[0]: float(r[1]) for r in rows[1:] if not r[0].isdigit() and r[0] != "joint_style"}
    assert params["bed_x"] == 220.0 and params["clearance"] == pytest.approx(0.3)
    assert params["scale"] == pytest.approx(BENNETT_SCALE)
    assert params["hub_radius"] == pytest.approx(8.0)
    sizes["design.csv"] = os.path.getsize(csv_path)
    with capsys.disabled():
        print("\n[export sizes] Bennett, scale 200: "
              + ", ".join(f"{name} {size / 1024:.1f} KiB" for name, size in sizes.items()))
