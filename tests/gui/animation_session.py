# SPDX-License-Identifier: GPL-3.0-or-later
"""Run inside FreeCAD's GUI under Xvfb by test_animation_export.py (see session_support.py).

Environment: RL_GUI_OUT (results.json and the files written), RL_GUI_MECHANISM (the
Bennett mechanism file).  Exports the Bennett's animation as GIF and MP4 by the macro API
and by the Export animation panel, cancels exports, feeds bad arguments and a stale
document, runs the Tool path as BSpline and Tool frames as placements commands and the
Animate panel's joint-angle plot.  The files' content is checked by the test (Pillow,
ffprobe); this session records what only the GUI knows (angles, undo, camera, times).
"""

import os
import sys
import time

sys.path.insert(0, os.environ["RL_GUI_TESTS"])

import FreeCAD as App  # noqa: E402
import FreeCADGui as Gui  # noqa: E402
from PySide import QtCore, QtGui  # noqa: E402

from session_support import (OUT, menu_and_toolbar_checks, new_document,  # noqa: E402
                             process_events, record_message_boxes, results, start,
                             window_shot)

MECHANISM_FILE = os.environ["RL_GUI_MECHANISM"]
OUR_COMMANDS = ("RL_ExportAnimation", "RL_ToolPathCurve", "RL_PoseFrames")
messages = results["messages"]
state = {}


def out(name):
    return os.path.join(OUT, name)


def folder_listing(folder):
    return sorted(os.listdir(folder))


def picture_method():
    from freecad_rl import animation
    return App.ParamGet(animation.PICTURE_PARAMETERS).GetString(
        animation.PICTURE_METHOD[0], "<unset>")


def camera(view):
    """The 3D view's camera without its clipping planes (every render adjusts those)."""
    return [line for line in view.getCamera().splitlines()
            if not line.strip().startswith(("nearDistance", "farDistance"))]


def document_state(doc, motion):
    """What an export must leave as it was."""
    view = Gui.getDocument(doc.Name).ActiveView
    return {"angle": float(motion.Angle), "undo": doc.UndoCount, "redo": doc.RedoCount,
            "camera": camera(view), "picture_method": picture_method(),
            "placements": [str(doc.getObject(name).Placement) for name in motion.LinkNames]}


def unchanged(before, doc, motion, checks):
    """Which parts of document_state are as `before`; the camera's lines that are not
    go to checks["camera_changes"]."""
    after = document_state(doc, motion)
    if after["camera"] != before["camera"]:
        checks["camera_changes"] = [[a, b] for a, b in zip(before["camera"], after["camera"])
                                    if a != b]
    return {k: v == before[k] for k, v in after.items()}


def setup(checks):
    window = Gui.getMainWindow()
    window.move(0, 0)
    window.resize(1480, 1050)
    Gui.activateWorkbench("RationalLinkagesWorkbench")
    checks["workbench"] = Gui.activeWorkbench().name()
    from freecad_rl import commands
    state["commands"] = commands
    record_message_boxes()
    doc = new_document("BennettAnimation")
    motion = commands.COMMANDS["RL_OpenMechanism"].Activated(MECHANISM_FILE, doc)
    Gui.activeDocument().activeView().viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    process_events(0.3)
    motion.Angle = 37.0
    doc.recompute()
    state["doc"], state["motion"] = doc, motion
    checks["mechanism"] = [motion.Label, len(motion.LinkNames)]
    checks["picture_method_before"] = picture_method()


def _export(name, **kwargs):
    """export_animation into OUT/name with `kwargs`; (path, seconds, progress calls)."""
    from freecad_rl import animation
    calls = []

    def progress(done, total):
        calls.append([done, total])
        return True

    start_time = time.perf_counter()
    path = animation.export_animation(state["doc"], out(name), progress=progress, **kwargs)
    return path, round(time.perf_counter() - start_time, 3), calls


def gif_small(checks):
    doc, motion = state["doc"], state["motion"]
    before = document_state(doc, motion)
    path, seconds, calls = _export("small.gif", frames=24, size=(320, 240))
    checks["path"] = path
    checks["seconds"] = seconds
    checks["unchanged"] = unchanged(before, doc, motion, checks)
    checks["angle_after"] = float(motion.Angle)
    checks["progress_first"], checks["progress_last"] = calls[0], calls[-1]
    checks["progress_monotone"] = all(b[0] == a[0] + 1 for a, b in zip(calls, calls[1:]))
    checks["files_in_folder"] = [n for n in folder_listing(OUT) if "small" in n]


