# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 13, item 3, headless: the tool path as a real FreeCAD B-spline edge and the tool
poses as a "Tool frames" group of frames (freecad_rl.tool_path_geometry), on the paper's Bennett
and 6R documents."""

import math
import time

import numpy as np
import pytest

import FreeCAD as App
import Part

import freecad_rl
from freecad_rl import tool_path_geometry as tpg
from freecad_rl.mechanism_document import home_extent, mechanism_assembly
from kinematics.tool_path_curve import tool_path_nurbs

from paper import SIX_R_DEMO_SCALE, six_r_mechanism

SCALES = {"bennett": 200.0, "six_r": SIX_R_DEMO_SCALE}


@pytest.fixture(scope="module", params=list(SCALES))
def built(request, bennett):
    """(doc, motion, mechanism, scale, curve feature, creation seconds) of one example."""
    mechanism = bennett if request.param == "bennett" else six_r_mechanism()
    scale = SCALES[request.param]
    doc = App.newDocument(f"RLToolPath_{request.param}")
    motion = freecad_rl.make_mechanism(mechanism, doc, scale=scale)
    start = time.perf_counter()
    curve = tpg.make_tool_path_curve(doc)
    seconds = time.perf_counter() - start
    yield doc, motion, mechanism, scale, curve, seconds
    App.closeDocument(doc.Name)


def _origins(mechanism, angles_deg, scale):
    """Tool origins (mm, base frame) at driving angles in degrees."""
    t = mechanism.t_from_angle(np.radians(angles_deg))
    return mechanism.tool_pose(np.asarray(t)).translation() * scale


def _assert_on_curve(edge, mechanism, scale, angles_deg, tol):
    """The edge passes through the tool origin at the angles: at the mapped parameter
    (value), by distance (distToShape) and by projection (parameter, mapped back)."""
    nurbs = tool_path_nurbs(mechanism, scale)
    curve = edge.Curve
    for angle, origin in zip(angles_deg, _origins(mechanism, angles_deg, scale)):
        point = App.Vector(*origin)
        u = nurbs.parameter_from_angle(math.radians(angle))
        assert (curve.value(u) - point).Length <= tol, angle
        assert edge.distToShape(Part.Vertex(point))[0] <= tol, angle
        found = nurbs.angle_from_parameter(curve.parameter(point))
        assert abs((found - math.radians(angle) + math.pi) % (2 * math.pi) - math.pi) \
            <= 1e-6, angle


def _random_angles(seed=11):
    return np.random.default_rng(seed).uniform(0.0, 360.0, 20)


def test_the_bspline_passes_through_the_tool_origin(built):
    doc, motion, mechanism, scale, obj, seconds = built
    assert obj.Label == "ToolPathCurve" and obj.Proxy.Type == tpg.TOOL_PATH_CURVE_TYPE
    assert obj.Motion == motion and "Invalid" not in obj.State
    assert len(obj.Shape.Edges) == 1
    edge = obj.Shape.Edges[0]
    assert isinstance(edge.Curve, Part.BSplineCurve)
    assert edge.Curve.Degree == 2 * mechanism.curve().degree
    assert edge.Curve.isRational() and all(w > 0 for w in edge.Curve.getWeights())
    assert edge.Curve.isClosed() and edge.isClosed()
    _assert_on_curve(edge, mechanism, scale, _random_angles(), 1e-6 * scale)
    assert seconds < 5.0


def test_the_tool_frame_of_the_animation_runs_on_the_curve(built):
    """In the Assembly, like the tool frame: both move with it, and the frame placed by the
    Motion driver stays on the curve at every angle."""
    doc, motion, mechanism, scale, obj, _ = built
    assembly = mechanism_assembly(motion)
    assert obj.getParentGeoFeatureGroup() == assembly
    tool_frame = doc.getObject(motion.ToolFrameName)
    try:
        assembly.Placement = App.Placement(App.Vector(30, -20, 5), App.Rotation(10, 20, 30))
        for angle in (0.0, 75.0, 222.5):
            motion.Angle = angle
            doc.recompute()
            frame_origin = obj.getGlobalPlacement().inverse().multVec(
                tool_frame.getGlobalPlacement().Base)
            assert obj.Shape.distToShape(Part.Vertex(frame_origin))[0] <= 1e-6 * scale
    finally:
        assembly.Placement = App.Placement()
        motion.Angle = 0.0
        doc.recompute()


def test_a_second_call_returns_the_same_curve(built):
    doc, motion, _, _, obj, _ = built
    assert tpg.make_tool_path_curve(doc, motion) == obj
    assert [o.Name for o in doc.Objects if freecad_rl.mechanism_document.proxy_type(o)
            == tpg.TOOL_PATH_CURVE_TYPE] == [obj.Name]


def test_pose_frames_are_the_tool_frame_at_equal_angles(built):
    doc, motion, mechanism, scale, _, _ = built
    group = tpg.make_pose_frames(doc, 12)
    assert group.TypeId == "App::DocumentObjectGroup" and group.Label == "Tool frames"
    assert group.getParentGeoFeatureGroup() == mechanism_assembly(motion)
    frames = group.Group
    assert [f.Label for f in frames] == [f"ToolFrame_{30 * k:03d}deg" for k in range(12)]
    _assert_frames(frames, mechanism, scale, [30.0 * k for k in range(12)])
    for frame in frames:
        assert len(frame.Shape.Edges) == 3
        assert frame.Shape.Edges[0].Length == pytest.approx(
            tpg.FRAME_FRACTION * home_extent(mechanism) * scale)


def _assert_frames(frames, mechanism, scale, angles):
    size = home_extent(mechanism) * scale
    t = mechanism.t_from_angle(np.radians(angles))
    poses = mechanism.tool_pose(np.asarray(t))
    origins = poses.translation() * scale
    rotations = poses.rotation_matrix()
    assert len(frames) == len(angles)
    for frame, angle, origin, rotation in zip(frames, angles, origins, rotations):
        assert frame.Angle.Value == pytest.approx(angle, abs=1e-12)
        assert np.abs(np.array(frame.Placement.Base) - origin).max() <= 1e-9 * size
        m = frame.Placement.Rotation.toMatrix()
        found = np.array([[m.A11, m.A12, m.A13], [m.A21, m.A22, m.A23],
                          [m.A31, m.A32, m.A33]])
        assert np.abs(found - rotation).max() <= 1e-9
        assert frame.getParentGeoFeatureGroup() == frames[0].getParentGeoFeatureGroup()


def test_pose_frames_again_replace_the_old_ones(built):
    doc, motion, mechanism, scale, _, _ = built
    first = tpg.make_pose_frames(doc, 12, motion=motion)
    assert len(first.Group) == 12
    first.Label = "Poses001"          # as a group made before the "Tool frames" label
    again = tpg.make_pose_frames(doc, 7, motion=motion)
    assert again == first and again.Label == "Tool frames"
    assert [g for g in doc.Objects if g.TypeId == "App::DocumentObjectGroup"] == [first]
    assert len([o for o in doc.Objects if o.Label.startswith("ToolFrame_")]) == 7
    assert [f.Label for f in again.Group][:2] == ["ToolFrame_000deg", "ToolFrame_051.43deg"]
    _assert_frames(again.Group, mechanism, scale, [360.0 * k / 7 for k in range(7)])


@pytest.mark.parametrize("count", [0, -1, 1e9, math.nan, "x", 2.5, True, None, 361],
                         ids=["zero", "negative", "huge", "nan", "text", "fraction", "bool",
                              "none", "above-cap"])
def test_a_bad_count_is_refused_with_a_message(built, count):
    doc = built[0]
    names = sorted(o.Name for o in doc.Objects)
    with pytest.raises(ValueError, match="number of pose frames"):
        tpg.make_pose_frames(doc, count)
    assert sorted(o.Name for o in doc.Objects) == names


def test_a_scale_change_is_followed(doc, bennett):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    obj = tpg.make_tool_path_curve(doc)
    motion.Scale = 260.0
    doc.recompute()
    assert "Invalid" not in obj.State and "Touched" not in obj.State
    _assert_on_curve(obj.Shape.Edges[0], bennett, 260.0, _random_angles(3), 1e-6 * 260.0)
    sheet = motion.Sheet                   # a Design-cell edit keeps it right and valid
    sheet.set(sheet.getCellFromAlias("cp0_1"), "=12 mm")
    doc.recompute()
    assert "Invalid" not in obj.State and "Touched" not in obj.State
    _assert_on_curve(obj.Shape.Edges[0], bennett, 260.0, _random_angles(4), 1e-6 * 260.0)
    motion.Scale = 0.0
    doc.recompute()
    assert "Invalid" in obj.State and "Scale" in obj.getStatusString()


def test_save_and_reopen_keeps_it_working(tmp_path, bennett):
    doc = App.newDocument("RLToolPathSave")
    freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    tpg.make_tool_path_curve(doc)
    tpg.make_pose_frames(doc, 6)
    path = str(tmp_path / "tool_path.FCStd")
    doc.saveAs(path)
    App.closeDocument(doc.Name)
    doc = App.openDocument(path)
    try:
        obj = doc.getObjectsByLabel("ToolPathCurve")[0]
        motion = doc.getObjectsByLabel("Motion")[0]
        assert obj.Proxy.Type == tpg.TOOL_PATH_CURVE_TYPE and obj.Motion == motion
        assert tpg.tool_path_curve_of(motion) == obj
        assert obj.Shape.Edges[0].isClosed()
        _assert_on_curve(obj.Shape.Edges[0], bennett, 200.0, _random_angles(5), 1e-6 * 200.0)
        motion.Scale = 150.0                   # the restored proxy rebuilds it
        doc.recompute()
        _assert_on_curve(obj.Shape.Edges[0], bennett, 150.0, _random_angles(6), 1e-6 * 150.0)
        group = tpg.pose_frames_of(motion)
        assert group is not None and len(group.Group) == 6
        assert len(tpg.make_pose_frames(doc, 4).Group) == 4    # still found: replaced
        assert len([o for o in doc.Objects if o.Label.startswith("ToolFrame_")]) == 4
    finally:
        App.closeDocument(doc.Name)


def test_both_are_one_undo_step(doc, bennett):
    doc.UndoMode = 1
    freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    before = sorted(o.Name for o in doc.Objects)
    tpg.make_tool_path_curve(doc)
    tpg.make_pose_frames(doc, 4)
    assert doc.UndoNames[:2] == ["Create pose frames", "Create tool path curve"]
    doc.undo()
    doc.undo()
    assert sorted(o.Name for o in doc.Objects) == before


@pytest.mark.parametrize("call", ["curve", "frames"])
def test_a_stale_document_is_refused(doc, bennett, call):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    sheet = motion.Sheet
    sheet.set(sheet.getCellFromAlias("a_1"), "=1/0")
    doc.recompute()
    names = sorted(o.Name for o in doc.Objects)
    with pytest.raises(ValueError, match="incomplete or out of date.*a_1"):
        if call == "curve":
            tpg.make_tool_path_curve(doc)
        else:
            tpg.make_pose_frames(doc, 12)
    assert sorted(o.Name for o in doc.Objects) == names


def test_several_mechanisms_each_get_their_own(doc, bennett):
    first = freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    second = freecad_rl.make_mechanism(bennett, doc, scale=120.0)
    with pytest.raises(ValueError, match="select one"):
        tpg.make_tool_path_curve(doc)
    curves = [tpg.make_tool_path_curve(doc, motion) for motion in (first, second)]
    groups = [tpg.make_pose_frames(doc, 3, motion) for motion in (first, second)]
    for motion, curve, group, scale in zip((first, second), curves, groups, (200.0, 120.0)):
        assert curve.Motion == motion and curve != curves[1 - curves.index(curve)]
        assert curve.getParentGeoFeatureGroup() == mechanism_assembly(motion)
        _assert_on_curve(curve.Shape.Edges[0], bennett, scale, _random_angles(8), 1e-6 * scale)
        _assert_frames(group.Group, bennett, scale, [0.0, 120.0, 240.0])
    assert groups[0] != groups[1]
    with pytest.raises(ValueError, match="not in document"):
        other = App.newDocument("RLToolPathOther")
        try:
            tpg.make_tool_path_curve(other, first)
        finally:
            App.closeDocument(other.Name)
