# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 11, documents: two different mechanisms in one document each act on their own
objects only; a mechanism that is incomplete or out of date is refused by everything that
exports, checks or saves it; a failed change leaves the document as it was, undo on or off."""

import csv
import json
import os
import shutil

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from print_labels import print_labels
from freecad_rl import clearance_doc, export, files, mechanism_document
from freecad_rl.mechanism_document import MotionDriver, motion_of
from kinematics import RationalMechanism

from paper import SIX_R_DEMO_SCALE, six_r_mechanism

BENNETT_SCALE = 200.0
FIXTURE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data",
                       "bennett_fc020.FCStd")


def _names(doc):
    return sorted(o.Name for o in doc.Objects)


def _cells(sheet, motion):
    n = len(motion.LinkNames)
    return np.array([[sheet.get(f"{key}_{i}").Value for key in ("d", "a", "cp0", "cp1")]
                     for i in range(n)])


# --- two mechanisms in one document ----------------------------------------------------------

@pytest.fixture(scope="module")
def two(bennett):
    """(doc, Bennett's Motion, 6R's Motion): different sizes, joints and cells."""
    doc = App.newDocument("RLTwoMechanisms")
    first = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    second = freecad_rl.make_mechanism(six_r_mechanism(), doc, scale=SIX_R_DEMO_SCALE)
    yield doc, first, second
    App.closeDocument(doc.Name)


def test_every_object_knows_its_own_mechanism(two):
    doc, first, second = two
    assert len(first.LinkNames) == 4 and len(second.LinkNames) == 6
    for motion in (first, second):
        _, links, sheet = freecad_rl.mechanism_parts(doc, motion)
        assembly = mechanism_document.mechanism_assembly(motion)
        assert motion.Sheet == sheet and sheet.TypeId == "Spreadsheet::Sheet"
        members = {o.Name for o in assembly.Group}
        assert {sheet.Name, motion.Name} <= members
        own = links + MotionDriver.pins(motion) + [sheet, assembly] + \
            [o for o in assembly.Group if o.TypeId.startswith("Part::")]
        for obj in own:
            assert motion_of(obj) == motion, obj.Label
    assert first.Sheet != second.Sheet
    assert not np.allclose(_cells(first.Sheet, first)[:4], _cells(second.Sheet, second)[:4])


def test_without_a_motion_two_mechanisms_ask_which(two):
    doc, _, _ = two
    for call in (lambda: freecad_rl.mechanism_parts(doc),
                 lambda: freecad_rl.set_angle(doc, 10.0),
                 lambda: freecad_rl.export_design_csv(doc, "unused.csv"),
                 lambda: freecad_rl.clearance_report(doc)):
        with pytest.raises(ValueError, match=r"2 mechanisms .*select one"):
            call()
    assert not os.path.exists("unused.csv")


def test_set_angle_moves_only_its_own_mechanism(two):
    doc, first, second = two
    still = {link.Name: App.Placement(link.Placement)
             for link in freecad_rl.mechanism_parts(doc, first)[1]}
    before = [App.Placement(link.Placement) for link in freecad_rl.mechanism_parts(doc, second)[1]]
    freecad_rl.set_angle(doc, 70.0, motion=second)
    try:
        assert float(second.Angle) == pytest.approx(70.0) and float(first.Angle) == 0.0
        moved = freecad_rl.mechanism_parts(doc, second)[1]
        assert any((a.Base - b.Placement.Base).Length > 1.0 for a, b in zip(before, moved))
        for name, placement in still.items():
            assert doc.getObject(name).Placement.Matrix == placement.Matrix
    finally:
        freecad_rl.set_angle(doc, 0.0, motion=second)


def test_design_csv_and_mechanism_file_are_each_mechanisms_own(two, tmp_path):
    doc, first, second = two
    for motion in (first, second):
        n = len(motion.LinkNames)
        path = export.export_design_csv(doc, str(tmp_path / f"{motion.Name}.csv"), motion)
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
        table = np.array([[float(v) for v in row[1:]] for row in rows[1:n + 1]])
        sheet = motion.Sheet
        expected = np.array([[sheet.get(f"{key}_{i}").Value
                              for key in ("d", "a", "alpha", "cp0", "cp1")] for i in range(n)])
        assert np.allclose(table, expected, atol=1e-8)
        assert rows[n + 1][0] == "joint_style"

        saved = str(tmp_path / f"{motion.Name}.json")
        files.save_mechanism_file(motion, saved)
        loaded = RationalMechanism.from_saved_file(saved)
        assert loaded.num_joints == n
        cps = loaded.get_design(float(motion.Scale), None).connection_points
        assert np.allclose(cps, expected[:, 3:], atol=1e-6)


def test_exports_and_checks_use_their_own_parts(two, tmp_path):
    doc, first, second = two
    for motion in (first, second):
        labels = set(print_labels(clearance_doc.printed_parts(doc, motion)))
        own = set(print_labels(freecad_rl.mechanism_parts(doc, motion)[1]))
        assert own <= labels
        job = freecad_rl.prepare_print(doc, motion=motion)
        assert job.motion == motion and {p.label for p in job.parts} == labels
        folder = tmp_path / motion.Name
        written = export.export_stl(doc, str(folder), job)
        assert sorted(os.listdir(folder)) == sorted(f"{label}.stl" for label in labels)
        assert len(written) == len(labels)
        physical = {o.Label for o, _ in clearance_doc.physical_parts(doc, motion)}
        report = freecad_rl.clearance_report(doc, motion=motion)
        assert report.pairs and all(set(p.parts) <= physical for p in report.pairs)
        records = freecad_rl.collision_report(doc, motion=motion)
        expected = freecad_rl.physical_mechanism(doc, motion).collision_check(records=True)
        assert len(records) == len(expected)
        assert all(max(r["links"]) < len(motion.LinkNames) for r in records)


def test_mechanism_source_follows_the_selected_object(two):
    doc, first, second = two
    link = doc.getObject(second.LinkNames[2])
    assert freecad_rl.workflow.mechanism_source(doc, [link]) == second
    assert freecad_rl.workflow.mechanism_source(doc, [first.Sheet]) == first
    assert freecad_rl.workflow.mechanism_source(doc, []) is None     # several: select one


# --- incomplete or out of date: refused --------------------------------------------------------

def _refusals(doc, folder):
    """Every export, check and save on the document's mechanism: name -> call."""
    motion = mechanism_document.find_motion(doc)
    return {
        "export_stl": lambda: freecad_rl.export_stl(doc, folder),
        "export_step": lambda: freecad_rl.export_step(doc, folder),
        "export_plates": lambda: freecad_rl.export_plates(doc, folder),
        "export_parts_list": lambda: freecad_rl.export_parts_list(doc, folder),
        "export_mechanism": lambda: freecad_rl.export_mechanism(doc, folder),
        "export_design_csv": lambda: freecad_rl.export_design_csv(
            doc, os.path.join(folder, "design.csv")),
        "save_mechanism_file": lambda: freecad_rl.save_mechanism_file(
            motion, os.path.join(folder, "m.json")),
        "clearance_report": lambda: freecad_rl.clearance_report(doc),
        "collision_report": lambda: freecad_rl.collision_report(doc),
        "solid_sweep": lambda: freecad_rl.solid_sweep(doc, step=90.0),
        "make_collision_free": lambda: freecad_rl.make_collision_free(doc),
    }