def gif_selection(checks):
    """A selected link is drawn as the others in the animation, and stays selected."""
    doc, motion = state["doc"], state["motion"]
    link = doc.getObject(motion.LinkNames[1])
    Gui.Selection.clearSelection()
    plain = _export("plain.gif", frames=3, size=(200, 150))[0]
    Gui.Selection.addSelection(link)
    process_events(0.2)
    selected = _export("selected.gif", frames=3, size=(200, 150))[0]
    checks["files"] = [plain, selected]
    checks["selection_after"] = [o.Name for o in Gui.Selection.getSelection(doc.Name)]
    checks["link"] = link.Name
    Gui.Selection.clearSelection()


def gif_default(checks):
    """The issue's speed target: 120 frames of 800 x 600 (the defaults) <= 15 s."""
    doc, motion = state["doc"], state["motion"]
    before = document_state(doc, motion)
    from freecad_rl import animation
    start_time = time.perf_counter()
    checks["path"] = animation.export_animation(doc, out("default.gif"))
    checks["seconds"] = round(time.perf_counter() - start_time, 3)
    results["timings"]["gif_120_frames_800x600_s"] = checks["seconds"]
    checks["unchanged"] = unchanged(before, doc, motion, checks)


def gif_standard_view(checks):
    """view="Isometric": that direction, fitted to the cycle; view="Fitted": the 3D view's
    direction (Front, zoomed out), fitted; the 3D view's camera as it was afterwards."""
    doc, motion = state["doc"], state["motion"]
    view = Gui.getDocument(doc.Name).ActiveView
    view.viewFront()
    Gui.SendMsgToActiveView("ViewFit")
    for _ in range(3):   # the mechanism a small part of the view
        Gui.SendMsgToActiveView("ZoomOut")
    process_events(0.1)
    before = document_state(doc, motion)
    checks["path"], checks["seconds"], _ = _export("iso.gif", frames=12, size=(240, 180),
                                                   view="Isometric")
    checks["front_path"], _, _ = _export("front.gif", frames=12, size=(240, 180))
    checks["fitted_path"], _, _ = _export("fitted.gif", frames=12, size=(240, 180),
                                          view="Fitted")
    checks["unchanged"] = unchanged(before, doc, motion, checks)
    view.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    process_events(0.1)


def mp4(checks):
    doc, motion = state["doc"], state["motion"]
    before = document_state(doc, motion)
    checks["path"], checks["seconds"], calls = _export("small.mp4", frames=24, fps=24,
                                                       size=(320, 240))
    checks["progress_last"] = calls[-1]
    from freecad_rl import animation
    start_time = time.perf_counter()
    checks["default_path"] = animation.export_animation(doc, out("default.mp4"))
    checks["default_seconds"] = round(time.perf_counter() - start_time, 3)
    results["timings"]["mp4_120_frames_800x600_s"] = checks["default_seconds"]
    checks["unchanged"] = unchanged(before, doc, motion, checks)


def _refused(call):
    """[exception type, message] of call(), or None when it did not raise."""
    try:
        call()
    except Exception as exc:  # noqa: BLE001 - recorded for the test
        return [type(exc).__name__, str(exc)]
    return None


def bad_arguments(checks):
    from freecad_rl import animation
    doc, motion = state["doc"], state["motion"]
    before = document_state(doc, motion)
    old = out("old.gif")
    with open(old, "wb") as fh:
        fh.write(b"the old file")
    state["old_bytes"] = b"the old file"
    cases = {"extension_avi": dict(path=out("anim.avi")),
             "extension_none": dict(path=out("anim")),
             "frames_zero": dict(path=old, frames=0),
             "fps_nan": dict(path=old, fps=float("nan")),
             "size_huge": dict(path=old, size=(8000, 600)),
             "odd_mp4": dict(path=out("odd.mp4"), size=(321, 240)),
             "view_unknown": dict(path=old, view="Sideways")}
    for name, kwargs in cases.items():
        path = kwargs.pop("path")
        checks[name] = _refused(lambda: animation.export_animation(doc, path, **kwargs))
    other = new_document("Stale")
    stale_motion = state["commands"].COMMANDS["RL_OpenMechanism"].Activated(MECHANISM_FILE,
                                                                            other)
    checks["foreign_motion"] = _refused(lambda: animation.export_animation(
        doc, old, motion=stale_motion))
    other.removeObject(stale_motion.LinkNames[1])
    checks["stale"] = _refused(lambda: animation.export_animation(other, old))
    closed_name = other.Name
    App.closeDocument(closed_name)
    checks["closed"] = _refused(lambda: animation.export_animation(other, old))
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    with open(old, "rb") as fh:
        checks["old_file_intact"] = fh.read() == state["old_bytes"]
    checks["files"] = [n for n in folder_listing(OUT) if n.startswith(("anim", "odd", "."))]
    checks["unchanged"] = unchanged(before, doc, motion, checks)


