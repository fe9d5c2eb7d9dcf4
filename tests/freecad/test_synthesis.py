# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 14, headless FreeCAD: Pose objects drive a mechanism through the Synthesis feature
(freecad_rl.synthesis).  Moving a pose and recomputing gives a mechanism whose tool frame
passes through the new poses and whose links close the loop; bad poses put only the
Synthesis in error; the document saves, reopens and still follows; 3 poses give a Bennett;
the collision-free search re-runs on recompute; the explorer macro works on Pose objects."""

import json
import math

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl import synthesis as syn
from freecad_rl.mechanism_document import MotionDriver, current_mechanism, pose_placement
from freecad_rl.workflow import pose_families, poses_from_placements
from kinematics import DualQuaternion

from paper import BENNETT_DEMO_SCALE, bennett_curve, load_examples

SCALE = 25.0        # mm per unit, the 6R demo's
EQ4 = load_examples()["poses_eq4"]["poses"]


def _placements(poses, scale=SCALE):
    return [pose_placement(DualQuaternion(p), scale) for p in poses]


def _rotated(placement, degrees, axis=(1, 0, 0)):
    """`placement` turned by `degrees` about an axis through its origin (world direction)."""
    moved = App.Placement(placement)
    moved.Rotation = App.Rotation(App.Vector(*axis), degrees).multiply(placement.Rotation)
    return moved


def _same(p, q, tol):
    """Equal placements: origins within tol mm, unit quaternions within tol (either sign)."""
    a, b = np.array(p.Rotation.Q), np.array(q.Rotation.Q)
    return (p.Base - q.Base).Length <= tol and min(np.abs(a - b).max(),
                                                   np.abs(a + b).max()) <= tol


def _motion(synthesis):
    return synthesis.Document.getObject(synthesis.MotionName)


def _pose_parameters(synthesis):
    """Curve parameters (pose 0: inf) of the Synthesis's poses, from an independent
    interpolation of its current Pose placements."""
    placements = [p.Placement for p in synthesis.Poses]
    poses, _ = poses_from_placements(placements, unit=float(_motion(synthesis).Scale))
    if len(poses) == 4:
        return [math.inf] + list(pose_families(poses)[synthesis.Family].parameters)
    if len(poses) == 2:
        return [math.inf, 0.0]       # the two-pose rule's (kinematics.interpolation)
    return [math.inf, -1.0, 1.0]     # the quadratic's default parameters


def _assert_tool_frame_reaches_poses(synthesis, tol_fraction=1e-6):
    """At the driving angle of each pose the document's ToolFrame Placement is the Pose's
    Placement: origin within tol_fraction of the scale, rotation within 1e-6."""
    doc, motion = synthesis.Document, _motion(synthesis)
    mechanism = motion.Proxy.mechanism(motion)
    scale = float(motion.Scale)
    tool = doc.getObject(motion.ToolFrameName)
    for pose, t in zip(synthesis.Poses, _pose_parameters(synthesis)):
        angle = 0.0 if math.isinf(t) else math.degrees(float(mechanism.angle_from_t(t)))
        motion.Angle = angle
        doc.recompute()
        gap = (tool.Placement.Base - pose.Placement.Base).Length
        assert gap <= tol_fraction * scale, (pose.Label, gap)
        assert _same(App.Placement(pose.Placement.Base, tool.Placement.Rotation),
                     pose.Placement, 1e-6), pose.Label
    motion.Angle = 0.0
    doc.recompute()


def _assert_loop_closed(motion, angles=(0.0, 47.0, 133.0, 250.0)):
    """At each angle, every joint axis seen from its two links (their Placements in the
    document, times the inverse home frame, applied to the joint's home axis) is one line."""
    doc = motion.Document
    links = MotionDriver.links(motion)
    n = len(links)
    for angle in angles:
        motion.Angle = angle
        doc.recompute()
        moves = [link.Placement.multiply(link.HomeFrame.inverse()) for link in links]
        for j in range(n):
            home = links[j].HomeFrame
            point, direction = home.Base, home.Rotation.multVec(App.Vector(0, 0, 1))
            lines = [(m.multVec(point), m.Rotation.multVec(direction))
                     for m in (moves[j - 1], moves[j])]
            (p0, d0), (p1, d1) = lines
            assert d0.cross(d1).Length <= 1e-9, (angle, j)
            assert (p1 - p0).cross(d0).Length <= 1e-9 * float(motion.Scale), (angle, j)
    motion.Angle = 0.0
    doc.recompute()


@pytest.fixture
def eq4(doc):
    """A Synthesis over Pose objects at the paper's Eq. 4 poses (25 mm per unit)."""
    poses = [syn.make_pose(p, doc) for p in _placements(EQ4)]
    return syn.make_synthesis(poses, doc=doc, unit=SCALE)


def test_pose_objects(doc):
    placements = _placements(EQ4)
    poses = [freecad_rl.make_pose(p, doc, size=12.0) for p in placements]
    group = syn.poses_group(doc)
    assert group is not None and group.Label == "Poses"
    assert [p.Name for p in group.Group] == [p.Name for p in poses]
    assert [p.Index for p in poses] == [1, 2, 3, 4]
    assert [p.Label for p in poses] == ["Pose 1", "Pose 2", "Pose 3", "Pose 4"]
    for pose, placement in zip(poses, placements):
        assert _same(pose.Placement, placement, 1e-12)
        assert len(pose.Shape.Edges) == 3
        assert max(e.Length for e in pose.Shape.Edges) == pytest.approx(12.0)
        # the frame's origin is the pose's origin
        assert pose.Shape.Vertexes[0].Point.isEqual(placement.Base, 1e-9) or any(
            v.Point.isEqual(placement.Base, 1e-9) for v in pose.Shape.Vertexes)
    # attachable like any placed object: attach pose 1 to a box's XY plane, offset 5 mm
    box = doc.addObject("Part::Box", "Box")
    box.Placement = App.Placement(App.Vector(10, 20, 30), App.Rotation(App.Vector(0, 0, 1), 30))
    doc.recompute()
    pose = poses[0]
    assert pose.hasExtension("Part::AttachExtension")
    support = "AttachmentSupport" if hasattr(pose, "AttachmentSupport") else "Support"
    setattr(pose, support, [(box, "")])
    pose.MapMode = "ObjectXY"
    pose.AttachmentOffset = App.Placement(App.Vector(0, 0, 5), App.Rotation())
    doc.recompute()
    expected = box.Placement.multiply(App.Placement(App.Vector(0, 0, 5), App.Rotation()))
    assert _same(pose.Placement, expected, 1e-9)
    with pytest.raises(ValueError, match="Placement"):
        syn.make_pose("not a placement", doc)


def test_synthesis_builds_the_eq4_mechanism(eq4):
    motion = _motion(eq4)
    assert "Invalid" not in eq4.State and eq4.Status.startswith("6R linkage")
    assert float(motion.Scale) == SCALE
    sheet = motion.Sheet
    assert sheet.get("synthesis_family") == 0 and sheet.get("synthesis_lambda") == 0
    _assert_tool_frame_reaches_poses(eq4)
    _assert_loop_closed(motion)
    current_mechanism(eq4.Document, motion)     # complete and up to date


def test_moving_a_pose_updates_the_mechanism(eq4):
    doc, motion = eq4.Document, _motion(eq4)
    before = motion.MechanismData
    pose = eq4.Poses[1]
    pose.Placement = _rotated(pose.Placement, 3.0)
    doc.recompute()
    assert "Invalid" not in eq4.State, eq4.Status
    assert motion.MechanismData != before
    _assert_tool_frame_reaches_poses(eq4)
    _assert_loop_closed(motion)
    motion_, links, sheet = current_mechanism(doc, motion)
    # the Design sheet holds the new DH parameters: a_0 is the first common normal
    design = motion.Proxy.mechanism(motion).get_design(float(motion.Scale), None)
    assert sheet.get("a_0").Value == pytest.approx(design.dh[0][1], abs=1e-6)
    assert all(link.State == ["Up-to-date"] for link in links)


def test_family_and_lambda_pick_the_member(eq4):
    doc, motion = eq4.Document, _motion(eq4)
    eq4.Lambda = 0.4
    doc.recompute()
    assert "Invalid" not in eq4.State, eq4.Status
    assert motion.Sheet.get("synthesis_lambda") == pytest.approx(0.4)
    _assert_tool_frame_reaches_poses(eq4)
    eq4.Family = 5
    doc.recompute()
    assert "Invalid" in eq4.State and "family 5 does not exist" in eq4.Status


def test_bad_poses_leave_the_last_good_mechanism(eq4):
    doc, motion = eq4.Document, _motion(eq4)
    good = motion.MechanismData
    cells = motion.Sheet.getContents(motion.Sheet.getCellFromAlias("a_0"))
    eq4.Poses[2].Placement = App.Placement(eq4.Poses[1].Placement)   # two equal poses
    doc.recompute()
    assert "Invalid" in eq4.State
    assert "same pose" in eq4.Status
    assert motion.MechanismData == good
    assert motion.Sheet.getContents(motion.Sheet.getCellFromAlias("a_0")) == cells
    others = [o for o in doc.Objects if o.Name != eq4.Name and o.State != ["Up-to-date"]]
    assert others == []
    current_mechanism(doc, motion)      # the mechanism stays usable (exports, checks)
    eq4.Poses[2].Placement = _placements(EQ4)[2]
    doc.recompute()
    assert "Invalid" not in eq4.State
    _assert_tool_frame_reaches_poses(eq4)


def test_a_pose_that_would_break_a_link_leaves_the_mechanism(eq4):
    """Pose 2 turned 8 degrees about the world z axis: with the default connection points
    the first half of Link0 would fall into two pieces; the Synthesis says so and the links
    stay whole."""
    doc, motion = eq4.Document, _motion(eq4)
    good = motion.MechanismData
    pose = eq4.Poses[1]
    start = App.Placement(pose.Placement)
    turn = App.Placement(App.Vector(), App.Rotation(App.Vector(0, 0, 1), 8.0))
    pose.Placement = turn.multiply(start)
    doc.recompute()
    assert "Invalid" in eq4.State and "Link0 would be broken" in eq4.Status
    assert motion.MechanismData == good
    assert [o.Name for o in doc.Objects if o.State != ["Up-to-date"]] == [eq4.Name]
    current_mechanism(doc, motion)
    pose.Placement = start
    doc.recompute()
    assert "Invalid" not in eq4.State, eq4.Status
    _assert_tool_frame_reaches_poses(eq4)


def test_save_reopen_move_recompute(tmp_path):
    doc = App.newDocument("RLSynthesisSaved")
    syn.make_synthesis(_placements(EQ4), doc=doc, unit=SCALE)
    proxies = [o for o in doc.Objects if hasattr(getattr(o, "Proxy", None), "dumps")]
    assert any(syn.proxy_type(o) == syn.POSE_TYPE for o in proxies)
    for o in proxies:       # what FreeCAD writes into the file: JSON-safe, never an error
        json.dumps(o.Proxy.dumps())
    path = str(tmp_path / "synthesis.FCStd")
    doc.saveAs(path)
    App.closeDocument(doc.Name)
    reopened = App.openDocument(path)
    try:
        synthesis = next(o for o in reopened.Objects if syn.proxy_type(o) == syn.SYNTHESIS_TYPE)
        assert [p.Label for p in synthesis.Poses] == ["Pose 1", "Pose 2", "Pose 3", "Pose 4"]
        assert all(syn.proxy_type(p) == syn.POSE_TYPE for p in synthesis.Poses)
        pose = synthesis.Poses[3]
        pose.Placement = _rotated(pose.Placement, -2.0, axis=(0, 1, 0))
        reopened.recompute()
        assert "Invalid" not in synthesis.State, synthesis.Status
        _assert_tool_frame_reaches_poses(synthesis)
        _assert_loop_closed(_motion(synthesis))
    finally:
        App.closeDocument(reopened.Name)


def test_three_poses_give_a_bennett(doc):
    poses = [syn.make_pose(p, doc) for p in _placements(EQ4[:3], 40.0)]
    synthesis = syn.make_synthesis(poses, doc=doc, unit=40.0)
    motion = _motion(synthesis)
    assert len(motion.LinkNames) == 4
    _assert_tool_frame_reaches_poses(synthesis)
    poses[2].Placement = _rotated(poses[2].Placement, 4.0, axis=(0, 0, 1))
    doc.recompute()
    assert "Invalid" not in synthesis.State, synthesis.Status
    _assert_tool_frame_reaches_poses(synthesis)
    _assert_loop_closed(motion)


def test_two_poses_give_a_bennett(doc):
    """Two poses (as New mechanism from poses takes them): the two-pose Bennett, through
    both, following a moved pose."""
    poses = [syn.make_pose(p, doc) for p in _placements([EQ4[0], EQ4[2]], 40.0)]
    synthesis = syn.make_synthesis(poses, doc=doc, unit=40.0)
    motion = _motion(synthesis)
    assert len(motion.LinkNames) == 4
    _assert_tool_frame_reaches_poses(synthesis)
    poses[1].Placement = _rotated(poses[1].Placement, 4.0, axis=(0, 0, 1))
    doc.recompute()
    assert "Invalid" not in synthesis.State, synthesis.Status
    _assert_tool_frame_reaches_poses(synthesis)
    _assert_loop_closed(motion)


def test_collision_free_reruns_on_recompute(doc):
    """The paper's Bennett (Eq. 2) through three of its poses, at make demo's scale, where
    it has a collision-free design."""
    curve = bennett_curve()
    poses = [syn.make_pose(pose_placement(curve.evaluate(t), BENNETT_DEMO_SCALE), doc)
             for t in (math.inf, -1.0, 1.0)]
    synthesis = syn.make_synthesis(poses, doc=doc, unit=BENNETT_DEMO_SCALE,
                                   collision_free=True, margin=1.0)
    poses[1].Placement = _rotated(poses[1].Placement, 2.0)
    doc.recompute()
    assert "Invalid" not in synthesis.State, synthesis.Status
    assert "collision-free" in synthesis.Status
    report = freecad_rl.clearance_report(doc, margin=1.0, motion=_motion(synthesis))
    assert report.lower_bound >= 1.0 - 1e-9


def test_bad_input_leaves_the_document(doc):
    names = {o.Name for o in doc.Objects}
    with pytest.raises(ValueError, match="2, 3 or 4 poses"):
        syn.make_synthesis(_placements(EQ4[:1]), doc=doc, unit=SCALE)
    with pytest.raises(ValueError, match="2, 3 or 4 poses"):
        syn.make_synthesis(_placements(EQ4 + EQ4[:1]), doc=doc, unit=SCALE)
    assert {o.Name for o in doc.Objects} == names
    same = _placements([EQ4[0], EQ4[1], EQ4[1], EQ4[3]])
    with pytest.raises(ValueError, match="same pose"):
        syn.make_synthesis(same, doc=doc, unit=SCALE)
    assert {o.Name for o in doc.Objects} == names


def test_explore_solutions_macro(eq4):
    table = freecad_rl.explore_solutions(eq4, samples=15)
    families = {m.family for m in table}
    assert families == {0, 1} or families == {0}
    zero = table.member(0, 0.0)
    assert zero.lam == 0.0 and zero.factorizable
    assert table.best_by("size").size <= zero.size + 1e-9
    # the λ = 0 member is the mechanism the Synthesis built (same size, mm)
    motion = _motion(eq4)
    design = motion.Proxy.mechanism(motion).get_design(SCALE, None)
    assert zero.size == pytest.approx(sum(abs(d) + abs(a) for d, a, _ in design.dh), rel=1e-6)
    # the same table from the Pose objects (unit given)
    again = freecad_rl.explore_solutions(list(eq4.Poses), samples=15, unit=SCALE)
    assert again.member(0, 0.0).size == pytest.approx(zero.size)
