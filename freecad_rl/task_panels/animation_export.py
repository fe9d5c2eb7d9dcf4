# SPDX-License-Identifier: GPL-3.0-or-later
"""Export animation: one cycle of the mechanism as a GIF or MP4 file, with progress and
Cancel."""

import os

import FreeCAD as App
from PySide import QtGui

from .. import animation
from ..mechanism_document import mechanism_parts
from .widgets import LongWorkPanel, button, error_text, set_status, standard_buttons

FILE_FILTER = "Animated GIF (*.gif);;MP4 video, H.264 (*.mp4)"
CURRENT_VIEW = "Current view"
FITTED_VIEW = "Current direction, fitted to the cycle"


def default_animation_path(doc):
    """<document label>.gif beside the document's file (in the home folder for a document
    never saved)."""
    name = "".join("_" if c in '\\/:*?"<>|' else c for c in (doc.Label or doc.Name)).strip()
    folder = os.path.dirname(doc.FileName) if getattr(doc, "FileName", "") else \
        os.path.expanduser("~")
    return os.path.join(folder, f"{name or 'mechanism'}.gif")


def _int_box(low, high, value, suffix="", tip=""):
    box = QtGui.QSpinBox()
    box.setRange(low, high)
    box.setValue(value)
    if suffix:
        box.setSuffix(suffix)
    if tip:
        box.setToolTip(tip)
    return box


