# SPDX-License-Identifier: GPL-3.0-or-later
"""Run inside FreeCAD's GUI (`freecad gui_session.py`, under Xvfb) by tests/gui/test_gui.py.

Environment: RL_GUI_OUT (folder for results.json and screenshots), RL_GUI_MECHANISM (a
mechanism JSON file), RL_GUI_EXAMPLES (examples/paper_examples.json).  Drives the real
workbench -- every command, every task panel's OK and Cancel -- and quits FreeCAD when done.
Each step records its checks in results["checks"][step]; an exception in a step is recorded
in results["errors"] and the next step still runs.
"""

import json
import os
import sys
import time

import numpy as np

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

sys.path.insert(0, os.environ["RL_GUI_TESTS"])
from session_support import (OUT, dialog_button, eventually, global_rect, image_stats,  # noqa: E402
                             in_sight,
                             make_default_button, mouse, new_document, process_events,
                             record_message_boxes, results, send_key,
                             small_window_with_help_stub, start, task_view, window_shot)

MECHANISM_FILE = os.environ["RL_GUI_MECHANISM"]
with open(os.environ["RL_GUI_EXAMPLES"], encoding="utf-8") as _fh:
    EXAMPLES = json.load(_fh)
BENNETT = EXAMPLES["bennett_eq2"]["polynomials"]
POSES = EXAMPLES["poses_eq4"]["poses"]

messages = results["messages"]
state = {}


try:  # real key and mouse events (QTest), where FreeCAD's PySide has it
    from PySide2.QtTest import QTest
except ImportError:
    try:
        from PySide6.QtTest import QTest
    except ImportError:
        QTest = None
results["qtest"] = QTest is not None


def key_click(widget, key):
    if QTest is not None:
        QTest.keyClick(widget, key)
    else:
        send_key(widget, key)


def mouse_click(widget):
    """A left click in the middle of `widget` as a user makes it: the mouse moves onto it,
    then presses and releases (QTest's events where FreeCAD's PySide has it, else events
    sent to it).  Without the move, FreeCAD 1.0 (Qt 6) loses the first click of a session's
    panel."""
    centre = widget.rect().center()
    if QTest is not None:
        QTest.mouseMove(widget, centre)
        process_events(0.05)
        QTest.mouseClick(widget, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, centre)
    else:
        mouse("move", widget, centre, QtCore.Qt.NoButton)
        mouse("press", widget, centre)
        mouse("release", widget, centre)


def key_clicks(widget, text):
    if QTest is not None:
        QTest.keyClicks(widget, text)
    else:
        for char in text:
            key = getattr(QtCore.Qt, f"Key_{char}", None) if char.isalnum() else \
                {".": QtCore.Qt.Key_Period, "-": QtCore.Qt.Key_Minus,
                 " ": QtCore.Qt.Key_Space, ",": QtCore.Qt.Key_Comma}[char]
            send_key(widget, key if key is not None else QtCore.Qt.Key_unknown, char)


def view_shot(name, doc, zoom=1.0):
    """The 3D view of `doc` rendered off-screen (800 x 600, white background)."""
    from pivy import coin  # noqa: F401 - FreeCAD 1.0 wraps camera nodes only after this
    view = Gui.getDocument(doc.Name).ActiveView
    view.viewIsometric()
    view.fitAll()
    camera = view.getCameraNode()
    if hasattr(camera, "height"):  # orthographic: zoom in on the links
        camera.height.setValue(camera.height.getValue() * zoom)
    process_events(0.1)
    path = os.path.join(OUT, name)
    view.saveImage(path, 800, 600, "White")
    results["screenshots"][path] = dict(image_stats(path), kind="view")
    return path


def object_names(doc):
    return sorted(o.Name for o in doc.Objects)


def _round(x):
    return round(float(x), 6) + 0.0


def snapshot(doc):
    """Names and the relevant property values of every object (rounded), sheet cells."""
    snap = {}
    for obj in doc.Objects:
        props = {"Label": obj.Label}
        for name in ("Angle", "MechanismData", "Scale", "LinkNames", "CP0", "CP1",
                     "CP1Prev", "CP0Next"):
            if hasattr(obj, name):
                value = getattr(obj, name)
                props[name] = _round(value.Value) if hasattr(value, "Value") else \
                    _round(value) if isinstance(value, float) else value
        if hasattr(obj, "Placement"):
            p = obj.Placement
            props["Placement"] = [_round(c) for c in (p.Base.x, p.Base.y, p.Base.z)] + \
                [_round(abs(c)) for c in p.Rotation.Q]
        shape = getattr(obj, "Shape", None)
        if shape is not None and not shape.isNull():
            # the volume (not the bounding box, which OCC widens once the view has
            # triangulated the shape) tells whether the shape was rebuilt differently
            props["Volume"] = round(shape.Volume, 3) + 0.0
        if obj.TypeId == "Spreadsheet::Sheet":
            cells = {}
            for col in "ABCDEF":
                for row in range(1, 30):
                    contents = obj.getContents(f"{col}{row}")
                    if contents:
                        cells[f"{col}{row}"] = contents
            props["cells"] = cells
        snap[obj.Name] = props
    return snap


def diff(a, b):
    """Keys and properties that differ between two snapshots (for messages)."""
    out = []
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            out.append(f"{name} {'added' if name in b else 'removed'}")
            continue
        for prop in sorted(set(a[name]) | set(b[name])):
            if a[name].get(prop) != b[name].get(prop):
                out.append(f"{name}.{prop}")
    return out


# --- the steps --------------------------------------------------------------------------

def activate(checks):
    window = Gui.getMainWindow()
    window.move(0, 0)
    window.resize(1480, 1050)
    for dock in window.findChildren(QtGui.QDockWidget):
        name = dock.objectName() or dock.windowTitle()
        if name.replace(" ", "") == "ComboView":
            window.resizeDocks([dock], [440], QtCore.Qt.Horizontal)
        elif name.replace(" ", "") in ("Reportview", "ReportView", "Pythonconsole",
                                       "PythonConsole"):
            dock.hide()  # more room for the task panel and the 3D view in the screenshots
    Gui.activateWorkbench("RationalLinkagesWorkbench")
    results["active_workbench"] = Gui.activeWorkbench().name()
    from freecad_rl import commands
    state["commands"] = commands
    record_message_boxes()
    results["commands"] = {name: name in Gui.listCommands() for name in commands.COMMANDS}
    resources = {}
    for name, command in commands.COMMANDS.items():
        res = command.GetResources()
        resources[name] = {"icon": os.path.exists(res["Pixmap"]),
                           "menu_text": bool(res.get("MenuText")),
                           "tooltip": bool(res.get("ToolTip"))}
    checks["resources"] = resources
    toolbars = [tb for tb in Gui.getMainWindow().findChildren(QtGui.QToolBar)
                if tb.windowTitle() == "Rational Linkages"]
    texts = [a.text() for tb in toolbars for a in tb.actions()]
    menu_texts = [commands.COMMANDS[n].GetResources()["MenuText"] for n in commands.COMMANDS]
    checks["toolbar_has_all"] = all(t in texts for t in menu_texts)
    process_events(0.1)
    menus = [m for m in Gui.getMainWindow().menuBar().findChildren(QtGui.QMenu)
             if m.title().replace("&", "") == "Rational Linkages"]
    menu_actions = [a.text() for m in menus for a in m.actions()]
    checks["menu_has_all"] = bool(menus) and all(t in menu_actions for t in menu_texts)
    checks["menu_texts"] = menu_texts
    # the accelerator (Alt + letter) of each menu entry, as Qt reads it from the action
    checks["menu_mnemonics"] = [QtGui.QKeySequence.mnemonic(a.text()).toString()
                                for m in menus for a in m.actions()
                                if a.text() in menu_texts]


def active_states():
    commands = state["commands"]
    return {name: bool(cmd.IsActive()) for name, cmd in commands.COMMANDS.items()}


