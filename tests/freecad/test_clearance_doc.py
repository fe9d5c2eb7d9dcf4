# SPDX-License-Identifier: GPL-3.0-or-later
"""Collision-free prototypes judged by FreeCAD's own solids (OCC), headless.

Both paper examples are built with make_mechanism(collision_free=True) at make demo's scales;
at every 2 degrees of the driving joint (and at the clearance report's critical angles) no
two printed parts share volume (OCC common), and parts that share no joint stay at least
0.9 x margin apart (OCC distToShape).  Also: the capsules contain the solids they stand for,
the report reads the document's cells, make_collision_free is one undo step and can be
cancelled without a trace.
"""

import json

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl.workflow import connection_points_mm
from kinematics.clearance import body_model
from kinematics.collision_free import SearchCancelled
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,
                   six_r_mechanism)

MARGIN = 1.0


def _built(name, mechanism, scale):
    doc = App.newDocument(name)
    motion = freecad_rl.make_mechanism(mechanism, doc, scale=scale, collision_free=True,
                                       margin=MARGIN)
    return doc, motion


@pytest.fixture(scope="module", params=["bennett", "six_r"])
def prototype(request):
    if request.param == "bennett":
        doc, motion = _built("CFBennett", bennett_mechanism(), BENNETT_DEMO_SCALE)
    else:
        doc, motion = _built("CFSixR", six_r_mechanism(), SIX_R_DEMO_SCALE)
    yield doc, motion
    App.closeDocument(doc.Name)


def test_solids_never_overlap_over_the_cycle(prototype):
    doc, motion = prototype
    report = freecad_rl.clearance_report(doc, margin=MARGIN)
    assert report.collision_free, report.text()
    sweep = freecad_rl.solid_sweep(doc, step=2.0, extra_angles=[p.angle for p in report.pairs])
    assert len(sweep.angles) == 180 + len(report.pairs)
    assert sweep.overlap < 1e-6, f"parts share {sweep.overlap} mm^3 at {sweep.overlap_angle}"
    assert sweep.gap >= 0.9 * MARGIN, f"parts that share no joint come {sweep.gap} mm close"


def test_capsules_contain_the_solids(prototype):
    """Every vertex of every part's tessellation (links and pins) lies in one of that part's
    capsules, so the capsules' clearance can never exceed the solids'."""
    doc, motion = prototype
    motion.Angle = 0.0
    doc.recompute()
    mechanism, scale = freecad_rl.clearance_doc.document_mechanism(doc)
    links = freecad_rl.mechanism_parts(doc)[1]
    model = body_model(mechanism, scale, [p.Proxy.dimensions(p) for p in links])
    parts = [part for part, _ in freecad_rl.physical_parts(doc)]
    assert len(parts) == 2 * len(links)
    for part in parts:
        points, _ = part.Shape.tessellate(0.05)
        pts = np.array([[v.x, v.y, v.z] for v in points])
        mine = [c for c, (label, _) in enumerate(model.names) if label == part.Label]
        assert mine
        outside = np.full(len(pts), np.inf)
        for c in mine:
            a, b, r = model.start[c], model.end[c], model.radius[c]
            s = np.clip((pts - a) @ (b - a) / max((b - a) @ (b - a), 1e-300), 0.0, 1.0)
            dist = np.linalg.norm(pts - (a + s[:, None] * (b - a)), axis=1) - r
            outside = np.minimum(outside, dist)
        assert outside.max() <= 1e-6, f"{part.Label}: a point {outside.max()} mm outside"


def test_one_source_of_truth(prototype):
    """The mechanism data holds the sheet's connection points; the report's parts are the
    printed parts."""
    doc, motion = prototype
    data = json.loads(motion.MechanismData)
    stored = np.array(data["physical_model"]["connection_points"]) * motion.Scale
    assert np.allclose(stored, connection_points_mm(doc), atol=1e-6)
    report = freecad_rl.clearance_report(doc, margin=MARGIN)
    labels = {p.Label for p in freecad_rl.printed_parts(doc)}
    assert {label for pair in report.pairs for label in pair.parts} == labels
    # every pair of parts but each pin with the link that carries it (they move as one)
    n, joints = len(labels), len(labels) // 2
    assert len(report.pairs) == n * (n - 1) // 2 - joints
    carried = {(f"Pin{j}", f"Link{(j - 1) % joints}") for j in range(joints)}
    assert not carried & {tuple(sorted(pair.parts, reverse=True)) for pair in report.pairs}


