# SPDX-License-Identifier: GPL-3.0-or-later
"""Solution explorer: the members of both families of cubic motions through a Synthesis
feature's four poses, rated, previewed in the 3D view, and one of them chosen.

Units in what the panel shows: lambda as the family parameter (no unit), size in mm (sum of
|a_i| + |d_i| at the mechanism's scale), total rotation of the driving joint in degrees,
fairness in mm^2 per rad^3 (kinematics.solution_explorer), clearance in mm (the certified
lower bound over the cycle, computed on demand for the selected member).  Family is the
Synthesis's Family property (from 0).
"""

import math
import time

from PySide import QtCore, QtGui

from kinematics.solution_explorer import MAX_SAMPLES, member_clearance
from kinematics.solution_plot import solution_figure

from .. import synthesis as rl_synthesis
from ..clearance_doc import sheet_physical_parameters
from ..mechanism_document import design_sheet
from ..undo import transaction
from .widgets import (ERROR_COLOR, HINT_COLOR, Panel, button, error_text, plot_canvas,
                      set_status, standard_buttons, status_label)

DEGREE = "\N{DEGREE SIGN}"
LAMBDA = "\N{GREEK SMALL LETTER LAMDA}"
#: Members (shared by the families) the panel explores by default.
DEFAULT_SAMPLES = 200
#: (text of the "Best by" box, SolutionMember attribute), in the box's order.
BEST_BY = (("size", "size"), ("total rotation", "total_rotation"),
           ("fairness", "fairness"), ("clearance", "clearance"))
#: (header, tooltip) of the table's columns.
COLUMNS = (("Family", "The Synthesis's Family (from 0)"),
           (LAMBDA, "The member of the family (the Synthesis's Lambda)"),
           ("6R", "Does the motion factorize into a real 6R linkage?"),
           ("Size [mm]", "Sum of |a_i| + |d_i| of the DH table at the mechanism's scale"),
           (f"Rotation [{DEGREE}]", "Total rotation of the driving joint from the first pose "
                                    "to the last"),
           ("Fairness", "Integral of the squared acceleration of the tool origin over one "
                        "cycle, mm^2/rad^3 (smaller: smoother)"),
           ("Clearance [mm]", "Certified clearance of the printed parts (Clearance button); "
                              "negative: they overlap"))
_CURSOR_COLOR = "#f2a900"


def _number(value, digits):
    return "\N{EM DASH}" if value is None else f"{value:.{digits}f}"


def _fairness_text(value):
    return "\N{EM DASH}" if value is None else f"{value:.4g}"


class _HoverLeave(QtCore.QObject):
    """Event filter on the table's viewport: the mouse left it -> on_leave()."""

    def __init__(self, on_leave):
        super().__init__()
        self._on_leave = on_leave

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        if event.type() == QtCore.QEvent.Leave:
            self._on_leave()
        return False


