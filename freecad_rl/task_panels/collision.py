# SPDX-License-Identifier: GPL-3.0-or-later
"""Collision check: self-collisions of the physical model and the certified clearance of
the printed parts (the clearance helpers are shared with the Make collision-free panel)."""

import time

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from .. import clearance_doc, preferences, workflow
from ..mechanism_document import mechanism_parts
from .widgets import (ERROR_COLOR, Panel, UndoStep, button, debounce, error_text,
                      plot_canvas, set_status, spin, status_label)


def _highlight_links(doc, links):
    """Select the links (through their Assembly, so that the 3D view highlights them)."""
    Gui.Selection.clearSelection()
    for link in links:
        parent = link.getParentGeoFeatureGroup() if hasattr(link, "getParentGeoFeatureGroup") \
            else None
        if parent is not None:
            Gui.Selection.addSelection(doc.Name, parent.Name, f"{link.Name}.")
        else:
            Gui.Selection.addSelection(link)


DEGREE = "\N{DEGREE SIGN}"


def intervals_text(intervals):
    """Angle spans in degrees, (start, end) with end < start wrapping through 0."""
    if not intervals:
        return "\N{EM DASH}"
    return ", ".join(f"{a:.1f}{DEGREE}\N{EN DASH}{b:.1f}{DEGREE}" for a, b in intervals)


def clearance_summary(report):
    """(text, ok) of a kinematics.clearance.ClearanceResult for a status label."""
    if not report.pairs:
        return "No pairs of printed parts to check.", True
    ok = report.collision_free
    first = report.pairs[0]
    verdict = (f"certified collision-free with a {report.margin:g} mm margin" if ok else
               f"{len(report.interfering())} pair(s) may come closer than "
               f"{report.margin:g} mm")
    return (f"Minimum clearance {report.min_clearance:.3f} mm ({first.parts[0]}\N{EN DASH}"
            f"{first.parts[1]} at {report.angle:.1f}{DEGREE}); certified lower bound "
            f"{report.lower_bound:.3f} mm: {verdict}."), ok


def pairs_tree():
    tree = QtGui.QTreeWidget()
    tree.setColumnCount(4)
    tree.setHeaderLabels(["Parts", "Min clearance", "At", "Below margin"])
    tree.setRootIsDecorated(False)
    tree.setAlternatingRowColors(True)
    tree.setUniformRowHeights(True)
    tree.setMinimumHeight(120)
    return tree


def fill_pairs(tree, report):
    """One row per pair of parts (closest first): parts, min clearance (mm), angle (deg),
    the angle spans below the margin; pairs below the margin in red."""
    tree.blockSignals(True)
    tree.clear()
    for pair in report.pairs:
        item = QtGui.QTreeWidgetItem([
            f"{pair.parts[0]} \N{EN DASH} {pair.parts[1]}", f"{pair.min_clearance:.3f} mm",
            f"{pair.angle:.1f}{DEGREE}", intervals_text(pair.intervals)])
        item.setToolTip(0, f"certified: >= {pair.lower_bound:.3f} mm at every angle; closest "
                           f"capsules {' / '.join(map(str, pair.capsules))}")
        item.setToolTip(3, intervals_text(pair.intervals))
        item.setTextAlignment(1, int(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter))
        item.setTextAlignment(2, int(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter))
        if pair.intervals:
            for col in range(4):
                item.setForeground(col, QtGui.QBrush(QtGui.QColor(ERROR_COLOR)))
        tree.addTopLevelItem(item)
    for col in range(3):
        tree.resizeColumnToContents(col)
    tree.blockSignals(False)


