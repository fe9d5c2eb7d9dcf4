# SPDX-License-Identifier: GPL-3.0-or-later
"""Print-ready parts of the paper examples, judged by FreeCAD's own solids (OCC), headless.

Both paper examples are built once (make_mechanism(collision_free=True) at make demo's
scales).  Checked on the exact solids: every joint holds (a part pushed 1 mm along its axis
runs into another part of the joint) yet no two parts overlap, at home and at other driving
angles; each pin runs through both bores with the designed clearance (coaxial probe
cylinders); the exported STL files are closed meshes standing stably on z = 0 inside the
bed; the plates keep the parts apart and inside the bed; the screw style has ISO holes,
counterbores and nut traps; clearance cell edits change the bores and bad values put the
parts in error; a small bed leaves the large parts off the plates with a warning.
"""

import itertools
import math
import os
import re
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import FreeCAD as App
import Mesh
import MeshPart
import Part

import freecad_rl
from print_labels import print_labels
from freecad_rl.export import placed_shape
from freecad_rl.printing import pin_layout, print_frame
from kinematics.bodies import SCREW_LENGTHS, LinkLayout, pocket_frame
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,
                   six_r_mechanism)

#: Common volume (mm^3) below which two solids do not overlap, above which they collide.
NO_OVERLAP = 1e-6
COLLIDES = 1e-3
#: The smallest flat base a part may stand on (mm^2).
MIN_BASE = 20.0
#: ISO dimensions (mm) of the M3 screw joint: clearance hole ISO 273 medium, counterbore
#: for an ISO 4762 head, hexagon nut ISO 4032 width across flats.
M3_HOLE = 3.4
M3_COUNTERBORE = 6.5
M3_HEAD_HEIGHT = 3.0
M3_NUT_WIDTH = 5.5


# --- fixtures and helpers ------------------------------------------------------------------

@pytest.fixture(scope="module", params=["bennett", "six_r"])
def prototype(request):
    if request.param == "bennett":
        mechanism, scale = bennett_mechanism(), BENNETT_DEMO_SCALE
    else:
        mechanism, scale = six_r_mechanism(), SIX_R_DEMO_SCALE
    doc = App.newDocument(f"PrintReady_{request.param}")
    motion = freecad_rl.make_mechanism(mechanism, doc, scale=scale, collision_free=True)
    yield doc, motion
    App.closeDocument(doc.Name)


@pytest.fixture(scope="module")
def print_job(prototype):
    doc, _ = prototype
    return freecad_rl.prepare_print(doc)


def _vec(p):
    return App.Vector(*(float(c) for c in p))


def _arr(v):
    return np.array([v.x, v.y, v.z])


def _sheet(doc):
    return freecad_rl.mechanism_parts(doc)[2]


def _cell_mm(doc, alias):
    value = _sheet(doc).get(alias)
    return float(getattr(value, "Value", value))


def _set_cell(doc, alias, content):
    """Set a Design cell, return its old content."""
    sheet = _sheet(doc)
    cell = sheet.getCellFromAlias(alias)
    old = sheet.getContents(cell)
    sheet.set(cell, content)
    return old


def _links(doc):
    return freecad_rl.mechanism_parts(doc)[1]


def _solid_parts(doc):
    return list(_links(doc)) + list(freecad_rl.joint_pins(doc))


