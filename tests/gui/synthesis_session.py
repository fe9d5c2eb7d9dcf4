# SPDX-License-Identifier: GPL-3.0-or-later
"""Run inside FreeCAD's GUI under Xvfb by test_synthesis_gui.py (see session_support.py).

Environment: RL_GUI_OUT (results.json, screenshots), RL_GUI_EXAMPLES
(examples/paper_examples.json).  Builds the paper's four Eq. 4 poses (25 mm per unit) as Pose
objects with Add pose, runs Synthesis from poses, drags pose 2 (its Placement set as the
Transform dragger does, no recompute) and reads the Synthesis's preview polyline, recomputes
and moves the mechanism to pose 2; opens the Solution explorer (hover, click, Best by,
Clearance, OK), the panel in a 1366 x 768 window, a 3-pose Synthesis's explorer, and bad
selections.  Lengths in mm, angles in degrees.
"""

import json
import math
import os
import sys

sys.path.insert(0, os.environ["RL_GUI_TESTS"])

import FreeCAD as App  # noqa: E402
import FreeCADGui as Gui  # noqa: E402
import numpy as np  # noqa: E402
from PySide import QtCore, QtGui  # noqa: E402

from session_support import (dialog_button, eventually, in_sight,  # noqa: E402
                             make_default_button,
                             menu_and_toolbar_checks, mouse, new_document, process_events,
                             record_message_boxes, results, send_key,
                             small_window_with_help_stub, start, window_shot)

with open(os.environ["RL_GUI_EXAMPLES"], encoding="utf-8") as _fh:
    POSES = json.load(_fh)["poses_eq4"]["poses"]
POSE_SCALE = 25.0           # mm per unit of the Eq. 4 poses
SAMPLES = 40                # members in the session (the panel's default: 200)
OUR_COMMANDS = ("RL_AddPose", "RL_Synthesis", "RL_SolutionExplorer")
messages = results["messages"]
state = {}


# --- helpers -----------------------------------------------------------------------------

def placements():
    """The Eq. 4 poses as FreeCAD Placements at POSE_SCALE."""
    from kinematics import DualQuaternion
    from freecad_rl.mechanism_document import pose_placement
    return [pose_placement(DualQuaternion(p), POSE_SCALE) for p in POSES]


def origin(placement):
    return np.array([placement.Base.x, placement.Base.y, placement.Base.z])


def polyline_distance(points, point):
    """[distance (mm) from `point` to the polyline through `points` ((M, 3)), length (mm) of
    the polyline's segment nearest to it]."""
    a, b = points[:-1], points[1:]
    ab = b - a
    length2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
    s = np.clip(((point - a) * ab).sum(axis=1) / length2, 0.0, 1.0)
    distances = np.linalg.norm(a + s[:, None] * ab - point, axis=1)
    nearest = int(np.argmin(distances))
    return [float(distances[nearest]), float(math.sqrt(length2[nearest]))]


def preview_check(synthesis):
    """What the Synthesis's preview shows against its poses as they are now: {"count":
    points, "poses": polyline_distance of every pose's origin, "exact": largest distance
    (mm) of the points from the exact tool path of the current poses (current_curve),
    "curve_at_poses": distance (mm) of that curve at each pose's parameter t_k from pose
    k's origin (k = 1..3)}."""
    from freecad_rl import synthesis as rl_synthesis
    from freecad_rl import workflow
    points = preview(synthesis)
    scale = float(motion_of(synthesis).Scale)
    curve = rl_synthesis.current_curve(synthesis)
    exact = rl_synthesis.tool_path_points(curve, scale)
    out = {"count": len(points),
           "poses": [polyline_distance(points, origin(p.Placement)) for p in synthesis.Poses],
           "exact": float(np.abs(points - exact).max()) if points.shape == exact.shape
           else None}
    if len(synthesis.Poses) == 4:
        poses, _ = workflow.poses_from_placements([p.Placement for p in synthesis.Poses],
                                                  scale)
        family = workflow.pose_families(poses)[int(synthesis.Family)]
        out["curve_at_poses"] = [
            float(np.linalg.norm(np.asarray(curve.evaluate(float(t)).translation(),
                                            dtype=float).reshape(3) * scale
                                 - origin(synthesis.Poses[k].Placement)))
            for k, t in enumerate(family.parameters, start=1)]
    return out