def cancel(checks):
    """progress returning False: RuntimeError "cancelled", no file, the old one intact."""
    from freecad_rl import animation
    doc, motion = state["doc"], state["motion"]
    before = document_state(doc, motion)
    for name, path in (("gif_over_old", out("old.gif")), ("gif_new", out("cancel.gif")),
                       ("mp4_new", out("cancel.mp4"))):
        calls = []

        def stop_at_ten(done, total):
            calls.append(done)
            return done < 10

        checks[name] = _refused(lambda: animation.export_animation(
            doc, path, frames=60, size=(320, 240), progress=stop_at_ten))
        checks[name + "_calls"] = calls[-1]
        checks[name + "_exists"] = os.path.exists(path)
    with open(out("old.gif"), "rb") as fh:
        checks["old_file_intact"] = fh.read() == state["old_bytes"]
    checks["temporary_files"] = [n for n in folder_listing(OUT) if n.startswith(".")]
    checks["unchanged"] = unchanged(before, doc, motion, checks)


def export_panel(checks):
    doc, motion = state["doc"], state["motion"]
    cmd = state["commands"].COMMANDS["RL_ExportAnimation"]
    checks["is_active"] = bool(cmd.IsActive())
    before = document_state(doc, motion)
    panel = cmd.Activated()
    checks["panel"] = type(panel).__name__
    checks["dialog_open"] = bool(Gui.Control.activeDialog())
    checks["defaults"] = [os.path.basename(panel.path.text()), panel.frames.value(),
                          panel.fps.value(), panel.width.value(), panel.height.value(),
                          panel.view.currentData()]
    checks["label"] = doc.Label
    process_events(0.3)
    window_shot("export_animation_panel.png")
    # a bad extension: said in the status, no message box, the panel stays open
    panel.path.setText(out("panel.avi"))
    checks["bad_accept"] = panel.accept()
    checks["bad_status"] = [panel.status.kind, panel.status.text()]
    checks["bad_still_open"] = not panel.closed and bool(Gui.Control.activeDialog())
    # Cancel pressed while it runs: no file
    panel.path.setText(out("panel_cancel.gif"))
    panel.frames.setValue(60)
    QtCore.QTimer.singleShot(600, lambda: panel.cancel_button.click())
    checks["cancel_result"] = panel.run()
    checks["cancel_status"] = [panel.status.kind, panel.status.text()]
    checks["cancel_file"] = os.path.exists(out("panel_cancel.gif"))
    checks["cancel_calls"] = panel.progress_calls
    # OK writes the file and closes the panel
    panel.path.setText(out("panel.gif"))
    panel.frames.setValue(12)
    panel.width.setValue(160)
    panel.height.setValue(120)
    bar_values = []
    panel.progress.valueChanged.connect(bar_values.append)
    steps = panel.PROGRESS_STEPS
    checks["ok"] = panel.accept()
    checks["ok_result"] = panel.result
    checks["ok_progress"] = [max(bar_values), steps, panel.progress_calls]
    checks["closed"] = panel.closed and not Gui.Control.activeDialog()
    checks["messages"] = list(messages)
    checks["unchanged"] = unchanged(before, doc, motion, checks)
    # Export, then OK: OK only closes (one render, the file written once)
    panel = cmd.Activated(path=out("panel_export_ok.gif"))
    panel.frames.setValue(6)
    panel.width.setValue(80)
    panel.height.setValue(60)
    checks["export_then_ok"] = [panel.export() is not None,
                                os.path.getmtime(out("panel_export_ok.gif"))]
    calls = panel.progress_calls
    checks["export_then_ok"] += [panel.accept(), panel.progress_calls == calls,
                                 os.path.getmtime(out("panel_export_ok.gif")), panel.closed]
    # Export, a setting changed, then OK: OK exports again
    panel = cmd.Activated(path=out("panel_export_changed.gif"))
    panel.frames.setValue(6)
    panel.width.setValue(80)
    panel.height.setValue(60)
    first = panel.export()
    panel.frames.setValue(8)
    calls = panel.progress_calls
    checks["export_change_ok"] = [first is not None, panel.accept(),
                                  panel.progress_calls > calls, panel.closed]
    # Cancel closes it and writes nothing
    panel = cmd.Activated(path=out("panel_rejected.gif"))
    checks["reject"] = panel.reject()
    checks["reject_file"] = os.path.exists(out("panel_rejected.gif"))