def inactive_without_document(checks):
    for name in list(App.listDocuments()):
        App.closeDocument(name)
    process_events()
    checks["no_document"] = active_states()
    # the new-mechanism commands make a document, as FreeCAD's own create commands do
    from freecad_rl import task_panels
    for name in ("RL_NewFromPolynomial", "RL_NewFromPoses"):
        Gui.runCommand(name, 0)
        process_events(0.1)
        panel = task_panels.active_panel()
        doc = App.ActiveDocument
        checks[f"{name}_without_document"] = [type(panel).__name__, doc is not None,
                                              len(App.listDocuments())]
        if name == "RL_NewFromPolynomial":
            panel.set_polynomials(BENNETT)
            checks["built_in_new_document"] = panel.accept() and \
                panel.result.Document is doc
        else:
            panel.reject()
        for doc_name in list(App.listDocuments()):
            App.closeDocument(doc_name)
        process_events()
    # an empty document open: both panels build into it, no new document
    for name in ("RL_NewFromPolynomial", "RL_NewFromPoses"):
        empty = new_document("EmptyDoc")
        Gui.runCommand(name, 0)
        process_events(0.1)
        panel = task_panels.active_panel()
        if name == "RL_NewFromPolynomial":
            panel.set_polynomials(BENNETT)
        else:
            panel.set_poses_text("\n".join(", ".join(str(c) for c in p) for p in POSES[:3]))
        accepted = panel.accept()
        checks[f"{name}_into_empty_document"] = [
            accepted, accepted and panel.result.Document is empty, len(App.listDocuments())]
        App.closeDocument(empty.Name)
        process_events()
    doc = new_document("GuiTest")
    state["doc"] = doc
    checks["empty_document"] = active_states()
    results["save_active_without_model"] = checks["empty_document"]["RL_SaveMechanism"]


def open_and_save(checks):
    commands = state["commands"]
    doc = state["doc"]
    undo = doc.UndoCount
    motion = commands.COMMANDS["RL_OpenMechanism"].Activated(MECHANISM_FILE)
    results["opened"] = motion is not None and motion.isValid()
    checks["opened_into_active_document"] = motion.Document is doc
    checks["labels"] = sorted(o.Label for o in doc.Objects)
    checks["undo_steps"] = doc.UndoCount - undo
    results["view_provider_icon"] = motion.ViewObject.Proxy.getIcon()
    checks["with_mechanism"] = active_states()
    results["save_active_with_model"] = checks["with_mechanism"]["RL_SaveMechanism"]
    saved = os.path.join(OUT, "saved.json")
    commands.COMMANDS["RL_SaveMechanism"].Activated(saved)
    results["saved"] = os.path.exists(saved)
    from kinematics import RationalMechanism
    checks["saved_joints"] = RationalMechanism.from_saved_file(saved).num_joints
    # a standalone line model (the old use) still saves
    import freecad_rl
    other = new_document("LineModelDoc")
    line = freecad_rl.load_mechanism_file(MECHANISM_FILE, other)
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(line)
    saved_line = os.path.join(OUT, "saved_line.json")
    checks["line_model_save_active"] = bool(commands.COMMANDS["RL_SaveMechanism"].IsActive())
    commands.COMMANDS["RL_SaveMechanism"].Activated(saved_line)
    checks["line_model_saved"] = os.path.exists(saved_line)
    Gui.Selection.clearSelection()
    App.closeDocument(other.Name)
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    # a bad file: message, nothing created
    bad = os.path.join(OUT, "broken.json")
    with open(bad, "w") as fh:
        fh.write("{not json")
    before = object_names(doc)
    count = len(App.listDocuments())
    checks["bad_file_result"] = commands.COMMANDS["RL_OpenMechanism"].Activated(bad)
    checks["bad_file_message"] = bool(messages) and messages[-1][0] == "error"
    checks["bad_file_nothing_created"] = (object_names(doc) == before
                                          and len(App.listDocuments()) == count)
    # the 3D view with the mechanism
    motion.Angle = 60.0
    doc.recompute()
    view_shot("mechanism_3d.png", doc, zoom=0.6)
    motion.Angle = 0.0
    doc.recompute()


def polynomial_panel(checks):
    commands = state["commands"]
    cmd = commands.COMMANDS["RL_NewFromPolynomial"]
    doc = new_document("PolyDoc")
    before = snapshot(doc)
    undo = doc.UndoCount
    bad = list(BENNETT)
    bad[5] = "-7812 - 14586*t - 1333*t^2"  # off the Study quadric
    panel = cmd.Activated(polynomials=bad)
    checks["dialog_open"] = bool(Gui.Control.activeDialog())
    checks["is_active_while_open"] = active_states()
    checks["bad_status"] = panel.status.text()
    n_msgs = len(messages)
    checks["bad_accept"] = panel.accept()
    checks["bad_accept_message"] = len(messages) > n_msgs and "Study quadric" in messages[-1][2]
    checks["bad_kept_text"] = panel.polynomials()[5] == bad[5]
    checks["bad_still_open"] = bool(Gui.Control.activeDialog())
    panel.set_polynomials(["1 + t^^2"] + BENNETT[1:])
    checks["syntax_status"] = panel.status.text()
    panel.set_polynomials(BENNETT)
    checks["good_status"] = panel.status.text()
    checks["good_ok"] = panel.check.ok and panel.check.mechanism.num_joints == 4
    window_shot("polynomial_panel.png")
    checks["reject"] = panel.reject()
    checks["closed_after_reject"] = not Gui.Control.activeDialog()
    checks["cancel_unchanged"] = diff(before, snapshot(doc))
    checks["cancel_undo_steps"] = doc.UndoCount - undo
    # the table route, then OK; the empty panel shows a hint, not an error
    panel = cmd.Activated()
    checks["empty_status"] = [panel.status.text(), panel.status.kind]
    n_msgs = len(messages)
    checks["empty_accept"] = panel.accept()
    checks["empty_accept_message"] = messages[n_msgs:]
    checks["empty_still_open"] = not panel.closed
    table = "\n".join(line for line in (
        "0 0 0", "4440 39870 22134", "16428 9927 -42966", "-37296 -73843 -115878",
        "0 0 0", "-1332 -14586 -7812", "-2664 -1473 6510", "-1332 -1881 -3906"))
    checks["table_filled"] = panel.fill_from_table(table)
    checks["table_ok"] = bool(panel.update_check().ok)
    n_msgs = len(messages)
    checks["bad_table"] = panel.fill_from_table("1 2 3\n4 5")
    checks["bad_table_message"] = len(messages) > n_msgs
    checks["bad_table_kept_fields"] = bool(panel.check.ok)
    checks["accept"] = panel.accept()
    checks["closed_after_accept"] = not Gui.Control.activeDialog()
    motion = panel.result
    checks["built_links"] = len(motion.LinkNames)
    checks["built_in_document"] = motion.Document is doc
    checks["accept_undo_steps"] = doc.UndoCount - undo
    doc.undo()
    checks["undo_removes_all"] = object_names(doc) == []


