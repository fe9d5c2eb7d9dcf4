# SPDX-License-Identifier: GPL-3.0-or-later
"""The macro API behind the GUI commands (freecad_rl.workflow, files), headless."""

import json
import math
import os
from fractions import Fraction

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from print_labels import print_labels
from freecad_rl import workflow
from kinematics import DualQuaternion, RationalMechanism
from paper import load_examples

EXAMPLES = load_examples()
BENNETT = EXAMPLES["bennett_eq2"]["polynomials"]
POSES = EXAMPLES["poses_eq4"]["poses"]
TABLE = """0 0 0
4440 39870 22134
16428 9927 -42966
-37296 -73843 -115878
0 0 0
-1332 -14586 -7812
-2664 -1473 6510
-1332 -1881 -3906"""


@pytest.fixture
def undo_doc(doc):
    doc.UndoMode = 1
    return doc


def test_parse_number_keeps_integers_and_fractions_exact():
    assert workflow.parse_number("-42") == Fraction(-42)
    assert isinstance(workflow.parse_number("3/4"), Fraction)
    assert workflow.parse_number("0.5") == 0.5 and isinstance(workflow.parse_number("0.5"),
                                                              float)
    assert workflow.parse_number("1e-3") == 1e-3
    for bad in ("abc", "1/0", "--1", ""):
        with pytest.raises(ValueError):
            workflow.parse_number(bad)


def test_coefficient_table_rows_or_columns():
    polys = workflow.parse_coefficient_table(TABLE)
    assert polys[1] == "4440*t^2 + 39870*t + 22134"
    assert polys[0] == "0"
    transposed = "\n".join("\t".join(row) for row in zip(*[line.split()
                                                           for line in TABLE.splitlines()]))
    assert workflow.parse_coefficient_table(transposed) == polys
    bracketed = "\n".join("[" + ", ".join(line.split()) + "]," for line in TABLE.splitlines())
    assert workflow.parse_coefficient_table(bracketed) == polys
    check = workflow.check_motion_polynomial(polys)
    assert check.ok and check.curve == workflow.check_motion_polynomial(BENNETT).curve


@pytest.mark.parametrize("text, why", [("", "empty"), ("1 2\n3", "same number"),
                                       ("1 2 3\n4 5 6", "8 rows"), ("1 x 3", "line 1")])
def test_bad_coefficient_tables(text, why):
    with pytest.raises(ValueError, match=why):
        workflow.parse_coefficient_table(text)


def test_polynomial_text_reads_back_as_the_same_numbers():
    from kinematics import RationalCurve
    exact = [Fraction(1, 3), Fraction(-2), Fraction(0), Fraction(7, 2)]
    text = workflow.polynomial_text(exact)
    assert text == "1/3*t^3 - 2*t^2 + 7/2"
    assert list(RationalCurve([text] + ["0"] * 7).coeffs[0]) == exact
    floats = [0.1, -2.5e-7, 3.0]  # floats stay floats (a decimal would be read exactly)
    back = RationalCurve([workflow.polynomial_text(floats)] + ["0"] * 7).coeffs[0]
    assert not RationalCurve([workflow.polynomial_text(floats)] + ["0"] * 7).is_exact
    assert list(back) == floats


def test_polynomial_check_messages():
    good = workflow.check_motion_polynomial(BENNETT)
    assert good.ok and good.on_study_quadric and good.mechanism.num_joints == 4
    assert "4 joints (Bennett 4R linkage)" in good.summary()
    off = list(BENNETT)
    off[5] = "-7812 - 14586*t - 1333*t^2"
    bad = workflow.check_motion_polynomial(off)
    assert not bad.ok and bad.on_study_quadric is False
    assert "Study quadric: NO" in bad.summary() and "not on the Study quadric" in bad.error
    syntax = workflow.check_motion_polynomial(["1 + t^^2"] + BENNETT[1:])
    assert syntax.curve is None and "Cannot read" in syntax.summary()
    with pytest.raises(ValueError, match="Study quadric"):
        workflow.mechanism_from_polynomials(off)