def preview(synthesis):
    from freecad_rl import synthesis as rl_synthesis
    points = rl_synthesis.preview_points(synthesis)
    return np.zeros((0, 3)) if points is None else points


def motion_of(synthesis):
    return synthesis.Document.getObject(synthesis.MotionName)


def tool_frame_at_pose(synthesis, k):
    """Move the mechanism to where pose k (0-based, k >= 1) is reached and recompute:
    [distance of the tool frame's origin from pose k's (mm), rotation angle between them
    (degrees)].  Pose k is reached at the family's parameter t_k (kinematics.interpolation);
    for 3 poses at the quadratic's."""
    from freecad_rl import workflow
    motion = motion_of(synthesis)
    mechanism = motion.Proxy.mechanism(motion)
    poses, _ = workflow.poses_from_placements([p.Placement for p in synthesis.Poses],
                                              float(motion.Scale))
    family = workflow.pose_families(poses)[int(synthesis.Family)]
    t = float(family.parameters[k - 1])
    motion.Angle = math.degrees(mechanism.angle_from_t(t)) % 360.0
    synthesis.Document.recompute()
    frame = synthesis.Document.getObject(motion.ToolFrameName).Placement
    target = synthesis.Poses[k].Placement
    turn = frame.Rotation.multiply(target.Rotation.inverted()).Angle
    return [float((frame.Base - target.Base).Length), math.degrees(min(turn, 2 * math.pi -
                                                                        turn))]


def valid(obj):
    return "Invalid" not in obj.State and "Error" not in obj.State


def press_enter(panel, widget):
    """Return and Enter in `widget` with the task dialog's OK the default button (FreeCAD
    presses the default button on a Return nobody took); True if the panel stayed open."""
    make_default_button()
    widget.setFocus()
    for key in (QtCore.Qt.Key_Return, QtCore.Qt.Key_Enter):
        send_key(widget, key)
    process_events(0.1)
    return not panel.closed


