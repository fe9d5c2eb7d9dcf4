# SPDX-License-Identifier: GPL-3.0-or-later
"""Edit the physical model: the connection points of the links, live."""

import re

from PySide import QtCore, QtGui

from .. import workflow
from ..mechanism_document import invalid_objects, mechanism_parts
from .widgets import Panel, UndoStep, debounce, error_text, set_status, spin

_JOINT_OF_LINK = re.compile(r"\bjoint i(\+1)?\b")


def joint_numbers(text, link, n):
    """`text` with "joint i" / "joint i+1" (of link `link` in a loop of `n`) as numbers."""
    if link is None:
        return text
    return _JOINT_OF_LINK.sub(lambda m: f"joint {(link + 1) % n if m.group(1) else link}",
                              text)

class PhysicalModelPanel(Panel):
    """Slider and spin box per connection point cp0_i, cp1_i (mm, the Design cells); the
    collision status of the physical model follows every change at once, also while a slider
    is dragged (milliseconds); the Design cells and the links (a rebuild of their solids,
    seconds) follow when the slider is let go, or after REBUILD_MS without a change of a
    spin box or of a slider moved by keys or wheel.  Not during a drag: FreeCAD's progress
    bar drops mouse input during a long recompute, which would end the drag short of the
    mouse.  Errors name the joints by number.  OK also stores the connection points in the
    Motion driver's mechanism data; Cancel restores the cells.  For tests:
    set_value(link, which, mm), apply_changes(), status_ok, accept(), reject()."""

    TITLE = "Edit physical model"
    ICON = "EditPhysicalModel.svg"
    HELP = "physical-model"
    SLIDER_STEPS_PER_MM = 10
    REBUILD_MS = 300  # a dragged slider at rest this long: the links are rebuilt

    def __init__(self, doc, motion=None):
        super().__init__()
        self.doc = doc
        self.motion, self.links, self.sheet = mechanism_parts(doc, motion)  # or ValueError
        if self.sheet is None:
            raise ValueError("the document has no Design spreadsheet")
        self.scale = float(self.motion.Scale)
        self.values = workflow.connection_points_mm(doc, self.motion)
        self.original = {}
        for i in range(len(self.values)):
            for w in (0, 1):
                address = self.sheet.getCellFromAlias(f"cp{w}_{i}")
                self.original[address] = self.sheet.getContents(address)
        self.mechanism = workflow.physical_mechanism(doc, self.motion)
        self.undo = UndoStep(doc, "Edit physical model")
        self.pending = {}
        self.status_ok = None
        self.collisions = None
        intro = QtGui.QLabel("Where each link meets its joints: cp0_i along joint axis i, "
                             "cp1_i along axis i+1, from the foot of the common normal "
                             "(Design sheet cells, mm).")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)
        grid = QtGui.QGridLayout()
        grid.setColumnStretch(2, 1)
        span = max(2.0 * float(self.sheet.get("joint_length").Value), 50.0)
        self.sliders, self.spins, self.slider_origins = {}, {}, {}
        for i, row in enumerate(self.values):
            title = QtGui.QLabel(f"<b>Link {i}</b>")
            grid.addWidget(title, 2 * i, 0)
            for w in (0, 1):
                value = float(row[w])
                # the slider is an offset from the starting value, in steps of 0.1 mm
                slider = QtGui.QSlider(QtCore.Qt.Horizontal)
                steps = self.SLIDER_STEPS_PER_MM
                slider.setRange(-int(round(span * steps)), int(round(span * steps)))
                slider.setValue(0)
                slider.setMinimumWidth(90)
                self.slider_origins[i, w] = value
                box = spin(-1e4, 1e4, value, 2, " mm", step=0.5)
                slider.valueChanged.connect(
                    lambda v, i=i, w=w: self.set_value(
                        i, w, self.slider_origins[i, w] + v / self.SLIDER_STEPS_PER_MM,
                        apply=False))
                box.valueChanged.connect(
                    lambda v, i=i, w=w: self.set_value(i, w, v, apply=False))
                name = QtGui.QLabel(f"cp{w}_{i}")
                name.setToolTip(f"along joint axis {i if w == 0 else (i + 1) % len(self.values)}")
                grid.addWidget(name, 2 * i + w, 1)
                grid.addWidget(slider, 2 * i + w, 2)
                grid.addWidget(box, 2 * i + w, 3)
                self.sliders[i, w], self.spins[i, w] = slider, box
                slider.sliderReleased.connect(self.apply_changes)
        self.layout.addLayout(grid)
        self.layout.addStretch(1)
        self.timer = debounce(self.apply_changes, self.REBUILD_MS)
        self._update_status()

    def set_value(self, link, which, mm, apply=True):
        """Set cp{which}_{link} to `mm`: the physical model and its collision status now,
        the cell and the links now (apply=True), or after REBUILD_MS without a change (when
        no slider is held: then when it is let go)."""
        mm = float(mm)
        link, which = int(link), int(which)
        self.pending[link, which] = mm
        for widget, value in ((self.spins[link, which], mm),
                              (self.sliders[link, which],
                               int(round((mm - self.slider_origins[link, which])
                                         * self.SLIDER_STEPS_PER_MM)))):
            if widget.value() != value:
                widget.blockSignals(True)
                widget.setValue(value)
                widget.blockSignals(False)
        try:
            self.mechanism.set_connection_point(link, which, mm / self.scale)
        except ValueError as exc:
            set_status(self.status, f"Cannot use cp{which}_{link} = {mm:g} mm: "
                       f"{error_text(exc)}", False)
            self.status_ok = False
        else:
            self._update_status()
        if apply:
            return self.apply_changes()
        if not any(slider.isSliderDown() for slider in self.sliders.values()):
            self.timer.start()   # a held slider applies when it is let go
        return None

    def apply_changes(self):
        """Write the pending values into the Design sheet, recompute, re-check collisions."""
        self.timer.stop()
        if not self.pending:
            return self.status_ok
        self.undo.begin()
        pending, self.pending = self.pending, {}
        try:
            for (i, w), mm in pending.items():
                workflow.set_connection_point_mm(self.doc, i, w, mm, recompute=False,
                                                 motion=self.motion)
                self.values[i, w] = mm
            self.doc.recompute()
        except Exception as exc:  # noqa: BLE001
            set_status(self.status, f"Cannot apply: {error_text(exc)}", False)
            self.status_ok = False
            return False
        return self._update_status()

    def invalid_links(self):
        """(label, reason) of the links that are in error, the joints named by number."""
        index = {link.Label: link.LinkIndex for link in self.links}
        n = len(self.links)
        return [(label, joint_numbers(why, index.get(label), n))
                for label, why in invalid_objects(self.links)]

    def _update_status(self):
        lines = []
        bad = self.invalid_links()
        for label, why in bad:
            lines.append(f"{label}: {why}")
        try:
            self.collisions = workflow.collision_report(self.doc, self.mechanism, self.motion)
        except Exception as exc:  # noqa: BLE001
            self.collisions = None
            lines.append(f"Collision check failed: {error_text(exc)}")
        else:
            if self.collisions:
                angles = sorted({round(r["angle"], 1) for r in self.collisions})
                shown = ", ".join(f"{a:.1f}\N{DEGREE SIGN}" for a in angles[:8])
                lines.append(f"{len(self.collisions)} collision(s) of the physical model, at "
                             f"{shown}{' ...' if len(angles) > 8 else ''}")
            else:
                lines.append("Physical model collision-free over the full cycle")
        self.status_ok = not bad and self.collisions == []
        set_status(self.status, "\n".join(lines), self.status_ok)
        return self.status_ok

    def accept(self):
        self.apply_changes()
        bad = self.invalid_links()
        if bad:
            self._error("Some links are not valid with these values, change them or "
                        "cancel:\n" + "\n".join(f"{label}: {why}" for label, why in bad))
            return False
        self.timer.stop()
        try:
            self.undo.begin()
            workflow.store_physical_model(self.doc, self.motion)
        except Exception as exc:  # noqa: BLE001
            self._error(exc)
            return False
        self.undo.commit()
        self._close()
        return True

    def reject(self):
        self.timer.stop()
        self.pending = {}
        self.undo.abort()
        changed = False
        for address, contents in self.original.items():
            if self.sheet.getContents(address) != contents:
                self.sheet.set(address, contents)
                changed = True
        if changed or any(not link.isValid() for link in self.links):
            self.doc.recompute()
        self._close()
        return True