class AnimationExportPanel(LongWorkPanel):
    """One full cycle of the driving joint rendered from the 3D view into a GIF or an MP4
    file (animation.export_animation): file (by its extension), frames, frames per second,
    width and height in pixels, the view (the 3D view's direction fitted to the cycle, the
    default; its camera as it is; or a standard view fitted to the cycle).  Export (or OK, which then closes the panel) writes the file with a
    progress bar; Cancel stops it and leaves no file (an old one intact).  The document
    does not change.  Errors are said in the status.  For tests: path (line edit), frames,
    fps, width, height (spin boxes), view (combo box), browse(), run() / export() (the
    path written, or None), result, elapsed (s), running, cancel(), cancel_button,
    status, step_label, progress, progress_calls, accept(), reject()."""

    TITLE = "Export animation"
    ICON = "ExportAnimation.svg"
    HELP = "export-animation"

    def __init__(self, doc, motion=None, path=None):
        super().__init__()
        self.doc = doc
        self.motion = mechanism_parts(doc, motion)[0]  # ValueError without one
        self.result = None
        self._exported = None      # the settings of the last export that wrote its file
        self.elapsed = None
        intro = QtGui.QLabel("Renders one full turn of the driving joint from the 3D view "
                             "into an animated GIF or an MP4 video (by the file's "
                             "extension). The document does not change.")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)

        group = QtGui.QGroupBox("Animation")
        form = QtGui.QFormLayout(group)
        self.frames = _int_box(animation.MIN_FRAMES, animation.MAX_FRAMES, 120,
                               tip="Frames over one turn of joint 0 (frame k at 360 k / "
                                   "frames degrees); the animation loops")
        self.fps = _int_box(int(animation.MIN_FPS), int(animation.MAX_FPS), 30, " fps",
                            f"Frames per second (a GIF at most {animation.MAX_GIF_FPS:g})")
        self.width = _int_box(animation.MIN_SIDE, animation.MAX_SIDE, 800, " px",
                              "Width of the frames (even for MP4)")
        self.height = _int_box(animation.MIN_SIDE, animation.MAX_SIDE, 600, " px",
                               "Height of the frames (even for MP4)")
        self.view = QtGui.QComboBox()
        self.view.addItem(FITTED_VIEW, animation.FITTED_VIEW)
        self.view.addItem(CURRENT_VIEW, None)
        for name in animation.STANDARD_VIEWS:
            self.view.addItem(f"{name} (fitted to the cycle)", name)
        self.view.setToolTip("The 3D view's direction with the whole cycle filling the "
                             "frame (the default), the 3D view's camera as it is, or a "
                             "standard view fitted to the whole cycle; the 3D view is as it "
                             "was afterwards")
        form.addRow("Frames", self.frames)
        form.addRow("Speed", self.fps)
        form.addRow("Width", self.width)
        form.addRow("Height", self.height)
        form.addRow("View", self.view)
        self.layout.addWidget(group)

        out = QtGui.QGroupBox("File")
        out_row = QtGui.QHBoxLayout(out)
        self.path = QtGui.QLineEdit(path or default_animation_path(doc))
        self.path.setToolTip("The file written: .gif (animated GIF) or .mp4 (H.264 video, "
                             "needs ffmpeg); a file of that name is replaced")
        self.browse_button = button("Browse\N{HORIZONTAL ELLIPSIS}", self.browse)
        out_row.addWidget(self.path, 1)
        out_row.addWidget(self.browse_button)
        self.layout.addWidget(out)
        self.add_run_buttons("Export", "Render the frames and write the file",
                             "Stop the export (no file is written, an old one stays)")
        self.layout.addStretch(1)
        set_status(self.status, "Choose the file and press Export or OK.", None)

    def getStandardButtons(self):  # noqa: N802 - FreeCAD's name
        return standard_buttons(QtGui.QDialogButtonBox.Ok, QtGui.QDialogButtonBox.Cancel)

    def browse(self):
        """Choose the file in a dialog; the chosen path (or None)."""
        start = os.path.expanduser(self.path.text().strip()) or default_animation_path(
            self.doc)
        path, chosen = QtGui.QFileDialog.getSaveFileName(self.form, self.TITLE, start,
                                                         FILE_FILTER)
        if not path:
            return None
        if not os.path.splitext(path)[1]:
            path += ".mp4" if "mp4" in chosen else ".gif"
        self.path.setText(path)
        return path

    def _set_running(self, running):
        super()._set_running(running)
        for widget in (self.frames, self.fps, self.width, self.height, self.view,
                       self.path, self.browse_button):
            widget.setEnabled(not running)

    def run(self):
        """Export with the panel's settings; the path written, or None (cancelled, or an
        error: said in the status)."""
        if self.running or self.closed:
            return None
        self.result = self.elapsed = None
        frames = self.frames.value()

        def progress(done, total):
            preparing = total - frames
            text = (f"Frame {done - preparing} of {frames}" if done > preparing else
                    f"Preparing the view and the colours ({done} of {preparing})")
            return self._progress(done / total, text)

        path = self.path.text().strip()
        set_status(self.status, f"Exporting {os.path.basename(path) or path}"
                   "\N{HORIZONTAL ELLIPSIS}", True)
        try:
            result, elapsed = self.run_work(
                lambda: animation.export_animation(
                    self.doc, path, frames=frames, fps=self.fps.value(),
                    size=(self.width.value(), self.height.value()),
                    view=self.view.currentData(), motion=self.motion, progress=progress),
                "Starting\N{HORIZONTAL ELLIPSIS}")
        except Exception as exc:  # noqa: BLE001 - said in the status and the report view
            if self._cancel_requested and isinstance(exc, RuntimeError) and \
                    str(exc) == animation.CANCELLED:
                self.step_label.setText("Cancelled")
                set_status(self.status, "Export cancelled: no file was written (a file "
                           "that was there is unchanged).", False)
            else:
                self.step_label.setText("Export failed")
                text = error_text(exc)
                App.Console.PrintError(f"{self.TITLE}: {text}\n")
                set_status(self.status, f"Export failed: {text}", False)
            return None
        self.result, self.elapsed = result, elapsed
        self._exported = self.settings()
        size = os.path.getsize(result)
        self.step_label.setText(f"Done in {elapsed:.1f} s")
        set_status(self.status, f"Wrote {os.path.basename(result)}: {frames} frames of "
                   f"{self.width.value()} \N{MULTIPLICATION SIGN} {self.height.value()} "
                   f"pixels, {size / 1024:.0f} kB, in {elapsed:.1f} s.", True)
        self.status.setToolTip(result)
        App.Console.PrintMessage(f"{self.TITLE}: wrote {result} in {elapsed:.1f} s\n")
        return result

    export = run

    def settings(self):
        """What an export reads from the panel: path, frames, fps, size, view."""
        return (self.path.text().strip(), self.frames.value(), self.fps.value(),
                self.width.value(), self.height.value(), self.view.currentData())

    def accept(self):
        """OK: export, then close (the panel stays open after an error or a cancel).  Right
        after an Export with the same settings, OK only closes: the file is written."""
        if self.running:
            return False
        if self.result is None or self._exported != self.settings():
            if self.run() is None:
                return False
        self._close()
        return True
