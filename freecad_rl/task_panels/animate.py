# SPDX-License-Identifier: GPL-3.0-or-later
"""Animate a mechanism: angle slider, play / pause, speed, loop, and the plot of every
joint's angle against the driving angle with a cursor at the current angle."""

import collections
import math
import time

import FreeCADGui as Gui
from PySide import QtCore, QtGui

from kinematics.motion_plot import draw_joint_angles
from kinematics.motion_study import motion_table

from .. import preferences, workflow
from ..clearance_doc import document_mechanism
from ..mechanism_document import mechanism_parts
from .widgets import Panel, UndoStep, button, error_text, plot_canvas, set_status, spin

HINT = "Drag the slider, type an angle or press Play."


class _FrameCounter(QtCore.QObject):
    """Event filter on the 3D view's viewport: the times of the frames it paints."""

    def __init__(self):
        super().__init__()
        self.times = collections.deque(maxlen=1000)

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        if event.type() == QtCore.QEvent.Paint:
            self.times.append(time.perf_counter())
        return False


def _view_3d(doc):
    """The document's active 3D view, or None."""
    gui_doc = Gui.getDocument(doc.Name) if doc is not None else None
    view = getattr(gui_doc, "ActiveView", None)
    return view if hasattr(view, "graphicsView") and hasattr(view, "redraw") else None


