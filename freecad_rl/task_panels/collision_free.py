# SPDX-License-Identifier: GPL-3.0-or-later
"""Make collision-free: search connection points for a margin, with progress and Cancel."""

import FreeCAD as App
from PySide import QtGui

from .. import clearance_doc, preferences
from ..mechanism_document import mechanism_parts
from .collision import clearance_summary, fill_pairs, pairs_tree
from .widgets import LongWorkPanel, error_text, set_status, spin, standard_buttons


class CollisionFreePanel(LongWorkPanel):
    """Search connection points so that every pair of printed parts keeps the margin over
    the full cycle (clearance_doc.make_collision_free), with a progress bar; the result is
    written into the Design sheet as one undo step ("Make collision-free") and the panel
    lists the certified clearance of every pair of parts.  Cancel stops a running search
    (the document is left as it was) or closes the panel.  For tests: margin, run() (the
    CollisionFreeDesign, or None), running, cancel(), report (ClearanceResult of the
    document after a run), pairs, progress, status, reject()."""

    TITLE = "Make collision-free"
    ICON = "MakeCollisionFree.svg"
    HELP = "collision-free"

    def __init__(self, doc, motion=None):
        super().__init__()
        self.doc = doc
        self.motion = mechanism_parts(doc, motion)[0]  # ValueError without one
        self.result = None
        self.report = None
        intro = QtGui.QLabel("Moves the connection points of the links along their joint "
                             "axes until every pair of printed parts keeps the margin over "
                             "the full cycle (certified). The new values go into the Design "
                             "sheet as one undo step.")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)
        form = QtGui.QFormLayout()
        self.margin = spin(0.0, 100.0, preferences.defaults()["margin"], 2, " mm", step=0.5)
        self.margin.setToolTip("Smallest distance every pair of printed parts must keep")
        form.addRow("Margin", self.margin)
        self.layout.addLayout(form)
        self.add_run_buttons("Run", "Search and apply the design as one undo step",
                             "Stop the search; the document stays as it was")
        self.pairs = pairs_tree()
        self.pairs.setMinimumHeight(150)
        self.layout.addWidget(self.pairs)
        self._show_current()

    def getStandardButtons(self):  # noqa: N802 - FreeCAD's name
        return standard_buttons(QtGui.QDialogButtonBox.Close)

    def _show_current(self):
        """The certified clearance of the document as it is (before a run)."""
        try:
            report = clearance_doc.clearance_report(self.doc, self.margin.value(), self.motion)
        except Exception as exc:  # noqa: BLE001
            set_status(self.status, f"Current design: no certified clearance "
                       f"({error_text(exc)})", False)
            return None
        text, ok = clearance_summary(report)
        set_status(self.status, "Current design: " + text, ok)
        fill_pairs(self.pairs, report)
        return report

    def _set_running(self, running):
        super()._set_running(running)
        self.margin.setEnabled(not running)

    def run(self):
        """Search with the margin and apply the design; the CollisionFreeDesign, or None
        (cancelled, or no design: the message is shown)."""
        from kinematics.collision_free import SearchCancelled
        if self.running or self.closed:
            return None
        self.result = None
        margin = self.margin.value()
        set_status(self.status, f"Searching for a design with a {margin:g} mm margin"
                   "\N{HORIZONTAL ELLIPSIS}", True)
        try:
            result, elapsed = self.run_work(
                lambda: clearance_doc.make_collision_free(
                    self.doc, margin, motion=self.motion, progress=self._progress),
                "Searching\N{HORIZONTAL ELLIPSIS}")
        except SearchCancelled:
            self.step_label.setText("Cancelled")
            set_status(self.status, "Search cancelled: the document is unchanged.", False)
            return None
        except Exception as exc:  # noqa: BLE001 - message box and report view
            self.step_label.setText("No design found")
            set_status(self.status, f"No collision-free design: {error_text(exc)}", False)
            self._error(exc)
            return None
        self.result = result
        self.step_label.setText(f"Done in {elapsed:.1f} s: applied as one undo step "
                                "(Edit \N{RIGHTWARDS ARROW} Undo \"Make collision-free\")")
        try:  # the document's own clearance, from the cells just written
            report = clearance_doc.clearance_report(self.doc, margin, self.motion)
        except Exception as exc:  # noqa: BLE001
            App.Console.PrintWarning(f"{self.TITLE}: {error_text(exc)}\n")
            report = result.clearance
        self.report = report
        text, ok = clearance_summary(report)
        set_status(self.status, "New design: " + text, ok)
        fill_pairs(self.pairs, report)
        return result
