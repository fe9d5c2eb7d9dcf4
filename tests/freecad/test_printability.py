# SPDX-License-Identifier: GPL-3.0-or-later
"""Printability of the exported parts, judged by a real slicer and an independent mesh
library, headless.

Both paper designs are built as `make demo` builds them (make_mechanism with
collision_free=True at the demo scales), with printed pins and with M3 screws, and exported
(export_mechanism: STL, STEP, plates, parts list).  PrusaSlicer (kinematics.slicer) slices
every part with automatic supports at 45 degrees; its G-code decides:

* no support at all for pins, at most 5 % of any link's extrusion, and no support
  extrusion inside a bore, pocket, channel, slot, lap screw hole or screw slot
  (the cylinders of the layout, taken to the G-code's frame by the part's print frame);
* the parts list carries the slicer's estimates per part and per plate.

trimesh (kinematics.mesh_checks) checks every exported STL: one connected flat base of at
least 20 mm^2 with the centre of mass 2 mm inside and 10 degrees before it tips; inward-ray
wall thickness under 0.4 mm on less than 1 mm^2.  OCC measures the snap lip against the
bore: the prongs closed by the computed amount pass it in every direction, a little less
does not.  The slicer is installed by tools/setup.sh: a missing slicer fails, it is never
skipped.
"""

import csv
import os

import numpy as np
import pytest

import FreeCAD as App
import Part
import freecad_rl
from freecad_rl.link_geometry import half_solids
from freecad_rl.printing import STL_LINEAR_DEFLECTION, pin_layout, print_frame
from kinematics.bodies import LinkLayout, pocket_frame
from kinematics.mesh_checks import bed_base, load_mesh, wall_thickness
from kinematics.slicer import find_slicer
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,
                   six_r_mechanism)

#: PrusaSlicer puts the centre of a part's bounding box at the middle of the 220 mm bed.
BED_CENTRE = np.array([110.0, 110.0, 0.0])
#: How far (mm) inside a hole's wall a support extrusion counts as inside the hole.
INSIDE = 0.3
#: Requirements of issue 21.
MAX_LINK_SUPPORT = 0.05
MIN_BASE = 20.0
MIN_COM_INSIDE = 2.0
MIN_TIP_ANGLE = 10.0
THIN = 0.4
MAX_THIN_AREA = 1.0


def test_the_slicer_is_installed():
    assert find_slicer() is not None, "prusa-slicer is missing: run tools/setup.sh"


@pytest.fixture(scope="module", params=[("bennett", "pin"), ("six_r", "pin"),
                                        ("bennett", "M3"), ("six_r", "M3")],
                ids=lambda p: f"{p[0]}-{p[1]}")
def exported(request, tmp_path_factory):
    name, style = request.param
    mechanism, scale = ((bennett_mechanism(), BENNETT_DEMO_SCALE) if name == "bennett"
                        else (six_r_mechanism(), SIX_R_DEMO_SCALE))
    doc = App.newDocument(f"Printability_{name}_{style}")
    cells = {} if style == "pin" else {"joint_style": style}
    freecad_rl.make_mechanism(mechanism, doc, scale=scale, collision_free=True, cells=cells)
    folder = str(tmp_path_factory.mktemp(f"{name}_{style}"))
    result = freecad_rl.export_mechanism(doc, folder)
    yield doc, folder, result.job
    App.closeDocument(doc.Name)


def _holes(part):
    """(start, end, radius) of every hole of a printed part, in its own frame."""
    if part.kind == "pin":
        return []
    layout = LinkLayout(part.source.Proxy.dimensions(part.source))
    holes = list(layout.bores) + [channel[:3] for channel in layout.channels if channel]
    # a hex trap: the circle inside it (half its width across flats)
    holes += [(floor, outer, size if kind == "round" else size / 2)
              for floor, outer, kind, size in layout.pockets]
    for screw in layout.split.lap.screws if layout.split else []:
        # a slot: the cylinder inside it round the screw's axis
        holes += [screw.hole, (screw.head_slot[0], screw.head_slot[1], screw.head_slot[2] / 2),
                  (screw.nut_slot[0], screw.nut_slot[1], screw.nut_slot[2] / 2)]
    return holes