def row_point(panel, row):
    """A point of row `row` in the table's viewport, in its first column (in sight)."""
    rows = panel.rows
    item = rows.topLevelItem(row)
    rows.scrollToItem(item)
    process_events(0.05)
    rect = rows.visualItemRect(item)
    return QtCore.QPoint(rect.left() + min(12, rows.columnWidth(0) // 2), rect.center().y())


def plot_lines(panel):
    """Per axes of the panel's plot: [labels of its lines (the cursor: "cursor"), number of
    points of each], and the cursors' x against the selected member's lambda."""
    out = []
    for axes in panel.figure.axes:
        out.append([["cursor" if line in panel.cursors else line.get_label(),
                     len(line.get_xdata())] for line in axes.get_lines()])
    lam = panel.selected_member().lam
    cursors = [float(c.get_xdata()[0]) for c in panel.cursors]
    return {"axes": out, "cursor_at_selected": all(abs(x - lam) < 1e-12 for x in cursors)}


def member_rows(panel):
    """[family text, lambda text, size text] of every row of the panel's table."""
    rows = panel.rows
    return [[rows.topLevelItem(i).text(c) for c in (0, 1, 3)]
            for i in range(rows.topLevelItemCount())]


# --- steps -------------------------------------------------------------------------------

def setup(checks):
    window = Gui.getMainWindow()
    window.move(0, 0)
    window.resize(1480, 1050)
    for dock in window.findChildren(QtGui.QDockWidget):
        name = (dock.objectName() or dock.windowTitle()).replace(" ", "").lower()
        if name == "comboview":     # room for the table and the plot (as in the docs)
            window.resizeDocks([dock], [460], QtCore.Qt.Horizontal)
        elif name in ("reportview", "pythonconsole"):
            dock.hide()
    Gui.activateWorkbench("RationalLinkagesWorkbench")
    checks["workbench"] = Gui.activeWorkbench().name()
    from freecad_rl import commands
    state["commands"] = commands
    record_message_boxes()
    state["doc"] = new_document("SynthesisGui")
    checks["inactive_without_poses"] = {
        name: bool(commands.COMMANDS[name].IsActive()) for name in OUR_COMMANDS}


def add_poses(checks):
    """Pose 1 by Add pose with nothing selected (the origin: Eq. 4's identity pose), a
    second one beside it (then undone), poses 2-4 at Eq. 4's placements in one call."""
    commands, doc = state["commands"], state["doc"]
    add = commands.COMMANDS["RL_AddPose"]
    Gui.Selection.clearSelection()
    undo = doc.UndoCount
    first = add.Activated()
    checks["first"] = [len(first), str(first[0].Placement) == str(App.Placement()),
                       doc.UndoCount - undo]
    Gui.Selection.clearSelection()
    beside = add.Activated()[0]
    checks["beside_offset"] = [beside.Placement.Base.x, beside.Placement.Base.y,
                               beside.Placement.Base.z, float(first[0].FrameSize.Value)]
    checks["beside_label"] = beside.Label
    name = beside.Name
    doc.undo()
    checks["beside_undone"] = doc.getObject(name) is None
    undo = doc.UndoCount
    rest = add.Activated(placements()[1:])
    checks["rest_undo_steps"] = doc.UndoCount - undo
    checks["selected_after"] = [o.Name for o in Gui.Selection.getSelection()] == \
        [p.Name for p in rest]
    poses = first + rest
    state["poses"] = poses
    from freecad_rl.synthesis import poses_group
    group = poses_group(doc)
    checks["group"] = [group.Label if group else None,
                       [o.Label for o in group.Group] if group else []]
    checks["labels"] = [p.Label for p in poses]
    checks["indices"] = [int(p.Index) for p in poses]
    checks["placement_errors"] = [float((p.Placement.Base - q.Base).Length) for p, q in
                                  zip(poses, placements())]
    checks["valid"] = [valid(p) for p in poses]
    checks["active_with_poses"] = {
        name: bool(commands.COMMANDS[name].IsActive()) for name in OUR_COMMANDS}
    # the number label is shown and hidden with its Pose (a Coin switch under it)
    switches = []
    for visible in (False, True):
        poses[0].ViewObject.Visibility = visible
        process_events(0.1)
        switches.append(poses[0].ViewObject.Proxy._label_switch.whichChild.getValue())
    checks["label_switch_hidden_shown"] = switches


def synthesis_command(checks):
    """Synthesis from poses over the 4 Poses selected in order."""
    commands, doc, poses = state["commands"], state["doc"], state["poses"]
    Gui.Selection.clearSelection()
    for pose in poses:
        Gui.Selection.addSelection(pose)
    undo = doc.UndoCount
    synthesis = commands.COMMANDS["RL_Synthesis"].Activated()
    process_events(0.2)
    state["synthesis"] = synthesis
    motion = motion_of(synthesis)
    checks["undo_steps"] = doc.UndoCount - undo
    checks["synthesis"] = [synthesis.Label, valid(synthesis), synthesis.Status]
    checks["pose_order"] = [p.Name for p in synthesis.Poses] == [p.Name for p in poses]
    checks["motion"] = [motion is not None, len(motion.LinkNames) if motion else 0,
                        float(motion.Scale) if motion else None]
    checks["family_lambda"] = [int(synthesis.Family), float(synthesis.Lambda)]
    checks["document_errors"] = [o.Label for o in doc.Objects if not valid(o)]
    checks["tool_frame_at_pose"] = {k: tool_frame_at_pose(synthesis, k) for k in (1, 2, 3)}
    checks["explorer_active"] = bool(commands.COMMANDS["RL_SolutionExplorer"].IsActive())
    Gui.Selection.clearSelection()
    Gui.activeDocument().activeView().viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")


def drag_pose(checks):
    """Pose 2 turned by 2 degrees about the base's z axis through the origin (its origin
    moves too), set as the Transform dragger sets it: no recompute.  The preview follows
    at once; the mechanism only on recompute, and then reaches the new pose 2."""
    doc, synthesis, poses = state["doc"], state["synthesis"], state["poses"]
    motion = motion_of(synthesis)
    before = preview(synthesis)
    old = App.Placement(poses[1].Placement)
    checks["preview_before"] = preview_check(synthesis)
    data = motion.MechanismData
    turned = App.Placement(App.Vector(), App.Rotation(App.Vector(0, 0, 1), 2.0)).multiply(old)
    poses[1].Placement = turned
    process_events(0.1)
    after = preview(synthesis)
    checks["origin_moved"] = float((turned.Base - old.Base).Length)
    checks["preview_after"] = preview_check(synthesis)
    checks["preview_after_old_origin"] = polyline_distance(after, origin(old))
    checks["preview_changed"] = bool(len(after) != len(before) or
                                     np.abs(after - before).max() > 1e-6)
    checks["mechanism_unchanged_before_recompute"] = motion.MechanismData == data
    doc.recompute()
    checks["valid_after_recompute"] = [valid(synthesis), synthesis.Status]
    checks["mechanism_changed"] = motion.MechanismData != data
    checks["tool_frame_at_pose"] = {k: tool_frame_at_pose(synthesis, k) for k in (1, 2, 3)}
    checks["document_errors"] = [o.Label for o in doc.Objects if not valid(o)]


def explorer_panel(checks):
    """Solution explorer on the 4-pose Synthesis: the table, hover and click preview, Best
    by size, Clearance, OK (one undo step) and the mechanism that follows."""
    from freecad_rl import synthesis as rl_synthesis
    from kinematics.physical import dh_parameters
    commands, doc, synthesis = state["commands"], state["doc"], state["synthesis"]
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(synthesis)
    panel = commands.COMMANDS["RL_SolutionExplorer"].Activated(samples=SAMPLES)
    process_events(0.5)
    checks["panel"] = [type(panel).__name__, bool(Gui.Control.activeDialog()),
                       panel.synthesis.Name == synthesis.Name]
    checks["status"] = [panel.status.kind, panel.status.text()]
    table = panel.table
    rows = member_rows(panel)
    checks["rows"] = len(rows)
    checks["table_size"] = len(table)
    checks["families"] = sorted({r[0] for r in rows})
    checks["rows_per_family"] = {f: sum(r[0] == f for r in rows) for f in ("0", "1")}
    checks["samples_box"] = panel.samples.value()
    zero = {f: next((r for r in rows if r[0] == f and float(r[1]) == 0.0), None)
            for f in ("0", "1")}
    checks["lambda_zero_rows"] = zero
    checks["selected_start"] = [panel.selected_member().family, panel.selected_member().lam]
    checks["size_texts_match"] = all(r[2] == f"{m.size:.1f}" for r, m in zip(rows, table)
                                     if m.factorizable)
    checks["plot"] = [panel.plot_note, panel.figure is not None,
                      len(panel.figure.axes) if panel.figure is not None else 0]
    checks["plot_lines"] = plot_lines(panel)
    # hover a row (a real mouse move over it): the preview is that member's tool path
    scale = table.scale
    start = preview(synthesis)
    hovered = next(i for i, m in enumerate(table) if m.family == 1 and m.factorizable)
    mouse("move", panel.rows.viewport(), row_point(panel, hovered), QtCore.Qt.NoButton)
    process_events(0.1)
    shown = preview(synthesis)
    expected = rl_synthesis.tool_path_points(table[hovered].curve, scale)
    checks["hover"] = [hovered, float(np.abs(shown - expected).max()) if shown.shape ==
                       expected.shape else None,
                       float(np.abs(shown - start).max()) if shown.shape == start.shape
                       else None]
    # the mouse leaves the table: the selected member's path again
    QtGui.QApplication.sendEvent(panel.rows.viewport(), QtCore.QEvent(QtCore.QEvent.Leave))
    process_events(0.05)
    back = preview(synthesis)
    checks["hover_left"] = float(np.abs(back - start).max()) if back.shape == start.shape \
        else None
    # a click selects a row and previews it
    clicked = next(i for i, m in enumerate(table) if m.family == 0 and m.factorizable
                   and i != panel.selected_row())
    pos = row_point(panel, clicked)
    mouse("press", panel.rows.viewport(), pos)
    mouse("release", panel.rows.viewport(), pos)
    process_events(0.1)
    shown = preview(synthesis)
    expected = rl_synthesis.tool_path_points(table[clicked].curve, scale)
    checks["click"] = [clicked, panel.selected_row(),
                       float(np.abs(shown - expected).max()) if shown.shape ==
                       expected.shape else None]
    # Best by clearance before any is computed: says so, selects nothing new
    selected = panel.selected_row()
    checks["best_clearance_none"] = [panel.best_by("clearance"), panel.selected_row() ==
                                     selected, panel.selection_status.kind]
    # Best by size: the smallest size of the table
    best = panel.best_by("size")
    member = panel.selected_member()
    checks["best_size"] = [best, member.size, member.family, member.lam,
                           min(m.size for m in table if m.factorizable),
                           panel.best.currentText()]
    shown = preview(synthesis)
    checks["best_preview"] = float(np.abs(
        shown - rl_synthesis.tool_path_points(member.curve, scale)).max())
    window_shot("solution_explorer_panel.png")  # the smallest linkage previewed
    window = Gui.getMainWindow()
    checks["shot_view_left"] = window.centralWidget().mapTo(window, QtCore.QPoint(0, 0)).x()
    checks["preview_rgb"] = [int(round(255 * c)) for c in rl_synthesis.PREVIEW_COLOR]
    # Clearance of the selected member, by its button
    panel.clearance_button.click()
    process_events(0.1)
    value = panel.clearances.get(best)
    checks["clearance"] = [value, panel.rows.topLevelItem(best).text(6),
                           panel.selection_status.kind, panel.selection_status.text()]
    checks["plot_lines_with_clearance"] = plot_lines(panel)
    panel.select_row(0)
    checks["best_clearance"] = [panel.best_by("clearance"), best]
    panel.best_by("size")
    # OK: Family and Lambda of the selected member, one undo step, the mechanism follows
    motion = motion_of(synthesis)
    undo = doc.UndoCount
    checks["ok"] = panel.accept()
    process_events(0.2)
    checks["closed"] = panel.closed and not Gui.Control.activeDialog()
    checks["after_ok"] = [int(synthesis.Family), float(synthesis.Lambda), valid(synthesis),
                          synthesis.Status]
    checks["undo_steps"] = doc.UndoCount - undo
    mechanism = motion.Proxy.mechanism(motion)
    dh = dh_parameters(mechanism.joint_axes())
    checks["mechanism_size"] = float(motion.Scale) * float(np.abs(dh[:, :2]).sum())
    checks["tool_frame_at_pose"] = {k: tool_frame_at_pose(synthesis, k) for k in (1, 2, 3)}
    checks["preview_after_ok"] = preview_check(synthesis)
    checks["document_errors"] = [o.Label for o in doc.Objects if not valid(o)]
    checks["messages"] = list(messages)
    # Cancel changes nothing
    panel = commands.COMMANDS["RL_SolutionExplorer"].Activated(samples=8)
    before = [int(synthesis.Family), float(synthesis.Lambda), doc.UndoCount]
    panel.select_row(len(panel.table) - 1)
    chosen = panel.selected_member()
    panel.samples.setValue(10)
    panel.explore_button.click()             # sample again: the selection stays put
    again = panel.selected_member()
    checks["explore_again"] = [len(panel.table), chosen.family, again.family,
                               chosen.lam, again.lam,
                               min(abs(m.lam - chosen.lam) for m in panel.table
                                   if m.family == chosen.family)]
    checks["cancel"] = [panel.reject(), before == [int(synthesis.Family),
                                                   float(synthesis.Lambda), doc.UndoCount]]
    checks["preview_after_cancel"] = preview_check(synthesis)


def small_window(checks):
    """The panel at 1366 x 768 with the Report view open: its status and OK in sight;
    Return / Enter in its spin box keeps it open; "?" opens its help section."""
    commands = state["commands"]
    with small_window_with_help_stub(checks) as stub:
        panel = commands.COMMANDS["RL_SolutionExplorer"].Activated(samples=8)
        process_events(0.5)
        ok = dialog_button("OK")
        checks["status_in_sight"] = eventually(lambda: in_sight(panel.status))
        checks["selection_status_in_sight"] = eventually(
            lambda: in_sight(panel.selection_status))
        checks["ok_in_sight"] = ok is not None and eventually(lambda: in_sight(ok))
        checks["help_in_sight"] = eventually(lambda: in_sight(panel.help_button))
        checks["enter_kept_open"] = press_enter(panel, panel.samples)
        panel.help_button.click()
        process_events(0.05)
        checks["help_sections"] = list(stub.sections)
        panel.reject()


def three_poses(checks):
    """A Synthesis of Eq. 4's first three poses (a Bennett): the explorer says there is
    nothing to explore, with a Close button."""
    commands = state["commands"]
    doc = new_document("SynthesisBennett")
    poses = commands.COMMANDS["RL_AddPose"].Activated(placements()[:3], doc)
    Gui.Selection.clearSelection()
    synthesis = commands.COMMANDS["RL_Synthesis"].Activated()
    motion = motion_of(synthesis)
    checks["synthesis"] = [valid(synthesis), len(motion.LinkNames), len(synthesis.Poses)]
    checks["tool_frame_at_pose"] = {
        k: tool_frame_at_pose_bennett(synthesis, k) for k in (1, 2)}
    n = len(messages)
    panel = commands.COMMANDS["RL_SolutionExplorer"].Activated()
    process_events(0.2)
    checks["panel"] = [type(panel).__name__, panel.table is None, panel.status.text(),
                       dialog_button("Close") is not None, dialog_button("OK") is None]
    checks["messages"] = messages[n:]
    checks["reject"] = panel.reject()
    state["bennett_doc"] = doc
    state["bennett_poses"] = poses


def tool_frame_at_pose_bennett(synthesis, k):
    """As tool_frame_at_pose for a quadratic: pose k is where the tool path comes closest
    (the Bennett motion passes through its three poses): the smallest distance (mm) from
    pose k's origin to the tool origin's path, sampled finely then refined."""
    from scipy.optimize import minimize_scalar
    motion = motion_of(synthesis)
    mechanism = motion.Proxy.mechanism(motion)
    scale = float(motion.Scale)
    target = origin(synthesis.Poses[k].Placement)

    def distance(phi):
        point = mechanism.tool_pose(math.tan(phi)).translation() * scale
        return float(np.linalg.norm(np.asarray(point, dtype=float).reshape(3) - target))

    grid = np.linspace(-math.pi / 2 + 1e-6, math.pi / 2 - 1e-6, 721)
    best = grid[int(np.argmin([distance(p) for p in grid]))]
    step = grid[1] - grid[0]
    found = minimize_scalar(distance, bounds=(best - step, best + step), method="bounded",
                            options={"xatol": 1e-12})
    return float(found.fun)


def bad_input(checks):
    """Bad selections and poses: a message box each (no traceback), nothing left behind."""
    commands = state["commands"]
    doc = state["bennett_doc"]
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    poses = state["bennett_poses"]
    # one Pose selected (2, 3 or 4 make a synthesis)
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(poses[0])
    names = sorted(o.Name for o in doc.Objects)
    n = len(messages)
    checks["one_selected"] = [commands.COMMANDS["RL_Synthesis"].Activated() is None,
                              messages[n:]]
    # a fourth pose equal to the third: no motion through them
    Gui.Selection.clearSelection()
    twin = commands.COMMANDS["RL_AddPose"].Activated([poses[2].Placement], doc)[0]
    names = sorted(o.Name for o in doc.Objects)
    undo = doc.UndoCount
    n = len(messages)
    result = commands.COMMANDS["RL_Synthesis"].Activated(poses + [twin])
    checks["same_pose"] = [result is None, messages[n:]]
    checks["same_pose_unchanged"] = [sorted(o.Name for o in doc.Objects) == names,
                                     doc.UndoCount - undo]
    # Add pose at a selected object's Placement
    box = doc.addObject("Part::Box", "Box")
    box.Placement = App.Placement(App.Vector(12, -7, 30), App.Rotation(App.Vector(1, 1, 0),
                                                                       30))
    doc.recompute()
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(box)
    at_box = commands.COMMANDS["RL_AddPose"].Activated()[0]
    checks["at_box"] = [float((at_box.Placement.Base - box.Placement.Base).Length),
                        float(at_box.Placement.Rotation.multiply(
                            box.Placement.Rotation.inverted()).Angle)]
    # the explorer in a document without a Synthesis
    other = new_document("NoSynthesis")
    n = len(messages)
    checks["explorer_without_synthesis"] = [
        bool(commands.COMMANDS["RL_SolutionExplorer"].IsActive()),
        commands.COMMANDS["RL_SolutionExplorer"].Activated() is None, messages[n:]]
    n = len(messages)
    checks["synthesis_without_poses"] = [
        bool(commands.COMMANDS["RL_Synthesis"].IsActive()),
        commands.COMMANDS["RL_Synthesis"].Activated() is None, messages[n:]]
    App.closeDocument(other.Name)
    checks["dialog_open"] = bool(Gui.Control.activeDialog())


def menu_and_toolbar(checks):
    commands = state["commands"]
    checks.update(menu_and_toolbar_checks(commands, OUR_COMMANDS))
    checks["separate_group"] = commands.TOOLBAR_COMMANDS[-4:] == ["Separator"] + \
        list(OUR_COMMANDS)


start([setup, add_poses, synthesis_command, drag_pose, explorer_panel, small_window,
       three_poses, bad_input, menu_and_toolbar])