class Joint:
    """Joint j of the document at its current configuration: the links (first = link j-1,
    which carries the pin; second = link j), the pin, and the axis in the base frame (a
    point, the unit direction from the pin's head to its tip)."""

    def __init__(self, doc, pin):
        links = _links(doc)
        n = len(links)
        self.index = pin.JointIndex
        self.pin = pin
        self.first = links[(self.index - 1) % n]
        self.second = links[self.index]
        point, direction = LinkLayout(pin.Proxy.dimensions(pin)).pin.axis()
        self.point = _arr(pin.Placement.multVec(_vec(point)))
        self.direction = _arr(pin.Placement.Rotation.multVec(_vec(direction)))
        self.first_layout = LinkLayout(self.first.Proxy.dimensions(self.first))
        self.second_layout = LinkLayout(self.second.Proxy.dimensions(self.second))

    @property
    def parts(self):
        return [self.first, self.second, self.pin]

    def along(self, link, local_point):
        """Position (mm along the axis) of a point given in a link's local frame; it must lie
        on this joint's axis (the parts are coaxial)."""
        p = _arr(link.Placement.multVec(_vec(local_point)))
        s = float((p - self.point) @ self.direction)
        off_axis = np.linalg.norm(p - self.point - s * self.direction)
        assert off_axis < 1e-6, f"{link.Label}: a joint {self.index} point {off_axis} mm " \
                                "off the pin's axis"
        return s

    def first_bore(self):
        """(start, end) along the axis of the bored part of link j-1's hub: from its catch
        pocket's floor to the hub's inner face."""
        return (self.along(self.first, self.first_layout.pockets[1][0]),
                self.along(self.first, self.first_layout.hub_next[1]))

    def second_bore(self):
        """(start, end) of the bored part of link j's hub: inner face to head pocket floor."""
        return (self.along(self.second, self.second_layout.hub_own[1]),
                self.along(self.second, self.second_layout.pockets[0][0]))

    def cylinder(self, radius, start, end, inset=0.01):
        """Cylinder on the axis from `start` to `end` (mm along it), `inset` shorter at
        both ends."""
        lo, hi = sorted((start, end))
        lo, hi = lo + inset, hi - inset
        base = self.point + lo * self.direction
        return Part.makeCylinder(radius, hi - lo, _vec(base), _vec(self.direction))

    def tube(self, inner, outer, start, end):
        return self.cylinder(outer, start, end).cut(self.cylinder(inner, start, end, 0.0))

    def hex_prism(self, across_flats, start, end, corner, inset=0.01):
        """Hexagonal prism on the axis, a corner towards the unit vector `corner`."""
        lo, hi = sorted((start, end))
        lo, hi = lo + inset, hi - inset
        x = corner - self.direction * float(corner @ self.direction)
        x /= np.linalg.norm(x)
        y = np.cross(self.direction, x)
        r = across_flats / math.sqrt(3)
        centre = self.point + lo * self.direction
        corners = [_vec(centre + r * (math.cos(k * math.pi / 3) * x
                                      + math.sin(k * math.pi / 3) * y)) for k in range(6)]
        face = Part.Face(Part.makePolygon(corners + [corners[0]]))
        return face.extrude(_vec(self.direction * (hi - lo)))


def _joints(doc):
    return [Joint(doc, pin) for pin in freecad_rl.joint_pins(doc)]


def _common(a, b):
    return a.common(b).Volume


def _assert_no_overlaps(shapes, labels, where):
    for (a, la), (b, lb) in itertools.combinations(zip(shapes, labels), 2):
        if not a.BoundBox.intersect(b.BoundBox):
            continue        # disjoint boxes: no common volume
        volume = _common(a, b)
        assert volume < NO_OVERLAP, f"{la} and {lb} share {volume} mm^3 {where}"


def _assert_valid(objects):
    for obj in objects:
        assert obj.isValid(), (obj.Label, obj.getStatusString())
        assert not obj.Shape.isNull() and obj.Shape.isValid(), obj.Label


def _at_home(doc, motion):
    motion.Angle = 0.0
    doc.recompute()


# --- 1, 2: the joints hold, nothing overlaps -----------------------------------------------