def _inside_hole(points, start, end, radius):
    axis = end - start
    length = np.linalg.norm(axis)
    axis = axis / length
    along = (points - start) @ axis
    off = np.linalg.norm(points - start - np.outer(along, axis), axis=1)
    return (along > 0.0) & (along < length) & (off < radius - INSIDE)


def _local_points(part, gcode_points):
    """G-code points (mm) in the part's own frame."""
    inverse = print_frame(part).inverse()
    mesh_points = gcode_points - BED_CENTRE
    return np.array([[q.x, q.y, q.z] for q in
                     (inverse.multVec(App.Vector(*map(float, p))) for p in mesh_points)])


def test_every_part_was_sliced(exported):
    _, _, job = exported
    for part in job.parts:
        assert part.slice is not None, part.label
        assert part.slice.total_mm > 0 and part.slice.print_time_s > 0
    assert len(job.plate_slices) == len(job.plates)
    assert all(cut is not None and cut.print_time_s > 0 for cut in job.plate_slices)


def test_pins_need_no_support_and_links_at_most_five_percent(exported):
    _, _, job = exported
    print("[support, % of extrusion] " + ", ".join(
        f"{p.label} {100 * p.slice.support_fraction:.2f}" for p in job.parts))
    for part in job.parts:
        if part.kind == "pin":
            assert part.slice.support_mm == 0.0, part.label
        else:
            assert part.slice.support_fraction <= MAX_LINK_SUPPORT, (
                f"{part.label}: {100 * part.slice.support_fraction:.1f} % support")
    links = [p for p in job.parts if p.kind == "link"]
    # the goal is no support at all: all links together stay under 1 %
    share = sum(p.slice.support_mm for p in links) / sum(p.slice.total_mm for p in links)
    assert share < 0.01


def test_no_support_inside_a_hole(exported):
    """No support extrusion inside a bore, pocket, slot or channel."""
    _, folder, job = exported
    for part in job.parts:
        points = part.slice.support_points
        if len(points) == 0:
            continue
        local = _local_points(part, points)
        for start, end, radius in _holes(part):
            inside = _inside_hole(local, start, end, radius)
            assert not inside.any(), (f"{part.label}: {inside.sum()} support moves inside "
                                      f"a hole of radius {radius:g} mm")


def test_the_print_frame_takes_the_part_to_its_mesh(exported):
    """The check above is only as good as the frame: the vertices of a part's own solid
    (a half of a link, or a pin in its link's frame), taken by print_frame, are vertices of
    the printed shape."""
    _, _, job = exported
    for part in job.parts:
        if part.half:
            k = "ab".index(part.half)
            own = half_solids(part.source.Proxy.dimensions(part.source))[k]
        else:
            own = part.source.Shape.copy()
            own.Placement = App.Placement()
        frame = print_frame(part)
        printed = np.array([[v.Point.x, v.Point.y, v.Point.z] for v in part.shape.Vertexes])
        for vertex in own.Vertexes[:12]:
            p = frame.multVec(vertex.Point)
            assert np.linalg.norm(printed - [p.x, p.y, p.z], axis=1).min() < 1e-6


def test_each_part_stands_on_one_flat_base(exported):
    _, folder, job = exported
    for part in job.parts:
        mesh = load_mesh(os.path.join(folder, f"{part.label}.stl"))
        base = bed_base(mesh)
        assert base.largest_area >= MIN_BASE, part.label
        assert base.components == 1, part.label
        assert base.com_inside_mm >= MIN_COM_INSIDE, part.label
        assert base.tip_angle_deg >= MIN_TIP_ANGLE, part.label


#: How many of each STL's largest triangles test_stl_follows_the_exact_surface measures.
LARGEST_TRIANGLES = 150


