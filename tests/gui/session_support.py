# SPDX-License-Identifier: GPL-3.0-or-later
"""What every GUI session script (run inside FreeCAD's GUI under Xvfb) shares: the results
record, a step runner that records exceptions and goes on, event processing, image
statistics, the task view's widgets and buttons, synthetic mouse and key events, the main
window at 1366 x 768 with the help stubbed, the workbench's menu and toolbar entries, and
quitting.  A session script imports it after
`sys.path.insert(0, os.environ["RL_GUI_TESTS"])` (FreeCAD runs the script without __file__).

results.json: {"steps": [names of finished steps, then "done"], "errors": [tracebacks],
"checks": {step: {...}}, "screenshots": {path: stats}, "messages": [], "timings": {step: s}}.
Widget positions are in pixels (widget coordinates unless said global).
"""

import contextlib
import json
import os
import sys
import time
import traceback
import types

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

OUT = os.environ["RL_GUI_OUT"]
results = {"steps": [], "errors": [], "checks": {}, "screenshots": {}, "messages": [],
           "timings": {}}


def process_events(seconds=0.0):
    """Let Qt run for `seconds` (at least one pass of the event loop)."""
    end = time.perf_counter() + seconds
    while True:
        QtGui.QApplication.processEvents()
        if time.perf_counter() >= end:
            break
        time.sleep(0.005)


def eventually(predicate, seconds=5.0):
    """predicate() once it is true, letting Qt run in between, or its value after `seconds`
    (for layouts that settle later on a loaded machine: a wait, never a pass by itself)."""
    end = time.perf_counter() + seconds
    while True:
        value = predicate()
        if value or time.perf_counter() >= end:
            return value
        process_events(0.05)


def image_stats(path):
    """Size, number of distinct colours and dark samples (every second pixel) of a PNG."""
    image = QtGui.QImage(path)
    colors, dark = set(), 0
    for y in range(0, image.height(), 2):
        for x in range(0, image.width(), 2):
            rgb = image.pixel(x, y) & 0xFFFFFF
            colors.add(rgb)
            r, g, b = rgb >> 16, (rgb >> 8) & 255, rgb & 255
            if r + g + b < 200:
                dark += 1
    return {"width": image.width(), "height": image.height(), "colors": len(colors),
            "dark_samples": dark}


def window_shot(name):
    """The whole main window as the user sees it (task panel and 3D view)."""
    process_events(0.3)
    window = Gui.getMainWindow()
    screen = QtGui.QApplication.primaryScreen()
    if screen is not None:  # the screen's pixels: the 3D view's OpenGL image included
        size = screen.geometry()
        pixmap = screen.grabWindow(window.winId(), 0, 0, min(window.width(), size.width()),
                                   min(window.height(), size.height()))
    else:
        pixmap = window.grab()
    if pixmap.isNull() or pixmap.width() < 100:
        pixmap = window.grab()
    path = os.path.join(OUT, name)
    pixmap.save(path, "PNG")
    results["screenshots"][path] = dict(image_stats(path), kind="window")
    return path


def menu_actions(title):
    """The actions of the main window's top-level menu `title` (compared without &)."""
    for action in Gui.getMainWindow().menuBar().actions():
        if action.menu() is not None and action.text().replace("&", "") == title:
            return list(action.menu().actions())
    return []


def record_message_boxes():
    """Make the workbench's error and info boxes append ["error" or "info", title, message]
    to results["messages"] instead (the boxes are the same calls in real use)."""
    from freecad_rl.task_panels import widgets
    messages = results["messages"]
    widgets.show_error = lambda title, msg: messages.append(["error", title, str(msg)])
    widgets.show_info = lambda title, msg: messages.append(["info", title, str(msg)])


def menu_and_toolbar_checks(commands, names):
    """For each command of `names` (freecad_rl.commands): registered, its icon file exists
    and loads, a tooltip, its menu text, how many entries of that text the "Rational
    Linkages" toolbars and menus have, and whether the toolbar's shows an icon; "mnemonics":
    the letter after "&" (lower case) in the menu text of every command that has one."""
    found = {}
    registered = Gui.listCommands()
    toolbars = [tb for tb in Gui.getMainWindow().findChildren(QtGui.QToolBar)
                if tb.windowTitle() == "Rational Linkages"]
    menus = [m for m in Gui.getMainWindow().menuBar().findChildren(QtGui.QMenu)
             if m.title().replace("&", "") == "Rational Linkages"]
    for name in names:
        res = commands.COMMANDS[name].GetResources()
        text = res["MenuText"]
        in_toolbar = [a for tb in toolbars for a in tb.actions() if a.text() == text]
        in_menu = [a for m in menus for a in m.actions() if a.text() == text]
        found[name] = {"registered": name in registered,
                       "icon_file": os.path.exists(res["Pixmap"]),
                       "icon_loads": not QtGui.QIcon(res["Pixmap"]).isNull(),
                       "tooltip": bool(res.get("ToolTip")), "menu_text": text,
                       "toolbar": len(in_toolbar),
                       "toolbar_icon": bool(in_toolbar) and not in_toolbar[0].icon().isNull(),
                       "menu": len(in_menu)}
    letters = [commands.COMMANDS[n].GetResources()["MenuText"] for n in commands.COMMANDS]
    found["mnemonics"] = [t[t.index("&") + 1].lower() for t in letters if "&" in t]
    return found


def task_view():
    """FreeCAD's task view (the scroll area that shows the task panels), or None."""
    for area in Gui.getMainWindow().findChildren(QtGui.QScrollArea):
        if "TaskView" in area.metaObject().className():
            return area
    return None


