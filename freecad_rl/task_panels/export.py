# SPDX-License-Identifier: GPL-3.0-or-later
"""Export for printing: joint style, bed, plates, folder, progress and Cancel."""

import html
import os

import FreeCAD as App
from PySide import QtCore, QtGui

from kinematics.bodies import JOINT_STYLES, SCREWS

from .. import export, workflow
from ..mechanism_document import BED_DEFAULTS, invalid_objects, joint_pins, mechanism_parts
from ..printing import bed_size
from .widgets import (ERROR_COLOR, HINT_COLOR, OK_COLOR, WARNING_COLOR, LongWorkPanel, button,
                      error_text, spin, standard_buttons)

def _joint_style_tips():
    """What each joint style is, for the tooltips of the joint style box."""
    tips = {"pin": "Printed snap pins: every joint is held by a printed pin with a head and "
                   "a snap lip; nothing to buy"}
    for name, iso in SCREWS.items():
        tips[name] = (f"{name} screw and nut: every joint is held by a socket head cap screw "
                      f"ISO 4762 {name} and a hexagon nut ISO 4032 (bores {iso['hole']:g} mm, "
                      "a counterbore for the head, a pocket for the nut); the parts list "
                      "names the screws to buy")
    return tips


JOINT_STYLE_TIPS = _joint_style_tips()


def default_export_folder(doc):
    """A folder named after the document: next to the document's file, or in the home
    folder for a document never saved."""
    name = "".join("_" if c in '\\/:*?"<>|' else c for c in (doc.Label or doc.Name)).strip()
    base = os.path.dirname(doc.FileName) if getattr(doc, "FileName", "") else \
        os.path.expanduser("~")
    return os.path.join(base, f"{name or 'mechanism'}_print")


def _html_lines(lines):
    """Rich text of (text, colour) lines for a status label."""
    return "<br>".join(f'<span style="color:{color};">{html.escape(str(text))}</span>'
                       for text, color in lines)



#: Columns of the parts list after an export, and their tooltips.
PART_COLUMNS = ["Part", "Size x \N{MULTIPLICATION SIGN} y \N{MULTIPLICATION SIGN} z (mm)",
                "Print time", "Filament", "Support", "Plate"]
PART_COLUMN_TIPS = ["The printed part (a and b: the two halves of a link); hover for why it "
                    "is printed so",
                    "Its size as it lies on the bed",
                    "PrusaSlicer's estimate (0.4 mm nozzle, 0.2 mm layers, 15 % infill); "
                    "\N{EM DASH} when prusa-slicer is not installed",
                    "Grams of filament (PrusaSlicer), or of PLA printed solid (our estimate)",
                    "Grams of support material (PrusaSlicer), or the area that needs support "
                    "(our estimate)",
                    "The plate it is laid out on"]


def part_row(job, k):
    """The texts of the parts list row of job.parts[k] (PART_COLUMNS)."""
    part = job.parts[k]
    x, y, z = part.size
    plate = job.plate_of(k)
    cut = part.slice
    times = "\N{MULTIPLICATION SIGN}"
    if cut is not None:
        minutes = f"{cut.print_time_s / 60:.0f} min" if cut.print_time_s else "\N{EM DASH}"
        estimate = [minutes, f"{cut.filament_g:.1f} g", f"{cut.support_g:.1f} g"]
    else:
        estimate = ["\N{EM DASH}", f"{part.mass:.1f} g solid",
                    f"{part.support_area:.0f} mm\N{SUPERSCRIPT TWO}"]
    return ([part.label, f"{x:.1f} {times} {y:.1f} {times} {z:.1f}"] + estimate
            + [str(plate) if plate else "none (too large)"])