def test_every_joint_holds_its_parts_along_the_axis(prototype):
    doc, motion = prototype
    _at_home(doc, motion)
    joints = _joints(doc)
    assert len(joints) == len(_links(doc)) and [j.index for j in joints] == \
        list(range(len(joints)))
    for joint in joints:
        parts = joint.parts
        for a, b in itertools.combinations(parts, 2):
            volume = _common(a.Shape, b.Shape)
            assert volume < NO_OVERLAP, f"joint {joint.index}: {a.Label} and {b.Label} " \
                                        f"share {volume} mm^3 at home"
        for part in parts:
            others = [o for o in parts if o is not part]
            for sign in (1.0, -1.0):
                moved = part.Shape.copy()
                moved.translate(_vec(sign * joint.direction))
                volume = max(_common(moved, o.Shape) for o in others)
                assert volume > COLLIDES, f"joint {joint.index}: {part.Label} slides " \
                                          f"{sign:+g} mm along the axis without hitting anything"


@pytest.mark.parametrize("angle", [0.0, 90.0, 200.0])
def test_no_two_parts_overlap(prototype, angle):
    doc, motion = prototype
    parts = _solid_parts(doc)
    try:
        _at_home(doc, motion)
        home = [p.Placement.copy() for p in parts]
        motion.Angle = angle
        doc.recompute()
        _assert_valid(parts)
        if angle:
            moved = [(p.Placement.Base - h.Base).Length > 1e-3
                     or abs(abs(sum(a * b for a, b in zip(p.Placement.Rotation.Q,
                                                         h.Rotation.Q))) - 1) > 1e-9
                     for p, h in zip(parts, home)]
            assert sum(moved) >= len(parts) - 2, "the driver did not move the parts"
        _assert_no_overlaps([p.Shape for p in parts], [p.Label for p in parts],
                            f"at {angle} degrees")
    finally:
        _at_home(doc, motion)


# --- 3: pins in their bores ----------------------------------------------------------------

def test_pins_pass_through_both_bores_with_the_clearance(prototype):
    doc, motion = prototype
    _at_home(doc, motion)
    clearance = _cell_mm(doc, "clearance")
    pin_radius = _cell_mm(doc, "pin_radius")
    hub_radius = _cell_mm(doc, "hub_radius")
    play = _cell_mm(doc, "axial_gap") / 2
    bore = pin_radius + clearance
    for joint in _joints(doc):
        pin = joint.pin.Shape
        for link in (joint.first, joint.second):
            gap = pin.distToShape(link.Shape)[0]
            assert gap == pytest.approx(min(clearance, play), abs=1e-5), (joint.index,
                                                                          link.Label)
        for link, (start, end) in ((joint.first, joint.first_bore()),
                                   (joint.second, joint.second_bore())):
            where = f"joint {joint.index}, {link.Label}"
            assert abs(end - start) > 1.0, where
            inside = joint.cylinder(bore - 0.01, start, end)
            assert _common(inside, link.Shape) < NO_OVERLAP, f"{where}: bore too narrow"
            wider = joint.cylinder(bore + 0.05, start, end)
            assert _common(wider, link.Shape) > COLLIDES, f"{where}: bore too wide"
            # the pin's shaft fills the bore up to pin_radius, the rest is the clearance
            beyond = joint.tube(pin_radius + 0.01, hub_radius + 1.0, start, end)
            assert _common(beyond, pin) < NO_OVERLAP, f"{where}: the pin is too thick"
            # on its rim the pin is round but for its flats (|y| <= flat): 2/pi asin(f/r)
            # of the rim is pin
            rim = joint.tube(pin_radius - 0.01, pin_radius, start, end)
            kept = 2 / math.pi * math.asin(pin_layout(joint.pin).flat / pin_radius)
            assert _common(rim, pin) > 0.95 * kept * rim.Volume, f"{where}: the pin is too thin"
        # the pin runs the whole length through both bores: every section across the axis
        # has at least the two prongs' area (it lies on a flat and is split at its tip)
        ends = [s for pair in (joint.first_bore(), joint.second_bore()) for s in pair]
        prongs = 2 * pin_layout(joint.pin).snap.prong.area
        for at in np.linspace(min(ends) + 0.05, max(ends) - 0.05, 12):
            section = pin.slice(_vec(joint.direction),
                                float((joint.point + at * joint.direction) @ joint.direction))
            area = sum(Part.Face(wire).Area for wire in section)
            assert area > 0.98 * prongs, (joint.index, at)


