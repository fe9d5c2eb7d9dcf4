# SPDX-License-Identifier: GPL-3.0-or-later
"""Run inside FreeCAD's GUI (`freecad -u user.cfg help_preferences_session.py`, under Xvfb)
by tests/gui/test_help_preferences.py: the help command and menu entries, the preferences
page in Edit -> Preferences (change, OK, Cancel), the recompute shortcut and a Design cell
edited in the spreadsheet view.  Environment: RL_GUI_OUT (results.json goes there),
RL_GUI_MECHANISM (a mechanism JSON file).  Quits FreeCAD when done.

The shared helpers are session_support.py's.
"""

import os
import re
import sys
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

sys.path.insert(0, os.environ["RL_GUI_TESTS"])
from session_support import menu_actions, process_events, start  # noqa: E402

MECHANISM_FILE = os.environ["RL_GUI_MECHANISM"]
PAGE = "RationalLinkagesPreferences"


def with_preferences(edit):
    """Open Edit -> Preferences at our group and run edit(dialog, page, checks) once it is
    shown; edit closes the dialog (OK or Cancel).  Returns what edit recorded."""
    seen = {}
    timer = QtCore.QTimer()
    timer.setInterval(50)

    def poll():
        dialog = QtGui.QApplication.activeModalWidget()
        if dialog is None:
            return
        timer.stop()
        try:
            page = dialog.findChild(QtGui.QWidget, PAGE)
            seen["page_found"] = page is not None
            seen["groups"] = group_names(dialog)
            if page is not None:
                edit(dialog, page, seen)
        except Exception:
            seen["error"] = traceback.format_exc()
        finally:
            if dialog.isVisible():
                dialog.reject()
                seen.setdefault("left_open", True)
    timer.timeout.connect(poll)
    timer.start()
    report_before = len(report_text())
    try:
        Gui.showPreferences("Rational Linkages", 0)  # modal: returns when the dialog closes
    finally:
        timer.stop()
    seen["report"] = report_text()[report_before:]
    return seen


def group_names(dialog):
    """The groups listed on the dialog's left (0.20: a list widget, 1.0: a tree view)."""
    names = []
    for lw in dialog.findChildren(QtGui.QListWidget):
        names += [lw.item(k).text() for k in range(lw.count())]
    for tree in dialog.findChildren(QtGui.QTreeView):
        model = tree.model()
        if model is not None:
            names += [model.index(r, 0).data() for r in range(model.rowCount())]
    return [n for n in names if n]


def report_text():
    """The Report view's text (FreeCAD's warnings, such as a missing icon, land there)."""
    view = Gui.getMainWindow().findChild(QtGui.QTextEdit, "Report view")
    return view.toPlainText() if view is not None else ""


def page_values(page):
    from freecad_rl import preferences
    values = {}
    for name in preferences.defaults():
        if name == "joint_style":
            values[name] = page.findChild(QtGui.QComboBox, name).currentText()
        else:
            values[name] = page.findChild(QtGui.QDoubleSpinBox, name).value()
    return values


def ok_button(dialog):
    box = dialog.findChild(QtGui.QDialogButtonBox)
    return box.button(QtGui.QDialogButtonBox.Ok)


# --- the steps --------------------------------------------------------------------------

def help_command(checks):
    from freecad_rl import help as rl_help
    Gui.activateWorkbench("RationalLinkagesWorkbench")
    process_events(0.2)
    checks["workbench"] = Gui.activeWorkbench().name()
    checks["registered"] = rl_help.COMMAND in Gui.listCommands()
    res = rl_help.HelpCommand().GetResources()
    checks["icon"] = os.path.isfile(res["Pixmap"])
    checks["menu_text"] = res["MenuText"]
    help_menu = menu_actions("Help")
    checks["help_menu"] = [a.text() for a in help_menu]
    checks["workbench_menu"] = [a.text() for a in menu_actions("Rational Linkages")]
    opened = []
    real = rl_help.open_url
    rl_help.open_url = opened.append
    try:
        for action in help_menu:
            if action.text() == res["MenuText"]:
                action.trigger()
        process_events(0.1)
        checks["menu_opened"] = list(opened)
        Gui.runCommand(rl_help.COMMAND, 0)
        process_events(0.1)
        checks["command_opened"] = opened[len(checks["menu_opened"]):]
        checks["section_url"] = rl_help.open_help("collision-free")
    finally:
        rl_help.open_url = real
    checks["expected_url"] = rl_help.help_url()


def preferences_page(checks):
    from freecad_rl import preferences
    checks["defaults_before"] = preferences.defaults()

    def change_and_ok(dialog, page, seen):
        seen["shown"] = page_values(page)
        page.findChild(QtGui.QDoubleSpinBox, "hub_radius").setValue(9.5)
        page.findChild(QtGui.QDoubleSpinBox, "bed_x").setValue(300.0)
        page.findChild(QtGui.QDoubleSpinBox, "animation_speed").setValue(45.0)
        page.findChild(QtGui.QComboBox, "joint_style").setCurrentIndex(1)
        ok_button(dialog).click()
    checks["ok"] = with_preferences(change_and_ok)
    checks["defaults_after_ok"] = preferences.defaults()
    group = App.ParamGet(preferences.PARAM_PATH)
    checks["stored"] = [group.GetFloat("hub_radius"), group.GetFloat("bed_x"),
                        group.GetFloat("animation_speed"), group.GetInt("joint_style")]

    def change_and_cancel(dialog, page, seen):
        seen["shown"] = page_values(page)
        page.findChild(QtGui.QDoubleSpinBox, "hub_radius").setValue(12.0)
        page.findChild(QtGui.QComboBox, "joint_style").setCurrentIndex(2)
        dialog.reject()
    checks["cancel"] = with_preferences(change_and_cancel)
    checks["defaults_after_cancel"] = preferences.defaults()
    # set from Python: the page shows it
    preferences.set_default("snap_lip", 0.75)

    def look(dialog, page, seen):
        seen["shown"] = page_values(page)
        dialog.reject()
    checks["reopened"] = with_preferences(look)