def poses_panel(checks):
    commands = state["commands"]
    cmd = commands.COMMANDS["RL_NewFromPoses"]
    from kinematics import DualQuaternion
    doc = new_document("PosesDoc")
    markers = []
    for k, pose in enumerate(POSES):
        dq = DualQuaternion([float(x) for x in pose]).normalized()
        w, x, y, z = (float(c) for c in dq.primal)
        v = dq.translation() * 100.0
        obj = doc.addObject("Part::Box", f"Pose{k}")
        obj.Length = obj.Width = obj.Height = 10
        obj.Placement = App.Placement(App.Vector(*v), App.Rotation(x, y, z, w))
        markers.append(obj)
    doc.recompute()
    Gui.Selection.clearSelection()
    for obj in markers:
        Gui.Selection.addSelection(obj)
    before = snapshot(doc)
    undo = doc.UndoCount
    panel = cmd.Activated()
    checks["from_selection_ok"] = bool(panel.mechanism is not None)
    checks["families"] = len(panel.families)
    checks["status"] = panel.status.text()
    checks["preview_shown"] = panel.preview.is_shown()
    # the interpolated motion passes through the selected Placements (mm)
    unit = panel.scale.value()
    errors = []
    for obj, t in zip(markers[1:], panel.families[panel.family.currentIndex()].parameters):
        pose = panel.curve.evaluate(float(t))
        origin = pose.translation() * unit
        errors.append(float(max(abs(origin[0] - obj.Placement.Base.x),
                                abs(origin[1] - obj.Placement.Base.y),
                                abs(origin[2] - obj.Placement.Base.z))))
        r = pose.rotation_matrix()
        m = obj.Placement.Rotation.toMatrix()
        errors.append(float(max(abs(r[i][j] - m.A[4 * i + j]) for i in range(3)
                                for j in range(3))))
    checks["through_placements_max_error"] = max(errors)
    checks["other_family"] = panel.set_solution(1, 0.0)
    t_bad = float(panel.families[0].parameters[1])
    checks["lam_equal_parameter"] = panel.set_solution(0, t_bad)
    checks["lam_equal_parameter_status"] = panel.status.text()
    checks["lam_equal_parameter_preview"] = panel.preview.is_shown()
    checks["back_to_default"] = panel.set_solution(0, 0.0)
    Gui.Selection.clearSelection()
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    window_shot("poses_panel.png")
    checks["reject"] = panel.reject()
    checks["preview_removed"] = not panel.preview.is_shown()
    checks["cancel_unchanged"] = diff(before, snapshot(doc))
    checks["cancel_undo_steps"] = doc.UndoCount - undo
    # the empty panel: a hint, not an error; the poses numbered from 1 in every message
    panel = cmd.Activated()
    checks["empty_status"] = [panel.status.text(), panel.status.kind]
    checks["empty_preview"] = panel.preview.is_shown()
    good = [", ".join(str(c) for c in p) for p in POSES]
    numbering = {}
    for name, lines in (("zero_primal", [good[0], "0, 0, 0, 0, 1, 0, 0, 0", good[2]]),
                        ("short_line", [good[0], good[1], "1, 2, 3, 4"]),
                        ("same_pose", [good[0], good[1], good[1]]),
                        ("blank_lines", [good[0], "", good[1], "1, 2, 3, 4"])):
        panel.set_poses_text("\n".join(lines))
        numbering[name] = [panel.status.text(), panel.status.kind]
    checks["numbering"] = numbering
    panel.set_poses_text("\n".join(good))
    checks["family_texts"] = [panel.family.itemText(k) for k in range(panel.family.count())]
    # poses rounded to 10 digits in a rational frame: off the quadric by rounding only;
    # the panel offers the projection with the number, and the motion follows after it
    from fractions import Fraction
    from kinematics import DualQuaternion
    from kinematics.dual_quaternion import quaternion_multiply
    primal = np.array([Fraction(x) for x in (1, 3, -2, 1)], dtype=object)
    shift = np.array([Fraction(0), Fraction(-9, 2), Fraction(1), Fraction(11, 3)], dtype=object)
    frame = DualQuaternion(np.concatenate([primal, -quaternion_multiply(shift, primal) / 2]))
    rounded = [", ".join(f"{float(x):.10g}" for x in
                         (frame.inverse() * DualQuaternion(p) * frame).normalized().array())
               for p in POSES]
    panel.set_poses_text("\n".join(rounded))
    checks["rounded_poses"] = [panel.mechanism is None, not panel.project_button.isHidden(),
                               panel.project_button.text(), panel.status.text()]
    checks["projected"] = [panel.project_poses(), panel.mechanism is not None,
                           not panel.project_button.isHidden(), panel.status.text()]
    panel.set_poses_text("\n".join(good[:2]))       # two poses: the rule's Bennett, said
    checks["two_poses"] = [panel.mechanism is not None and panel.mechanism.num_joints,
                           panel.status.text(), panel.preview.is_shown()]
    panel.reject()
    # typed poses (the paper's Eq. 4), bad input first
    panel = cmd.Activated(poses_text="1, 0, 0, 0\n0 0 0 1 1 0 1 0\n1 2 0 0 -2 1 0 0")
    n_msgs = len(messages)
    checks["bad_accept"] = panel.accept()
    checks["bad_message"] = len(messages) > n_msgs and "8 Study parameters" in messages[-1][2]
    checks["bad_message_text"] = messages[-1][2] if len(messages) > n_msgs else ""
    checks["bad_kept_text"] = panel.text.toPlainText().startswith("1, 0, 0, 0")
    panel.set_poses_text("\n".join(", ".join(str(c) for c in p) for p in POSES))
    checks["typed_ok"] = bool(panel.mechanism is not None)
    checks["accept"] = panel.accept()
    checks["preview_removed_after_accept"] = not panel.preview.is_shown()
    motion = panel.result
    checks["built_links"] = len(motion.LinkNames)
    checks["accept_undo_steps"] = doc.UndoCount - undo
    state["six_r_doc"] = doc


class _PaintCounter(QtCore.QObject):
    """Counts the paint events of a widget (the 3D view's frames)."""

    def __init__(self):
        super().__init__()
        self.times = []

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        if event.type() == QtCore.QEvent.Paint:
            self.times.append(time.perf_counter())
        return False