# --- 4, 5: STL files and plates ------------------------------------------------------------

def _mesh_arrays(mesh):
    points, facets = mesh.Topology
    pts = np.array([[p.x, p.y, p.z] for p in points])
    tri = np.array(facets, dtype=int)
    cross = np.cross(pts[tri[:, 1]] - pts[tri[:, 0]], pts[tri[:, 2]] - pts[tri[:, 0]])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    normal = cross / np.maximum(2 * area, 1e-300)[:, None]
    return pts, tri, area, normal


def _fine_mesh(shape):
    return MeshPart.meshFromShape(Shape=shape, LinearDeflection=0.01, AngularDeflection=0.1,
                                  Relative=False)


def _center_of_mass(shape):
    solids = shape.Solids
    total = sum(s.Volume for s in solids)
    return sum((_arr(s.CenterOfMass) * s.Volume for s in solids), np.zeros(3)) / total


def test_stl_files_stand_stably_on_the_bed(prototype, print_job, tmp_path):
    doc, motion = prototype
    job = print_job
    printed = freecad_rl.printed_parts(doc)
    assert [p.label for p in job.parts] == print_labels(printed)
    bed = (_cell_mm(doc, "bed_x"), _cell_mm(doc, "bed_y"), _cell_mm(doc, "bed_z"))
    paths = freecad_rl.export_stl(doc, str(tmp_path), job)
    assert [os.path.basename(p) for p in paths] == [f"{label}.stl"
                                                    for label in print_labels(printed)]
    for part, path in zip(job.parts, paths):
        mesh = Mesh.Mesh(path)
        assert mesh.CountFacets > 100, part.label
        assert mesh.isSolid() and not mesh.hasNonManifolds(), part.label
        assert mesh.Volume == pytest.approx(part.shape.Volume, rel=0.01), part.label
        box = mesh.BoundBox
        assert abs(box.ZMin) < 1e-3, (part.label, box.ZMin)
        # the STL is the part's shape as it will be printed
        shape_box = _fine_mesh(part.shape).BoundBox
        for a, b in ((box.XMin, shape_box.XMin), (box.XMax, shape_box.XMax),
                     (box.YMin, shape_box.YMin), (box.YMax, shape_box.YMax),
                     (box.ZMin, shape_box.ZMin), (box.ZMax, shape_box.ZMax)):
            assert a == pytest.approx(b, abs=0.05), part.label
        pts, tri, area, normal = _mesh_arrays(mesh)
        base = np.all(np.abs(pts[tri][:, :, 2]) < 1e-3, axis=1) & (normal[:, 2] < -0.999)
        assert area[base].sum() >= MIN_BASE, (part.label, area[base].sum())
        foot = pts[np.unique(tri[base])][:, :2]
        hull = ConvexHull(foot)
        com = _center_of_mass(part.shape)
        inside = -float((hull.equations[:, :2] @ com[:2] + hull.equations[:, 2]).max())
        assert inside > 0.5, f"{part.label}: centre of mass {inside} mm inside its base"
        assert (box.XLength <= bed[0] and box.YLength <= bed[1] and box.ZLength <= bed[2]), \
            (part.label, box)
        assert part.fits, part.label
        # the reported size covers the part and is within the bed too
        for size, length, room in zip(part.size, (box.XLength, box.YLength, box.ZLength),
                                      bed):
            assert length - 0.05 <= size <= room, part.label
        if part.kind == "pin":
            # lying on its flat: the axis horizontal, the slot vertical, the base as wide as
            # the head cut at the flat, as long as the pin
            layout = pin_layout(part.source)
            _, direction = layout.axis()
            turn = print_frame(part).Rotation
            axis = _arr(turn.multVec(_vec(direction)))
            assert abs(axis[2]) < 1e-9, part.label
            _, x, _ = pocket_frame(layout.slot[0], layout.slot[1])
            assert abs(_arr(turn.multVec(_vec(x)))[2]) < 1e-9, part.label   # slot vertical
            across = np.cross([0.0, 0.0, 1.0], axis)
            width = np.ptp(foot @ across[:2])
            head = layout.head[2]
            assert width == pytest.approx(2 * math.sqrt(head ** 2 - layout.flat ** 2),
                                          abs=0.05), part.label
            assert np.ptp(foot @ axis[:2]) > 0.9 * layout.overall_length(), part.label


