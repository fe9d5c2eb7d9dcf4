# SPDX-License-Identifier: GPL-3.0-or-later
"""What the task panels share: message boxes, spin boxes, the status area at the top of
every panel, the "?" button, the undo step, the panel base classes.

Every panel's form is: a compact status area with the "?" button at the top (always in
sight), then the panel's body, which scrolls inside the panel when the task view is too
small, so that the status and the task dialog's OK / Cancel stay visible.  Return / Enter
anywhere in a panel only takes what was typed; it never presses OK.
"""

import importlib
import time

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from .. import resources

OK_COLOR = "#1b5e20"
ERROR_COLOR = "#b00020"
WARNING_COLOR = "#b35900"
HINT_COLOR = "#555555"


# --- messages ---------------------------------------------------------------------------------

def show_error(title, message):
    """An error for the user: report view and a message box with the message (no
    traceback).  Tests replace this function (widgets.show_error) to collect the messages."""
    App.Console.PrintError(f"{title}: {message}\n")
    QtGui.QMessageBox.critical(Gui.getMainWindow(), title, str(message))


def show_info(title, message):
    """A result for the user: report view and an information box (widgets.show_info)."""
    App.Console.PrintMessage(f"{title}: {message}\n")
    QtGui.QMessageBox.information(Gui.getMainWindow(), title, str(message))


def error_text(exc):
    """The message of an exception (for an OSError the reason, which names the path); its
    type too when it is neither a ValueError nor an OSError (a bug, not bad input)."""
    if isinstance(exc, ValueError):
        return str(exc)
    if isinstance(exc, OSError) and exc.strerror:
        name = exc.filename
        return exc.strerror if not name or str(name) in exc.strerror else \
            f"{exc.strerror}: {name}"
    return f"{type(exc).__name__}: {exc}"


_active = [None]


class _DocumentWatch:
    """Document observer: when the document of the open panel is closed under it (its tab's
    X while the panel is open), the panel stops and closes before anything of it touches
    the deleted objects again (Panel.document_closed)."""

    def slotDeletedDocument(self, doc):  # noqa: N802 - FreeCAD's name
        panel = _active[0]
        if panel is None or panel.closed:
            return
        mine = getattr(panel, "doc", None)
        try:
            same = mine is not None and mine.Name == doc.Name
        except Exception:  # noqa: BLE001 - the panel's document is already gone
            same = True
        if same:
            panel.document_closed()


_watch = []


def show_panel(panel):
    """Open a task panel; ValueError if another one is open."""
    if Gui.Control.activeDialog():
        raise ValueError("Another task panel is open: close it first (OK or Cancel).")
    if not _watch:
        _watch.append(_DocumentWatch())
        App.addDocumentObserver(_watch[0])
    Gui.Control.showDialog(panel)
    _active[0] = panel
    return panel


def active_panel():
    """The workbench's task panel that is open now (for macros and tests), or None."""
    panel = _active[0]
    return panel if panel is not None and not panel.closed else None


def fit_view():
    if Gui.ActiveDocument is not None:
        Gui.SendMsgToActiveView("ViewFit")


# --- small widgets ----------------------------------------------------------------------------

def plot_canvas():
    """(Figure, Qt canvas widget) of matplotlib for a panel's plot, or (None, reason) when
    matplotlib or its Qt backend is missing (the panel then works without the plot)."""
    try:
        from matplotlib.figure import Figure
        try:  # matplotlib >= 3.5: the Qt binding that is loaded (Qt5 or Qt6)
            from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg as Canvas
        except ImportError:
            from matplotlib.backends.backend_qt5agg import FigureCanvasQTAgg as Canvas
    except Exception as exc:  # noqa: BLE001 - any import problem: no plot, panel works
        return None, f"{type(exc).__name__}: {exc}"
    figure = Figure(figsize=(4.0, 2.6), dpi=90)
    canvas = Canvas(figure)
    canvas.setMinimumHeight(230)
    canvas.setSizePolicy(QtGui.QSizePolicy.Expanding, QtGui.QSizePolicy.Expanding)
    return figure, canvas


def spin(minimum, maximum, value, decimals=3, suffix="", step=1.0, special=None):
    box = QtGui.QDoubleSpinBox()
    box.setRange(minimum, maximum)
    box.setDecimals(decimals)
    box.setSingleStep(step)
    box.setValue(value)
    if suffix:
        box.setSuffix(suffix)
    if special:
        box.setSpecialValueText(special)
    return box


