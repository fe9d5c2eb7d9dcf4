# SPDX-License-Identifier: GPL-3.0-or-later
"""A document saved by FreeCAD 0.20.2 (tests/data/bennett_fc020.FCStd, written by
tools/make_compat_fixture.py) opens in the FreeCAD running the tests -- 0.20 here, 1.0 in
make test-freecad1 -- with its proxies restored and the animation working."""

import math
import os
import shutil

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl.mechanism_document import LINK_TYPE, MOTION_TYPE, MotionDriver

FIXTURE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data",
                       "bennett_fc020.FCStd")


@pytest.fixture
def old_doc(tmp_path):
    path = tmp_path / "bennett_fc020.FCStd"
    shutil.copy(FIXTURE, path)
    doc = App.openDocument(str(path))
    yield doc
    App.closeDocument(doc.Name)


def test_fixture_was_written_by_freecad_020():
    import zipfile
    with zipfile.ZipFile(FIXTURE) as archive:
        head = archive.read("Document.xml")[:400].decode()
    assert 'ProgramVersion="0.20' in head


def test_proxies_and_properties_restored(old_doc):
    motion, links, sheet = freecad_rl.mechanism_parts(old_doc)
    assert motion.Proxy.Type == MOTION_TYPE
    assert [link.Proxy.Type for link in links] == [LINK_TYPE] * 4
    assert sheet is not None and sheet.get("a_0").Value == pytest.approx(48.517961, abs=1e-6)
    for link in links:
        assert link.isValid() and len(link.Shape.Solids) == 1


@pytest.mark.parametrize("angle", [0.0, 37.0, 121.5, 250.0])
def test_animation_places_links_from_the_kinematics(old_doc, angle):
    motion, links, _ = freecad_rl.mechanism_parts(old_doc)
    motion.Angle = angle
    old_doc.recompute()
    m = MotionDriver.mechanism(motion.Proxy, motion)
    poses = m.link_poses(m.t_from_angle(math.radians(angle)))
    for link in links:
        expected = freecad_rl.mechanism_document.pose_placement(
            poses[link.LinkIndex], motion.Scale).multiply(link.HomeFrame)
        assert (link.Placement.Base - expected.Base).Length < 1e-9
        q1, q2 = np.array(link.Placement.Rotation.Q), np.array(expected.Rotation.Q)
        assert abs(abs(q1 @ q2) - 1.0) < 1e-12
    assert all(o.isValid() for o in old_doc.Objects)


def test_spreadsheet_edit_after_reopen(old_doc):
    _, links, sheet = freecad_rl.mechanism_parts(old_doc)
    # the shapes as rebuilt by this version (the file holds 0.20-era one-piece links)
    for link in links:
        link.touch()
    old_doc.recompute()
    before = [link.Shape.Volume for link in links]
    sheet.set("hub_radius", "=9 mm")
    old_doc.recompute()
    after = [link.Shape.Volume for link in links]
    assert all(a > b for a, b in zip(after, before)), list(zip(before, after))


def test_upgrade_adds_pins_and_cells(old_doc):
    """A document from before separate pins: its links rebuild with both hubs bored, and
    upgrade_document adds the cells and pins (one undo step) so the joints hold again."""
    motion, links, sheet = freecad_rl.mechanism_parts(old_doc)
    assert freecad_rl.joint_pins(old_doc) == []
    assert not sheet.getCellFromAlias("joint_style")
    old_doc.UndoMode = 1
    undo = old_doc.UndoCount
    assert freecad_rl.upgrade_document(old_doc) == 4
    assert old_doc.UndoCount == undo + 1
    pins = freecad_rl.joint_pins(old_doc)
    assert [p.JointIndex for p in pins] == [0, 1, 2, 3]
    assert sheet.get("joint_style") == "pin" and sheet.get("bed_x").Value == 220.0
    for obj in links + pins:
        assert obj.isValid() and len(obj.Shape.Solids) == 1
        assert dict(obj.ExpressionEngine)["Clearance"] == f"{sheet.Name}.clearance"
    for pin in pins:
        for link in links:
            assert pin.Shape.common(link.Shape).Volume < 1e-6
    sheet.set(sheet.getCellFromAlias("joint_style"), "M4")
    old_doc.recompute()
    assert all(p.isValid() for p in pins) and freecad_rl.printed_parts(old_doc) == links
    assert freecad_rl.upgrade_document(old_doc) == 0