class ExportPanel(LongWorkPanel):
    """Export for printing: joint style (Design cell joint_style: printed pins, M3 or M4
    screws), the printer's bed (cells bed_x, bed_y, bed_z), plates (on/off, 3MF or STL), the
    folder; Export writes everything (export.export_mechanism) with a progress bar and
    Cancel, then lists every printed part (size, support, vertical bores, plate) and the
    hardware.  Each change of a cell is one undo step ("Set joint style", "Set bed size");
    the export itself does not change the document.  For tests: style (combo box),
    set_joint_style(name), bed_x, bed_y, bed_z (spin boxes), bed_values(), plates (check
    box), plate_format (combo box), folder (line edit), browse(), run() / export() (the
    MechanismExport, or None), running, cancel(), cancel_button, result, status,
    step_label, progress, progress_calls, parts (tree), hardware (label), reject()."""

    TITLE = "Export for printing"
    ICON = "ExportLinks.svg"
    HELP = "export"
    BED_CELLS = ("bed_x", "bed_y", "bed_z")

    def __init__(self, doc, folder=None, motion=None):
        super().__init__()
        self.doc = doc
        self.motion, self.links, self.sheet = mechanism_parts(doc, motion)  # or ValueError
        if self.sheet is None:
            raise ValueError("the document has no Design spreadsheet")
        self.result = None
        intro = QtGui.QLabel("Writes one STL and one STEP per printed part (links and pins) "
                             "in its print orientation, the plates, the parts list and the "
                             "design table into a folder.")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)

        # joints and bed: Design cells, one undo step per change
        group = QtGui.QGroupBox("Design")
        form = QtGui.QFormLayout(group)
        self.style = QtGui.QComboBox()
        for name in JOINT_STYLES:
            text = {"pin": "pin (printed snap pins)"}.get(name, f"{name} (screw + nut)")
            self.style.addItem(text, name)
            self.style.setItemData(self.style.count() - 1, JOINT_STYLE_TIPS.get(name, name),
                                   QtCore.Qt.ToolTipRole)
        form.addRow("Joint style", self.style)
        self.bed_x, self.bed_y, self.bed_z = (
            spin(1.0, 5000.0, default, 1, " mm", step=10.0)
            for _, default, _ in BED_DEFAULTS)
        for box, (name, _, text), axis in zip(self._bed_boxes(), BED_DEFAULTS, "xyz"):
            box.setKeyboardTracking(False)  # the cell is written on Enter, not per key
            box.setToolTip(f"{text[0].upper()}{text[1:]} (Design cell {name}); parts that "
                           "do not fit are exported with a warning, not on a plate")
            form.addRow(f"Bed {axis}", box)
        self.layout.addWidget(group)

        # output
        out = QtGui.QGroupBox("Output")
        out_form = QtGui.QFormLayout(out)
        self.plates = QtGui.QCheckBox("Lay out all parts on plates")
        self.plates.setChecked(True)
        self.plates.setToolTip("Place every part that fits the bed on plates of the bed's "
                               "size, one file per plate (plate_1, plate_2, ...)")
        self.plate_format = QtGui.QComboBox()
        self.plate_format.addItem("3MF", "3mf")
        self.plate_format.addItem("STL", "stl")
        self.plate_format.setToolTip("File format of the plates, one mesh per plate (a "
                                     "slicer's 'split to objects' separates the parts)")
        self.plates.toggled.connect(self.plate_format.setEnabled)
        plate_row = QtGui.QHBoxLayout()
        plate_row.addWidget(self.plates, 1)
        plate_row.addWidget(self.plate_format)
        out_form.addRow(plate_row)
        self.folder = QtGui.QLineEdit(folder or default_export_folder(doc))
        self.folder.setToolTip("The folder the files are written into (created if needed; "
                               "files of the same name are replaced)")
        self.browse_button = button("Browse\N{HORIZONTAL ELLIPSIS}", self.browse)
        folder_row = QtGui.QHBoxLayout()
        folder_row.addWidget(self.folder, 1)
        folder_row.addWidget(self.browse_button)
        out_form.addRow("Folder", folder_row)
        self.layout.addWidget(out)

        self.add_run_buttons("Export", "Prepare every printed part and write the files",
                             "Stop the export (files already written stay)")
        self.status.setTextFormat(QtCore.Qt.RichText)
        # a long path must not widen the panel beyond the task view (it wraps, or is cut)
        self.status.setSizePolicy(QtGui.QSizePolicy.Ignored, QtGui.QSizePolicy.Preferred)
        self.status.setMinimumWidth(120)
        self.parts = QtGui.QTreeWidget()
        self.parts.setColumnCount(len(PART_COLUMNS))
        self.parts.setHeaderLabels(PART_COLUMNS)
        for col, tip in enumerate(PART_COLUMN_TIPS):
            self.parts.headerItem().setToolTip(col, tip)
        self.parts.setRootIsDecorated(False)
        self.parts.setAlternatingRowColors(True)
        self.parts.setUniformRowHeights(True)
        self.parts.setMinimumHeight(150)
        self.layout.addWidget(self.parts)
        self.hardware = QtGui.QLabel()
        self.hardware.setWordWrap(True)
        self.hardware.setTextInteractionFlags(QtCore.Qt.TextSelectableByMouse)
        self.hardware.hide()
        self.layout.addWidget(self.hardware)

        self._read_cells()
        self.style.currentIndexChanged.connect(self._style_changed)
        for box in self._bed_boxes():
            box.valueChanged.connect(self._bed_changed)
        self._show_status([("Choose the folder and press Export.", HINT_COLOR)])

    def getStandardButtons(self):  # noqa: N802 - FreeCAD's name
        return standard_buttons(QtGui.QDialogButtonBox.Close)

    # --- the Design cells ---------------------------------------------------------------

    def _bed_boxes(self):
        return (self.bed_x, self.bed_y, self.bed_z)

    def _has_cell(self, alias):
        return bool(self.sheet.getCellFromAlias(alias))

    def _read_cells(self):
        """Show the cells' values (without writing them back)."""
        style = str(self.sheet.get("joint_style")).strip() if self._has_cell("joint_style") \
            else "pin"
        index = self.style.findData(style)
        if index < 0:  # not a known style: shown as it is (the parts are in error)
            self.style.addItem(style, style)
            index = self.style.count() - 1
        self.style.blockSignals(True)
        self.style.setCurrentIndex(index)
        self.style.blockSignals(False)
        self.style.setToolTip(JOINT_STYLE_TIPS.get(style, "")
                              if self._has_cell("joint_style") else
                              "The Design sheet has no joint_style cell")
        try:
            values = bed_size(self.doc, self.motion)
        except ValueError as exc:
            values = None
            self._show_status([(error_text(exc), ERROR_COLOR)])
        for box, value in zip(self._bed_boxes(), values or ()):
            box.blockSignals(True)
            box.setValue(value)
            box.blockSignals(False)
        self._enable_cells(True)

    def _enable_cells(self, enabled):
        """The joint style and bed boxes editable (where the sheet has their cells)."""
        self.style.setEnabled(enabled and self._has_cell("joint_style"))
        for box, name in zip(self._bed_boxes(), self.BED_CELLS):
            box.setEnabled(enabled and self._has_cell(name))

    def joint_style(self):
        return self.style.currentData()

    def set_joint_style(self, style):
        """Choose a joint style as the user does (writes the cell, rebuilds the parts)."""
        index = self.style.findData(style)
        if index < 0:
            raise ValueError(f"joint style must be one of "
                             f"{', '.join(JOINT_STYLE_TIPS)} (got {style!r})")
        self.style.setCurrentIndex(index)
        return self.invalid_parts()

    def _style_changed(self, index):
        style = self.style.itemData(index)
        self.style.setToolTip(JOINT_STYLE_TIPS.get(style, ""))
        if self.running or style == str(self.sheet.get("joint_style")).strip():
            return
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.BusyCursor)
        try:
            with workflow.transaction(self.doc, "Set joint style"):
                self.sheet.set(self.sheet.getCellFromAlias("joint_style"), style)
                self.doc.recompute()
        except Exception as exc:  # noqa: BLE001 - said in the status
            self._show_status([(f"Cannot set the joint style: {error_text(exc)}",
                                ERROR_COLOR)])
            self._read_cells()
            return
        finally:
            QtGui.QApplication.restoreOverrideCursor()
        bad = self.invalid_parts()
        if bad:
            self._show_status([(f"Joint style {style}: some parts are not valid (change the "
                                "style back or undo):", ERROR_COLOR)]
                              + [(f"{label}: {why}", ERROR_COLOR) for label, why in bad])
        else:
            self._show_status([(f"Joint style {style}: links and pins rebuilt.", OK_COLOR)])

    def invalid_parts(self):
        """(label, reason) of the links and pins that are in error."""
        return invalid_objects(list(self.links) + list(joint_pins(self.doc, self.motion)))

    def bed_values(self):
        return tuple(box.value() for box in self._bed_boxes())

    def _bed_changed(self, *_):
        if self.running:
            return
        try:
            current = bed_size(self.doc, self.motion)
        except ValueError:
            current = (None, None, None)
        # a cell more precise than the box's decimals is only written when it is changed
        changes = [(name, box.value()) for name, box, old in
                   zip(self.BED_CELLS, self._bed_boxes(), current)
                   if self._has_cell(name) and (old is None or abs(box.value() - old)
                                                > 0.5 * 10.0 ** -box.decimals())]
        if not changes:
            return
        try:
            with workflow.transaction(self.doc, "Set bed size"):
                for name, value in changes:
                    self.sheet.set(self.sheet.getCellFromAlias(name), f"={value:g} mm")
                self.doc.recompute()
        except Exception as exc:  # noqa: BLE001
            self._show_status([(f"Cannot set the bed size: {error_text(exc)}", ERROR_COLOR)])
            return
        bed = " \N{MULTIPLICATION SIGN} ".join(f"{v:g}" for v in self.bed_values())
        self._show_status([(f"Bed {bed} mm.", OK_COLOR)])

    # --- export -------------------------------------------------------------------------

    def browse(self):
        """Choose the folder in a dialog; the chosen folder (or None)."""
        start = os.path.expanduser(self.folder.text().strip())
        while start and not os.path.isdir(start) and os.path.dirname(start) != start:
            start = os.path.dirname(start)
        folder = QtGui.QFileDialog.getExistingDirectory(self.form, self.TITLE,
                                                        start or os.path.expanduser("~"))
        if not folder:
            return None
        self.folder.setText(folder)
        return folder

    def _show_status(self, lines):
        colors = {color for _, color in lines}
        self.status.kind = "error" if ERROR_COLOR in colors else \
            "hint" if colors == {HINT_COLOR} else "ok"
        self.status.setText(_html_lines(lines))
        self.status.setStyleSheet("")
        self.status.setToolTip("")

    def status_text(self):
        """The status as plain text (lines)."""
        doc = QtGui.QTextDocument()
        doc.setHtml(self.status.text())
        return doc.toPlainText()

    def _set_running(self, running):
        super()._set_running(running)
        for widget in (self.plates, self.folder, self.browse_button):
            widget.setEnabled(not running)
        self._enable_cells(not running)
        self.plate_format.setEnabled(not running and self.plates.isChecked())

    def _progress(self, fraction, text):
        """export_mechanism's callback (see _LongWorkPanel); the last step always goes on."""
        live = super()._progress(fraction, str(text)[:1].upper() + str(text)[1:])
        return float(fraction) >= 1.0 or live

    def _folder(self):
        folder = os.path.expanduser(self.folder.text().strip())
        if not folder:
            raise ValueError("Choose a folder to write the files into.")
        return export.prepare_folder(os.path.abspath(folder))

    def run(self):
        """Export with the panel's settings; the MechanismExport, or None (cancelled, or an
        error: said in the status)."""
        if self.running or self.closed:
            return None
        self.result = None
        self.progress.setValue(0)
        self._read_cells()  # the cells as they are now (an undo may have changed them)
        self.parts.clear()
        self.hardware.hide()
        try:
            folder = self._folder()
        except (ValueError, OSError) as exc:
            self.step_label.setText("")
            self._show_status([(error_text(exc), ERROR_COLOR)])
            return None
        plates = self.plates.isChecked()
        plate_format = self.plate_format.currentData() if plates else "3mf"
        self._show_status([(f"Exporting into {folder}\N{HORIZONTAL ELLIPSIS}", OK_COLOR)])
        try:
            result, elapsed = self.run_work(
                lambda: export.export_mechanism(self.doc, folder, plates=plates,
                                                plate_format=plate_format,
                                                progress=self._progress, motion=self.motion),
                "Preparing the parts\N{HORIZONTAL ELLIPSIS}")
        except Exception as exc:  # noqa: BLE001 - said in the status and the report view
            if self._cancel_requested and isinstance(exc, RuntimeError) and \
                    str(exc) == "cancelled":
                self.step_label.setText("Cancelled")
                self._show_status([("Export cancelled: files already written stay in "
                                    f"{folder}.", ERROR_COLOR)])
            else:
                self.step_label.setText("Export failed")
                text = error_text(exc)
                App.Console.PrintError(f"{self.TITLE}: {text}\n")
                self._show_status([(f"Export failed: {text}", ERROR_COLOR)])
            return None
        self.result = result
        self.step_label.setText(f"Done in {elapsed:.1f} s")
        self._show_result(result, folder)
        App.Console.PrintMessage(f"{self.TITLE}: wrote {len(result.paths)} files into "
                                 f"{folder}\n")
        return result

    export = run

    def _show_result(self, result, folder):
        job = result.job
        names = [os.path.basename(p) for p in result.paths]
        plate_files = [n for n in names if n.startswith("plate_")]
        lines = [(f"Wrote {len(result.paths)} files into the folder "
                  f"{os.path.basename(folder) or folder}:", OK_COLOR),
                 (f"{sum(n.endswith('.stl') and n not in plate_files for n in names)} STL "
                  f"and {sum(n.endswith('.step') for n in names)} STEP files of the printed "
                  "parts", OK_COLOR)]
        if plate_files:
            for name, plate in zip(plate_files, job.plates):
                lines.append((f"{name}: {len(plate)} part(s)", OK_COLOR))
        else:
            lines.append(("No plates (laying out is off)", OK_COLOR))
        lines.append((", ".join(n for n in names if n in ("parts.csv", "parts.txt",
                                                           "design.csv")), OK_COLOR))
        if result.removed:
            lines.append((f"Removed {len(result.removed)} files of the earlier export there "
                          "that this one does not write again: "
                          + ", ".join(os.path.basename(p) for p in result.removed),
                          WARNING_COLOR))
        lines += [(f"\N{WARNING SIGN} {w}", WARNING_COLOR) for w in result.warnings]
        self._show_status(lines)
        self.status.setToolTip(folder)
        self._fill_parts(job)

    def _fill_parts(self, job):
        self.parts.clear()
        right = int(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter)
        for k, part in enumerate(job.parts):
            item = QtGui.QTreeWidgetItem(part_row(job, k))
            item.setToolTip(0, f"{part.text()}\n{part.reason}")
            for col in range(1, len(PART_COLUMNS)):
                item.setTextAlignment(col, right)
            if not job.plate_of(k):
                for col in range(len(PART_COLUMNS)):
                    item.setForeground(col, QtGui.QBrush(QtGui.QColor(WARNING_COLOR)))
            self.parts.addTopLevelItem(item)
        for col in range(len(PART_COLUMNS)):
            self.parts.resizeColumnToContents(col)
        if job.hardware:
            self.hardware.setText("Hardware to buy:\n" + "\n".join(
                f"{count} \N{MULTIPLICATION SIGN} {text}" for text, count in job.hardware))
            self.hardware.show()
        else:
            self.hardware.setText("")
            self.hardware.hide()

    def hardware_lines(self):
        """The hardware list shown after an export (one text per kind of part)."""
        return self.hardware.text().splitlines()[1:]