def _assert_all_refused(doc, tmp_path, *words):
    folder = str(tmp_path / "out")
    for name, call in _refusals(doc, folder).items():
        with pytest.raises(ValueError) as info:
            call()
        text = str(info.value)
        assert "incomplete or out of date" in text, (name, text)
        for word in words:
            assert word in text, (name, word, text)
    assert not os.path.exists(folder) or os.listdir(folder) == []


@pytest.mark.parametrize("content, word", [("=nosuchalias*2", "nosuchalias"),
                                           ("=1/0", "division by zero"),
                                           ("=cp0_0*2", "cp0_0")],
                         ids=["unknown-alias", "division-by-zero", "circular"])
def test_a_design_cell_in_error_is_refused(doc, bennett, tmp_path, content, word):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    sheet = motion.Sheet
    sheet.set(sheet.getCellFromAlias("cp0_0"), content)
    doc.recompute()
    _assert_all_refused(doc, tmp_path, "Design cell cp0_0", word)


@pytest.mark.parametrize("name", ["Link2", "Pin1"])
def test_a_deleted_part_is_refused(doc, bennett, tmp_path, name):
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    doc.removeObject(name)
    doc.recompute()
    _assert_all_refused(doc, tmp_path, f"{name} was deleted")


def test_a_deleted_design_sheet_is_refused(doc, bennett, tmp_path):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    doc.removeObject(motion.Sheet.Name)
    doc.recompute()
    _assert_all_refused(doc, tmp_path, "Design spreadsheet was deleted")