def _answer_input_dialog(seen, value):
    """Answer the QInputDialog that is open: note its value, set `value`, press OK."""
    for widget in QtGui.QApplication.topLevelWidgets():
        if isinstance(widget, QtGui.QInputDialog) and widget.isVisible():
            seen.append(widget.intValue())
            widget.setIntValue(value)
            widget.accept()
            return
    QtCore.QTimer.singleShot(100, lambda: _answer_input_dialog(seen, value))


def geometry_commands(checks):
    doc = state["doc"]
    commands = state["commands"]
    names = set(o.Name for o in doc.Objects)
    undo = doc.UndoCount
    curve = commands.COMMANDS["RL_ToolPathCurve"].Activated()
    checks["curve"] = [curve.TypeId, curve.Shape.ShapeType,
                       type(curve.Shape.Edges[0].Curve).__name__ if curve.Shape.Edges else
                       None, curve.Shape.isClosed()]
    checks["curve_undo_steps"] = doc.UndoCount - undo
    name = curve.Name
    doc.undo()
    doc.recompute()
    checks["curve_after_undo"] = doc.getObject(name) is not None
    checks["new_after_curve_undo"] = sorted(set(o.Name for o in doc.Objects) - names)
    undo = doc.UndoCount
    group = commands.COMMANDS["RL_PoseFrames"].Activated(count=6)
    checks["poses"] = [group.Label, len(group.Group),
                       sorted(f.Label for f in group.Group)]
    checks["poses_undo_steps"] = doc.UndoCount - undo
    doc.undo()
    doc.recompute()
    checks["new_after_poses_undo"] = sorted(set(o.Name for o in doc.Objects) - names)
    # the count asked in a dialog (default 12)
    seen = []
    QtCore.QTimer.singleShot(100, lambda: _answer_input_dialog(seen, 4))
    group = commands.COMMANDS["RL_PoseFrames"].Activated()
    checks["dialog_default"] = seen
    checks["dialog_frames"] = len(group.Group) if group is not None else None
    doc.undo()
    doc.recompute()
    checks["messages"] = list(messages)


def cursor_pixels(panel, deg):
    """(pixels of the cursor's colour, rows) in the canvas's column at `deg` inside the
    axes, as the canvas widget shows them now."""
    figure = panel.figure
    axes = figure.axes[0]
    image = panel.canvas.grab().toImage()
    scale = image.width() / figure.bbox.width    # widget image pixels per figure pixel
    x = int(round(axes.transData.transform((deg, 0.0))[0] * scale))
    top = int((figure.bbox.height - axes.bbox.y1) * scale) + 3
    bottom = int((figure.bbox.height - axes.bbox.y0) * scale) - 3
    count = 0
    for y in range(top, bottom):
        for dx in (-1, 0, 1):
            if is_cursor_colour(QtGui.QColor(image.pixel(x + dx, y))):
                count += 1
                break
    return count, bottom - top


def is_cursor_colour(pixel):
    """The cursor's amber (#f2a900), also blended with the white around it by
    antialiasing; not joint 1's orange (#ff7f0e: far less green)."""
    red, green, blue = pixel.red(), pixel.green(), pixel.blue()
    return red > 180 and blue < 120 and 0.62 <= green / red <= 0.85


