# SPDX-License-Identifier: GPL-3.0-or-later
"""New mechanism from 2, 3 or 4 poses, with a preview of the tool path."""

import re

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtGui

from kinematics import DualQuaternion, FactorizationProvider, RationalMechanism
from kinematics.dual_quaternion import MAX_CORRECTION

from .. import workflow
from .polynomial import size_group, size_text
from .widgets import Panel, button, debounce, error_text, fit_view, set_status, spin

EMPTY_HINT = ("Type 2, 3 or 4 poses below, one per line, or select 2 to 4 objects and take "
              "their Placements; the tool path is previewed in the 3D view.")
_LINE_PREFIX = re.compile(r"^pose line \d+:\s*")
_KINEMATICS_POSES = re.compile(r"\b(poses?) (\d+)(?: and (\d+))?")


def parse_pose_lines(text):
    """The poses of the text (one per non-empty line), numbered from 1 in the messages."""
    poses = []
    for line in text.splitlines():
        if not line.strip().strip("[](){},;"):
            continue
        try:
            poses += workflow.parse_poses(line)
        except ValueError as exc:
            raise ValueError(f"pose {len(poses) + 1}: "
                             f"{_LINE_PREFIX.sub('', str(exc))}") from None
    return poses


def numbered_from_one(text):
    """A kinematics message with its poses (numbered from 0) numbered from 1, as the
    panel's lines are."""
    def renumber(match):
        out = f"{match.group(1)} {int(match.group(2)) + 1}"
        return out + (f" and {int(match.group(3)) + 1}" if match.group(3) else "")
    return _KINEMATICS_POSES.sub(renumber, text)


class PathPreview:
    """A temporary Coin3D line in the 3D view (no document object): the tool path and the
    poses' origins."""

    def __init__(self):
        self.node = None
        self.root = None

    @staticmethod
    def _root():
        gui_doc = Gui.ActiveDocument
        view = getattr(gui_doc, "ActiveView", None) if gui_doc is not None else None
        if view is None or not hasattr(view, "getSceneGraph"):
            return None
        return view.getSceneGraph()

    def show(self, path_mm, markers_mm=()):
        """Draw the path (and markers); False if there is no 3D view to draw in."""
        self.remove()
        if len(path_mm) < 2:
            return False
        try:
            from pivy import coin  # before getSceneGraph: FreeCAD wraps nodes with pivy
            root = self._root()
            if root is None:
                return False
            node = self._node(coin, path_mm, markers_mm)
            root.addChild(node)
        except (ImportError, RuntimeError, AttributeError) as exc:
            App.Console.PrintWarning(f"Rational Linkages: no path preview ({exc})\n")
            return False
        self.node, self.root = node, root
        return True

    @staticmethod
    def _node(coin, path_mm, markers_mm):
        sep = coin.SoSeparator()
        pick = coin.SoPickStyle()
        pick.style = coin.SoPickStyle.UNPICKABLE
        sep.addChild(pick)
        color = coin.SoBaseColor()
        color.rgb.setValue(0.85, 0.05, 0.05)
        style = coin.SoDrawStyle()
        style.lineWidth = 3.0
        style.pointSize = 9.0
        sep.addChild(color)
        sep.addChild(style)
        coords = coin.SoCoordinate3()
        points = [tuple(float(c) for c in p) for p in path_mm]
        coords.point.setValues(0, len(points), points)
        sep.addChild(coords)
        line = coin.SoLineSet()
        line.numVertices.setValue(len(points))
        sep.addChild(line)
        if len(markers_mm):
            msep = coin.SoSeparator()
            mcolor = coin.SoBaseColor()
            mcolor.rgb.setValue(0.0, 0.2, 0.8)
            mcoords = coin.SoCoordinate3()
            marks = [tuple(float(c) for c in p) for p in markers_mm]
            mcoords.point.setValues(0, len(marks), marks)
            msep.addChild(mcolor)
            msep.addChild(mcoords)
            msep.addChild(coin.SoPointSet())
            sep.addChild(msep)
        return sep

    def is_shown(self):
        return self.node is not None and self.root is not None and \
            self.root.findChild(self.node) >= 0

    def remove(self):
        if self.node is not None and self.root is not None:
            if self.root.findChild(self.node) >= 0:
                self.root.removeChild(self.node)
        self.node = self.root = None


