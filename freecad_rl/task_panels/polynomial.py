# SPDX-License-Identifier: GPL-3.0-or-later
"""New mechanism from a motion polynomial."""

from PySide import QtGui

from .. import preferences, workflow
from ..mechanism_document import home_extent, size_following_cells
from .widgets import Panel, button, debounce, fit_view, set_status, spin

EMPTY_HINT = ("Type the eight Study parameters p0..p7 of C(t) below, or paste a coefficient "
              "table; the Study-quadric check and the factorization show here.")


def size_text(mechanism, scale, joint_length):
    """The size the linkage will have (at the typed scale, or at the automatic one:
    workflow.suggested_scale) and its hub radius there (size_following_cells), or None
    before there is a mechanism."""
    if mechanism is None:
        return None
    try:
        if scale.value():
            mm_per_unit = scale.value()
            across = home_extent(mechanism) * mm_per_unit
        else:
            mm_per_unit, across = workflow.suggested_scale(mechanism, joint_length.value())
    except ValueError:
        return None
    preferred = preferences.defaults()
    hub = size_following_cells(preferences.cells(), across,
                               preferred["size_for_radii"])["hub_radius"]
    return (f"{'Scale' if scale.value() else 'Automatic scale'} {mm_per_unit:.4g} mm/unit: "
            f"about {across:.0f} mm across, hub radius {hub:.3g} mm")


def size_group(layout):
    """The "Size" group of the new-mechanism panels: (scale spin box, 0 = automatic;
    joint length spin box starting at the preferred joint length), added to `layout`."""
    size = QtGui.QGroupBox("Size")
    form = QtGui.QFormLayout(size)
    scale = spin(0.0, 1e6, 0.0, 4, " mm/unit", special="auto (about 150 mm)")
    joint_length = spin(0.1, 1000.0, preferences.defaults()["joint_length"], 2, " mm")
    form.addRow("Scale", scale)
    form.addRow("Joint length", joint_length)
    layout.addWidget(size)
    return scale, joint_length


class PolynomialPanel(Panel):
    """Eight polynomials p0..p7 in t (or a pasted coefficient table) -> mechanism.

    Shows the Study-quadric check and the factorization before building (a hint while
    nothing is typed).  For tests: set_polynomials(list), fill_from_table(text),
    update_check(), accept(), reject(); `result` is the Motion driver after OK."""

    TITLE = "New mechanism from a motion polynomial"
    ICON = "NewFromPolynomial.svg"
    HELP = "polynomial"

    def __init__(self, doc=None, polynomials=None):
        super().__init__()
        self.doc = doc
        self.result = None
        self.check = None
        self._checked_text = None
        intro = QtGui.QLabel("The motion polynomial C(t) as its eight Study parameters "
                             "p0..p7, each a polynomial in t, e.g. 22134 + 39870*t + "
                             "4440*t^2. Empty fields are 0.")
        intro.setWordWrap(True)
        self.layout.addWidget(intro)
        group = QtGui.QGroupBox("Study parameters")
        form = QtGui.QFormLayout(group)
        self.edits = []
        for name in workflow.STUDY_NAMES:
            edit = QtGui.QLineEdit()
            edit.setPlaceholderText("0")
            edit.textChanged.connect(self._changed)
            edit.returnPressed.connect(self.update_check)
            form.addRow(name, edit)
            self.edits.append(edit)
        self.layout.addWidget(group)

        table_group = QtGui.QGroupBox("Or paste a coefficient table")
        table_layout = QtGui.QVBoxLayout(table_group)
        self.table = QtGui.QPlainTextEdit()
        self.table.setPlaceholderText("8 rows p0..p7, coefficients from t^n down to t^0\n"
                                      "(or rows of 8 numbers, one per power)")
        self.table.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.FixedFont))
        self.table.setMaximumHeight(110)
        table_layout.addWidget(self.table)
        table_layout.addWidget(button("Fill p0..p7 from the table", self.fill_from_table))
        self.layout.addWidget(table_group)

        self.scale, self.joint_length = size_group(self.layout)
        for box in (self.scale, self.joint_length):
            box.valueChanged.connect(lambda *_: self._show_check())
        self.layout.addStretch(1)
        self.timer = debounce(self.update_check, 300)
        if polynomials is not None:
            self.set_polynomials(polynomials)
        self.update_check()

    def polynomials(self):
        return [e.text().strip() or "0" for e in self.edits]

    def is_empty(self):
        return not any(e.text().strip() for e in self.edits)

    def set_polynomials(self, polynomials):
        polynomials = [str(p) for p in polynomials]
        if len(polynomials) != 8:
            raise ValueError(f"need 8 polynomials p0..p7, got {len(polynomials)}")
        for edit, text in zip(self.edits, polynomials):
            edit.setText(text)
        self.update_check()

    def fill_from_table(self, text=None):
        """Fill the eight fields from a coefficient table (the text box's, or `text`)."""
        if text is not None:
            self.table.setPlainText(text)
        try:
            polys = workflow.parse_coefficient_table(self.table.toPlainText())
        except ValueError as exc:
            self._error(exc)
            return False
        self.set_polynomials(polys)
        return True

    def _changed(self, *_):
        self.timer.start()

    def update_check(self):
        """Parse, check and factorize now; the result is in self.check and the status (a
        hint while every field is empty)."""
        self.timer.stop()
        text = self.polynomials()
        if text == self._checked_text and self.check is not None:
            return self.check
        self.check = workflow.check_motion_polynomial(text)
        self._checked_text = text
        self._show_check()
        return self.check

    def _show_check(self):
        if self.check is None:
            return
        if self.is_empty():
            set_status(self.status, EMPTY_HINT, None)
            return
        size = size_text(self.check.mechanism, self.scale, self.joint_length)
        set_status(self.status, self.check.summary() + (f"\n{size}" if size else ""),
                   self.check.ok)

    def scale_value(self):
        return self.scale.value() or None

    def accept(self):
        check = self.update_check()
        if not check.ok:
            self._error("Type the polynomials p0..p7 first." if self.is_empty() else
                        check.error)
            return False
        try:
            self.result = workflow.make_mechanism(
                check.mechanism, workflow.target_document(self.doc), scale=self.scale_value(),
                joint_length=self.joint_length.value())
        except Exception as exc:  # noqa: BLE001 - shown to the user, panel stays open
            self._error(exc)
            return False
        self._close()
        fit_view()
        return True

    def reject(self):
        self.timer.stop()
        self._close()
        return True