class SolutionExplorerPanel(Panel):
    """For a Synthesis of 4 poses: both families sampled over lambda
    (freecad_rl.synthesis.explore_solutions), one row per member, the criteria plotted
    against lambda per family; hovering or selecting a row previews that member's tool
    path in the 3D view (synthesis.set_preview); "Best by" selects the best row of a
    criterion; "Clearance" computes the certified clearance of the selected member
    (with the Design sheet's physical cells and joint length, default connection points).
    OK sets the Synthesis's Family and Lambda to the selected member and recomputes (one
    undo step); Cancel changes nothing and puts the preview back to the Synthesis's own
    motion.  For 3 poses it says that the Bennett motion is unique.  For tests:
    explore(samples), table (the SolutionTable, None for 3 poses), rows (the QTreeWidget),
    select_row(i), hover_row(i), selected_row(), selected_member(), best_by(text or
    criterion), compute_clearance(), clearances ({row: mm}), preview_points (the member's
    path previewed, None for the Synthesis's own), figure, canvas, cursors (the plot's
    lines at the selected lambda), plot_note, accept(), reject()."""

    TITLE = "Solution explorer"
    ICON = "SolutionExplorer.svg"
    HELP = "solution-explorer"

    def __init__(self, doc, synthesis, samples=None):
        super().__init__()
        self.doc = doc
        self.synthesis = synthesis
        self.table = None
        self.clearances = {}
        self.preview_points = None
        self.figure = self.canvas = None
        self.plot_note = ""
        self.cursors = []
        self._selected = None
        self.pose_count = len(synthesis.Poses)
        self.selection_status = self.add_status(status_label())
        if self.pose_count != 4:
            self._nothing_to_explore()
            return
        intro = QtGui.QLabel(
            "Four poses admit two one-parameter families of cubic motions, each member a "
            "6R linkage. Hover over or select a member to preview its tool path; OK builds "
            f"it (the Synthesis's Family and {LAMBDA}).")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)
        self.layout.addLayout(self._controls(samples))
        self.rows = self._rows_widget()
        self.layout.addWidget(self.rows)
        self._build_plot()
        self.explore()

    # --- building ----------------------------------------------------------------------

    def _nothing_to_explore(self):
        self.rows = None
        text = ("3 poses give a unique Bennett motion (a quadratic): there is nothing to "
                "explore." if self.pose_count == 3 else
                f"The Synthesis has {self.pose_count} poses; the explorer needs 4.")
        set_status(self.status, text, None if self.pose_count == 3 else False)
        self.selection_status.hide()
        note = QtGui.QLabel("The Synthesis feature builds that motion's linkage itself; "
                            "move a pose and recompute to change it.")
        note.setWordWrap(True)
        self.layout.addWidget(note)
        self.layout.addStretch(1)

    def _controls(self, samples):
        form = QtGui.QFormLayout()
        row = QtGui.QHBoxLayout()
        self.samples = QtGui.QSpinBox()
        self.samples.setRange(1, MAX_SAMPLES)
        self.samples.setValue(int(samples) if samples is not None else DEFAULT_SAMPLES)
        self.samples.setToolTip(f"members to explore, shared evenly by the families "
                                f"({LAMBDA} = 0 in each)")
        row.addWidget(self.samples, 1)
        self.explore_button = button("Explore", self.explore,
                                     "Sample both families again with this many values")
        row.addWidget(self.explore_button)
        form.addRow("Samples", row)
        best = QtGui.QHBoxLayout()
        self.best = QtGui.QComboBox()
        for text, _ in BEST_BY:
            self.best.addItem(text)
        self.best.setToolTip("Select the best member: smallest size, total rotation or "
                             "fairness, largest clearance (of the members whose clearance "
                             "was computed)")
        self.best.activated.connect(lambda index: self.best_by(BEST_BY[index][1]))
        best.addWidget(self.best, 1)
        self.clearance_button = button(
            "Clearance", self.compute_clearance,
            "Certified clearance of the selected member's printed parts over the cycle "
            "(the Design sheet's physical cells, default connection points)")
        best.addWidget(self.clearance_button)
        form.addRow("Best by", best)
        return form

    def _rows_widget(self):
        rows = QtGui.QTreeWidget()
        rows.setColumnCount(len(COLUMNS))
        rows.setHeaderLabels([header for header, _ in COLUMNS])
        for column, (_, tip) in enumerate(COLUMNS):
            rows.headerItem().setToolTip(column, tip)
        rows.setRootIsDecorated(False)
        rows.setAlternatingRowColors(True)
        rows.setUniformRowHeights(True)
        rows.setSelectionMode(QtGui.QAbstractItemView.SingleSelection)
        rows.setMinimumHeight(150)
        rows.setMouseTracking(True)
        rows.itemEntered.connect(lambda item, _column: self.hover_row(self._row_of(item)))
        rows.itemSelectionChanged.connect(self._selection_changed)
        self._leave = _HoverLeave(self._hover_ended)
        rows.viewport().installEventFilter(self._leave)
        return rows

    def _build_plot(self):
        """The criteria against lambda, one line per family (or a note why there is no
        plot); a cursor at the selected member's lambda."""
        figure, canvas = plot_canvas()
        if figure is None:
            self.plot_note = f"No plot of the criteria: matplotlib is not available ({canvas})"
            note = QtGui.QLabel(self.plot_note)
            note.setWordWrap(True)
            note.setStyleSheet(f"color: {HINT_COLOR};")
            self.layout.addWidget(note)
            return
        figure.set_size_inches(4.0, 4.4)
        canvas.setMinimumHeight(380)
        canvas.setToolTip(f"The criteria of every factorizable member against {LAMBDA}; the "
                          "vertical line is the selected member")
        self.figure, self.canvas = figure, canvas
        self.layout.addWidget(canvas)

    # --- exploring ---------------------------------------------------------------------

    def explore(self, samples=None):
        """Sample both families with `samples` (default: the spin box) lambda values each;
        the SolutionTable, or None after an error (said in the status).  The selection goes
        to the member nearest the Synthesis's Family and Lambda (first time) or to the one
        selected before."""
        if self.pose_count != 4 or self.closed:
            return None
        if samples is not None:
            self.samples.setValue(int(samples))
        before = self._selected_key()
        set_status(self.status, "Exploring\N{HORIZONTAL ELLIPSIS}", None)
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        start = time.perf_counter()
        try:
            table = rl_synthesis.explore_solutions(self.synthesis,
                                                   samples=self.samples.value())
        except Exception as exc:  # noqa: BLE001 - the status tells the user
            self.table = None
            self._fill_rows()
            self._draw_plot()
            set_status(self.status, f"No solutions to explore: {error_text(exc)}", False)
            return None
        finally:
            QtGui.QApplication.restoreOverrideCursor()
        elapsed = time.perf_counter() - start
        self.table = table
        self.clearances = {}
        self._fill_rows()
        self._draw_plot()
        good = sum(1 for m in table if m.factorizable)
        skipped = f", {len(table.skipped)} {LAMBDA} values refused" if table.skipped else ""
        set_status(self.status, f"{len(table)} members in {len(table.families)} "
                   f"families ({good} factorizable{skipped}) at {table.scale:.4g} mm per "
                   f"unit, in {elapsed:.1f} s.", good > 0)
        family, lam = before if before is not None else (int(self.synthesis.Family),
                                                         float(self.synthesis.Lambda))
        self.select_row(self._nearest_row(family, lam))
        return table

    def _nearest_row(self, family, lam):
        try:
            member = self.table.member(family, lam)
        except ValueError:
            return 0 if len(self.table) else None
        return next(i for i, m in enumerate(self.table) if m is member)

    def _fill_rows(self):
        rows = self.rows
        rows.blockSignals(True)
        rows.clear()
        right = int(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter)
        for i, member in enumerate(self.table or ()):
            item = QtGui.QTreeWidgetItem(self._row_texts(member, None))
            item.setData(0, QtCore.Qt.UserRole, i)
            for column in range(len(COLUMNS)):
                if column != 2:
                    item.setTextAlignment(column, right)
            if not member.factorizable:
                for column in range(len(COLUMNS)):
                    item.setForeground(column, QtGui.QBrush(QtGui.QColor(ERROR_COLOR)))
                item.setToolTip(2, member.error or "")
            rows.addTopLevelItem(item)
        for column in range(len(COLUMNS)):
            rows.resizeColumnToContents(column)
        rows.blockSignals(False)
        self._selected = None

    @staticmethod
    def _row_texts(member, clearance):
        rotation = None if member.total_rotation is None else math.degrees(
            member.total_rotation)
        value = member.clearance if member.clearance is not None else clearance
        return [str(member.family), f"{member.lam:.6g}",
                "yes" if member.factorizable else "no", _number(member.size, 1),
                _number(rotation, 2), _fairness_text(member.fairness), _number(value, 3)]

    def _row_of(self, item):
        return None if item is None else int(item.data(0, QtCore.Qt.UserRole))

    # --- the plot ----------------------------------------------------------------------

    def _draw_plot(self):
        if self.figure is None:
            return
        self.cursors = []
        if self.table is None:
            self.figure.clear()
            return
        _, axes_list = solution_figure(self.table, self.figure, self.clearances,
                                       with_clearance=True)
        if len(self.table):
            self.cursors = [axes.axvline(0.0, color=_CURSOR_COLOR, linewidth=1.5)
                            for axes in axes_list]
        if not self.clearances and "clearance" not in self.table.criteria:
            axes_list[-1].text(0.5, 0.5, "computed on demand (Clearance)", fontsize=7,
                               ha="center", va="center", color=HINT_COLOR,
                               transform=axes_list[-1].transAxes)
        self.figure.subplots_adjust(left=0.2, right=0.97, top=0.97, bottom=0.1, hspace=0.15)
        self._move_cursor()

    def _move_cursor(self):
        member = self.selected_member()
        for cursor in self.cursors:
            cursor.set_visible(member is not None)
            if member is not None:
                cursor.set_xdata([member.lam, member.lam])
        if self.canvas is not None:
            self.canvas.draw_idle()

    # --- selection and preview ---------------------------------------------------------

    def _value(self, row, attr):
        member = self.table[row]
        value = getattr(member, attr)
        if value is None and attr == "clearance":
            value = self.clearances.get(row)
        return value

    def selected_row(self):
        """The index (in the table) of the selected member, or None."""
        return self._selected

    def selected_member(self):
        return None if self._selected is None or self.table is None else \
            self.table[self._selected]

    def _selected_key(self):
        member = self.selected_member()
        return None if member is None else (member.family, member.lam)

    def select_row(self, row):
        """Select row `row` (None: none) of the table, as a click does; previews it."""
        if self.rows is None:
            return False
        if row is None:
            self.rows.clearSelection()
            return False
        item = self.rows.topLevelItem(row)
        if item is None:
            return False
        self.rows.setCurrentItem(item)
        item.setSelected(True)
        self.rows.scrollToItem(item)
        if self._selected != row:  # setCurrentItem emitted nothing (already current)
            self._selection_changed()
        return True

    def _selection_changed(self):
        items = self.rows.selectedItems()
        self._selected = self._row_of(items[0]) if items else None
        self._show_selected()
        self._move_cursor()

    def _show_selected(self):
        member = self.selected_member()
        if member is None:
            set_status(self.selection_status, "Select a member (a row) to preview it.", None)
            self._preview(None)
            return
        rotation = "\N{EM DASH}" if member.total_rotation is None else \
            f"{math.degrees(member.total_rotation):.2f}{DEGREE}"
        if member.factorizable:
            text = (f"Selected: family {member.family}, {LAMBDA} = {member.lam:.6g}: size "
                    f"{member.size:.1f} mm, total rotation {rotation}, fairness "
                    f"{member.fairness:.4g}")
            clearance = self._value(self._selected, "clearance")
            if clearance is not None:
                text += f", clearance {clearance:.3f} mm" + (
                    " (the printed parts overlap: Make collision-free after OK)"
                    if clearance < 0 else "")
            set_status(self.selection_status, text + ".", True)
        else:
            set_status(self.selection_status, f"Selected: family {member.family}, "
                       f"{LAMBDA} = {member.lam:.6g}: no 6R linkage ({member.error}).", False)
        self._preview(member)

    def hover_row(self, row):
        """Preview the member of row `row` (the mouse is over it); None: the selected one."""
        if self.table is None or self.closed:
            return False
        member = self.table[row] if row is not None else self.selected_member()
        return self._preview(member)

    def _hover_ended(self):
        if not self.closed:
            self._preview(self.selected_member())

    def _preview(self, member):
        """Draw `member`'s tool path in the Synthesis's view (None: clear); True if drawn."""
        points = None
        if member is not None and self.table is not None:
            points = rl_synthesis.tool_path_points(member.curve, self.table.scale)
        self.preview_points = points
        try:
            rl_synthesis.set_preview(self.synthesis, points)
        except Exception as exc:  # noqa: BLE001 - a preview problem never stops the panel
            set_status(self.selection_status, f"No preview: {error_text(exc)}", False)
            return False
        return points is not None

    # --- criteria ----------------------------------------------------------------------

    def best_by(self, criterion):
        """Select the best row by `criterion` (an attribute of BEST_BY or its text); the
        row, or None (the status says why)."""
        names = dict(BEST_BY)
        attr = names.get(criterion, criterion)
        if attr not in names.values():
            raise ValueError(f"unknown criterion {criterion!r}; the criteria are "
                             + ", ".join(names))
        self.best.setCurrentIndex([a for _, a in BEST_BY].index(attr))
        if self.table is None:
            return None
        rated = [(self._value(i, attr), i) for i, m in enumerate(self.table)
                 if m.factorizable and self._value(i, attr) is not None]
        if not rated:
            set_status(self.selection_status,
                       "No clearance computed yet: select members and press Clearance."
                       if attr == "clearance" else f"No member has a {attr}.", False)
            return None
        _, row = max(rated) if attr == "clearance" else min(rated)
        self.select_row(row)
        return row

    def compute_clearance(self):
        """Certified clearance (mm, lower bound over the cycle) of the selected member's
        printed parts, shown in its row and the status; None after an error (shown)."""
        row, member = self._selected, self.selected_member()
        if member is None or not member.factorizable:
            set_status(self.selection_status, "Select a member with a 6R linkage first.",
                       False)
            return None
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            sheet = design_sheet(rl_synthesis.synthesis_motion(self.synthesis))
            physical = sheet_physical_parameters(sheet)
            joint_length = float(sheet.get("joint_length").Value)
            result = member_clearance(member.mechanism, self.table.scale, physical,
                                      joint_length)
        except Exception as exc:  # noqa: BLE001 - the status and a message box say why
            set_status(self.selection_status, f"No clearance: {error_text(exc)}", False)
            self._error(exc)
            return None
        finally:
            QtGui.QApplication.restoreOverrideCursor()
        value = float(result.lower_bound)
        self.clearances[row] = value
        item = self.rows.topLevelItem(row)
        item.setText(6, _number(value, 3))
        if result.pairs:
            first = result.pairs[0]
            item.setToolTip(6, f"closest: {first.parts[0]} \N{EN DASH} {first.parts[1]}, "
                               f"{result.min_clearance:.3f} mm at {result.angle:.1f}{DEGREE}")
        self._draw_plot()
        self._show_selected()
        return value

    # --- closing -----------------------------------------------------------------------

    def getStandardButtons(self):  # noqa: N802 - FreeCAD's name
        if self.pose_count != 4:
            return standard_buttons(QtGui.QDialogButtonBox.Close)
        return standard_buttons(QtGui.QDialogButtonBox.Ok, QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        """Set the Synthesis's Family and Lambda to the selected member and recompute, one
        undo step ("Choose solution"); False (the message shown) if that is not possible."""
        if self.pose_count != 4:
            return self.reject()
        member = self.selected_member()
        if member is None or not member.factorizable:
            self._error("Select a member with a 6R linkage first." if member is None else
                        f"Family {member.family}, {LAMBDA} = {member.lam:.6g} gives no 6R "
                        f"linkage ({member.error}): select another member.")
            return False
        synthesis, doc = self.synthesis, self.synthesis.Document
        try:
            with transaction(doc, "Choose solution", properties=[(synthesis, "Family"),
                                                                (synthesis, "Lambda")]):
                synthesis.Family = int(member.family)
                synthesis.Lambda = float(member.lam)
                doc.recompute()
                if "Invalid" in synthesis.State:
                    raise ValueError(synthesis.Status)
        except Exception as exc:  # noqa: BLE001
            self._error(exc)
            return False
        self._preview(None)
        self._close()
        return True

    def reject(self):
        if self.table is not None or self.preview_points is not None:
            self._preview(None)
        self._close()
        return True