def test_poses_text_round_trip():
    text = "\n".join(", ".join(str(c) for c in p) for p in POSES)
    poses = workflow.parse_poses(text + "\n\n")
    assert poses == [[Fraction(c) for c in p] for p in POSES]
    assert workflow.parse_poses(workflow.pose_text(poses[3])) == [poses[3]]
    with pytest.raises(ValueError, match="line 2: a pose needs 8"):
        workflow.parse_poses("1 0 0 0 0 0 0 0\n1 2 3")
    dq = DualQuaternion.from_rotation_translation((0.6, 0.8, 0, 0), (1.5, -2, 0.25))
    back = np.array(workflow.parse_poses(workflow.pose_text(dq))[0], dtype=float)
    assert np.allclose(back, dq.array(), atol=1e-11)


def test_placements_to_poses_scalar_last_and_unit():
    # 90 degrees about z, then a translation: FreeCAD's Rotation.Q is (x, y, z, w)
    placement = App.Placement(App.Vector(10, 20, 30), App.Rotation(App.Vector(0, 0, 1), 90))
    poses, unit = workflow.poses_from_placements([App.Placement(), placement], unit=10.0)
    assert unit == 10.0
    pose = poses[1]
    assert np.allclose(pose.primal, [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)])
    assert np.allclose(pose.translation(), [1, 2, 3])
    assert np.allclose(pose.act_on_point([1, 0, 0]), [1, 3, 3])  # R x + v / unit
    _, auto = workflow.poses_from_placements([App.Placement(), placement])
    assert auto == pytest.approx(math.sqrt(10 ** 2 + 20 ** 2 + 30 ** 2))
    with pytest.raises(ValueError):
        workflow.poses_from_placements([placement], unit=-1.0)


def paper_placements(mm_per_unit=100.0):
    out = []
    for pose in POSES:
        dq = DualQuaternion([float(x) for x in pose]).normalized()
        w, x, y, z = (float(c) for c in dq.primal)
        out.append(App.Placement(App.Vector(*(dq.translation() * mm_per_unit)),
                                 App.Rotation(x, y, z, w)))
    return out


def test_interpolation_through_placements():
    placements = paper_placements()
    poses, unit = workflow.poses_from_placements(placements)
    families = workflow.pose_families(poses)
    assert len(families) == 2
    curve = workflow.interpolate_poses(poses, 0, 0.0)
    for placement, t in zip(placements[1:], families[0].parameters):
        origin = curve.evaluate(float(t)).translation() * unit
        assert np.allclose(origin, list(placement.Base), atol=1e-6)
    path = workflow.curve_path(curve)
    assert path.shape == (241, 3) and np.allclose(path[0], 0) and np.allclose(path[-1], 0)
    assert workflow.pose_families(poses[:3]) == []
    assert workflow.interpolate_poses(poses[:3]).degree == 2
    with pytest.raises(ValueError, match="family 5"):
        workflow.interpolate_poses(poses, family=5)


def test_new_mechanisms_are_one_undo_step(undo_doc):
    motion = workflow.make_mechanism_from_polynomials(BENNETT, undo_doc)
    assert len(motion.LinkNames) == 4
    assert undo_doc.UndoCount == 1  # make_line_model joins make_mechanism's transaction
    undo_doc.undo()
    assert undo_doc.Objects == []


def test_new_mechanism_from_poses(undo_doc):
    motion = workflow.make_mechanism_from_poses(POSES, doc=undo_doc)
    assert len(motion.LinkNames) == 6
    assert undo_doc.UndoCount == 1
    assert all(o.isValid() for o in undo_doc.Objects)


def test_target_document_never_mixes_two_mechanisms(doc):
    App.setActiveDocument(doc.Name)
    assert workflow.target_document() is doc
    workflow.make_mechanism_from_polynomials(BENNETT, doc)
    other = workflow.target_document()
    try:
        assert other is not doc and workflow.find_motion(other) is None
    finally:
        App.closeDocument(other.Name)