def test_stl_follows_the_exact_surface(exported):
    """The centres of each exported STL's largest triangles lie within 3 STL_LINEAR_DEFLECTION
    of the part's exact surface (print_mesh refines OCC's mesh, whose triangles across a
    narrow curved strip, the rib between two lap screw slots on 6R Link5a, cut up to 0.7 mm
    into the part; a triangle's edges within 2 deflections keep its centre within 3)."""
    _, folder, job = exported
    for part in job.parts:
        mesh = load_mesh(os.path.join(folder, f"{part.label}.stl"))
        centres = mesh.triangles_center[np.argsort(mesh.area_faces)[-LARGEST_TRIANGLES:]]
        shell = part.shape.Shells[0]
        worst = max(shell.distToShape(Part.Vertex(App.Vector(*map(float, c))))[0]
                    for c in centres)
        assert worst <= 3 * STL_LINEAR_DEFLECTION, f"{part.label}: {worst:.3f} mm off"


def test_walls_are_not_thin(exported):
    """Inward-ray thickness (sharp edges read thin by construction; the estimate is good to
    about 0.1 mm^2): less than 1 mm^2 below 0.4 mm on every part."""
    _, folder, job = exported
    areas = {}
    for part in job.parts:
        result = wall_thickness(load_mesh(os.path.join(folder, f"{part.label}.stl")))
        areas[part.label] = result.area_below(THIN)
    print("[thin area below 0.4 mm, mm^2] " + ", ".join(f"{label} {area:.2f}"
                                                       for label, area in areas.items()))
    for part in job.parts:
        assert areas[part.label] < MAX_THIN_AREA, \
            f"{part.label}: {areas[part.label]:.2f} mm^2 thinner than {THIN} mm"


def test_parts_list_has_the_slicers_estimates(exported):
    _, folder, job = exported
    with open(os.path.join(folder, "parts.csv"), encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    printed = [r for r in rows if r["kind"] in ("link", "pin")]
    assert len(printed) == len(job.parts)
    for row, part in zip(printed, job.parts):
        assert row["estimate"] == "PrusaSlicer"
        assert float(row["filament_g"]) == pytest.approx(part.slice.filament_g, abs=0.01)
        assert float(row["print_time_min"]) > 0 and row["orientation"]
    text = open(os.path.join(folder, "parts.txt"), encoding="utf-8").read()
    assert "estimates by PrusaSlicer" in text
    assert all(f"Plate {k}:" in text for k in range(1, len(job.plates) + 1))
    links = [p for p in job.parts if p.kind == "link"]
    assert all(p.half in ("a", "b") for p in links)        # the paper's links all split
    if job.parts[-1].kind == "pin":
        assert all(f"Pin{j}" in text for j in range(len(links) // 2))


def test_snap_lip_passes_the_bore_by_the_computed_closing(exported):
    """OCC: the section of a pin's lip, its two prongs shifted towards each other by the
    computed closing, fits the bore in every direction; shifted 5 % less it does not; its
    extent along the slot is the flats' (pin.flat) and across it r_lip."""
    doc, _, job = exported
    pins = [p.source for p in job.parts if p.kind == "pin"]
    if "pin" not in doc.Name:
        assert not pins                      # screws are bought, not printed
        return
    for pin in pins[:2]:
        layout = pin_layout(pin)
        fit = layout.snap
        start, end, lip_radius = layout.lip
        axis, x, y = pocket_frame(layout.slot[0], layout.slot[1])
        middle = (start + end) / 2
        local = pin.Shape.copy()
        local.Placement = App.Placement()
        section = local.slice(App.Vector(*map(float, axis)), float(middle @ axis))
        points = np.array([[p.x, p.y, p.z] for wire in section
                           for p in wire.discretize(Deflection=0.002)]) - middle
        u, v = points @ x, points @ y
        bore = layout.shaft[2] + float(_cell(doc, "clearance"))
        assert np.abs(v).max() == pytest.approx(layout.flat, abs=5e-3)
        assert np.abs(u).max() == pytest.approx(lip_radius, abs=5e-3)

        def worst(delta):
            return float(np.hypot(np.abs(u) - delta, v).max())

        assert worst(fit.closing) <= bore + 5e-3
        assert worst(0.95 * fit.closing) > bore
        assert fit.strain <= 0.02


def _cell(doc, alias):
    sheet = freecad_rl.mechanism_parts(doc)[2]
    value = sheet.get(alias)
    return getattr(value, "Value", value)