def button(text, slot, tip=""):
    """A push button that Return never presses as the default one."""
    out = QtGui.QPushButton(text)
    out.setAutoDefault(False)
    out.setDefault(False)
    if tip:
        out.setToolTip(tip)
    out.clicked.connect(lambda *_: slot())
    return out


def progress_bar(steps):
    bar = QtGui.QProgressBar()
    bar.setRange(0, steps)
    bar.setValue(0)
    return bar


class SteadyLabel(QtGui.QLabel):
    """A word-wrapped label that never gets lower while it is shown: it keeps the height
    of the longest text it has shown at its width, so that the buttons under it stay where
    they are when a job's shorter status replaces a longer one."""

    def __init__(self, text=""):
        super().__init__(text)
        self.setWordWrap(True)

    def setText(self, text):  # noqa: N802 - Qt's name
        if self.isVisible():
            self._hold(self.height())          # the height the text so far was given
        super().setText(text)
        if self.isVisible():
            self._hold(self.heightForWidth(self.width()))

    def _hold(self, height):
        if height > self.minimumHeight():
            self.setMinimumHeight(height)


def status_label():
    """A status line of the status area: wraps, selectable; its colour says what it is."""
    label = SteadyLabel()
    label.setTextInteractionFlags(QtCore.Qt.TextSelectableByMouse)
    label.setFrameShape(QtGui.QFrame.StyledPanel)
    label.setMargin(3)
    label.kind = "hint"
    return label


def set_status(label, text, ok):
    """Show `text` as a result (ok True), an error (False) or a hint (None)."""
    label.kind = "hint" if ok is None else "ok" if ok else "error"
    label.setText(text)
    color = {"hint": HINT_COLOR, "ok": OK_COLOR, "error": ERROR_COLOR}[label.kind]
    label.setStyleSheet(f"color: {color};")


def standard_buttons(*buttons):
    """An int for getStandardButtons (PySide2 and PySide6 enums)."""
    out = 0
    for b in buttons:
        try:
            out |= int(b)
        except TypeError:
            out |= int(b.value)
    return out


def debounce(slot, msec=250):
    timer = QtCore.QTimer()
    timer.setSingleShot(True)
    timer.setInterval(msec)
    timer.timeout.connect(slot)
    return timer


class UndoStep:
    """A transaction opened at the first change, committed on OK, aborted on Cancel."""

    def __init__(self, doc, name):
        self.doc = doc
        self.name = name
        self.is_open = False

    def begin(self):
        if not self.is_open:
            self.doc.openTransaction(self.name)
            self.is_open = True

    def commit(self):
        if self.is_open:
            self.doc.commitTransaction()
            self.is_open = False

    def abort(self):
        if self.is_open:
            self.doc.abortTransaction()
            self.is_open = False


# --- the panel's frame ------------------------------------------------------------------------

_ENTER_KEYS = (QtCore.Qt.Key_Return, QtCore.Qt.Key_Enter)


class _KeepEnter(QtCore.QObject):
    """Event filter on a panel's form: a Return / Enter that no widget of the form took (a
    spin box or line edit has taken the typed value by then) stops here, so that the task
    view does not press its default button and close the panel."""

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        return event.type() == QtCore.QEvent.KeyPress and event.key() in _ENTER_KEYS


def _task_view(widget):
    """The scroll area of FreeCAD's task view that shows `widget` (the nearest one around
    it), or None."""
    parent = widget.parentWidget()
    while parent is not None and not isinstance(parent, QtGui.QScrollArea):
        parent = parent.parentWidget()
    return parent