def measure_display_rate(panel, motion, seconds=1.6):
    """Play for `seconds`, sampling the angle at every pass of the event loop and counting
    the 3D view's paint events; then the panel's status, and the frames the session saw
    in the last second."""
    counter = _PaintCounter()
    viewport = None
    try:
        viewport = Gui.ActiveDocument.ActiveView.graphicsView().viewport()
        viewport.installEventFilter(counter)
    except Exception:  # noqa: BLE001 - no paint count (recorded as None)
        viewport = None
    samples = []
    panel.play()
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        QtGui.QApplication.processEvents()
        samples.append((time.perf_counter(), float(motion.Angle)))
        time.sleep(0.002)
    now = time.perf_counter()  # one instant for the status and the rate it must show
    panel.show_rate(now)
    text, rate = panel.status.text(), panel.display_rate(now)
    panel.pause()
    if viewport is not None:
        viewport.removeEventFilter(counter)
    moves = sum(1 for (_, a0), (t1, a1) in zip(samples, samples[1:])
                if a1 != a0 and t1 >= now - 1.0)
    return {"status": text, "kind": panel.status.kind, "panel_rate": rate,
            "moves_last_second": moves,
            "paints_last_second": sum(1 for t in counter.times if t >= now - 1.0)
            if viewport is not None else None,
            "timer_rate": 1000 // panel.FRAME_MS}


def animate_panel(checks):
    commands = state["commands"]
    cmd = commands.COMMANDS["RL_Animate"]
    doc = state["doc"]
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    motion = doc.getObject("Motion")
    motion.Angle = 10.0
    doc.recompute()
    before = snapshot(doc)
    undo = doc.UndoCount
    panel = cmd.Activated()
    checks["dialog_open"] = bool(Gui.Control.activeDialog())
    checks["initial_status"] = [panel.status.text(), panel.status.kind]
    # Return / Enter in the Angle and Speed boxes take the value; the panel stays open
    checks["enter_default_buttons"] = type_and_press_enter(panel, panel.angle, "75")
    checks["enter_angle"] = [float(motion.Angle), not panel.closed,
                             task_panels_active() is panel]
    type_and_press_enter(panel, panel.speed, "120")
    checks["enter_speed"] = [panel.speed.value(), not panel.closed,
                             bool(Gui.Control.activeDialog())]
    # "Go to the selected object's Placement": nothing selected, then the tool frame's
    # pose at 200 deg (as a selected object's Placement would give it)
    from freecad_rl.mechanism_document import pose_placement
    Gui.Selection.clearSelection()
    checks["go_to_nothing"] = [panel.go_to_selection(), panel.status.text()]
    mechanism = motion.Proxy.mechanism(motion)
    goal = pose_placement(mechanism.tool_pose(mechanism.t_from_angle(3.4906585039886591)),
                          float(motion.Scale))   # 200 deg
    found = panel.go_to_selection(goal)
    checks["go_to_selection"] = [found is not None and float(found.distance),
                                 float(motion.Angle), panel.status.text()]
    panel.set_angle(90.0)
    checks["slider_moves"] = float(motion.Angle) == 90.0 and panel.slider.value() == 900
    panel.slider.setValue(1200)  # as if the user dragged it
    checks["slider_drag"] = float(motion.Angle)
    panel.speed.setValue(180.0)
    angles = [float(motion.Angle)]
    panel.play()
    checks["playing"] = panel.is_playing()
    for _ in range(6):
        process_events(0.1)
        angles.append(float(motion.Angle))
    panel.pause()
    checks["angles_while_playing"] = angles
    checks["display_rate"] = measure_display_rate(panel, motion)
    checks["angle_changes"] = len(set(angles)) >= 4
    checks["paused"] = not panel.is_playing()
    panel.loop.setChecked(False)
    panel.set_angle(350.0)
    panel.tick(0.5)
    checks["no_loop_stops_at_360"] = float(motion.Angle) == 360.0 and not panel.is_playing()
    panel.loop.setChecked(True)
    panel.set_angle(350.0)
    panel.tick(0.5)
    checks["loop_wraps"] = round(float(motion.Angle), 6)
    times = panel.frame_times
    results["timings"]["bennett_frame_ms"] = round(1e3 * sum(times) / len(times), 2)
    window_shot("animate_panel.png")
    checks["reject"] = panel.reject()
    checks["cancel_restores_angle"] = float(motion.Angle)
    checks["cancel_unchanged"] = diff(before, snapshot(doc))
    checks["cancel_undo_steps"] = doc.UndoCount - undo
    panel = cmd.Activated()
    panel.set_angle(45.0)
    panel.set_angle(50.0)
    checks["accept"] = panel.accept()
    checks["accept_keeps_angle"] = float(motion.Angle)
    checks["accept_undo_steps"] = doc.UndoCount - undo
    doc.undo()
    doc.recompute()
    checks["undo_restores_angle"] = float(motion.Angle)
    # frame cost of the 6R
    six = state.get("six_r_doc")
    if six is not None:
        App.setActiveDocument(six.Name)
        Gui.ActiveDocument = Gui.getDocument(six.Name)
        panel = cmd.Activated()
        for k in range(30):
            panel.tick(1.0 / 30)
            QtGui.QApplication.processEvents()
        times = panel.frame_times
        results["timings"]["six_r_frame_ms"] = round(1e3 * sum(times) / len(times), 2)
        panel.reject()
        App.setActiveDocument(doc.Name)
        Gui.ActiveDocument = Gui.getDocument(doc.Name)


def collision_panel(checks):
    commands = state["commands"]
    cmd = commands.COMMANDS["RL_CollisionCheck"]
    doc = state["doc"]
    motion = doc.getObject("Motion")
    before = snapshot(doc)
    undo = doc.UndoCount
    panel = cmd.Activated()
    records = panel.run_check()
    checks["records"] = len(records)
    checks["list_items"] = panel.list.count()
    checks["summary"] = panel.status.text()
    checks["first_item"] = panel.list.item(0).text() if records else ""
    panel.show_record(0)
    checks["angle_moved"] = abs(float(motion.Angle) - records[0]["angle"]) < 1e-6
    selected = sorted(o.Name for o in Gui.Selection.getSelection("", 1))
    checks["selected"] = selected
    checks["expected_selection"] = sorted(motion.LinkNames[i] for i in records[0]["links"])
    panel.list.setCurrentRow(1)  # as if the user clicked the second entry
    checks["click_moves"] = abs(float(motion.Angle) - records[1]["angle"]) < 1e-6
    clearance_checks(checks, panel, doc)
    # the table of pairs grows into the task view's height (no empty space below it)
    process_events(0.3)
    row_height = max(panel.pairs.sizeHintForRow(0), 1)
    checks["pair_rows_in_sight"] = panel.pairs.viewport().height() // row_height
    view = task_view()
    checks["task_view_scrolls"] = view.verticalScrollBar().maximum() if view else None
    checks["panel_bottom_gap"] = (view.viewport().height()
                                  - panel.form.mapTo(view.viewport(), QtCore.QPoint(
                                      0, panel.form.height())).y()) if view else None
    checks["freecad_version"] = [int(x) for x in App.Version()[:2]]
    checks["fit_state"] = {"excess": panel.body._excess, "room": panel.body._room,
                           "max_height": panel.body.maximumHeight(),
                           "height": panel.body.height(),
                           "content_hint": view.widget().sizeHint().height() if view else None,
                           "viewport": view.viewport().height() if view else None}
    window_shot("collision_panel.png")
    checks["reject"] = panel.reject()
    checks["cancel_unchanged"] = diff(before, snapshot(doc))
    checks["cancel_undo_steps"] = doc.UndoCount - undo
    checks["selection_cleared"] = Gui.Selection.getSelection() == []
    panel = cmd.Activated()
    records = panel.run_check()
    panel.show_record(len(records) - 1)
    checks["accept"] = panel.accept()
    checks["accept_keeps_angle"] = abs(float(motion.Angle) - records[-1]["angle"]) < 1e-6
    checks["accept_undo_steps"] = doc.UndoCount - undo
    Gui.Selection.clearSelection()


def clearance_checks(checks, panel, doc, prefix=""):
    """The certified clearance part of an open Collision check panel: summary, one row
    per pair of parts, the plot (profile and margin), a click on a pair."""
    report = panel.clearance
    checks[prefix + "clearance_shown"] = report is not None
    checks[prefix + "clearance_status"] = panel.clearance_status.text()
    checks[prefix + "pair_rows"] = panel.pairs.topLevelItemCount()
    checks[prefix + "pairs"] = len(report.pairs)
    checks[prefix + "pair_parts"] = [list(p.parts) for p in report.pairs]
    checks[prefix + "lower_bound"] = report.lower_bound
    checks[prefix + "min_clearance"] = report.min_clearance
    checks[prefix + "collision_free"] = bool(report.collision_free)
    checks[prefix + "margin"] = panel.margin.value()
    rows = []
    for k in range(panel.pairs.topLevelItemCount()):
        item = panel.pairs.topLevelItem(k)
        rows.append([item.text(c) for c in range(4)])
    checks[prefix + "pair_texts"] = rows
    checks[prefix + "rows_match"] = all(
        row[0] == f"{p.parts[0]} \N{EN DASH} {p.parts[1]}"
        and row[1] == f"{p.min_clearance:.3f} mm" and row[2] == f"{p.angle:.1f}\N{DEGREE SIGN}"
        and (row[3] == "\N{EM DASH}") == (not p.intervals)
        for row, p in zip(rows, report.pairs))
    checks[prefix + "intervals_listed"] = [bool(p.intervals) for p in report.pairs]
    # the plot: minimum clearance over the cycle and the margin
    figure = panel.figure
    checks[prefix + "plot"] = figure is not None and panel.canvas is not None
    if figure is not None:
        process_events(0.1)
        ax = figure.axes[0]
        lines = {line.get_label(): line for line in ax.get_lines()}
        profile = lines.get("min clearance")
        margin_line = [line for label, line in lines.items() if label.startswith("margin")]
        checks[prefix + "plot_points"] = len(profile.get_xdata()) if profile is not None else 0
        checks[prefix + "plot_min"] = float(min(profile.get_ydata())) if profile is not None \
            else None
        checks[prefix + "plot_margin"] = [float(v) for v in margin_line[0].get_ydata()] \
            if margin_line else []
        checks[prefix + "canvas_visible"] = panel.canvas.isVisible() and \
            panel.canvas.width() > 200 and panel.canvas.height() > 150
        image = panel.canvas.grab().toImage()
        colors = {image.pixel(x, y) & 0xFFFFFF for y in range(0, image.height(), 3)
                  for x in range(0, image.width(), 3)}
        checks[prefix + "canvas_colors"] = len(colors)
    # choosing a pair moves to its angle and selects its two links
    row = 1 if len(report.pairs) > 1 else 0
    item = panel.pairs.topLevelItem(row)
    panel.pairs.setCurrentItem(item)  # as if the user clicked it
    motion = doc.getObject("Motion")
    checks[prefix + "pair_click_angle"] = abs(float(motion.Angle)
                                              - report.pairs[row].angle % 360.0) < 1e-6
    selected = sorted(o.Label for o in Gui.Selection.getSelection("", 1))
    checks[prefix + "pair_selected"] = selected
    checks[prefix + "pair_expected"] = sorted(report.pairs[row].parts)


def sheet_cells(doc):
    return snapshot(doc)[doc.getObjectsByLabel("Design")[0].Name]["cells"]


def type_and_press_enter(panel, widget, text):
    """Type `text` into a spin box or line edit of an open panel (all of it replaced) and
    press Return and Enter, as the user does, with the task dialog's OK / Close button the
    default one; returns how many default buttons there were."""
    process_events(0.05)
    defaults = make_default_button()
    widget.setFocus()
    widget.selectAll()  # of a spin box: the number, not its suffix
    if text:
        key_clicks(widget, text)
    for key in (QtCore.Qt.Key_Return, QtCore.Qt.Key_Enter):
        if not panel.closed:
            key_click(widget, key)
    process_events(0.1)
    if not panel.closed:
        for button in defaults:
            button.setDefault(False)
    return len(defaults)


def button_places(panel):
    """Where (global x, y of the top left corner) the panel's Run and Cancel buttons are."""
    return [[global_rect(b).x(), global_rect(b).y()]
            for b in (panel.run_button, panel.cancel_button)]


def collision_free_command(checks):
    """Make collision-free on the paper's Bennett (Eq. 2) at 200 mm per unit."""
    commands = state["commands"]
    from freecad_rl import clearance_doc, workflow
    cmd = commands.COMMANDS["RL_MakeCollisionFree"]
    doc = new_document("CollisionFreeDoc")
    workflow.make_mechanism_from_polynomials(BENNETT, doc, scale=200.0)
    motion = doc.getObject("Motion")
    checks["scale"] = float(motion.Scale)
    checks["active_with_mechanism"] = bool(cmd.IsActive())
    before = snapshot(doc)
    cells_before = sheet_cells(doc)
    data_before = motion.MechanismData
    undo = doc.UndoCount
    checks["initial_collision_free"] = bool(clearance_doc.clearance_report(doc, 1.0)
                                            .collision_free)
    panel = cmd.Activated()
    checks["opened"] = type(panel).__name__
    checks["dialog_open"] = bool(Gui.Control.activeDialog())
    checks["is_active_while_open"] = active_states()
    checks["initial_status"] = panel.status.text()
    checks["margin_default"] = panel.margin.value()
    # Enter in the margin box takes the value, the panel stays open -- even when the task
    # dialog's button is the default one (FreeCAD's task view then clicks it on Enter)
    checks["enter_default_buttons"] = type_and_press_enter(panel, panel.margin, "1.5")
    checks["enter_keeps_open"] = not panel.closed and bool(Gui.Control.activeDialog()) \
        and task_panels_active() is panel
    checks["enter_takes_value"] = panel.margin.value()
    checks["enter_undo_steps"] = doc.UndoCount - undo
    panel.margin.setValue(1.0)
    # Cancel during the search: stopped, the panel stays open, the document unchanged
    seen = {}

    def press_cancel():
        seen["running"] = panel.running
        seen["progress_calls"] = panel.progress_calls
        seen["buttons_running"] = button_places(panel)
        seen["reject"] = panel.reject()  # what the task dialog's Cancel/Close calls
    QtCore.QTimer.singleShot(400, press_cancel)
    checks["buttons_before_run"] = button_places(panel)
    t0 = time.perf_counter()
    checks["cancel_result"] = panel.run()
    results["timings"]["cancelled_search_s"] = round(time.perf_counter() - t0, 3)
    checks["cancel_seen"] = seen
    checks["cancel_status"] = panel.status.text()
    checks["cancel_still_open"] = not panel.closed and bool(Gui.Control.activeDialog())
    checks["cancel_not_running"] = not panel.running and panel.run_button.isEnabled()
    checks["cancel_cells_unchanged"] = sheet_cells(doc) == cells_before
    checks["cancel_unchanged"] = diff(before, snapshot(doc))
    checks["cancel_undo_steps"] = doc.UndoCount - undo
    # no design: the message only (no traceback), the panel stays, the document unchanged
    real = clearance_doc.make_collision_free

    def no_design(doc, margin=1.0, progress=None, motion=None):
        raise ValueError(f"no collision-free design with a {margin:g} mm margin (test)")
    clearance_doc.make_collision_free = no_design
    n_msgs = len(messages)
    try:
        checks["error_result"] = panel.run()
    finally:
        clearance_doc.make_collision_free = real
    checks["error_message"] = messages[n_msgs:]
    checks["error_status"] = panel.status.text()
    checks["error_still_open"] = not panel.closed
    checks["error_undo_steps"] = doc.UndoCount - undo
    # the search: certified collision-free, one undo step
    panel.progress_calls = 0
    t0 = time.perf_counter()
    result = panel.run()
    results["timings"]["collision_free_search_s"] = round(time.perf_counter() - t0, 3)
    checks["result"] = type(result).__name__
    checks["progress_calls"] = panel.progress_calls
    checks["progress_bar"] = [panel.progress.value(), panel.progress.maximum()]
    checks["status"] = panel.status.text()
    report = clearance_doc.clearance_report(doc, 1.0)  # independently of the panel
    checks["report_lower_bound"] = report.lower_bound
    checks["report_collision_free"] = bool(report.collision_free)
    checks["design_lower_bound"] = result.clearance.lower_bound if result is not None else None
    checks["panel_lower_bound"] = panel.report.lower_bound if panel.report else None
    checks["pair_rows"] = panel.pairs.topLevelItemCount()
    checks["pairs"] = len(report.pairs)
    checks["pair_texts"] = [[panel.pairs.topLevelItem(k).text(c) for c in range(4)]
                            for k in range(panel.pairs.topLevelItemCount())]
    checks["pair_rows_match"] = [
        [f"{p.parts[0]} \N{EN DASH} {p.parts[1]}", f"{p.min_clearance:.3f} mm",
         f"{p.angle:.1f}\N{DEGREE SIGN}"] for p in report.pairs] == \
        [row[:3] for row in checks["pair_texts"]]
    checks["undo_steps"] = doc.UndoCount - undo
    checks["undo_names"] = list(doc.UndoNames[:doc.UndoCount - undo])
    cells_after = sheet_cells(doc)
    checks["changed_cells"] = sorted(k for k in set(cells_before) | set(cells_after)
                                     if cells_before.get(k) != cells_after.get(k))
    checks["document_valid"] = all(o.isValid() for o in doc.Objects)
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    window_shot("collision_free_panel.png")
    checks["close"] = panel.reject()
    checks["closed"] = panel.closed and not Gui.Control.activeDialog()
    checks["close_keeps_design"] = sheet_cells(doc) == cells_after
    # the Collision check panel on the collision-free design
    check = commands.COMMANDS["RL_CollisionCheck"].Activated()
    check.run_check()
    clearance_checks(checks, check, doc, prefix="check_")
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    window_shot("clearance_panel.png")
    check.reject()
    checks["check_undo_steps"] = doc.UndoCount - undo
    # undo restores the previous Design cells and mechanism data
    doc.undo()
    doc.recompute()
    checks["undo_restores_cells"] = sheet_cells(doc) == cells_before
    checks["undo_restores_data"] = motion.MechanismData == data_before
    checks["undo_diff"] = diff(before, snapshot(doc))
    checks["after_undo_valid"] = all(o.isValid() for o in doc.Objects)
    App.closeDocument(doc.Name)
    App.setActiveDocument(state["doc"].Name)
    Gui.ActiveDocument = Gui.getDocument(state["doc"].Name)


def task_panels_active():
    from freecad_rl import task_panels
    return task_panels.active_panel()


def physical_model_panel(checks):
    commands = state["commands"]
    cmd = commands.COMMANDS["RL_EditPhysicalModel"]
    doc = state["doc"]
    motion = doc.getObject("Motion")
    link1 = doc.getObject(motion.LinkNames[1])
    sheet = doc.getObjectsByLabel("Design")[0]
    before = snapshot(doc)
    undo = doc.UndoCount
    data_before = motion.MechanismData
    panel = cmd.Activated()
    checks["rows"] = len(panel.values)
    checks["initial_status"] = panel.status.text()
    start = float(sheet.get("cp1_1").Value)
    bb_before = link1.Shape.BoundBox
    t0 = time.perf_counter()
    panel.set_value(1, 1, start + 6.0)
    results["timings"]["physical_update_s"] = round(time.perf_counter() - t0, 3)
    checks["cell_changed"] = round(float(sheet.get("cp1_1").Value) - start, 6)
    checks["link_changed"] = not link1.Shape.BoundBox.isInside(bb_before) or \
        link1.Shape.BoundBox != bb_before
    checks["status_after_change"] = panel.status.text()
    checks["status_ok_type"] = isinstance(panel.status_ok, bool)
    # drag a slider with the mouse: the physical model and its status follow while the
    # button is held; the cells and links (a rebuild of seconds, during which FreeCAD's
    # progress bar drops mouse input) only when it is let go, however long it rests
    slider = panel.sliders[2, 0]
    panel.body.ensureWidgetVisible(slider)
    process_events(0.1)
    cp0_2 = float(sheet.get("cp0_2").Value)
    centre = slider.rect().center()  # the handle: the slider is an offset, 0 in the middle
    mouse("press", slider, centre)
    process_events(0.1)
    pressed = slider.isSliderDown()
    cp_pressed = float(sheet.get("cp0_2").Value)
    mouse("move", slider, centre + QtCore.QPoint(12, 0))
    target = panel.slider_origins[2, 0] + slider.value() / panel.SLIDER_STEPS_PER_MM
    live = panel.mechanism.connection_points[2][0] * panel.scale
    status_live = bool(abs(live - target) < 1e-6)
    process_events(panel.REBUILD_MS / 1000 + 0.7)   # at rest, still held
    checks["drag"] = {
        "pressed": pressed, "still_down": slider.isSliderDown(), "status_live": status_live,
        "moved_by_mm": round(target - cp_pressed, 6),
        "cell_while_held": round(float(sheet.get("cp0_2").Value) - cp_pressed, 6)}
    mouse("release", slider, centre + QtCore.QPoint(12, 0))
    process_events(0.1)
    checks["drag"]["released_applied"] = abs(float(sheet.get("cp0_2").Value) - (
        panel.slider_origins[2, 0] + slider.value() / panel.SLIDER_STEPS_PER_MM)) < 1e-6
    checks["drag"]["status_after"] = panel.status.text()
    # a step of the slider (keyboard, wheel): the links follow after REBUILD_MS
    cp0_2 = float(sheet.get("cp0_2").Value)
    slider.setValue(slider.value() + 20)  # by 2 mm
    process_events(panel.REBUILD_MS / 1000 + 0.7)
    checks["slider_applied"] = round(float(sheet.get("cp0_2").Value) - cp0_2, 6)
    checks["slider_spin_follows"] = round(panel.spins[2, 0].value() - cp0_2, 6)
    window_shot("physical_panel.png")
    checks["reject"] = panel.reject()
    checks["cancel_unchanged"] = diff(before, snapshot(doc))
    checks["cancel_undo_steps"] = doc.UndoCount - undo
    checks["cancel_mechanism_data"] = motion.MechanismData == data_before
    # a value that breaks a link: status says so, OK refuses, Cancel repairs
    panel = cmd.Activated()
    # link 1's end on joint 1 where link 0's end is: a joint segment of length 0
    panel.set_value(1, 0, float(sheet.get("cp1_0").Value) - float(sheet.get("d_1").Value))
    checks["invalid_links"] = [label for label, _ in panel.invalid_links()]
    checks["invalid_status"] = panel.status.text()
    n_msgs = len(messages)
    checks["invalid_accept"] = panel.accept()
    checks["invalid_message"] = len(messages) > n_msgs
    checks["invalid_reject"] = panel.reject()
    checks["repaired"] = all(o.isValid() for o in doc.Objects)
    checks["invalid_cancel_unchanged"] = diff(before, snapshot(doc))
    # OK stores the connection points in the mechanism data
    panel = cmd.Activated()
    panel.set_value(1, 1, start + 4.0)
    checks["accept"] = panel.accept()
    data = json.loads(motion.MechanismData)
    cp = data["physical_model"]["connection_points"][1][1]
    checks["stored_cp_mm"] = round(cp * float(motion.Scale) - start, 6)
    checks["accept_undo_steps"] = doc.UndoCount - undo
    doc.undo()
    doc.recompute()
    checks["undo_restores"] = (motion.MechanismData == data_before
                               and abs(float(sheet.get("cp1_1").Value) - start) < 1e-9)


def export_command(checks):
    commands = state["commands"]
    doc = state["doc"]
    folder = os.path.join(OUT, "export")
    n_msgs = len(messages)
    paths = commands.COMMANDS["RL_Export"].Activated(folder, slicer=False)  # the files
    checks["files"] = sorted(os.path.basename(p) for p in paths)
    checks["all_exist"] = all(os.path.getsize(p) > 0 for p in paths)
    checks["reported"] = len(messages) > n_msgs and messages[-1][0] == "info"
    checks["report"] = messages[-1][2] if messages else ""
    checks["document_valid"] = all(o.isValid() for o in doc.Objects)


def _part_rows(panel):
    return [[panel.parts.topLevelItem(k).text(c) for c in range(6)]
            for k in range(panel.parts.topLevelItemCount())]


def _expected_part_rows(result):
    """The summary rows export_panel expects for a MechanismExport: size, PrusaSlicer's
    time, filament and support (the slicer is installed), plate."""
    job = result.job
    rows = []
    for k, part in enumerate(job.parts):
        x, y, z = part.size
        plate = job.plate_of(k)
        cut = part.slice
        rows.append([part.label, f"{x:.1f} \N{MULTIPLICATION SIGN} {y:.1f} "
                     f"\N{MULTIPLICATION SIGN} {z:.1f}",
                     f"{cut.print_time_s / 60:.0f} min", f"{cut.filament_g:.1f} g",
                     f"{cut.support_g:.1f} g", str(plate) if plate else "none (too large)"])
    return rows


def export_panel(checks):
    """The Export for printing panel on the paper's Bennett (Eq. 2) at 200 mm per unit:
    joint style and bed cells (one undo step each), Enter in a bed box, an export with plates,
    a folder that cannot be made, Cancel mid-way, screws with a small bed."""
    import csv
    import zipfile
    from freecad_rl import mechanism_document, printing, task_panels, workflow
    commands = state["commands"]
    cmd = commands.COMMANDS["RL_Export"]
    doc = new_document("ExportDoc")
    workflow.make_mechanism_from_polynomials(BENNETT, doc, scale=200.0)
    sheet = doc.getObjectsByLabel("Design")[0]
    pins = mechanism_document.joint_pins(doc)
    links = mechanism_document.mechanism_parts(doc)[1]
    cells_before = sheet_cells(doc)
    icon = pins[0].ViewObject.Proxy.getIcon()
    checks["pin_icon"] = [os.path.basename(icon), os.path.exists(icon),
                          not QtGui.QIcon(icon).pixmap(16, 16).isNull()]
    checks["active_with_mechanism"] = bool(cmd.IsActive())
    undo = doc.UndoCount
    n_msgs = len(messages)
    panel = cmd.Activated()
    checks["opened"] = type(panel).__name__
    checks["dialog_open"] = bool(Gui.Control.activeDialog())
    checks["is_active_while_open"] = active_states()
    checks["style_items"] = [panel.style.itemData(k) for k in range(panel.style.count())]
    checks["style_tooltips"] = [panel.style.itemData(k, QtCore.Qt.ToolTipRole) or ""
                                for k in range(panel.style.count())]
    checks["style_default"] = panel.style.currentData()
    checks["bed_default"] = list(panel.bed_values())
    checks["plates_default"] = panel.plates.isChecked()
    checks["formats"] = [panel.plate_format.itemText(k)
                         for k in range(panel.plate_format.count())]
    checks["folder_default"] = panel.folder.text()
    checks["document_label"] = [doc.Name, doc.Label]
    checks["folder_expected"] = os.path.join(os.path.expanduser("~"), f"{doc.Label}_print")
    checks["browse_button"] = panel.browse_button.text()
    # joint style M3, as if chosen in the box: the cell, the pins rebuilt as screws
    volumes = [p.Shape.Volume for p in pins]
    process_events(0.3)
    widgets = (panel.style, panel.bed_x, panel.bed_y, panel.bed_z, panel.folder,
               panel.run_button, panel.cancel_button)

    def where():
        return [list(global_rect(w).getRect()) for w in widgets]

    def layout_now():       # what may have moved them: for the failure message
        view = task_view()
        return {"form": list(global_rect(panel.form).getRect()),
                "status": list(global_rect(panel.status).getRect()),
                "body": list(global_rect(panel.body).getRect()),
                "body_scroll": panel.body.verticalScrollBar().value(),
                "task_view_scroll": view.verticalScrollBar().value() if view else None}
    before_m3, layout_before = where(), layout_now()
    panel.style.setCurrentIndex(panel.style.findData("M3"))
    process_events(0.3)
    checks["m3_geometry"] = [before_m3, where()]   # nothing moves when M3 is chosen
    checks["m3_layout"] = [layout_before, layout_now()]
    checks["m3_cell"] = sheet.get("joint_style")
    checks["m3_pin_styles"] = [p.JointStyle for p in pins]
    checks["m3_pins_valid"] = all(p.isValid() and not p.Shape.isNull() for p in pins)
    checks["m3_links_valid"] = all(o.isValid() for o in links)
    checks["m3_pins_rebuilt"] = all(abs(p.Shape.Volume - v) > 1.0
                                    for p, v in zip(pins, volumes))
    checks["m3_status"] = panel.status_text()
    checks["m3_invalid_parts"] = panel.invalid_parts()
    checks["m3_undo_steps"] = doc.UndoCount - undo
    checks["m3_undo_names"] = list(doc.UndoNames[:doc.UndoCount - undo])
    panel.style.setCurrentIndex(panel.style.findData("pin"))
    checks["pin_cell"] = sheet.get("joint_style")
    checks["pin_pins_valid"] = all(p.isValid() and not p.Shape.isNull() for p in pins)
    checks["pin_volumes_back"] = all(abs(p.Shape.Volume - v) < 1e-6
                                     for p, v in zip(pins, volumes))
    checks["pin_undo_steps"] = doc.UndoCount - undo
    # Enter in a bed box takes the value (one undo step) and does not close the panel
    checks["enter_default_buttons"] = type_and_press_enter(panel, panel.bed_x, "230")
    checks["enter_keeps_open"] = not panel.closed and bool(Gui.Control.activeDialog()) \
        and task_panels.active_panel() is panel
    checks["enter_takes_value"] = panel.bed_x.value()
    checks["enter_cell"] = sheet.getContents(sheet.getCellFromAlias("bed_x"))
    checks["enter_bed_size"] = list(printing.bed_size(doc))
    checks["enter_undo_steps"] = doc.UndoCount - undo
    checks["enter_undo_name"] = doc.UndoNames[0] if doc.UndoCount else ""
    panel.bed_x.setValue(220.0)
    checks["bed_back"] = list(printing.bed_size(doc))
    checks["bed_undo_steps"] = doc.UndoCount - undo
    undo_settings = doc.UndoCount
    # export with plates (3MF)
    folder = os.path.join(OUT, "export_panel")
    panel.folder.setText(folder)
    panel.plates.setChecked(True)
    panel.plate_format.setCurrentIndex(panel.plate_format.findData("3mf"))
    values, shown = [], []

    def progress_changed(value):  # what the user sees of the bar while the export runs
        values.append(value)
        if 0 < value < panel.PROGRESS_STEPS:
            image = panel.progress.grab().toImage()
            shown.append([value, in_sight(panel.progress), panel.step_label.text(),
                          len({image.pixel(x, image.height() // 2) & 0xFFFFFF
                               for x in range(image.width())})])
    panel.progress.valueChanged.connect(progress_changed)
    t0 = time.perf_counter()
    result = panel.run()
    results["timings"]["export_panel_s"] = round(time.perf_counter() - t0, 3)
    panel.progress.valueChanged.disconnect(progress_changed)
    checks["progress_shown"] = shown
    checks["result"] = type(result).__name__
    checks["paths"] = sorted(os.path.basename(p) for p in result.paths) if result else []
    checks["files"] = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
    checks["all_nonempty"] = bool(result) and all(os.path.getsize(p) > 0 for p in result.paths)
    checks["plate_is_3mf"] = zipfile.is_zipfile(os.path.join(folder, "plate_1.3mf")) \
        if os.path.exists(os.path.join(folder, "plate_1.3mf")) else False
    with open(os.path.join(folder, "parts.csv"), encoding="utf-8") as fh:
        checks["parts_csv"] = [row[:4] for row in csv.reader(fh)]
    with open(os.path.join(folder, "design.csv"), encoding="utf-8") as fh:
        design = {row[0]: row[1] for row in csv.reader(fh) if len(row) >= 2}
    checks["design_joint_style"] = design.get("joint_style")
    checks["design_bed_x"] = design.get("bed_x")
    checks["progress_calls"] = panel.progress_calls
    checks["progress_bar"] = [panel.progress.value(), panel.progress.maximum()]
    checks["progress_values"] = values
    checks["step_label"] = panel.step_label.text()
    checks["status"] = panel.status_text()
    checks["warnings"] = list(result.warnings) if result else None
    checks["plates"] = len(result.job.plates) if result else None
    checks["part_rows"] = _part_rows(panel)
    checks["part_rows_expected"] = _expected_part_rows(result) if result else None
    checks["hardware_lines"] = panel.hardware_lines()
    checks["hardware_visible"] = panel.hardware.isVisible()
    checks["export_undo_steps"] = doc.UndoCount - undo_settings
    checks["document_valid"] = all(o.isValid() for o in doc.Objects)
    checks["still_open"] = not panel.closed and bool(Gui.Control.activeDialog())
    checks["messages"] = messages[n_msgs:]
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    window_shot("export_panel.png")
    # a folder that cannot be made: said in the status, no traceback, the panel stays
    blocker = os.path.join(OUT, "not_a_folder")
    with open(blocker, "w") as fh:
        fh.write("a file")
    panel.folder.setText(os.path.join(blocker, "print"))
    checks["error_result"] = panel.run()
    checks["error_status"] = panel.status_text()
    checks["error_still_open"] = not panel.closed and not panel.running
    checks["error_messages"] = messages[n_msgs:]
    # Cancel mid-way (the third progress call presses the Cancel button)
    folder = os.path.join(OUT, "export_cancel")
    panel.folder.setText(folder)
    seen = {}
    timer = QtCore.QTimer()
    timer.setInterval(0)

    def press_cancel():
        if panel.progress_calls >= 3 and not seen:
            seen["running"] = panel.running
            seen["progress_calls"] = panel.progress_calls
            seen["progress"] = panel.progress.value()
            seen["cancel_enabled"] = panel.cancel_button.isEnabled()
            seen["export_enabled"] = panel.run_button.isEnabled()
            panel.cancel_button.click()
            seen["reject"] = panel.reject()  # the task dialog's Close: cancels, stays open
            timer.stop()
    timer.timeout.connect(press_cancel)
    timer.start()
    try:
        checks["cancel_result"] = panel.run()
    finally:
        timer.stop()
    checks["cancel_seen"] = seen
    checks["cancel_progress_calls"] = panel.progress_calls
    checks["cancel_status"] = panel.status_text()
    checks["cancel_step_label"] = panel.step_label.text()
    checks["cancel_still_open"] = not panel.closed and bool(Gui.Control.activeDialog())
    checks["cancel_not_running"] = not panel.running and panel.run_button.isEnabled() \
        and not panel.cancel_button.isEnabled()
    checks["cancel_files"] = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
    checks["cancel_messages"] = messages[n_msgs:]
    checks["cancel_undo_steps"] = doc.UndoCount - undo_settings
    # screws and a narrow bed: the hardware list, parts that do not fit, plates as STL
    panel.set_joint_style("M4")
    # a bed as deep as halfway between the narrowest and the widest part: some fit, some not
    widths = sorted(min(p.size[:2]) for p in printing.prepare_print(doc).parts)
    checks["screws_bed_y"] = round((widths[0] + widths[-1]) / 2, 1)
    checks["screws_widths"] = widths
    panel.bed_y.setValue(checks["screws_bed_y"])
    panel.plate_format.setCurrentIndex(panel.plate_format.findData("stl"))
    folder = os.path.join(OUT, "export_screws")
    panel.folder.setText(folder)
    result = panel.run()
    checks["screws_result"] = type(result).__name__
    checks["screws_files"] = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
    checks["screws_warnings"] = list(result.warnings) if result else None
    checks["screws_status"] = panel.status_text()
    checks["screws_status_colored"] = task_panels.WARNING_COLOR in panel.status.text()
    checks["screws_part_rows"] = _part_rows(panel)
    checks["screws_part_rows_expected"] = _expected_part_rows(result) if result else None
    checks["screws_hardware"] = [list(h) for h in result.job.hardware] if result else None
    checks["screws_hardware_lines"] = panel.hardware_lines()
    checks["screws_hardware_visible"] = panel.hardware.isVisible()
    window_shot("export_panel_screws.png")
    checks["screws_undo_steps"] = doc.UndoCount - undo
    checks["undo_names"] = list(doc.UndoNames[:doc.UndoCount - undo])
    # close; undoing every step puts the cells back
    checks["close"] = panel.reject()
    checks["closed"] = panel.closed and not Gui.Control.activeDialog()
    for _ in range(doc.UndoCount - undo):
        doc.undo()
    doc.recompute()
    checks["undo_restores_cells"] = sheet_cells(doc) == cells_before
    checks["after_undo_valid"] = all(o.isValid() for o in doc.Objects)
    checks["after_undo_pin_styles"] = [p.JointStyle for p in pins]
    App.closeDocument(doc.Name)
    App.setActiveDocument(state["doc"].Name)
    Gui.ActiveDocument = Gui.getDocument(state["doc"].Name)


def run_command(checks):
    """The commands as FreeCAD invokes them (toolbar, menu): Gui.runCommand, no arguments."""
    from freecad_rl import task_panels
    doc = state["doc"]
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    motion = doc.getObject("Motion")
    undo = doc.UndoCount
    start = float(motion.Angle)
    Gui.runCommand("RL_Animate", 0)
    process_events(0.05)
    panel = task_panels.active_panel()
    checks["animate_opened"] = type(panel).__name__
    panel.set_angle(start + 30.0)
    panel.play()
    process_events(0.3)
    panel.pause()
    checks["animate_moved"] = float(motion.Angle) != start
    checks["animate_accept"] = panel.accept()
    checks["animate_undo_steps"] = doc.UndoCount - undo
    checks["no_active_panel"] = task_panels.active_panel() is None
    other = new_document("RunCommandDoc")
    Gui.runCommand("RL_NewFromPolynomial", 0)
    process_events(0.05)
    panel = task_panels.active_panel()
    checks["polynomial_opened"] = type(panel).__name__
    panel.set_polynomials(BENNETT)
    checks["polynomial_accept"] = panel.accept()
    checks["polynomial_undo_steps"] = other.UndoCount
    for name in ("RL_CollisionCheck", "RL_MakeCollisionFree", "RL_EditPhysicalModel",
                 "RL_NewFromPoses", "RL_Export"):
        Gui.runCommand(name, 0)
        process_events(0.05)
        panel = task_panels.active_panel()
        checks[f"{name}_opened"] = type(panel).__name__
        panel.reject()
    checks["other_undo_steps_after_cancels"] = other.UndoCount
    App.closeDocument(other.Name)
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)


def two_mechanisms(checks):
    """Two different mechanisms in one document (the Bennett and the 6R): the commands act
    on the selected one (any of its objects), or say in a message box that one must be
    chosen; a folder that cannot be written is a message box naming it, no traceback."""
    import sys
    sys.path.insert(0, os.path.dirname(os.environ["RL_GUI_EXAMPLES"]))
    import freecad_rl
    from paper import SIX_R_DEMO_SCALE, six_r_mechanism
    commands = state["commands"]
    doc = new_document("GuiTwo")
    try:
        first = freecad_rl.open_mechanism_file(MECHANISM_FILE, doc)
        second = freecad_rl.make_mechanism(six_r_mechanism(), doc, scale=SIX_R_DEMO_SCALE)
        Gui.Selection.clearSelection()
        n = len(messages)
        folder = os.path.join(OUT, "two")
        checks["unselected_export"] = commands.COMMANDS["RL_Export"].Activated(folder)
        checks["unselected_message"] = messages[n:]
        checks["unselected_save_active"] = bool(commands.COMMANDS["RL_SaveMechanism"]
                                                .IsActive())
        Gui.Selection.addSelection(doc.Name, second.LinkNames[2])
        paths = commands.COMMANDS["RL_Export"].Activated(folder, slicer=False)
        checks["selected_stl"] = sorted(os.path.basename(p) for p in paths
                                        if p.endswith(".stl"))
        checks["second_parts"] = sorted(f"{p.label}.stl"
                                        for p in freecad_rl.prepare_print(doc, motion=second).parts)
        panel = commands.COMMANDS["RL_Animate"].Activated()
        checks["animate_motion"] = [panel.motion.Name, second.Name]
        panel.reject()
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(doc.Name, first.Sheet.Name)
        saved = os.path.join(OUT, "first.json")
        commands.COMMANDS["RL_SaveMechanism"].Activated(saved)
        from kinematics import RationalMechanism
        checks["saved_joints"] = RationalMechanism.from_saved_file(saved).num_joints
        blocker = os.path.join(OUT, "a file")
        with open(blocker, "w") as fh:
            fh.write("not a folder")
        n = len(messages)
        checks["blocked_export"] = commands.COMMANDS["RL_Export"].Activated(
            os.path.join(blocker, "sub"))
        checks["blocked_message"] = messages[n:]
        Gui.Selection.clearSelection()
    finally:
        App.closeDocument(doc.Name)
        App.setActiveDocument(state["doc"].Name)
        Gui.ActiveDocument = Gui.getDocument(state["doc"].Name)


def panels_in_a_small_window(checks):
    """Every panel at 1366 x 768 with the Report view open: its status and the task dialog's
    OK / Close in sight; Return / Enter in each of its spin boxes and line edits keeps it
    open; its "?" opens the help at its section."""
    commands = state["commands"]
    doc = state["doc"]
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    Gui.Selection.clearSelection()
    panels = {}
    with small_window_with_help_stub(checks) as stub:
        for name in ("RL_NewFromPolynomial", "RL_NewFromPoses", "RL_Animate",
                     "RL_CollisionCheck", "RL_MakeCollisionFree", "RL_EditPhysicalModel",
                     "RL_Export"):
            panel = commands.COMMANDS[name].Activated()
            process_events(0.5)
            ok = dialog_button("OK", "Close")
            view = task_view()
            row = {"panel": type(panel).__name__,
                   "status_in_sight": eventually(lambda: in_sight(panel.status)),
                   "ok_in_sight": ok is not None and eventually(lambda: in_sight(ok)),
                   "ok_default_by_freecad": ok is not None and ok.isDefault(),
                   "task_view_scrolls": view.verticalScrollBar().maximum() if view else None,
                   "status_kind": panel.status.kind}
            boxes = panel.form.findChildren(QtGui.QAbstractSpinBox) + [
                e for e in panel.form.findChildren(QtGui.QLineEdit)
                if not isinstance(e.parentWidget(), QtGui.QAbstractSpinBox)]
            kept = []
            for box in boxes:
                if box.isEnabled() and not panel.closed:
                    type_and_press_enter(panel, box, "")
                    kept.append(not panel.closed and task_panels_active() is panel)
            row["enter_boxes"] = len(kept)
            row["enter_kept_open"] = all(kept) and not panel.closed
            n = len(stub.sections)
            button = panel.help_button
            row["help_in_sight"] = eventually(lambda: in_sight(button))
            mouse_click(button)
            eventually(lambda: len(stub.sections) > n, 2.0)
            row["help_sections"] = stub.sections[n:]
            if name == "RL_Animate":  # the control: Enter on the task view presses OK
                make_default_button()
                key_click(task_view(), QtCore.Qt.Key_Return)
                process_events(0.1)
                checks["control_enter_on_task_view_closes"] = panel.closed
            if not panel.closed:
                panel.reject()
            process_events(0.1)
            panels[name] = row
    checks["panels"] = panels


def final_states(checks):
    checks["with_mechanism"] = active_states()
    panel = state["commands"].COMMANDS["RL_Animate"].Activated()
    checks["while_panel_open"] = active_states()
    panel.reject()
    checks["document_errors"] = [o.Label for o in state["doc"].Objects if not o.isValid()]


def dynamics_panel(checks):
    """Issue 23: the Dynamics study panel on the session's Bennett: the study computed on
    opening, the headline numbers and the plot, the CSV and the plot written, the Exudyn
    check, a second driving joint, and the document unchanged."""
    commands = state["commands"]
    doc = state["doc"]
    before = snapshot(doc)
    undo = doc.UndoCount
    panel = commands.COMMANDS["RL_DynamicsStudy"].Activated()
    checks["opened"] = type(panel).__name__
    eventually(lambda: panel.study is not None, 60)
    study = panel.study
    checks["headline"] = panel.result.text()
    checks["peak_torque"] = study.peak_torque_Nmm
    checks["torque_samples"] = len(study.torque_Nmm)
    checks["axes"] = len(panel.figure.axes) if panel.figure is not None else 0
    checks["plotted_points"] = len(panel.figure.axes[0].lines[0].get_xdata()) \
        if panel.figure is not None else 0
    csv_path = panel.export_csv(os.path.join(OUT, "dynamics.csv"))
    png_path = panel.save_plot(os.path.join(OUT, "dynamics.png"))
    with open(csv_path, encoding="utf-8") as fh:
        checks["csv_first_line"] = fh.readline().strip()
    checks["png_bytes"] = os.path.getsize(png_path)
    panel.payload.setValue(50.0)
    panel.driving_joint.setCurrentIndex(2)
    second = panel.compute()
    checks["second_joint"] = second.driving_joint
    checks["payload_raises_peak"] = second.peak_torque_Nmm > 0
    panel.driving_joint.setCurrentIndex(0)
    panel.payload.setValue(0.0)
    simulated = panel.run()
    checks["simulation_error_deg"] = simulated.simulation.max_angle_error_deg
    checks["simulation_progress_calls"] = panel.progress_calls
    checks["headline_after_simulation"] = panel.result.text()
    window_shot("dynamics_panel.png")
    checks["reject"] = panel.reject()
    checks["unchanged"] = diff(before, snapshot(doc))
    checks["undo_steps"] = doc.UndoCount - undo


STEPS = [activate, inactive_without_document, open_and_save, polynomial_panel, poses_panel,
         animate_panel, collision_panel, collision_free_command, physical_model_panel,
         dynamics_panel, export_command, export_panel, run_command, two_mechanisms,
         panels_in_a_small_window, final_states]


start(STEPS)