def _plot_clearance(figure, report, samples=360):
    """Minimum clearance of any pair against the driving angle, the margin and the pairs'
    minima."""
    figure.clear()
    ax = figure.add_subplot(111)
    angles, values = report.profile(samples)
    ax.plot(angles, values, color="#1f4e79", linewidth=1.5, label="min clearance")
    ax.axhline(report.margin, color="#b00020", linestyle="--", linewidth=1.2,
               label=f"margin {report.margin:g} mm")
    ax.axhline(0.0, color="#555555", linewidth=0.6)
    if report.pairs:
        ax.plot([report.angle], [report.min_clearance], "o", markersize=5,
                color="#2e7d32" if report.collision_free else "#b00020",
                label=f"min {report.min_clearance:.2f} mm at {report.angle:.0f}{DEGREE}")
    marker = ax.axvline(0.0, color="#f2a900", linewidth=1.2, label="_chosen pair")
    marker.set_visible(False)
    figure._rl_marker = marker  # noqa: SLF001 - moved by the panel, no redraw of the rest
    ax.set_xlim(0.0, 360.0)
    ax.set_xticks(range(0, 361, 60))
    ax.set_xlabel("driving angle (joint 0) [deg]", fontsize=8)
    ax.set_ylabel("clearance [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"certified >= {report.lower_bound:.2f} mm", fontsize=8)
    figure.tight_layout(pad=0.4)
    figure.canvas.draw_idle()
    return ax


class CollisionPanel(Panel):
    """Self-collisions of the physical model over the full cycle, listed by angle and
    segment pair; choosing one moves the mechanism there and selects the links involved.
    Below, the certified clearance of the printed parts (clearance_doc.clearance_report):
    minimum and certified lower bound, one row per pair of parts (min clearance, angle,
    spans below the margin; choosing one moves there and selects the two links) and a plot
    of the minimum clearance against the driving angle with the margin (when matplotlib is
    installed).  OK keeps that angle, Cancel restores the original one.  For tests:
    run_check(), records, show_record(row), update_clearance(), clearance, show_pair(row),
    margin, figure (None without matplotlib), accept(), reject()."""

    TITLE = "Collision check"
    ICON = "CollisionCheck.svg"
    HELP = "collision"
    FILL = True  # the table of pairs and the plot grow into the task view's height

    def __init__(self, doc, run=True, motion=None):
        super().__init__()
        self.doc = doc
        self.motion = mechanism_parts(doc, motion)[0]  # ValueError without one
        self.original_angle = float(self.motion.Angle)
        self.undo = UndoStep(doc, "Collision check")
        self.records = None
        set_status(self.status, "Checking the physical model for self-collisions"
                   "\N{HORIZONTAL ELLIPSIS}", None)
        self.clearance_status = self.add_status(status_label())
        set_status(self.clearance_status, "The certified clearance of the printed parts "
                   "follows.", None)
        self.list = QtGui.QListWidget()
        self.list.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.FixedFont))
        self.list.currentRowChanged.connect(self._row_changed)
        self.list.setMinimumHeight(60)
        self.list.setMaximumHeight(130)
        self.layout.addWidget(self.list)
        hint = QtGui.QLabel("Choose a collision to move the mechanism there and select the "
                            "links involved (segments of the physical line model: joint j "
                            "belongs to links j-1 and j).")
        hint.setWordWrap(True)
        self.layout.addWidget(hint)
        self.layout.addWidget(button("Check again", self.run_check))
        self._build_clearance_group()
        if run:
            QtCore.QTimer.singleShot(0, self._auto_run)

    def _build_clearance_group(self):
        self.clearance = None
        group = QtGui.QGroupBox("Certified clearance of the printed parts")
        box = QtGui.QVBoxLayout(group)
        form = QtGui.QFormLayout()
        self.margin = spin(0.0, 100.0, preferences.defaults()["margin"], 2, " mm", step=0.5)
        self.margin.setToolTip("Clearance the printed parts should keep; the spans of the "
                               "cycle where a pair may come closer are listed")
        form.addRow("Margin", self.margin)
        box.addLayout(form)
        self.pairs = pairs_tree()
        self.pairs.currentItemChanged.connect(self._pair_changed)
        box.addWidget(self.pairs, 1)
        self.figure, canvas = plot_canvas()
        if self.figure is None:
            self.canvas = None
            note = QtGui.QLabel(f"No clearance plot: matplotlib is not available ({canvas}).")
            note.setWordWrap(True)
            box.addWidget(note)
        else:
            self.canvas = canvas
            canvas.mpl_connect("button_press_event", self._plot_clicked)
            canvas.setToolTip("Click to move the mechanism to that angle")
            box.addWidget(canvas, 1)
        self.layout.addWidget(group, 1)
        self.clearance_timer = debounce(self.update_clearance, 300)
        self.margin.valueChanged.connect(lambda *_: self.clearance_timer.start())

    def _auto_run(self):
        if self.records is None and not self.closed:
            self.run_check()

    def run_check(self):
        """Run the collision check (busy indicator while it runs); returns the records."""
        progress = QtGui.QProgressDialog("Checking the physical model for self-collisions"
                                         "\N{HORIZONTAL ELLIPSIS}", "", 0, 0,
                                         Gui.getMainWindow())
        progress.setWindowTitle(self.TITLE)
        progress.setCancelButton(None)
        progress.setMinimumDuration(0)
        progress.setWindowModality(QtCore.Qt.WindowModal)
        progress.show()
        QtGui.QApplication.processEvents()
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        start = time.perf_counter()
        try:
            records = workflow.collision_report(self.doc, motion=self.motion)
        except Exception as exc:  # noqa: BLE001
            records = None
            error = exc
        finally:
            QtGui.QApplication.restoreOverrideCursor()
            progress.close()
            progress.deleteLater()
        elapsed = time.perf_counter() - start
        if records is None:
            set_status(self.status, f"The check failed: {error_text(error)}", False)
            self._error(error)
            return None
        self.records = records
        self.list.blockSignals(True)
        self.list.clear()
        for rec in records:
            item = QtGui.QListWidgetItem(rec["text"])
            item.setToolTip(f"t = {rec['t']:.9g}; collision point "
                            f"({', '.join(f'{c:.2f}' for c in rec['point'])}) mm")
            self.list.addItem(item)
        self.list.blockSignals(False)
        if records:
            angles = len({round(r["angle"], 6) for r in records})
            set_status(self.status, f"{len(records)} collision(s) at {angles} angle(s) of "
                       f"joint 0 (checked in {elapsed * 1e3:.0f} ms)", False)
        else:
            set_status(self.status, f"Collision-free over the full cycle (checked in "
                       f"{elapsed * 1e3:.0f} ms)", True)
        self.update_clearance()
        return records

    def update_clearance(self):
        """Certified clearance of the printed parts at the margin: summary, pairs, plot.
        Returns the ClearanceResult (None if it cannot be computed)."""
        self.clearance_timer.stop()
        try:
            report = clearance_doc.clearance_report(self.doc, self.margin.value(), self.motion)
        except Exception as exc:  # noqa: BLE001 - said in the panel and the report view
            self.clearance = None
            self.pairs.clear()
            if self.figure is not None:
                self.figure.clear()
                self.canvas.draw_idle()
            text = f"No certified clearance: {error_text(exc)}"
            set_status(self.clearance_status, text, False)
            App.Console.PrintError(f"{self.TITLE}: {text}\n")
            return None
        self.clearance = report
        text, ok = clearance_summary(report)
        set_status(self.clearance_status, text, ok)
        fill_pairs(self.pairs, report)
        if self.figure is not None:
            try:
                _plot_clearance(self.figure, report)
            except Exception as exc:  # noqa: BLE001 - the list still works
                App.Console.PrintWarning(f"{self.TITLE}: no clearance plot ({exc})\n")
        return report

    def _pair_changed(self, current, _previous=None):
        row = self.pairs.indexOfTopLevelItem(current) if current is not None else -1
        if row >= 0:
            self.show_pair(row)

    def show_pair(self, row):
        """Move the mechanism to the angle of pair `row`'s minimum clearance and select its
        two links; returns the links."""
        pair = self.clearance.pairs[row]
        if not self._move_to(pair.angle):
            return []
        links = []
        parts = {part.Label: part
                 for part, _ in clearance_doc.physical_parts(self.doc, self.motion)}
        for label in pair.parts:
            if label in parts:
                links.append(parts[label])
        _highlight_links(self.doc, links)
        marker = getattr(self.figure, "_rl_marker", None)
        if marker is not None:
            marker.set_xdata([pair.angle, pair.angle])
            marker.set_visible(True)
            self.canvas.draw_idle()
        item = self.pairs.topLevelItem(row)
        if self.pairs.currentItem() is not item:
            self.pairs.blockSignals(True)
            self.pairs.setCurrentItem(item)
            self.pairs.blockSignals(False)
        return links

    def _move_to(self, angle):
        self.undo.begin()
        try:
            workflow.set_angle(self.doc, float(angle), self.motion)
        except Exception as exc:  # noqa: BLE001
            self._error(exc)
            return False
        return True

    def _plot_clicked(self, event):
        if event.inaxes is not None and event.xdata is not None and not self.closed:
            self._move_to(min(max(float(event.xdata), 0.0), 360.0))

    def _row_changed(self, row):
        if row >= 0:
            self.show_record(row)

    def show_record(self, row):
        """Move the mechanism to collision `row` and select the links involved."""
        rec = self.records[row]
        self.undo.begin()
        try:
            workflow.set_angle(self.doc, rec["angle"], self.motion)
        except Exception as exc:  # noqa: BLE001
            self._error(exc)
            return []
        links = [self.doc.getObject(self.motion.LinkNames[i]) for i in rec["links"]]
        _highlight_links(self.doc, links)
        if self.list.currentRow() != row:
            self.list.blockSignals(True)
            self.list.setCurrentRow(row)
            self.list.blockSignals(False)
        return links

    def accept(self):
        self.clearance_timer.stop()
        self.undo.commit()
        self._close()
        return True

    def reject(self):
        self.clearance_timer.stop()
        self.undo.abort()
        if float(self.motion.Angle) != self.original_angle:
            self.motion.Angle = self.original_angle
        self.doc.recompute()
        Gui.Selection.clearSelection()
        self._close()
        return True