class AnimatePanel(Panel):
    """Angle slider (0-360 degrees of joint 0), play/pause, speed, loop.  OK keeps the angle,
    Cancel restores the original one.  While playing, the status shows the display rate
    (the frames the 3D view painted in the last second) and the cost of a model update;
    each step asks the 3D view for one frame, which it paints before the next step.  The
    speed starts at the user's preference (animation_speed).  Below, every joint's angle
    over the cycle (kinematics.motion_study, in closed form) with a cursor at the current
    angle that moves with it: drawn over the plot kept from its last full draw, which is
    not drawn again.  For tests: set_angle(deg), play(), pause(), tick(dt),
    display_rate(), accept(), reject(); frame_times holds the cost (s) of each model
    update, shown_at the time of each; figure, canvas, cursor and cursor_angle() (None
    without matplotlib or a motion table: plot_note says why), table (the MotionTable
    plotted)."""

    TITLE = "Animate mechanism"
    ICON = "Animate.svg"
    HELP = "animate"
    FRAME_MS = 30
    RATE_WINDOW = 1.0  # s: the display rate is measured over the last second
    STATUS_EVERY = 0.5  # s between updates of the status while playing
    PLOT_SAMPLES = 361

    def __init__(self, doc, motion=None):
        super().__init__()
        self.doc = doc
        self.motion = mechanism_parts(doc, motion)[0]  # ValueError without one
        self.original_angle = float(self.motion.Angle)
        self.undo = UndoStep(doc, "Animate mechanism")
        self.frame_times = []
        self.shown_at = collections.deque()
        self._last = None
        self._playing_since = None
        self._status_at = 0.0
        self.painted = _FrameCounter()
        self.view = self.viewport = None
        self.fps = self.status
        set_status(self.status, HINT, None)
        row = QtGui.QHBoxLayout()
        self.slider = QtGui.QSlider(QtCore.Qt.Horizontal)
        self.slider.setRange(0, 3600)
        self.slider.setSingleStep(10)
        self.slider.setPageStep(150)
        self.angle = spin(0.0, 360.0, 0.0, 1, "\N{DEGREE SIGN}")
        row.addWidget(self.slider, 1)
        row.addWidget(self.angle)
        self.layout.addWidget(QtGui.QLabel("Angle of the driving joint 0"))
        self.layout.addLayout(row)
        controls = QtGui.QFormLayout()
        self.play_button = QtGui.QPushButton("Play")
        self.play_button.setAutoDefault(False)
        self.play_button.setCheckable(True)
        self.play_button.toggled.connect(self._toggled)
        self.speed = spin(1.0, 1440.0, preferences.defaults()["animation_speed"], 0,
                          "\N{DEGREE SIGN}/s", step=10.0)
        self.loop = QtGui.QCheckBox("Loop")
        self.loop.setChecked(True)
        controls.addRow(self.play_button)
        controls.addRow("Speed", self.speed)
        controls.addRow(self.loop)
        controls.addRow(button("Go to the selected object's Placement", self.go_to_selection,
                               "Move to the driving angle where the tool frame reaches the "
                               "selected object's Placement, or comes nearest to it"))
        self.layout.addLayout(controls)
        self._build_plot()
        self.layout.addStretch(1)
        self._show_angle(min(max(self.original_angle, 0.0), 360.0))
        self.slider.valueChanged.connect(lambda v: self.set_angle(v / 10.0))
        self.angle.valueChanged.connect(lambda v: self.set_angle(v))
        self.timer = QtCore.QTimer()
        self.timer.setTimerType(QtCore.Qt.PreciseTimer)
        self.timer.setInterval(self.FRAME_MS)
        self.timer.timeout.connect(self.tick)

    def _build_plot(self):
        """The joint-angle plot (or a note saying why there is none)."""
        self.figure = self.canvas = self.cursor = self.table = None
        self._plot_background = None
        group = QtGui.QGroupBox("Joint angles over one turn of joint 0")
        box = QtGui.QVBoxLayout(group)
        try:
            mechanism, scale = document_mechanism(self.doc, self.motion)
            table = motion_table(mechanism, self.PLOT_SAMPLES, scale)
            figure, canvas = plot_canvas()
            if figure is None:
                raise ValueError(f"matplotlib is not available ({canvas})")
            axes = figure.add_subplot(111)
            self.cursor = draw_joint_angles(axes, table, self._cursor_angle())
            self.cursor.set_animated(True)  # not in a full draw: blitted over the plot
            figure.tight_layout(pad=0.4)
        except Exception as exc:  # noqa: BLE001 - the panel works without its plot
            self.cursor = None
            self.plot_note = f"No joint-angle plot: {error_text(exc)}"
            note = QtGui.QLabel(self.plot_note)
            note.setWordWrap(True)
            box.addWidget(note)
        else:
            self.plot_note = ""
            self.figure, self.canvas, self.table = figure, canvas, table
            canvas.mpl_connect("draw_event", self._plot_drawn)
            canvas.setToolTip("Every joint's angle against the driving angle (joint 0); "
                              "the cursor is the current angle")
            box.addWidget(canvas)
        self.layout.addWidget(group)

    def _cursor_angle(self):
        return min(max(float(self.motion.Angle), 0.0), 360.0)

    def _plot_drawn(self, event):
        """After a full draw of the plot (shown, resized): keep it without the cursor,
        then draw the cursor into it (the canvas shows it when the draw is painted)."""
        self._plot_background = self.canvas.copy_from_bbox(self.figure.bbox)
        self.cursor.axes.draw_artist(self.cursor)

    def _move_cursor(self):
        """The cursor at the current angle: the plot kept from its last full draw, the
        cursor drawn over it (under a millisecond; a full draw takes tens), shown with
        the slider's next paint (update, not a repaint of its own)."""
        if self.cursor is None or self.closed:
            return
        deg = self._cursor_angle()
        self.cursor.set_xdata([deg, deg])
        if self._plot_background is None:  # not drawn yet
            self.canvas.draw_idle()
            return
        self.canvas.restore_region(self._plot_background)
        self.cursor.axes.draw_artist(self.cursor)
        self.canvas.update()

    def cursor_angle(self):
        """Where the plot's cursor is (degrees), or None without a plot."""
        return None if self.cursor is None else float(self.cursor.get_xdata()[0])

    def _show_angle(self, deg):
        """The slider and the spin box at `deg`; a widget already there is not redrawn."""
        for widget, value in ((self.slider, int(round(deg * 10))),
                              (self.angle, round(deg, self.angle.decimals()))):
            if widget.value() != value:
                widget.blockSignals(True)
                widget.setValue(value)
                widget.blockSignals(False)

    def current_angle(self):
        return float(self.motion.Angle)

    def set_angle(self, deg):
        """Move the mechanism to `deg` (joint 0) and redraw; True if it moved."""
        deg = float(deg)
        if self.closed or deg == float(self.motion.Angle):
            return False
        start = time.perf_counter()
        self.undo.begin()
        try:
            workflow.set_angle(self.doc, deg, self.motion)
        except Exception as exc:  # noqa: BLE001 - e.g. a link in error; keep animating
            self.pause()
            set_status(self.status, f"Cannot move: {error_text(exc)}", False)
            return False
        self._show_angle(deg)
        self._move_cursor()
        now = time.perf_counter()
        self.frame_times.append(now - start)
        self.shown_at.append(now)
        while self.shown_at and self.shown_at[0] < now - self.RATE_WINDOW:
            self.shown_at.popleft()
        return True

    def go_to_selection(self, placement=None):
        """Move to where the tool frame comes nearest to `placement` (default: the first
        selected object's global Placement); the status says how near.  The
        NearestMotionPose, or None (the status says why)."""
        if placement is None:
            chosen = [o for o in Gui.Selection.getSelection(self.doc.Name)
                      if hasattr(o, "Placement")]
            if not chosen:
                set_status(self.status, "Select an object with a Placement first.", False)
                return None
            getter = getattr(chosen[0], "getGlobalPlacement", None)
            placement = getter() if getter is not None else chosen[0].Placement
        try:
            found = workflow.nearest_motion_pose(self.doc, placement, self.motion)
        except Exception as exc:  # noqa: BLE001 - the status tells the user
            set_status(self.status, f"Cannot go there: {error_text(exc)}", False)
            return None
        self.pause()
        self.set_angle(math.degrees(float(found.angle)) % 360.0)
        away = (f"{found.translation_distance:.3g} mm and "
                f"{math.degrees(float(found.rotation_angle)):.3g}\N{DEGREE SIGN}")
        reached = found.translation_distance < 1e-6 * float(self.motion.Scale) and \
            float(found.rotation_angle) < 1e-6
        set_status(self.status, (f"The tool frame reaches that pose at "
                                 f"{self.current_angle():.2f}\N{DEGREE SIGN}." if reached
                                 else f"Nearest tool pose at {self.current_angle():.2f}"
                                 f"\N{DEGREE SIGN}: {away} away."), True)
        return found

    def display_rate(self, now=None):
        """Frames shown per second, over the second before `now` (perf_counter s; default
        this instant), or since Play if shorter: those the 3D view painted (the model
        updates without a 3D view)."""
        frames = self.painted.times if self.viewport is not None else self.shown_at
        if now is None:
            now = time.perf_counter()
        recent = [t for t in frames if t >= now - self.RATE_WINDOW]
        since = self._playing_since if self._playing_since is not None else 0.0
        span = min(self.RATE_WINDOW, now - since)
        return len(recent) / span if span > 0 else 0.0

    def play(self):
        self.play_button.setChecked(True)

    def pause(self):
        self.play_button.setChecked(False)

    def is_playing(self):
        return self.timer.isActive()

    def _toggled(self, on):
        if on:
            if not self.loop.isChecked() and self.current_angle() >= 360.0:
                self.set_angle(0.0)
            self._last = self._playing_since = time.perf_counter()
            self._status_at = self._last
            self.shown_at.clear()
            self.painted.times.clear()
            self._watch_view(True)
            self.timer.start()
            self.play_button.setText("Pause")
        else:
            self.timer.stop()
            self._watch_view(False)
            self.play_button.setText("Play")

    def _watch_view(self, on):
        """Count the frames the 3D view paints (while playing)."""
        if self.viewport is not None:
            try:
                self.viewport.removeEventFilter(self.painted)
            except RuntimeError:  # the view was closed
                pass
            self.view = self.viewport = None
        view = _view_3d(self.doc) if on else None
        if view is not None:
            try:
                self.viewport = view.graphicsView().viewport()
            except (AttributeError, RuntimeError):
                return
            self.view = view
            self.viewport.installEventFilter(self.painted)

    def tick(self, dt=None):
        """One animation step: advance by speed x elapsed time (or `dt` seconds)."""
        now = time.perf_counter()
        if dt is None:
            dt = min(now - (self._last or now), 0.2) or self.FRAME_MS / 1000.0
        self._last = now
        angle = self.current_angle() + self.speed.value() * dt
        if angle >= 360.0:
            if self.loop.isChecked():
                angle -= 360.0
            else:
                angle = 360.0
                self.pause()
        if self.set_angle(angle) and self.view is not None:
            self.view.redraw()  # this frame, painted before the next step
        if self.is_playing() and now - self._status_at >= self.STATUS_EVERY:
            self._status_at = now
            self.show_rate()

    def show_rate(self, now=None):
        """The status: the display rate at `now` (as display_rate) and the cost of a model
        update."""
        recent = self.frame_times[-10:]
        cost = sum(recent) / len(recent) if recent else 0.0
        set_status(self.status, f"{self.display_rate(now):.1f} frames/s shown (model update "
                   f"{cost * 1e3:.1f} ms per frame)", True)

    def accept(self):
        if self.closed:
            return True
        self.pause()
        self.undo.commit()
        self._close()
        return True

    def reject(self):
        if self.closed:     # e.g. its document was closed (document_closed)
            return True
        self.pause()
        self.undo.abort()
        if float(self.motion.Angle) != self.original_angle:
            self.motion.Angle = self.original_angle
        self.doc.recompute()
        self._close()
        return True