def animate_panel(checks):
    """The joint-angle plot with its cursor at the current angle; moving the angle moves
    the cursor (drawn over the kept plot: no full draw)."""
    from freecad_rl import preferences
    motion = state["motion"]
    preferences.set_default("animation_speed", 150.0)
    try:
        panel = state["commands"].COMMANDS["RL_Animate"].Activated()
    finally:
        preferences.reset_default("animation_speed")
    process_events(0.5)
    checks["speed"] = panel.speed.value()
    checks["plot_note"] = panel.plot_note
    checks["has_plot"] = panel.figure is not None and panel.canvas is not None
    axes = panel.figure.axes[0]
    lines = [line for line in axes.get_lines() if line is not panel.cursor]
    checks["joint_lines"] = [line.get_label() for line in lines]
    checks["cursor_start"] = [panel.cursor_angle(), float(motion.Angle)]
    checks["cursor_pixels_start"] = cursor_pixels(panel, 37.0)
    draws = []
    panel.canvas.mpl_connect("draw_event", lambda event: draws.append(1))
    panel.set_angle(123.0)
    process_events(0.3)
    checks["cursor_moved"] = [panel.cursor_angle(), float(motion.Angle)]
    checks["cursor_pixels_new"] = cursor_pixels(panel, 123.0)
    checks["cursor_pixels_old"] = cursor_pixels(panel, 37.0)
    checks["full_draws_after_move"] = len(draws)
    checks["same_lines"] = [line for line in axes.get_lines() if line is not panel.cursor] \
        == lines
    panel.slider.setValue(2500)  # as if the user dragged it
    process_events(0.2)
    checks["cursor_slider"] = panel.cursor_angle()
    panel.play()
    process_events(0.5)
    panel.pause()
    process_events(0.2)
    checks["cursor_after_play"] = [panel.cursor_angle(), float(motion.Angle)]
    checks["cursor_pixels_after_play"] = cursor_pixels(panel, panel.cursor_angle())
    checks["full_draws_after_play"] = len(draws)
    # the cost of a cursor move against a full draw of the plot
    moves = []
    for k in range(10):
        panel.cursor.set_xdata([10.0 * k] * 2)
        begin = time.perf_counter()
        panel._move_cursor()  # noqa: SLF001 - what set_angle calls, timed alone
        moves.append(time.perf_counter() - begin)
    begin = time.perf_counter()
    panel.canvas.draw()
    checks["plot_ms"] = [round(1e3 * sorted(moves)[5], 2),
                         round(1e3 * (time.perf_counter() - begin), 1)]
    checks["canvas_size"] = [panel.canvas.width(), panel.canvas.height()]
    panel.set_angle(200.0)
    process_events(0.2)
    window_shot("animate_panel_plot.png")
    panel.reject()
    checks["angle_after_reject"] = float(motion.Angle)


def animate_document_closed(checks):
    """The document closed (its tab's X, Discard) while Animate plays: the panel stops
    and closes at once, and nothing raises afterwards (no timer ticks on deleted
    objects)."""
    raised = []
    hook = sys.excepthook
    sys.excepthook = lambda kind, value, tb: raised.append(f"{kind.__name__}: {value}")
    try:
        doc = new_document("ClosedWhilePlaying")
        state["commands"].COMMANDS["RL_OpenMechanism"].Activated(MECHANISM_FILE, doc)
        panel = state["commands"].COMMANDS["RL_Animate"].Activated()
        panel.play()
        process_events(0.5)
        checks["playing_before"] = panel.is_playing()
        App.closeDocument(doc.Name)
        process_events(1.0)
        checks["dialog_open_after"] = bool(Gui.Control.activeDialog())
        checks["panel_closed"] = panel.closed
        checks["timer_active_after"] = panel.timer.isActive()
        checks["reject_after"] = panel.reject()
        process_events(0.3)
    finally:
        sys.excepthook = hook
    checks["raised"] = raised


def menu_and_toolbar(checks):
    commands = state["commands"]
    checks.update(menu_and_toolbar_checks(commands, OUR_COMMANDS))
    for name in OUR_COMMANDS:
        checks[name]["active"] = bool(commands.COMMANDS[name].IsActive())


start([setup, gif_small, gif_selection, gif_default, gif_standard_view, mp4, bad_arguments,
       cancel, export_panel, geometry_commands, animate_panel, animate_document_closed,
       menu_and_toolbar])
