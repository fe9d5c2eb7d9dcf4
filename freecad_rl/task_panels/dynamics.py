# SPDX-License-Identifier: GPL-3.0-or-later
"""Dynamics study: the torque that drives the prototype at a constant speed, its power and
the joints' loads (freecad_rl.dynamics_doc.dynamics_study), and the Exudyn forward check.
The panel reads the document and never changes it."""

import os

from PySide import QtCore, QtGui

from .. import dynamics_doc
from ..mechanism_document import mechanism_parts
from .widgets import (LongWorkPanel, button, error_text, plot_canvas, set_status, spin,
                      status_label)

DEGREE = "\N{DEGREE SIGN}"


def headline(study):
    """The study's numbers in a few lines of text."""
    lines = [f"Peak torque {study.peak_torque_Nmm:.1f} N\N{MIDDLE DOT}mm "
             f"({study.peak_torque_kgcm:.2f} kg\N{MIDDLE DOT}cm), RMS "
             f"{study.rms_torque_Nmm:.1f} N\N{MIDDLE DOT}mm; peak power "
             f"{study.peak_power_W:.3g} W",
             f"Lowest pin safety factor {study.pin_safety_factor:.3g} (PLA shear); mass "
             f"{sum(p.mass_g for p in study.parts):.1f} g",
             f"Recommended driving joint: {study.best_driving_joint} (peak "
             f"{study.peak_torque_by_joint_Nmm[study.best_driving_joint]:.1f} "
             f"N\N{MIDDLE DOT}mm, worst transmission "
             f"{study.transmission_by_joint[study.best_driving_joint]:.3f}); no dead point "
             f"for any driving joint (proved)"]
    sing = study.singularities
    if sing.certified:
        lines.append("No singular configuration over the whole turn (certified)")
    elif sing.singular_deg:
        lines.append("Singular configurations at "
                     + ", ".join(f"{a:.1f}{DEGREE}" for a in sing.singular_deg))
    else:
        lines.append(f"Closest to singular at {sing.closest_deg:.1f}{DEGREE} (joint screws' "
                     f"condition {sing.closest_ratio:.1e}; not certified)")
    if study.simulation is not None:
        lines.append(f"Exudyn: the computed torque keeps the driving angle within "
                     f"{study.simulation.max_angle_error_deg:.3f}{DEGREE} over "
                     f"{study.simulation.steps} steps")
    return "\n".join(lines)