def global_rect(widget):
    """`widget`'s rectangle in global (screen) coordinates."""
    return QtCore.QRect(widget.mapToGlobal(QtCore.QPoint(0, 0)), widget.size())


def in_sight(widget):
    """Is `widget` shown and entirely inside the visible part of the task view (and inside
    every scroll area between them)?"""
    view = task_view()
    if view is None or not widget.isVisible():
        return False
    rect = global_rect(widget)
    parent = widget.parentWidget()
    while parent is not None:
        if isinstance(parent, QtGui.QScrollArea) and \
                not global_rect(parent.viewport()).contains(rect):
            return False
        if parent is view:
            return True
        parent = parent.parentWidget()
    return False


def dialog_button(*names):
    """The task dialog's button with one of these texts (OK, Close, ...), or None."""
    view = task_view()
    for box in (view.findChildren(QtGui.QDialogButtonBox) if view is not None else []):
        for button in box.buttons():
            if button.text().replace("&", "") in names:
                return button
    return None


def make_default_button():
    """Make the task dialog's OK (or Close) button the default one: FreeCAD's task view
    clicks the default button on a Return / Enter that no widget took.  Returns the
    buttons made default."""
    buttons = []
    view = task_view()
    for box in (view.findChildren(QtGui.QDialogButtonBox) if view is not None else []):
        for button in box.buttons():
            if button.text().replace("&", "") in ("OK", "Close"):
                button.setDefault(True)
                buttons.append(button)
    return buttons


def mouse(kind, widget, pos, buttons=QtCore.Qt.LeftButton):
    """A mouse press, move (with `buttons` held) or release at `pos` (widget coordinates),
    as the user makes it."""
    event_type = {"press": QtCore.QEvent.MouseButtonPress, "move": QtCore.QEvent.MouseMove,
                  "release": QtCore.QEvent.MouseButtonRelease}[kind]
    button = QtCore.Qt.NoButton if kind == "move" else QtCore.Qt.LeftButton
    held = QtCore.Qt.NoButton if kind == "release" else buttons
    event = QtGui.QMouseEvent(event_type, QtCore.QPointF(pos), QtCore.QPointF(
        widget.mapToGlobal(pos)), button, held, QtCore.Qt.NoModifier)
    QtGui.QApplication.sendEvent(widget, event)


def send_key(widget, key, text=""):
    """What QTest.keyClick does: a key press and release sent to `widget` (they go up to
    its parents when it does not take them)."""
    for kind in (QtCore.QEvent.KeyPress, QtCore.QEvent.KeyRelease):
        QtGui.QApplication.sendEvent(widget, QtGui.QKeyEvent(kind, key, QtCore.Qt.NoModifier,
                                                             text))


class HelpStub:
    """Stands in for freecad_rl.help (no browser in the tests): records the sections."""

    def __init__(self):
        self.sections = []

    def open_help(self, section=None):
        self.sections.append(section)


@contextlib.contextmanager
def small_window_with_help_stub(checks):
    """The main window at 1366 x 768 with the Report view open (checks["window"]: [width,
    height, Report view shown]) and freecad_rl.help replaced by a HelpStub, which it
    yields; afterwards the help module, the Report view and the window's size are restored."""
    window = Gui.getMainWindow()
    size = window.size()
    docks = [d for d in window.findChildren(QtGui.QDockWidget)
             if (d.objectName() or d.windowTitle()).replace(" ", "").lower() == "reportview"]
    for dock in docks:
        dock.show()
    window.resize(1366, 768)
    process_events(0.5)
    checks["window"] = [window.width(), window.height(), any(d.isVisible() for d in docks)]
    stub = HelpStub()
    real = sys.modules.get("freecad_rl.help")
    module = types.ModuleType("freecad_rl.help")
    module.open_help = stub.open_help
    sys.modules["freecad_rl.help"] = module
    try:
        yield stub
    finally:
        if real is not None:
            sys.modules["freecad_rl.help"] = real
        else:
            sys.modules.pop("freecad_rl.help", None)
        for dock in docks:
            dock.hide()
        window.resize(size)
        process_events(0.2)


def save_results():
    with open(os.path.join(OUT, "results.json"), "w", encoding="utf-8") as fh:
        json.dump(results, fh, indent=1, default=str)


def new_document(name):
    """A new active document with undo on."""
    doc = App.newDocument(name)
    doc.UndoMode = 1
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    return doc


def run_step(func):
    """Run one step, recording its checks; an exception is recorded and the session goes
    on.  A task panel the step left open is closed and recorded as "dialog_left_open"."""
    checks = results["checks"].setdefault(func.__name__, {})
    start = time.perf_counter()
    try:
        func(checks)
        results["steps"].append(func.__name__)
    except Exception:
        results["errors"].append(f"{func.__name__}: {traceback.format_exc()}")
    finally:
        if Gui.Control.activeDialog():
            Gui.Control.closeDialog()
            checks["dialog_left_open"] = True
        results["timings"][func.__name__] = round(time.perf_counter() - start, 3)
        save_results()  # a crash later keeps what is known


def start(steps):
    """Run `steps` once FreeCAD's main window is up, then close every document (no "save
    changes?" question) and quit FreeCAD."""
    def run():
        try:
            for func in steps:
                run_step(func)
            results["steps"].append("done")
        except Exception:
            results["errors"].append(traceback.format_exc())
        finally:
            for name in list(App.listDocuments()):
                App.closeDocument(name)
            save_results()
            QtCore.QTimer.singleShot(0, Gui.getMainWindow().close)

    QtCore.QTimer.singleShot(500, run)