def recompute_shortcut(checks):
    window = Gui.getMainWindow()
    refresh = [a for a in menu_actions("Edit") if a.text().replace("&", "") in
               ("Refresh", "Recompute")]
    checks["edit_menu_refresh"] = [[a.text(), a.shortcut().toString()] for a in refresh]
    try:
        checks["std_refresh_shortcut"] = Gui.Command.get("Std_Refresh").getShortcut()
    except AttributeError:  # no Gui.Command
        checks["std_refresh_shortcut"] = None
    checks["ctrl_r_actions"] = sorted({a.text() for a in window.findChildren(QtGui.QAction)
                                       if a.shortcut().toString() == "Ctrl+R"})


def _cell_index(model, address):
    col, row = re.match(r"([A-Z]+)(\d+)$", address).groups()
    number = 0
    for ch in col:
        number = number * 26 + ord(ch) - ord("A") + 1
    return model.index(int(row) - 1, number - 1)


def sheet_edit_recomputes(checks):
    import freecad_rl
    doc = App.newDocument("HelpPrefsSheet")
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    try:
        freecad_rl.open_mechanism_file(MECHANISM_FILE, doc)
        doc.recompute()
        motion, links, sheet = freecad_rl.mechanism_parts(doc)
        volume = links[0].Shape.Volume
        Gui.getDocument(doc.Name).setEdit(sheet.Name)   # the spreadsheet view, as a double click
        process_events(0.5)
        tables = [t for t in Gui.getMainWindow().findChildren(QtGui.QTableView)
                  if t.isVisible() and t.model() is not None and t.model().rowCount() > 100]
        checks["sheet_views"] = len(tables)
        model = tables[0].model()
        address = sheet.getCellFromAlias("hub_radius")
        model.setData(_cell_index(model, address), "=9 mm", QtCore.Qt.EditRole)
        process_events(1.0)
        checks["cell"] = sheet.getContents(address)
        checks["hub_radius"] = [float(link.HubRadius.Value) for link in links]
        checks["volume_changed"] = abs(links[0].Shape.Volume - volume) > 1.0
        checks["touched_after_view_edit"] = [o.Name for o in doc.Objects
                                             if "Touched" in o.State]
        checks["valid"] = all(o.isValid() for o in doc.Objects)
        # the same change from Python waits for a recompute
        sheet.set(address, "=8.5 mm")
        checks["touched_after_python_set"] = bool([o for o in doc.Objects
                                                   if "Touched" in o.State])
        doc.recompute()
        checks["hub_radius_after_recompute"] = float(links[0].HubRadius.Value)
    finally:
        Gui.getDocument(doc.Name).resetEdit()
        App.closeDocument(doc.Name)


def web_view(checks):
    """The real opener: FreeCAD's web view (0.20), else the system browser (1.0)."""
    import importlib.util
    from freecad_rl import help as rl_help
    checks["web_module"] = importlib.util.find_spec("WebGui") is not None
    mdi = Gui.getMainWindow().findChild(QtGui.QMdiArea)
    before = len(mdi.subWindowList())
    checks["result"] = rl_help.open_url(rl_help.help_url("sheet"))
    process_events(2.0)
    checks["new_windows"] = len(mdi.subWindowList()) - before
    checks["titles"] = [w.windowTitle() for w in mdi.subWindowList()]


def panels_start_from_preferences(checks):
    """After preferences_page (animation speed 45, hub radius 9.5): the task panels and a
    new mechanism start from the stored defaults."""
    import freecad_rl
    from freecad_rl import commands, preferences
    preferences.set_default("margin", 2.5)
    preferences.set_default("joint_length", 30.0)
    doc = App.newDocument("HelpPrefsPanels")
    App.setActiveDocument(doc.Name)
    Gui.ActiveDocument = Gui.getDocument(doc.Name)
    try:
        motion = freecad_rl.open_mechanism_file(MECHANISM_FILE, doc)
        checks["hub_radius_cell"] = float(motion.Sheet.get("hub_radius").Value)
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(motion)
        for name, attribute in (("RL_Animate", "speed"), ("RL_CollisionCheck", "margin"),
                                ("RL_MakeCollisionFree", "margin"),
                                ("RL_NewFromPolynomial", "joint_length"),
                                ("RL_NewFromPoses", "joint_length")):
            panel = commands.COMMANDS[name].Activated()
            process_events(0.2)
            checks[name] = float(getattr(panel, attribute).value())
            panel.reject()
            process_events(0.2)
    finally:
        App.closeDocument(doc.Name)


STEPS = [help_command, preferences_page, recompute_shortcut, sheet_edit_recomputes,
         panels_start_from_preferences, web_view]


start(STEPS)