class DynamicsPanel(LongWorkPanel):
    """Driving joint, speed (rpm), payload (g at the tool frame), gravity along -z and the
    density (g/cm^3), their defaults from the Design cells (dynamics_doc.design_inputs);
    Compute shows the headline numbers and the plot of torque, power and the joints'
    loads; Simulate in Exudyn runs the forward check; Export CSV and Save plot write
    files.  For tests: compute(), run() (the Exudyn check), study, export_csv(path),
    save_plot(path), and the inputs driving_joint, speed, payload, gravity, density;
    accept(), reject()."""

    TITLE = "Dynamics study"
    ICON = "DynamicsStudy.svg"
    HELP = "dynamics"

    def __init__(self, doc, motion=None, run=True):
        super().__init__()
        self.doc = doc
        self.motion, links, _ = mechanism_parts(doc, motion)
        self.study = None
        form = QtGui.QFormLayout()
        self.driving_joint = QtGui.QComboBox()
        self.driving_joint.addItems([f"joint {j}" for j in range(len(links))])
        self.driving_joint.setToolTip("The joint a motor drives at the constant speed")
        form.addRow("Driving joint", self.driving_joint)
        self.speed = spin(0.1, 1000.0, 30.0, 1, " rpm", step=5.0)
        self.speed.setToolTip("The driving joint's constant speed")
        form.addRow("Speed", self.speed)
        given = dynamics_doc.design_inputs(doc, self.motion)
        self.payload = spin(0.0, 100000.0, given["payload_g"], 1, " g", step=10.0)
        self.payload.setToolTip("A point mass at the tool frame")
        form.addRow("Payload", self.payload)
        self.gravity = QtGui.QCheckBox("along -z of the document")
        self.gravity.setChecked(given["gravity"])
        self.gravity.setToolTip("Standard gravity, 9.81 m/s\N{SUPERSCRIPT TWO}, along the "
                                "document's -z axis")
        form.addRow("Gravity", self.gravity)
        self.density = spin(0.01, 25.0, given["density"], 3, " g/cm\N{SUPERSCRIPT THREE}",
                            step=0.05)
        self.density.setToolTip("The parts' material (PLA 1.24, PETG 1.27, ABS 1.04); the "
                                "Design cell `density` gives the default")
        form.addRow("Density", self.density)
        self.layout.addLayout(form)
        self.add_run_buttons("Simulate in Exudyn", "Run the Exudyn forward simulation "
                             "driven by the computed torque and show the angle error",
                             "Stop the simulation")
        self.compute_button = button("Compute", self.compute,
                                     "The torque, power and joint loads over one turn")
        # one row: Compute, Simulate in Exudyn, Cancel
        self.layout.itemAt(self.layout.count() - 1).layout().insertWidget(
            0, self.compute_button)
        self.result = status_label()
        self.layout.addWidget(self.result)
        self.figure, canvas = plot_canvas()
        if self.figure is None:
            note = QtGui.QLabel(f"No plot: matplotlib is not available ({canvas}).")
            note.setWordWrap(True)
            self.layout.addWidget(note)
        else:
            canvas.setMinimumHeight(330)
            self.layout.addWidget(canvas, 1)
        files = QtGui.QHBoxLayout()
        files.addWidget(button("Export CSV\N{HORIZONTAL ELLIPSIS}", self.export_csv,
                               "Write the study's table (angle, torque, power, loads)"))
        files.addWidget(button("Save plot\N{HORIZONTAL ELLIPSIS}", self.save_plot,
                               "Write the plot as PNG or SVG"))
        self.layout.addLayout(files)
        set_status(self.status, "Choose the drive and press Compute.", None)
        if run:
            QtCore.QTimer.singleShot(0, lambda: None if self.closed else self.compute())

    def _options(self):
        return dict(speed_rpm=float(self.speed.value()), payload_g=float(self.payload.value()),
                    driving_joint=int(self.driving_joint.currentIndex()),
                    density=float(self.density.value()),
                    gravity=(0.0, 0.0, -dynamics_doc.GRAVITY_MM_S2 if self.gravity.isChecked()
                             else 0.0))

    def compute(self, simulate=False):
        """Run the study (with the Exudyn check if simulate, with progress and Cancel);
        returns it (None after an error, which is shown, or a cancel)."""
        from kinematics.exudyn_model import SimulationCancelled
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            study = dynamics_doc.dynamics_study(
                self.doc, motion=self.motion, simulate=simulate,
                progress=(lambda share: self._progress(
                    share, f"Exudyn: {100 * share:.0f} % of one turn simulated"))
                if simulate else None, **self._options())
        except SimulationCancelled:
            set_status(self.status, "The simulation was cancelled.", None)
            return None
        except Exception as exc:  # noqa: BLE001 - shown to the user
            set_status(self.status, f"The study failed: {error_text(exc)}", False)
            self._error(exc)
            return None
        finally:
            QtGui.QApplication.restoreOverrideCursor()
        self.study = study
        set_status(self.status, "Computed for the parts as they are now.", True)
        set_status(self.result, headline(study), True)
        if self.figure is not None:
            from kinematics.dynamics_plot import draw_dynamics
            draw_dynamics(self.figure, study.dynamics, study.reactions)
            self.figure.canvas.draw_idle()
        return study

    def run(self):
        """Simulate in Exudyn (the study with simulate=True; progress and Cancel); returns
        the study (None after an error or a cancel)."""
        self._cancel_requested = False
        self.progress.setValue(0)
        self.step_label.setText("Exudyn: building the model\N{HORIZONTAL ELLIPSIS}")
        self._set_running(True)
        try:
            return self.compute(simulate=True)
        finally:
            self._set_running(False)
            self.progress.setValue(0)
            self.step_label.setText("\N{NO-BREAK SPACE}")

    def _set_running(self, running):
        super()._set_running(running)
        for widget in (self.compute_button, self.driving_joint, self.speed, self.payload,
                       self.gravity, self.density):
            widget.setEnabled(not running)
        QtGui.QApplication.processEvents()

    def _file(self, path, title, pattern, suffix):
        if path is None:
            start = os.path.splitext(self.doc.FileName or self.doc.Name)[0] + suffix
            path, _ = QtGui.QFileDialog.getSaveFileName(self.form, title, start, pattern)
        return path or None

    def export_csv(self, path=None):
        """Write the study's CSV (a file dialog without `path`); returns the path."""
        return self._write(path, "Export the dynamics study", "CSV (*.csv)",
                           "_dynamics.csv", lambda p: self.study.csv(p))

    def save_plot(self, path=None):
        """Write the plot (PNG or SVG; a file dialog without `path`); returns the path."""
        return self._write(path, "Save the dynamics plot", "PNG (*.png);;SVG (*.svg)",
                           "_dynamics.png", lambda p: self.study.plot(p))

    def _write(self, path, title, pattern, suffix, write):
        if self.study is None and self.compute() is None:
            return None
        path = self._file(path, title, pattern, suffix)
        if path is None:
            return None
        try:
            written = write(path)
        except (OSError, ValueError) as exc:
            self._error(exc)
            return None
        set_status(self.status, f"Wrote {written}", True)
        return written