def _selected_placements():
    out = []
    for obj in Gui.Selection.getSelection():
        if hasattr(obj, "Placement"):
            getter = getattr(obj, "getGlobalPlacement", None)
            out.append(getter() if getter is not None else obj.Placement)
    return out


#: What the panel says about the motion it picks for two poses (kinematics.interpolation).
TWO_POSES_NOTE = ("Two poses: many Bennett motions fit; this one (a fixed rule, the same "
                  "every time) has the shortest longest link possible, half the screw "
                  "translation from pose 1 to pose 2, which is reached at t = 0. Add a "
                  "third pose to choose another.")


class PosesPanel(Panel):
    """2, 3 or 4 poses (typed Study parameters, or the selected objects' Placements) -> motion
    through them -> mechanism.  Previews the tool path; lets the user pick the solution
    (family and family parameter lam for 4 poses).  Poses are numbered from 1, in the order
    of the lines, in everything the panel says.  For tests: set_poses_text(text),
    take_selection(), update_preview(), set_solution(family, lam), accept(), reject()."""

    TITLE = "New mechanism from poses"
    ICON = "NewFromPoses.svg"
    HELP = "poses"

    def __init__(self, doc=None, poses_text=None, use_selection=True):
        super().__init__()
        self.doc = doc
        self.result = None
        self.preview = PathPreview()
        self.curve = None
        self.mechanism = None
        self.families = []
        self._families_text = None
        self._placements = None
        self._fitted = False
        intro = QtGui.QLabel("Two or three poses give a Bennett linkage, four poses a 6R "
                             "linkage. One pose per line: the 8 Study parameters p0..p7 "
                             "(integers and fractions stay exact). Pose 1 is reached at the "
                             "home configuration.")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)
        self.text = QtGui.QPlainTextEdit()
        self.text.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.FixedFont))
        self.text.setPlaceholderText("1, 0, 0, 0, 0, 0, 0, 0\n0, 0, 0, 1, 1, 0, 1, 0\n...")
        self.text.setMinimumHeight(80)
        self.text.setMaximumHeight(110)
        self.text.setLineWrapMode(QtGui.QPlainTextEdit.NoWrap)
        self.text.textChanged.connect(self._text_changed)
        self.layout.addWidget(self.text)
        sel = QtGui.QGroupBox("From the selection")
        sel_form = QtGui.QFormLayout(sel)
        self.unit = spin(0.0, 1e6, 0.0, 3, " mm", special="auto (largest distance)")
        self.unit.setToolTip("Translations of the Placements are divided by this length, so "
                             "that the kinematics is well scaled")
        self.unit.valueChanged.connect(self._unit_changed)
        sel_form.addRow("Unit", self.unit)
        sel_form.addRow(button("Take the Placements of the 2 to 4 selected objects",
                               self.take_selection))
        self.layout.addWidget(sel)

        solutions = QtGui.QGroupBox("Solution")
        sol_form = QtGui.QFormLayout(solutions)
        self.family = QtGui.QComboBox()
        self.family.currentIndexChanged.connect(self._changed)
        self.lam = spin(-1e4, 1e4, 0.0, 4, step=0.1)
        self.lam.setToolTip("Family parameter lambda: the cubic meets the line through 1 and "
                            "k a second time in lambda - k (at t = lambda)")
        self.lam.valueChanged.connect(self._changed)
        sol_form.addRow("Family", self.family)
        sol_form.addRow("Parameter \N{GREEK SMALL LETTER LAMDA}", self.lam)
        self.layout.addWidget(solutions)

        self.project_button = button("Project onto the Study quadric", self.project_poses,
                                     "Correct poses that are off the Study quadric by "
                                     "rounding: the nearest pose with the same rotation "
                                     "(DualQuaternion.project_to_study_quadric)")
        self.project_button.hide()
        self.layout.addWidget(self.project_button)
        self.scale, self.joint_length = size_group(self.layout)
        self.scale.valueChanged.connect(self._changed)
        self.joint_length.valueChanged.connect(self._changed)
        self.layout.addStretch(1)
        self.timer = debounce(self.update_preview, 300)
        if poses_text is not None:
            self.set_poses_text(poses_text)
        elif use_selection and len(_selected_placements()) in (2, 3, 4):
            self.take_selection()
        self.update_preview()

    # input
    def set_poses_text(self, text):
        self._placements = None
        self.text.blockSignals(True)
        self.text.setPlainText(text)
        self.text.blockSignals(False)
        self.update_preview()

    def take_selection(self, placements=None):
        """Poses from Placements (default: the selected objects'); sets the scale to the
        unit so that the mechanism passes through them at their real size."""
        placements = list(placements) if placements is not None else _selected_placements()
        if len(placements) not in (2, 3, 4):
            self._error(f"Select 2, 3 or 4 objects with a Placement (selected: "
                        f"{len(placements)}).")
            return False
        self._placements = placements
        return self._poses_from_placements()

    def _poses_from_placements(self):
        try:
            poses, unit = workflow.poses_from_placements(self._placements,
                                                         self.unit.value() or None)
        except ValueError as exc:
            self._error(numbered_from_one(str(exc)))
            return False
        self.text.blockSignals(True)
        self.text.setPlainText("\n".join(workflow.pose_text(p) for p in poses))
        self.text.blockSignals(False)
        self.scale.blockSignals(True)
        self.scale.setValue(unit)
        self.scale.blockSignals(False)
        self.update_preview()
        return True

    def _unit_changed(self, *_):
        if self._placements is not None:
            self._poses_from_placements()

    def _text_changed(self):
        self._placements = None
        self.timer.start()

    def _changed(self, *_):
        self.timer.start()

    def set_solution(self, family=0, lam=0.0):
        self.family.blockSignals(True)
        self.family.setCurrentIndex(family)
        self.family.blockSignals(False)
        self.lam.blockSignals(True)
        self.lam.setValue(lam)
        self.lam.blockSignals(False)
        return self.update_preview()

    # kinematics
    def _update_families(self, poses, text):
        if text == self._families_text:
            return
        self._families_text = text
        self.families = workflow.pose_families(poses)
        current = self.family.currentIndex()
        self.family.blockSignals(True)
        self.family.clear()
        if self.families:
            for k, fam in enumerate(self.families):
                ts = ", ".join(f"{float(t):.4g}" for t in fam.parameters)
                self.family.addItem(f"Family {k + 1}: poses 2-4 at t = {ts}")
            self.family.setCurrentIndex(current if 0 <= current < len(self.families) else 0)
        else:
            self.family.addItem("Quadratic motion (the only solution)")
        self.family.blockSignals(False)
        self.family.setEnabled(bool(self.families))
        self.lam.setEnabled(bool(self.families))

    def _offer_projection(self, text):
        """Show the projection button when every pose off the Study quadric is off by no
        more than rounding (kinematics MAX_CORRECTION), with the largest correction."""
        self.project_button.hide()
        try:
            residuals = [DualQuaternion(p).study_residual() for p in parse_pose_lines(text)]
        except Exception:  # noqa: BLE001 - another error: nothing to project
            return
        worst = max(residuals, default=0.0)
        if 0 < worst <= MAX_CORRECTION:
            self.project_button.setText(f"Project onto the Study quadric (largest relative "
                                        f"correction {worst:.2g})")
            self.project_button.show()

    def project_poses(self):
        """Replace the poses by their projections onto the Study quadric (those on it stay
        as typed); the status says which poses moved and by how much.  False if none could
        be projected (the message says why)."""
        try:
            poses = parse_pose_lines(self.text.toPlainText())
            projected = [DualQuaternion(p).project_to_study_quadric() for p in poses]
        except Exception as exc:  # noqa: BLE001
            self._error(exc)
            return False
        moved = [(k + 1, c.relative) for k, (_, c) in enumerate(projected) if c.relative > 0]
        self.set_poses_text("\n".join(workflow.pose_text(q, digits=17) if c.relative > 0
                                      else workflow.pose_text(p)
                                      for p, (q, c) in zip(poses, projected)))
        if moved and self.mechanism is not None:
            note = ", ".join(f"pose {k} by {r:.2g}" for k, r in moved)
            set_status(self.status, f"{self.status.text()}\nProjected onto the Study quadric: "
                       f"{note} (relative)", True)
        return bool(moved)

    def is_empty(self):
        return not self.text.toPlainText().strip()

    def update_preview(self):
        """Interpolate, factorize and draw the tool path now.  True if a mechanism can be
        built (self.mechanism), else the status says why (a hint while nothing is typed)."""
        self.timer.stop()
        self.curve = self.mechanism = None
        text = self.text.toPlainText()
        if self.is_empty():
            self.preview.remove()
            self.project_button.hide()
            set_status(self.status, EMPTY_HINT, None)
            return False
        try:
            poses = parse_pose_lines(text)
            if len(poses) not in (2, 3, 4):
                raise ValueError(f"need 2, 3 or 4 poses (one per line), got {len(poses)}")
            try:
                self._update_families(poses, text)
                family = max(self.family.currentIndex(), 0)
                self.curve = workflow.interpolate_poses(poses, family, self.lam.value())
            except ValueError as exc:
                raise ValueError(numbered_from_one(str(exc))) from None
        except Exception as exc:  # noqa: BLE001 - the status tells the user
            self.preview.remove()
            set_status(self.status, f"No motion: {error_text(exc)}", False)
            self._offer_projection(text)
            return False
        self.project_button.hide()
        lines = [f"{'Cubic' if self.curve.degree == 3 else 'Quadratic'} motion through "
                 f"{len(poses)} poses"]
        if len(poses) == 2:
            lines.append(TWO_POSES_NOTE)
        try:
            self.mechanism = RationalMechanism(
                FactorizationProvider.factorize_motion_curve(self.curve))
            n = self.mechanism.num_joints
            lines.append(f"Factorization: {n} joints "
                         f"({'Bennett 4R' if n == 4 else f'{n}R'} linkage)")
            scale = workflow.scale_for(self.mechanism, self.scale.value() or None)
        except Exception as exc:  # noqa: BLE001
            self.mechanism = None
            lines.append(f"Factorization failed: {error_text(exc)}")
            scale = self.scale.value() or (self._unit() or 100.0)
        path = workflow.curve_path(self.curve) * scale
        markers = [p.translation() * scale if hasattr(p, "translation") else
                   DualQuaternion([float(x) for x in p]).translation() * scale
                   for p in poses]
        first = not self._fitted
        shown = self.preview.show(path, markers)
        if shown and first:  # bring the path into view once; later updates keep the view
            self._fitted = True
            fit_view()
        lines.append(f"Tool path previewed at {scale:.4g} mm/unit" if shown else
                     "(no 3D view for the preview)")
        size = size_text(self.mechanism, self.scale, self.joint_length)
        if size:
            lines.append(size)
        set_status(self.status, "\n".join(lines), self.mechanism is not None)
        return self.mechanism is not None

    def _unit(self):
        if self._placements is None:
            return None
        return workflow.poses_from_placements(self._placements, self.unit.value() or None)[1]

    def accept(self):
        if not self.update_preview():
            self._error("Type 2, 3 or 4 poses first (or take the selected objects' "
                        "Placements)." if self.is_empty() else self.status.text())
            return False
        try:
            self.result = workflow.make_mechanism(
                self.mechanism, workflow.target_document(self.doc),
                scale=self.scale.value() or None, joint_length=self.joint_length.value())
        except Exception as exc:  # noqa: BLE001
            self._error(exc)
            return False
        self.preview.remove()
        self._close()
        fit_view()
        return True

    def reject(self):
        self.timer.stop()
        self.preview.remove()
        self._close()
        return True