class FitScroll(QtGui.QScrollArea):
    """The panel's body: scrolls inside the panel, as high as the task view leaves room for
    (after the task dialog's buttons, the panel's title and its status area), so that the
    task view itself does not scroll them out of sight.  With `fill`, it asks for all of
    that room, so that the body's growing widgets (tables, plots) take the task view's
    empty space below."""

    MIN_HEIGHT = 120

    def __init__(self, body, fill=False):
        super().__init__()
        self.setWidget(body)
        self.setWidgetResizable(True)
        self.setFrameShape(QtGui.QFrame.NoFrame)
        self.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAsNeeded)
        self.view = None
        self.fill = fill
        self._room = 0
        self._pending = False
        self._excess = 0

    def sizeHint(self):  # noqa: N802 - Qt's name
        """All of the body (a scroll area's own hint stops at 24 lines); with `fill`, at
        least the room the task view leaves."""
        hint = self.widget().sizeHint()
        height = hint.height() + 2 * self.frameWidth()
        return QtCore.QSize(hint.width() + self.verticalScrollBar().sizeHint().width(),
                            max(height, self._room) if self.fill else height)

    def showEvent(self, event):  # noqa: N802 - Qt's name
        super().showEvent(event)
        view = _task_view(self)
        if view is not None and view is not self.view:
            self.view = view
            view.viewport().installEventFilter(self)
            if view.widget() is not None:
                view.widget().installEventFilter(self)
        self.refit()

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        """The task view's viewport resized or its content laid out again: fit."""
        if obj is not self.widget() and \
                event.type() in (QtCore.QEvent.Resize, QtCore.QEvent.LayoutRequest):
            self.refit()
        return super().eventFilter(obj, event)

    def refit(self):
        """Fit to the task view once the events now queued are handled."""
        if not self._pending:
            self._pending = True
            QtCore.QTimer.singleShot(0, self.fit)

    def _hint(self):
        hint = max(self.sizeHint().height(), self.minimumSizeHint().height())
        return min(hint, self.maximumHeight())

    def fit(self):
        """Set the largest height that keeps the whole task panel in the task view: the
        room the other parts' size hints leave, less what the task view still scrolls
        (wrapped labels are taller than their hints say)."""
        self._pending = False
        try:
            self._fit()
        except RuntimeError:  # the panel or the task view is gone (the dialog closed)
            pass

    def _fit(self):
        view = self.view
        content = view.widget() if view is not None else None
        if content is None or not self.isVisible():
            return
        others = content.sizeHint().height() - self._hint()
        room = view.viewport().height() - others - 4 - self._excess
        overflow = view.verticalScrollBar().maximum()
        if overflow > 0 and self.MIN_HEIGHT < self.maximumHeight() <= room + 1:
            self._excess += overflow
            room -= overflow
        elif overflow == 0 and self._excess > 0:
            # room left below everything the task view shows: give back what an earlier
            # overflow took (a transient one while the task view was laid out)
            gap = view.viewport().height() - _shown_bottom(content)
            if gap > 8:
                given = min(self._excess, gap - 4)
                self._excess -= given
                room += given
        room = max(room, self.MIN_HEIGHT)
        changed = False
        if abs(room - self.maximumHeight()) > 1:
            self.setMaximumHeight(room)
            changed = True
        if self.fill and abs(room - self._room) > 1:
            self._room = room
            self.updateGeometry()
            changed = True
        if changed:          # look again once the task view is laid out with the new height
            QtCore.QTimer.singleShot(50, self.refit)


def _shown_bottom(content):
    """The lowest bottom edge (in content's coordinates) of content's visible child
    widgets: below it the task view is empty."""
    bottoms = [child.geometry().bottom() + 1 for child in content.children()
               if isinstance(child, QtGui.QWidget) and child.isVisible()]
    return max(bottoms, default=0)