def test_physical_model_cells_collisions_and_storage(undo_doc):
    motion = workflow.make_mechanism_from_polynomials(BENNETT, undo_doc)
    cps = workflow.connection_points_mm(undo_doc)
    assert cps.shape == (4, 2)
    m = workflow.physical_mechanism(undo_doc)
    assert np.allclose(m.connection_points * motion.Scale, cps)
    report = workflow.collision_report(undo_doc)
    assert report and all(set(r) >= {"t", "angle", "segments", "links", "point", "text"}
                          for r in report)
    for rec in report:
        (ka, ia), (kb, ib) = rec["segments"]
        expected = set(workflow.links_of_segment(ka, ia, 4)) | set(
            workflow.links_of_segment(kb, ib, 4))
        assert rec["links"] == sorted(expected)
    assert workflow.links_of_segment("joint", 0, 4) == [0, 3]
    assert workflow.links_of_segment("link", 2, 4) == [2]
    before = undo_doc.UndoCount
    workflow.set_connection_point_mm(undo_doc, 1, 1, cps[1, 1] + 5.0)
    assert undo_doc.UndoCount == before + 1
    link1 = undo_doc.getObject(motion.LinkNames[1])
    assert float(link1.CP1.Value) == pytest.approx(cps[1, 1] + 5.0)
    data_before = motion.MechanismData
    workflow.store_physical_model(undo_doc)
    stored = json.loads(motion.MechanismData)["physical_model"]["connection_points"]
    assert stored[1][1] * motion.Scale == pytest.approx(cps[1, 1] + 5.0)
    assert undo_doc.UndoCount == before + 2
    undo_doc.undo()
    assert motion.MechanismData == data_before
    with pytest.raises(ValueError):
        workflow.set_connection_point_mm(undo_doc, 7, 0, 1.0)
    with pytest.raises(ValueError):
        workflow.set_connection_point_mm(undo_doc, 0, 0, float("nan"))


def test_transaction_joins_an_open_one(undo_doc):
    undo_doc.openTransaction("outer")
    with workflow.transaction(undo_doc, "inner"):
        undo_doc.addObject("App::FeaturePython", "A")
    with workflow.transaction(undo_doc, "inner 2"):
        undo_doc.addObject("App::FeaturePython", "B")
    undo_doc.commitTransaction()
    assert undo_doc.UndoNames == ["outer"]
    with pytest.raises(RuntimeError):
        with workflow.transaction(undo_doc, "failing"):
            undo_doc.addObject("App::FeaturePython", "C")
            raise RuntimeError("boom")
    assert sorted(o.Name for o in undo_doc.Objects) == ["A", "B"]


def test_set_angle_moves_the_links(doc):
    motion = workflow.make_mechanism_from_polynomials(BENNETT, doc)
    link = doc.getObject(motion.LinkNames[0])
    home = link.Placement
    workflow.set_angle(doc, 90.0)
    assert float(motion.Angle) == 90.0
    moved = link.Placement
    assert (moved.Base - home.Base).Length > 1e-6 or not moved.Rotation.isSame(home.Rotation)


def test_open_and_save_mechanism_files(doc, tmp_path, bennett):
    path = str(tmp_path / "bennett.json")
    bennett.save(path)
    App.setActiveDocument(doc.Name)
    motion = freecad_rl.open_mechanism_file(path)
    assert motion.Document is doc and len(motion.LinkNames) == 4
    assert doc.getObjectsByLabel("Design") and doc.getObjectsByLabel("Assembly")
    # saved from the Motion driver: the Design sheet's connection points, same links again
    workflow.set_connection_point_mm(doc, 2, 0, workflow.connection_points_mm(doc)[2, 0] + 3)
    out = str(tmp_path / "out.json")
    freecad_rl.save_mechanism_file(motion, out)
    saved = RationalMechanism.from_saved_file(out)
    assert np.allclose(saved.connection_points * motion.Scale,
                       workflow.connection_points_mm(doc))
    second = freecad_rl.open_mechanism_file(out)  # doc has a mechanism: a new document
    try:
        assert second.Document is not doc
        assert second.Document.Name.startswith("out")
    finally:
        App.closeDocument(second.Document.Name)
    line = freecad_rl.load_mechanism_file(path, doc)
    freecad_rl.save_mechanism_file(line, str(tmp_path / "line.json"))
    assert os.path.exists(tmp_path / "line.json")
    with pytest.raises(ValueError, match="not a Rational Linkages mechanism"):
        freecad_rl.save_mechanism_file(doc.getObjectsByLabel("Design")[0], out)
    with pytest.raises(OSError):
        freecad_rl.open_mechanism_file(str(tmp_path / "missing.json"))


def test_mechanism_source_for_save(doc):
    assert workflow.mechanism_source(doc) is None
    motion = workflow.make_mechanism_from_polynomials(BENNETT, doc)
    link = doc.getObject(motion.LinkNames[2])
    axes = doc.getObjectsByLabel("JointAxes")[0]
    assert workflow.mechanism_source(doc) is motion
    assert workflow.mechanism_source(doc, [link]) is motion
    assert workflow.mechanism_source(doc, [axes]) is motion  # part of the mechanism


