# SPDX-License-Identifier: GPL-3.0-or-later
"""Motion study of a mechanism document (freecad_rl.motion_study_doc), headless: the CSV of
the paper's collision-free Bennett prototype agrees with the document (ToolPath, ToolFrame
and link placements, clearance report), the plot is written, bad paths and a document that
is out of date are refused without writing anything."""

import math
import os

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl import preferences
from freecad_rl.clearance_doc import document_mechanism
from freecad_rl.motion_study_doc import document_motion_table, export_motion_csv, plot_motion
from kinematics.motion_study import read_motion_csv

from paper import BENNETT_DEMO_SCALE, bennett_mechanism

MARGIN = 1.0


@pytest.fixture(scope="module")
def prototype():
    """(doc, motion) of make demo's collision-free Bennett, and the CSV exported from it."""
    doc = App.newDocument("MotionStudyBennett")
    motion = freecad_rl.make_mechanism(bennett_mechanism(), doc, scale=BENNETT_DEMO_SCALE,
                                       collision_free=True, margin=MARGIN)
    yield doc, motion
    App.closeDocument(doc.Name)


@pytest.fixture(scope="module")
def exported(prototype, tmp_path_factory):
    doc, _ = prototype
    path = str(tmp_path_factory.mktemp("motion") / "bennett_motion.csv")
    assert export_motion_csv(doc, path) == path
    return read_motion_csv(path)


def _row(table, angle):
    rows = np.flatnonzero(table.column("driving_angle") == angle)
    assert len(rows) == 1
    return rows[0]


def test_csv_tool_positions_are_the_documents_tool_path(prototype, exported):
    doc, motion = prototype
    tool_path = doc.getObjectsByLabel("ToolPath")[0]
    points = np.array([[v.X, v.Y, v.Z] for v in tool_path.Shape.Vertexes])
    position = np.stack([exported.column(c) for c in "xyz"], axis=1)
    assert len(exported.values) == 361 and len(points) == 360    # the closed polygon
    np.testing.assert_allclose(position[:-1], points, rtol=0, atol=1e-6 * motion.Scale)


@pytest.mark.parametrize("angle", [0.0, 37.0, 128.0, 251.0, 360.0])
def test_csv_rows_are_the_documents_placements(prototype, exported, angle):
    """At an angle: the tool frame's placement is the CSV's position and quaternion, and the
    relative rotation of each pair of neighbouring links (FreeCAD's placements, without
    their home frames), signed about the joint's axis, is the CSV's joint angle."""
    doc, motion = prototype
    freecad_rl.set_angle(doc, angle)
    row = exported.values[_row(exported, angle)]
    tool_frame = doc.getObject(motion.ToolFrameName)
    base = tool_frame.Placement.Base
    np.testing.assert_allclose([base.x, base.y, base.z],
                               [row[exported.columns.index(c)] for c in "xyz"],
                               rtol=0, atol=1e-6 * motion.Scale)
    x, y, z, w = tool_frame.Placement.Rotation.Q           # FreeCAD: scalar last
    q = np.array([row[exported.columns.index(c)] for c in ("qw", "qx", "qy", "qz")])
    assert abs(abs(np.dot([w, x, y, z], q)) - 1.0) < 1e-9
    mechanism, _ = document_mechanism(doc)
    axes = mechanism.joint_axes(mechanism.t_from_angle(math.radians(angle)))
    links = freecad_rl.mechanism_parts(doc)[1]
    poses = [link.Placement.multiply(link.HomeFrame.inverse()).Rotation for link in links]
    joints = exported.joint_angles_deg()[_row(exported, angle)]
    for j in range(len(links)):
        relative = poses[j].multiply(poses[j - 1].inverted())
        rx, ry, rz, rw = relative.Q
        measured = 2 * math.atan2(float(np.dot([rx, ry, rz], axes[j, :3])), rw)
        difference = (math.radians(joints[j]) - measured + math.pi) % (2 * math.pi) - math.pi
        assert abs(difference) < 1e-9, (j, joints[j], math.degrees(measured))


def test_csv_clearance_is_positive_and_within_the_report(prototype, exported):
    doc, _ = prototype
    report = freecad_rl.clearance_report(doc, margin=MARGIN)
    assert report.collision_free, report.text()
    column = exported.column("min_clearance")
    assert np.all(np.isfinite(column)) and column.min() > 0
    # sampled values of what the report certifies from below
    assert column.min() >= report.lower_bound - 1e-9
    assert column.min() == pytest.approx(report.min_clearance, abs=0.05)
    assert column.min() >= MARGIN


def test_plot_png_and_svg_of_the_document(prototype, tmp_path):
    doc, _ = prototype
    png = str(tmp_path / "bennett.png")
    assert plot_motion(doc, png) == png
    with open(png, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    preferences.set_default("margin", 2.5)        # the default margin is the preference
    svg = str(tmp_path / "bennett.svg")
    plot_motion(doc, svg, samples=121)
    with open(svg, encoding="utf-8") as fh:
        text = fh.read()
    assert text.count('<g id="axes_') == 3 and "margin 2.5 mm" in text
    plot_motion(doc, svg, margin=0.5)
    with open(svg, encoding="utf-8") as fh:
        assert "margin 0.5 mm" in fh.read()
    assert sorted(os.listdir(tmp_path)) == ["bennett.png", "bennett.svg"]


def test_document_table_without_clearance_and_bad_arguments(prototype, tmp_path):
    doc, _ = prototype
    table = document_motion_table(doc, samples=13, clearance=False)
    assert not table.has_clearance and table.values.shape == (13, 2 + 4 + 8)
    with pytest.raises(ValueError, match=r"must end in \.png or \.svg"):
        plot_motion(doc, str(tmp_path / "plot.gif"))
    with pytest.raises(ValueError, match="margin"):
        plot_motion(doc, str(tmp_path / "plot.png"), margin=math.nan)
    with pytest.raises(ValueError, match="samples must be an integer"):
        export_motion_csv(doc, str(tmp_path / "m.csv"), samples=0)
    with pytest.raises(OSError, match="does not exist"):
        export_motion_csv(doc, str(tmp_path / "missing" / "m.csv"))
    folder = tmp_path / "folder.png"
    folder.mkdir()
    with pytest.raises(OSError, match="it is a folder"):
        plot_motion(doc, str(folder))
    assert os.listdir(tmp_path) == ["folder.png"] and os.listdir(folder) == []


def test_an_out_of_date_document_is_refused(doc, bennett, tmp_path):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=200.0)
    csv_path, png_path = str(tmp_path / "m.csv"), str(tmp_path / "m.png")
    export_motion_csv(doc, csv_path, samples=7)
    with open(csv_path, "rb") as fh:
        old = fh.read()
    sheet = motion.Sheet
    sheet.set(sheet.getCellFromAlias("cp0_1"), "=nosuchalias*2")
    doc.recompute()
    for call in (lambda: export_motion_csv(doc, csv_path),
                 lambda: plot_motion(doc, png_path)):
        with pytest.raises(ValueError, match="incomplete or out of date.*nosuchalias"):
            call()
    with open(csv_path, "rb") as fh:
        assert fh.read() == old
    assert os.listdir(tmp_path) == ["m.csv"]
    doc.removeObject(motion.LinkNames[2])
    with pytest.raises(ValueError, match="Link2 was deleted"):
        document_motion_table(doc)