class Panel:
    """Common part: the form (status area and "?" at the top, the scrolling body below),
    title and icon, closing the dialog once.  Subclasses add their widgets to self.layout
    (the body) and status widgets with self.add_status(widget)."""

    TITLE = ""
    ICON = "RationalLinkages.svg"
    HELP = None  # the section of the help page
    FILL = False  # the body takes all of the task view's height (FitScroll's fill)

    def __init__(self):
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(self.TITLE)
        self.form.setWindowIcon(QtGui.QIcon(resources.icon_path(self.ICON)))
        outer = QtGui.QVBoxLayout(self.form)
        outer.setContentsMargins(0, 0, 0, 0)
        header = QtGui.QHBoxLayout()
        self.status_area = QtGui.QVBoxLayout()
        self.status_area.setSpacing(3)
        header.addLayout(self.status_area, 1)
        self.help_button = QtGui.QToolButton()
        self.help_button.setText("?")
        self.help_button.setToolTip(f"Help on \"{self.TITLE}\"")
        self.help_button.clicked.connect(lambda *_: self.help())
        header.addWidget(self.help_button, 0, QtCore.Qt.AlignTop)
        outer.addLayout(header)
        self.status = self.add_status(status_label())
        body = QtGui.QWidget()
        self.layout = QtGui.QVBoxLayout(body)
        self.layout.setContentsMargins(0, 0, 4, 0)
        self.body = FitScroll(body, self.FILL)
        outer.addWidget(self.body, 1)
        self._keep_enter = _KeepEnter(self.form)
        self.form.installEventFilter(self._keep_enter)
        self.closed = False

    def add_status(self, widget):
        """Add a widget to the status area at the top; returns it."""
        self.status_area.addWidget(widget)
        return widget

    def help(self):
        """Open the help page at this panel's section; False without freecad_rl.help."""
        try:
            rl_help = importlib.import_module(__package__.rpartition(".")[0] + ".help")
        except ImportError:
            App.Console.PrintWarning("Rational Linkages: no help page installed\n")
            return False
        rl_help.open_help(self.HELP)
        return True

    def document_closed(self):
        """Its document was closed: stop every timer of the panel, drop its open undo steps
        (their document is gone), stop running work, and close."""
        for value in vars(self).values():
            if isinstance(value, QtCore.QTimer):
                value.stop()
            elif isinstance(value, UndoStep):
                value.is_open = False
        if getattr(self, "running", False):
            self._cancel_requested = True
        self._close()

    def _close(self):
        if not self.closed:
            self.closed = True
            if _active[0] is self:
                _active[0] = None
            if Gui.Control.activeDialog():
                Gui.Control.closeDialog()

    def _error(self, exc_or_text):
        text = exc_or_text if isinstance(exc_or_text, str) else error_text(exc_or_text)
        show_error(self.TITLE, text)


class LongWorkPanel(Panel):
    """A panel that runs long work with a progress bar and Cancel: the bar and the step
    under way are in the status area.  The work runs with self.running True and calls
    _progress(fraction, text), which returns False once Cancel was pressed."""

    PROGRESS_STEPS = 1000

    def __init__(self):
        super().__init__()
        self.running = False
        self._cancel_requested = False
        self.progress_calls = 0
        self.progress = self.add_status(progress_bar(self.PROGRESS_STEPS))
        self.step_label = SteadyLabel("\N{NO-BREAK SPACE}")   # a line high from the start
        self.add_status(self.step_label)

    def add_run_buttons(self, run_text, run_tip, cancel_tip):
        """Add the row of the Run button (self.run) and the Cancel button (enabled while
        the work runs): self.run_button, self.cancel_button."""
        row = QtGui.QHBoxLayout()
        self.run_button = button(run_text, self.run, run_tip)
        self.cancel_button = button("Cancel", self.cancel, cancel_tip)
        self.cancel_button.setEnabled(False)
        row.addWidget(self.run_button)
        row.addWidget(self.cancel_button)
        self.layout.addLayout(row)

    def _set_running(self, running):
        """Enable Run or Cancel; subclasses also lock the inputs the work reads."""
        self.running = running
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)

    def run_work(self, work, step_text):
        """Run work() (which reports through self._progress) with the bar at 0, `step_text`
        under it, the busy cursor and the panel locked; (work's result, seconds).  Its
        exception propagates once the panel is unlocked, with the bar back at 0."""
        self._cancel_requested = False
        self.progress_calls = 0
        self.progress.setValue(0)
        self.step_label.setText(step_text)
        self._set_running(True)
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.BusyCursor)
        start = time.perf_counter()
        try:
            result = work()
        except BaseException:
            self.progress.setValue(0)
            raise
        finally:
            QtGui.QApplication.restoreOverrideCursor()
            self._set_running(False)
        self.progress.setValue(self.PROGRESS_STEPS)
        return result, time.perf_counter() - start

    def _progress(self, fraction, text):
        """The work's callback: show the progress, keep the UI live; False when Cancel was
        pressed (the work stops)."""
        self.progress_calls += 1
        if not self.closed:
            self.progress.setValue(int(round(float(fraction) * self.PROGRESS_STEPS)))
            self.step_label.setText(str(text))
        QtGui.QApplication.processEvents()
        return not self._cancel_requested

    def cancel(self):
        """Stop the running work (its callback returns False); True if it was running."""
        if not self.running:
            return False
        self._cancel_requested = True
        self.step_label.setText("Cancelling\N{HORIZONTAL ELLIPSIS}")
        return True

    def accept(self):
        if self.running:
            return False
        self._close()
        return True

    def reject(self):
        """Cancel / Close: stops the running work (the panel stays open), else closes the
        panel."""
        if self.running:
            self.cancel()
            return False
        self._close()
        return True
