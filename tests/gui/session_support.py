# SPDX-License-Identifier: GPL-3.0-or-later
"""What every GUI session script (run inside FreeCAD's GUI under Xvfb) shares: the results
record, a step runner that records exceptions and goes on, event processing, image
statistics and quitting.  A session script imports it after
`sys.path.insert(0, os.environ["RL_GUI_TESTS"])` (FreeCAD runs the script without __file__).

results.json: {"steps": [names of finished steps, then "done"], "errors": [tracebacks],
"checks": {step: {...}}, "screenshots": {path: stats}, "messages": [], "timings": {step: s}}.
"""

import json
import os
import time
import traceback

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