def test_a_part_in_error_is_refused(doc, bennett, tmp_path):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    motion.Sheet.set(motion.Sheet.getCellFromAlias("hub_radius"), "=0 mm")
    doc.recompute()
    _assert_all_refused(doc, tmp_path, "Link0: hub_radius")


# --- rollback whatever the undo mode --------------------------------------------------------

def _fail(*_args, **_kwargs):
    raise RuntimeError("forced failure")


@pytest.mark.parametrize("undo_mode", [0, 1])
@pytest.mark.parametrize("step", ["_add_pins", "make_line_model", "_tool_path_shape"])
def test_failed_make_mechanism_leaves_nothing_behind(doc, bennett, monkeypatch, undo_mode,
                                                     step):
    doc.UndoMode = undo_mode
    freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)     # one already there
    names = _names(doc)
    monkeypatch.setattr(mechanism_document, step, _fail)
    with pytest.raises(RuntimeError, match="forced failure"):
        freecad_rl.make_mechanism(bennett, doc, scale=300.0)
    assert _names(doc) == names
    assert len(mechanism_document.motions(doc)) == 1
    assert all(o.isValid() for o in doc.Objects)


def test_failed_open_mechanism_file_closes_the_document_it_made(doc, bennett, tmp_path,
                                                                monkeypatch):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    path = str(tmp_path / "bennett.json")
    freecad_rl.save_mechanism_file(motion, path)
    documents = sorted(App.listDocuments())
    monkeypatch.setattr(mechanism_document, "_add_pins", _fail)
    App.setActiveDocument(doc.Name)
    with pytest.raises(RuntimeError, match="forced failure"):
        freecad_rl.open_mechanism_file(path)           # the active doc has one: a new doc
    assert sorted(App.listDocuments()) == documents


@pytest.mark.parametrize("undo_mode", [0, 1])
def test_failed_upgrade_leaves_the_old_document_as_it_was(tmp_path, monkeypatch, undo_mode):
    path = tmp_path / "old.FCStd"
    shutil.copy(FIXTURE, path)
    old = App.openDocument(str(path))
    try:
        old.UndoMode = undo_mode
        motion, links, sheet = freecad_rl.mechanism_parts(old)
        names = _names(old)
        contents = {f"{c}{r}": sheet.getContents(f"{c}{r}") for c in "ABC" for r in range(1, 40)}
        expressions = [dict(link.ExpressionEngine) for link in links]
        monkeypatch.setattr(mechanism_document, "_add_pins", _fail)
        with pytest.raises(RuntimeError, match="forced failure"):
            freecad_rl.upgrade_document(old)
        assert _names(old) == names
        assert {cell: sheet.getContents(cell) for cell in contents} == contents
        assert [dict(link.ExpressionEngine) for link in links] == expressions
        assert list(motion.PinNames) == []
        monkeypatch.undo()
        assert freecad_rl.upgrade_document(old) == 4           # and it still works
        assert len(freecad_rl.joint_pins(old)) == 4
    finally:
        App.closeDocument(old.Name)


@pytest.mark.parametrize("undo_mode", [0, 1])
def test_failed_make_collision_free_leaves_the_cells(doc, bennett, monkeypatch, undo_mode):
    doc.UndoMode = undo_mode
    motion = freecad_rl.make_mechanism(bennett, doc, scale=BENNETT_SCALE)
    sheet = motion.Sheet
    aliases = [f"cp{w}_{i}" for i in range(4) for w in (0, 1)]
    contents = {a: sheet.getContents(sheet.getCellFromAlias(a)) for a in aliases}
    data = motion.MechanismData

    class Found:
        connection_points = freecad_rl.workflow.connection_points_mm(doc) + 1.5

    monkeypatch.setattr(clearance_doc, "collision_free_design", lambda *a, **k: Found())
    monkeypatch.setattr(clearance_doc.RationalMechanism, "from_dict", _fail)
    with pytest.raises(RuntimeError, match="forced failure"):
        freecad_rl.make_collision_free(doc)
    assert {a: sheet.getContents(sheet.getCellFromAlias(a)) for a in aliases} == contents
    assert motion.MechanismData == data and json.loads(data)
    assert all("Touched" not in o.State and o.isValid() for o in doc.Objects)