def test_print_part_size_is_the_parts_extent(prototype, print_job):
    """PrintPart.size (what the parts list and the bed warnings report, and what the plates
    are packed with) is the part's extent as printed, to the STL's accuracy."""
    for part in print_job.parts:
        box = _fine_mesh(part.shape).BoundBox
        for size, length in zip(part.size, (box.XLength, box.YLength, box.ZLength)):
            assert size == pytest.approx(length, abs=0.05), (part.label, part.size, box)


def test_plates_keep_the_parts_apart_inside_the_bed(prototype, print_job, tmp_path):
    doc, motion = prototype
    job = print_job
    bed_x, bed_y = _cell_mm(doc, "bed_x"), _cell_mm(doc, "bed_y")
    paths = freecad_rl.export_plates(doc, str(tmp_path), job=job)
    assert len(paths) == len(job.plates) >= 1
    placed_indices = [k for plate in job.plates for k, _, _, _ in plate]
    assert sorted(placed_indices) == list(range(len(job.parts)))  # each exactly once
    assert len(job.parts) == len(print_labels(freecad_rl.printed_parts(doc)))
    for number, (plate, path) in enumerate(zip(job.plates, paths), start=1):
        assert os.path.basename(path) == f"plate_{number}.3mf"
        shapes = [placed_shape(job, k, x, y, turned) for k, x, y, turned in plate]
        for (k, _, _, _), shape in zip(plate, shapes):
            box = shape.BoundBox
            assert box.XMin >= -1e-6 and box.YMin >= -1e-6, job.parts[k].label
            assert box.XMax <= bed_x + 1e-6 and box.YMax <= bed_y + 1e-6, job.parts[k].label
            assert abs(_fine_mesh(shape).BoundBox.ZMin) < 1e-6, job.parts[k].label
            assert shape.Volume == pytest.approx(job.parts[k].shape.Volume, rel=1e-9)
        for (ka, _, _, _), (kb, _, _, _), a, b in (
                (pa, pb, sa, sb) for (pa, sa), (pb, sb) in
                itertools.combinations(zip(plate, shapes), 2)):
            ba, bb = a.BoundBox, b.BoundBox
            apart = (ba.XMax < bb.XMin or bb.XMax < ba.XMin or ba.YMax < bb.YMin
                     or bb.YMax < ba.YMin)
            assert apart, f"plate {number}: {job.parts[ka].label} and {job.parts[kb].label}"
        # the 3MF file: a zip with the model, whose vertices are the placed parts
        assert os.path.isfile(path) and zipfile.is_zipfile(path)
        with zipfile.ZipFile(path) as archive:
            assert "3D/3dmodel.model" in archive.namelist()
            root = ET.fromstring(archive.read("3D/3dmodel.model"))
        vertices = np.array([[float(v.get(c)) for c in "xyz"] for v in root.iter()
                             if v.tag.endswith("}vertex")])
        assert len(vertices) > 100 * len(plate)
        boxes = [_fine_mesh(s).BoundBox for s in shapes]
        lo = np.array([min(b.XMin for b in boxes), min(b.YMin for b in boxes), 0.0])
        hi = np.array([max(b.XMax for b in boxes), max(b.YMax for b in boxes),
                       max(b.ZMax for b in boxes)])
        assert np.allclose(vertices.min(axis=0), lo, atol=0.05), (vertices.min(axis=0), lo)
        assert np.allclose(vertices.max(axis=0), hi, atol=0.05), (vertices.max(axis=0), hi)


