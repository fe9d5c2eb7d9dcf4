# SPDX-License-Identifier: GPL-3.0-or-later
"""The workbench's help page (docs/help/index.html) and the command that opens it.

open_help(section) opens the page at one of SECTIONS, in FreeCAD's web view when the Web
module is there, else in the system browser.  Tests replace `open_url` (or pass `opener`).
"""

import os
import pathlib

from . import resources

HELP_PAGE = os.path.join(os.path.dirname(resources.RESOURCE_DIR), "docs", "help", "index.html")
#: The anchors of the page: one per command of the pipeline, the sheet, the conventions and
#: the preferences.
SECTIONS = ("polynomial", "poses", "animate", "collision", "collision-free", "physical-model",
            "dynamics", "export", "export-animation", "tool-path", "motion-study", "pose",
            "synthesis", "solution-explorer", "sheet", "conventions", "preferences")
COMMAND = "RL_Help"

__all__ = ["open_help", "help_url", "open_url", "register", "HELP_PAGE", "SECTIONS",
           "COMMAND"]


def help_url(section=None):
    """file:// URL of the help page, at `section` (one of SECTIONS) if given."""
    url = pathlib.Path(HELP_PAGE).as_uri()
    if section is None:
        return url
    if section not in SECTIONS:
        raise ValueError(f"unknown help section {section!r}; known: {', '.join(SECTIONS)}")
    return f"{url}#{section}"


def open_url(url):
    """Show `url` in FreeCAD's web view (a tab), else in the system browser; True if done."""
    try:
        import WebGui
    except ImportError:  # FreeCAD 1.0 (Debian) has no Web module
        from PySide import QtCore, QtGui
        return bool(QtGui.QDesktopServices.openUrl(QtCore.QUrl(url)))
    WebGui.openBrowser(url)
    return True


def open_help(section=None, opener=None):
    """Open the help page at `section` (None: the top) with `opener` (default open_url);
    returns the URL."""
    url = help_url(section)
    (opener or open_url)(url)
    return url


class HelpCommand:
    """Help -> Rational Linkages help."""

    def GetResources(self):
        return {"Pixmap": resources.icon_path("Help.svg"),
                "MenuText": "Rational Linkages help",
                "ToolTip": "Open the Rational Linkages documentation: the pipeline, every "
                           "command, the Design sheet's cells and the conventions"}

    def IsActive(self):
        return True

    def Activated(self):
        return open_help()


def register():
    """Add RL_Help to FreeCAD's commands (once)."""
    import FreeCADGui as Gui
    if COMMAND not in Gui.listCommands():
        Gui.addCommand(COMMAND, HelpCommand())