def test_export_mechanism(doc, tmp_path):
    workflow.make_mechanism_from_polynomials(BENNETT, doc)
    result = freecad_rl.export_mechanism(doc, str(tmp_path / "print"), slicer=False)
    names = sorted(os.path.basename(p) for p in result.paths)
    labels = print_labels(freecad_rl.printed_parts(doc))
    assert len(labels) == 12             # four links in two halves each, four pins
    assert names == sorted([f"{label}.{e}" for label in labels for e in ("stl", "step")]
                           + ["design.csv", "parts.csv", "parts.txt", "plate_1.3mf"])
    assert all(os.path.getsize(p) > 0 for p in result.paths)
    assert result.warnings == []
    assert not [f for f in os.listdir(tmp_path / "print") if ".tmp" in f]


def test_a_second_export_into_the_folder_does_not_mix_with_the_first(doc, bennett,
                                                                      tmp_path):
    """Pins, then M3 screws, into one folder: the pins' files go (result.removed), the
    parts list lists screws, the manifest lists exactly the second export's files, and a
    file of the user's stays.  An export made before manifests (parts.csv, no manifest)
    is recognised by its file names."""
    folder = str(tmp_path / "print")
    freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    first = freecad_rl.export_mechanism(doc, folder, slicer=False)
    notes = os.path.join(folder, "notes.txt")
    with open(notes, "w", encoding="utf-8") as fh:
        fh.write("mine\n")
    screwed = App.newDocument("RLTestM3")
    try:
        freecad_rl.make_mechanism(bennett, screwed, scale=200.0, cells={"joint_style": "M3"})
        second = freecad_rl.export_mechanism(screwed, folder, slicer=False)
    finally:
        App.closeDocument(screwed.Name)
    pins = sorted(os.path.basename(p) for p in first.paths
                  if os.path.basename(p).startswith("Pin"))
    assert len(pins) == 8                                   # four pins: STL and STEP
    assert sorted(os.path.basename(p) for p in second.removed) == pins
    left = set(os.listdir(folder))
    assert not any(name.startswith("Pin") for name in left) and "notes.txt" in left
    assert left == {os.path.basename(p) for p in second.paths} | {"notes.txt", "export.json"}
    with open(os.path.join(folder, "export.json"), encoding="utf-8") as fh:
        manifest = json.load(fh)
    assert manifest == {"version": 1,
                        "files": sorted(os.path.basename(p) for p in second.paths)}
    with open(os.path.join(folder, "parts.txt"), encoding="utf-8") as fh:
        assert "M3" in fh.read()
    # before manifests: the names tell
    os.remove(os.path.join(folder, "export.json"))
    for name in ("Pin7.stl", "plate_9.3mf"):
        with open(os.path.join(folder, name), "w", encoding="utf-8") as fh:
            fh.write("old\n")
    earlier = {os.path.basename(p) for p in freecad_rl.export.earlier_export(folder)}
    assert {"Pin7.stl", "plate_9.3mf", "parts.csv"} <= earlier and "notes.txt" not in earlier


def test_edited_physical_model_survives_save_and_open(tmp_path):
    """A mechanism file keeps its connection points: opening it does not refit them."""
    from kinematics import FactorizationProvider, RationalMechanism
    from paper import bennett_curve
    import FreeCAD as App
    from freecad_rl.files import open_mechanism_file
    m = RationalMechanism(FactorizationProvider.factorize_motion_curve(bennett_curve()))
    m.set_connection_point(0, 0, m.connection_points[0, 0] + 0.05)  # a longer joint 0
    path = str(tmp_path / "edited.json")
    m.save(path)
    doc = App.newDocument("EditedModel")
    try:
        motion = open_mechanism_file(path, doc, scale=200.0)
        sheet = doc.getObjectsByLabel("Design")[0]
        expected = m.get_design(200.0, None).connection_points
        for i in range(m.num_joints):
            assert sheet.get(f"cp0_{i}").Value == pytest.approx(expected[i, 0], abs=1e-6)
            assert sheet.get(f"cp1_{i}").Value == pytest.approx(expected[i, 1], abs=1e-6)
        assert RationalMechanism.from_dict(json.loads(motion.MechanismData)).to_dict()[
            "physical_model"] == m.to_dict()["physical_model"]
    finally:
        App.closeDocument(doc.Name)