# --- 6: screw joints -----------------------------------------------------------------------

def test_m3_screw_joints(prototype):
    doc, motion = prototype
    _at_home(doc, motion)
    links = _links(doc)
    n = len(links)
    clearance = _cell_mm(doc, "clearance")
    old = _set_cell(doc, "joint_style", "M3")
    try:
        doc.recompute()
        pins = freecad_rl.joint_pins(doc)
        _assert_valid(list(links) + list(pins))
        assert all(pin.JointStyle == "M3" for pin in pins)
        assert freecad_rl.printed_parts(doc) == list(links)
        job = freecad_rl.prepare_print(doc)
        assert [p.label for p in job.parts] == print_labels(links)
        screws = {text: count for text, count in job.hardware
                  if text.startswith("socket head cap screw ISO 4762 M3 x ")}
        nuts = dict(job.hardware).get("hexagon nut ISO 4032 M3")
        assert sum(screws.values()) == n and nuts == n, job.hardware
        # and two M2 lap screws and nuts per split link
        halves = sum(label.endswith("b") for label in print_labels(links))
        laps = {text: count for text, count in job.hardware if " M2" in text}
        assert sum(laps.values()) == 4 * halves, job.hardware
        assert len(job.hardware) == len(screws) + 1 + len(laps), job.hardware
        for joint in _joints(doc):
            where = f"joint {joint.index}"
            # a screw and a nut, and they hold the joint: nothing overlaps
            assert len(joint.pin.Shape.Solids) == 2, where
            screw, nut = sorted(joint.pin.Shape.Solids, key=lambda s: -s.Volume)
            for a, b in itertools.combinations(joint.parts, 2):
                assert _common(a.Shape, b.Shape) < NO_OVERLAP, (where, a.Label, b.Label)
            along = [float((_arr(v.Point) - joint.point) @ joint.direction)
                     for v in screw.Vertexes]
            nut_along = [float((_arr(v.Point) - joint.point) @ joint.direction)
                         for v in nut.Vertexes]
            length = round(max(along) - min(along) - M3_HEAD_HEIGHT, 6)
            assert f"socket head cap screw ISO 4762 M3 x {length:g} mm" in screws, where
            assert length in SCREW_LENGTHS, where
            assert max(along) >= max(nut_along) - 1e-6, f"{where}: the screw ends in the nut"
            shorter = [s for s in SCREW_LENGTHS if s < length]
            if shorter:
                assert max(shorter) + M3_HEAD_HEIGHT < max(nut_along) - min(along), where
            # clearance holes through both hubs
            for link, (start, end) in ((joint.first, joint.first_bore()),
                                       (joint.second, joint.second_bore())):
                hole = M3_HOLE / 2
                assert _common(joint.cylinder(hole - 0.01, start, end), link.Shape) \
                    < NO_OVERLAP, (where, link.Label)
                assert _common(joint.cylinder(hole + 0.05, start, end), link.Shape) \
                    > COLLIDES, (where, link.Label)
            # the head's counterbore in link j, from its floor out to the hub's end face
            floor = joint.along(joint.second, joint.second_layout.pockets[0][0])
            face = joint.along(joint.second, joint.second_layout.hub_own[0])
            counterbore = M3_COUNTERBORE / 2
            assert _common(joint.cylinder(counterbore - 0.01, floor, face),
                           joint.second.Shape) < NO_OVERLAP, where
            assert _common(joint.cylinder(counterbore + 0.05, floor, face),
                           joint.second.Shape) > COLLIDES, where
            # the hexagonal nut trap in link j-1, a corner where the nut has one
            floor = joint.along(joint.first, joint.first_layout.pockets[1][0])
            face = joint.along(joint.first, joint.first_layout.hub_next[0])
            _, x, _ = pocket_frame(joint.first_layout.pockets[1][0],
                                   joint.first_layout.pockets[1][1],
                                   joint.first_layout.trap_corner)
            corner = _arr(joint.first.Placement.Rotation.multVec(_vec(x)))
            trap = M3_NUT_WIDTH + 2 * clearance
            assert _common(joint.hex_prism(trap - 0.02, floor, face, corner),
                           joint.first.Shape) < NO_OVERLAP, where
            assert _common(joint.hex_prism(trap + 0.1, floor, face, corner),
                           joint.first.Shape) > COLLIDES, where
            # hexagonal, not round: a cylinder just wider than the flats meets the trap
            assert _common(joint.cylinder(trap / 2 + 0.05, floor, face),
                           joint.first.Shape) > COLLIDES, where
            # and the nut sits in the trap with the clearance on its flats
            assert nut.distToShape(joint.first.Shape)[0] == pytest.approx(
                min(clearance, _cell_mm(doc, "axial_gap") / 2), abs=1e-5), where
    finally:
        _set_cell(doc, "joint_style", old)
        doc.recompute()
    _assert_valid(_solid_parts(doc))
    assert all(pin.JointStyle == "pin" for pin in freecad_rl.joint_pins(doc))
    assert len(freecad_rl.printed_parts(doc)) == 2 * n