def test_make_collision_free_is_one_undo_step(doc, bennett):
    doc.UndoMode = 1
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_DEMO_SCALE)
    before = connection_points_mm(doc)
    assert not freecad_rl.clearance_report(doc).collision_free
    undo_before = doc.UndoCount
    result = freecad_rl.make_collision_free(doc, margin=MARGIN)
    assert doc.UndoCount == undo_before + 1
    after = connection_points_mm(doc)
    assert np.allclose(after, result.connection_points, atol=1e-6)
    report = freecad_rl.clearance_report(doc, margin=MARGIN)
    assert report.collision_free and report.lower_bound >= MARGIN
    doc.undo()
    doc.recompute()
    assert np.allclose(connection_points_mm(doc), before, atol=1e-9)


def test_cancelled_search_leaves_the_document(doc, bennett):
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_DEMO_SCALE)
    before = connection_points_mm(doc)
    data = freecad_rl.mechanism_parts(doc)[0].MechanismData
    calls = []

    def progress(fraction, text):
        calls.append((fraction, text))
        return len(calls) < 3

    with pytest.raises(SearchCancelled):
        freecad_rl.make_collision_free(doc, progress=progress)
    assert len(calls) == 3 and all(0.0 <= f <= 1.0 for f, _ in calls)
    assert np.array_equal(connection_points_mm(doc), before)
    assert freecad_rl.mechanism_parts(doc)[0].MechanismData == data


def test_no_design_at_a_tiny_scale_says_what_works(doc, bennett):
    """The document stays without a mechanism; the message names a scale that works."""
    with pytest.raises(ValueError, match="scale"):
        freecad_rl.make_mechanism(bennett, doc, scale=40.0, collision_free=True)
    assert freecad_rl.mechanism_document.find_motion(doc) is None


def test_solid_sweep_finds_the_default_design_colliding(doc, bennett):
    """The default physical model interpenetrates (the issue's finding), and the sweep puts
    the assembly back where it was."""
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_DEMO_SCALE)
    motion.Angle = 33.0
    doc.recompute()
    sweep = freecad_rl.clearance_doc.solid_sweep(doc, step=10.0)
    assert sweep.angles == [10.0 * k for k in range(36)]
    assert sweep.overlap > 1.0 and sweep.overlap_angle in sweep.angles
    assert float(motion.Angle) == 33.0
    report = freecad_rl.clearance_report(doc)
    assert report.lower_bound < 0  # the certified check agrees: the bodies overlap
    with pytest.raises(ValueError):
        freecad_rl.clearance_doc.solid_sweep(doc, step=0.0)


def test_boundary_gap_is_occs_distance_below_near():
    """The sweep's distance from the faces near the other part is OCC's distToShape of the
    whole solids wherever that is below `near`, and at least `near` elsewhere; a part held
    whole inside another is told apart from one beside it."""
    import Part
    from freecad_rl.clearance_doc import _boundary_gap, _one_inside
    rng = np.random.default_rng(7)
    ring = Part.makeCylinder(8, 20).cut(Part.makeCylinder(3.3, 20))
    ring = ring.fuse(Part.makeBox(30, 4, 4, App.Vector(0, -2, 8)))
    pin = Part.makeCylinder(3, 30, App.Vector(0, 0, -5)).fuse(Part.makeSphere(4.5))
    near = 5.0
    compared = 0
    for _ in range(40):
        moved = pin.copy()
        moved.Placement = App.Placement(App.Vector(*rng.uniform(-25, 25, 3)),
                                        App.Rotation(*rng.uniform(-180, 180, 3)))
        if ring.common(moved).Volume > 1e-9:
            continue
        exact = ring.distToShape(moved)[0]
        gap = _boundary_gap(ring, moved, near)
        if exact < near:
            assert gap == pytest.approx(exact, abs=1e-9)
            compared += 1
        else:
            assert gap >= near - 1e-9
        assert not _one_inside(ring, moved)
    assert compared >= 5
    inner = Part.makeBox(2, 2, 2, App.Vector(4, -1, 9))   # inside the ring's wall and rib
    assert _boundary_gap(ring, inner, near) > 0 and _one_inside(ring, inner)


def test_automatic_scale_with_collision_free(doc, bennett):
    """scale=None with collision_free=True: the printable scale or a larger one that works,
    recorded in Motion.Scale, and the document certified collision-free."""
    printable = freecad_rl.printable_scale(bennett)
    motion = freecad_rl.make_mechanism(bennett, doc, collision_free=True)
    assert printable <= motion.Scale <= 3.0 * printable
    assert freecad_rl.clearance_report(doc).collision_free