# --- 7: the clearance cell -----------------------------------------------------------------

@pytest.mark.parametrize("bad", ["abc", "=0 mm", "=-0.1 mm", "snap_lip"])
def test_bad_clearance_cell_puts_the_parts_in_error(prototype, bad):
    doc, motion = prototype
    _at_home(doc, motion)
    parts = _solid_parts(doc)
    volumes = [p.Shape.Volume for p in parts]
    content = f"={_cell_mm(doc, 'snap_lip'):g} mm" if bad == "snap_lip" else bad
    old = _set_cell(doc, "clearance", content)
    try:
        doc.recompute()
        for part in parts:
            assert not part.isValid(), part.Label
            status = part.getStatusString()
            assert "clearance" in status.lower(), status
            if bad == "snap_lip":
                assert "snap_lip" in status, status
    finally:
        _set_cell(doc, "clearance", old)
        doc.recompute()
    _assert_valid(parts)
    for part, volume in zip(parts, volumes):
        assert part.Shape.Volume == pytest.approx(volume, rel=1e-9), part.Label


def test_clearance_cell_changes_the_bores(prototype):
    doc, motion = prototype
    _at_home(doc, motion)
    links, pins = _links(doc), freecad_rl.joint_pins(doc)
    link_volumes = [link.Shape.Volume for link in links]
    pin_volumes = [pin.Shape.Volume for pin in pins]
    pin_radius = _cell_mm(doc, "pin_radius")
    clearance = _cell_mm(doc, "clearance") + 0.1
    old = _set_cell(doc, "clearance", f"={clearance:g} mm")
    try:
        doc.recompute()
        _assert_valid(list(links) + list(pins))
        for link, volume in zip(links, link_volumes):
            assert link.Shape.Volume < volume - 1.0, link.Label   # wider bores and pockets
        for pin, volume in zip(pins, pin_volumes):
            # a wider bore needs less of a slot for the lip to pass (kinematics.snap_fit)
            assert pin.Shape.Volume > volume, pin.Label
        for joint in _joints(doc):
            for link, (start, end) in ((joint.first, joint.first_bore()),
                                       (joint.second, joint.second_bore())):
                bore = pin_radius + clearance
                assert _common(joint.cylinder(bore - 0.01, start, end), link.Shape) \
                    < NO_OVERLAP, link.Label
                assert _common(joint.cylinder(bore + 0.05, start, end), link.Shape) \
                    > COLLIDES, link.Label
                beyond = joint.tube(pin_radius + 0.01, bore, start, end)
                assert _common(beyond, joint.pin.Shape) < NO_OVERLAP, joint.pin.Label
        _assert_no_overlaps([p.Shape for p in _solid_parts(doc)],
                            [p.Label for p in _solid_parts(doc)], "with the wider clearance")
    finally:
        _set_cell(doc, "clearance", old)
        doc.recompute()
    _assert_valid(list(links) + list(pins))
    for link, volume in zip(links, link_volumes):
        assert link.Shape.Volume == pytest.approx(volume, rel=1e-9), link.Label


# --- 8: a small bed --------------------------------------------------------------------------

def _fits_somehow(points, width, depth, step=0.5):
    """Whether the footprint (k, 2) fits a width x depth rectangle at some turn about z
    (sampled every `step` degrees); returns the best excess (mm, <= 0: fits)."""
    best = math.inf
    for angle in np.radians(np.arange(0.0, 180.0, step)):
        c, s = math.cos(angle), math.sin(angle)
        turned = points @ np.array([[c, -s], [s, c]])
        x, y = np.ptp(turned, axis=0)
        best = min(best, max(x - width, y - depth))
    return best


def test_too_small_bed_warns_and_leaves_parts_off_the_plates(prototype, tmp_path):
    doc, motion = prototype
    _at_home(doc, motion)
    default_bed = freecad_rl.printing.bed_size(doc)
    old = _set_cell(doc, "bed_x", "=20 mm")
    try:
        doc.recompute()
        bed = (_cell_mm(doc, "bed_x"), _cell_mm(doc, "bed_y"), _cell_mm(doc, "bed_z"))
        assert bed[0] == pytest.approx(20.0)
        result = freecad_rl.export_mechanism(doc, str(tmp_path), slicer=False)
    finally:
        _set_cell(doc, "bed_x", old)
        doc.recompute()
    job = result.job
    assert job.bed == pytest.approx(bed)
    too_large = [k for k, p in enumerate(job.parts) if not p.fits]
    assert too_large and len(too_large) < len(job.parts)
    assert len([w for w in result.warnings if "does not fit" in w]) == len(too_large)
    on_plates = [k for plate in job.plates for k, _, _, _ in plate]
    assert sorted(on_plates) == [k for k, p in enumerate(job.parts) if p.fits]
    for k, part in enumerate(job.parts):
        mesh = Mesh.Mesh(os.path.join(str(tmp_path), f"{part.label}.stl"))  # written anyway
        points = np.array([[p.x, p.y] for p in mesh.Topology[0]])
        excess = _fits_somehow(points, bed[0], bed[1])
        if part.fits:
            assert excess <= 0.05, part.label
            continue
        assert excess > 0.0, f"{part.label} fits the bed turned about z"
        warning = [w for w in result.warnings if w.startswith(f"{part.label} ")]
        assert len(warning) == 1, result.warnings
        size = re.search(r"\(([\d.]+) x ([\d.]+) x ([\d.]+) mm\)", warning[0])
        assert size, warning[0]
        box = mesh.BoundBox
        for text, size_mm, length in zip(size.groups(), part.size,
                                         (box.XLength, box.YLength, box.ZLength)):
            assert float(text) == pytest.approx(size_mm, abs=0.5), warning[0]
            assert float(text) >= length - 0.5, warning[0]    # it covers the part
        assert f"{bed[0]:g}" in warning[0] and "does not fit" in warning[0], warning[0]
    for plate in job.plates:
        for k, x, y, turned in plate:
            box = placed_shape(job, k, x, y, turned).BoundBox
            assert box.XMin >= -1e-6 and box.XMax <= bed[0] + 1e-6, job.parts[k].label
            assert box.YMin >= -1e-6 and box.YMax <= bed[1] + 1e-6, job.parts[k].label
    plates = sorted(p for p in result.paths if os.path.basename(p).startswith("plate_"))
    assert len(plates) == len(job.plates)
    with open(os.path.join(str(tmp_path), "parts.csv"), encoding="utf-8") as fh:
        text = fh.read()
    for k in too_large:
        assert f"{job.parts[k].label},link,1,none (too large)" in text or \
            f"{job.parts[k].label},pin,1,none (too large)" in text, text
    assert freecad_rl.printing.bed_size(doc) == default_bed
