# SPDX-License-Identifier: GPL-3.0-or-later
"""The macro API behind the GUI commands (no Qt here; usable from freecadcmd).

* new mechanisms from eight polynomials (or a pasted coefficient table) and from 3 or 4 poses
  (typed Study parameters or FreeCAD Placements);
* the physical model of a mechanism document: the connection points in the Design sheet, the
  collision check of the CAD links' line model, storing it back into the Motion driver;
* moving the mechanism (Motion.Angle) and exporting everything for printing.

Every function that changes a document is one undo step (it joins a transaction that is
already open, e.g. one of a task panel).
"""

import dataclasses
import json
import math
import re
from fractions import Fraction

import numpy as np

import FreeCAD as App

from kinematics import (DualQuaternion, FactorizationProvider, MotionInterpolation,
                        RationalCurve, RationalMechanism)
from kinematics.dh_table import mechanism_from_dh
from kinematics.limits import MAX_DIGITS

from .line_model import TYPE as LINE_MODEL_TYPE
from .mechanism_document import (BED_DEFAULTS, PHYSICAL_DEFAULTS, PREFERENCE, automatic_scale,
                                 current_mechanism, find_motion, home_extent, make_mechanism,
                                 mechanism_parts, motion_of, motions, proxy_type)
from .undo import transaction

__all__ = ["parse_number", "parse_coefficient_table", "polynomial_text", "PolynomialCheck",
           "check_motion_polynomial", "mechanism_from_polynomials",
           "make_mechanism_from_polynomials", "parse_poses", "pose_text",
           "poses_from_placements", "pose_families", "interpolate_poses",
           "mechanism_from_poses", "make_mechanism_from_poses", "curve_path",
           "find_motion", "target_document", "physical_mechanism", "connection_points_mm",
           "set_connection_point_mm", "store_physical_model", "links_of_segment",
           "collision_report", "set_angle", "mechanism_source", "scale_for",
           "suggested_scale", "document_section", "transaction", "sheet_dh",
           "mechanism_from_sheet", "nearest_motion_pose", "go_to_pose"]

STUDY_NAMES = tuple(f"p{i}" for i in range(8))
_SPLIT = re.compile(r"[\s,;]+")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?(/(\d+\.?\d*|\.\d+))?$")


# --- numbers and polynomials as text --------------------------------------------------------

def parse_number(token):
    """An integer or a fraction of integers 'p/q' as an exact Fraction; a decimal ('0.5')
    or exponent form ('1e-3') as a float (typed decimals are usually rounded values, which
    the kinematics then checks with a tolerance instead of exactly).  ValueError for text
    that is no such number, for more than limits.MAX_DIGITS digits and for floats that
    overflow or underflow."""
    text = token.strip()
    if not _NUMBER.match(text):
        raise ValueError(f"{token[:40]!r} is not a number")
    num, _, den = text.partition("/")
    if max(len(num), len(den)) > MAX_DIGITS + 2:
        raise ValueError(f"{text[:20]}...: more than {MAX_DIGITS} digits")
    try:
        if re.fullmatch(r"[+-]?\d+", num) and (not den or den.isdigit()):
            return Fraction(int(num), int(den) if den else 1)
        value = float(num) / (float(den) if den else 1.0)
    except ZeroDivisionError:
        raise ValueError(f"{token!r}: division by zero") from None
    if not math.isfinite(value):
        raise ValueError(f"{text}: too large for a float")
    if value == 0 and re.search(r"[1-9]", num.partition("e")[0].partition("E")[0]):
        raise ValueError(f"{text}: too small for a float (it would be 0)")
    return value


def _numbers(line):
    line = line.strip().strip("[](){}")
    return [parse_number(tok) for tok in _SPLIT.split(line.replace("[", " ").replace("]", " "))
            if tok]


def _format_number(c):
    """Text of a number that reads back as the same value and kind: p/q for exact numbers,
    exponent form for floats (the polynomial parser keeps plain decimals exact)."""
    if isinstance(c, Fraction):
        return str(c.numerator) if c.denominator == 1 else f"{c.numerator}/{c.denominator}"
    text = repr(float(c))
    return text if "e" in text or "inf" in text or "nan" in text else text + "e0"


def polynomial_text(coeffs, variable="t"):
    """Text of a polynomial (coefficients highest degree first), e.g. '4440*t^2 + 39870*t
    + 22134'; readable back by RationalCurve."""
    n = len(coeffs) - 1
    parts = []
    for k, c in enumerate(coeffs):
        if c == 0:
            continue
        power = n - k
        negative = c < 0
        mag = _format_number(-c if negative else c)
        if power == 0:
            term = mag
        else:
            var = variable if power == 1 else f"{variable}^{power}"
            term = var if mag == "1" else f"{mag}*{var}"
        if not parts:
            parts.append(f"-{term}" if negative else term)
        else:
            parts.append(f"- {term}" if negative else f"+ {term}")
    return " ".join(parts) if parts else "0"


def parse_coefficient_table(text, variable="t"):
    """Eight polynomial texts from a pasted coefficient table.

    Either 8 rows (p0..p7), each the coefficients from t^n down to t^0 (the coefficient array
    of DESIGN.md), or n+1 rows of 8 numbers (one row per power, highest first, columns
    p0..p7; e.g. pasted from a spreadsheet).  Numbers are separated by spaces, tabs, commas
    or semicolons; brackets are ignored.  ValueError says what is wrong."""
    rows = []
    for k, line in enumerate(text.splitlines(), start=1):
        if not line.strip().strip("[](){},;"):
            continue
        try:
            rows.append(_numbers(line))
        except ValueError as exc:
            raise ValueError(f"coefficient table, line {k}: {exc}") from None
    if not rows:
        raise ValueError("the coefficient table is empty")
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        raise ValueError("every row of the coefficient table needs the same number of "
                         f"coefficients (got rows of {sorted(widths)})")
    if len(rows) == 8:
        table = rows
    elif widths == {8}:
        table = [list(col) for col in zip(*rows)]
    else:
        raise ValueError(f"a coefficient table needs 8 rows (p0..p7, coefficients from t^n "
                         f"down to t^0) or rows of 8 numbers; got {len(rows)} rows of "
                         f"{widths.pop()}")
    return [polynomial_text(row, variable) for row in table]


# --- new mechanism from a motion polynomial ---------------------------------------------------

class PolynomialCheck:
    """What the polynomial panel shows before building: parsed curve, Study-quadric check,
    factorization (mechanism) or the reason it failed."""

    def __init__(self, curve=None, on_study_quadric=None, mechanism=None, error=None):
        self.curve = curve
        self.on_study_quadric = on_study_quadric
        self.mechanism = mechanism
        self.error = error

    @property
    def ok(self):
        return self.mechanism is not None

    def summary(self):
        lines = []
        if self.curve is None:
            return f"Cannot read the polynomials: {self.error}"
        lines.append(f"Degree {self.curve.degree}"
                     + (", exact coefficients" if self.curve.is_exact else ""))
        lines.append("Study quadric: " + ("yes (p0p4 + p1p5 + p2p6 + p3p7 = 0)"
                                          if self.on_study_quadric else "NO"))
        if self.mechanism is not None:
            n = self.mechanism.num_joints
            kind = {4: "Bennett 4R linkage", 6: "6R linkage"}.get(n, f"{n}R linkage")
            lines.append(f"Factorization: {n} joints ({kind})")
        else:
            lines.append(f"Factorization failed: {self.error}")
        return "\n".join(lines)


def check_motion_polynomial(polynomials, variable="t"):
    """PolynomialCheck of eight polynomials (texts, numbers or sympy expressions)."""
    try:
        curve = RationalCurve(list(polynomials), variable=variable)
    except (ValueError, TypeError, ArithmeticError) as exc:
        return PolynomialCheck(error=str(exc))
    on_quadric = curve.is_on_study_quadric()
    try:
        mechanism = RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return PolynomialCheck(curve, on_quadric, error=str(exc))
    return PolynomialCheck(curve, on_quadric, mechanism)


def mechanism_from_polynomials(polynomials, variable="t"):
    """RationalMechanism of the motion polynomial with these eight Study-parameter
    polynomials; ValueError with the reason otherwise."""
    check = check_motion_polynomial(polynomials, variable)
    if not check.ok:
        raise ValueError(check.error)
    return check.mechanism


def make_mechanism_from_polynomials(polynomials, doc=None, scale=None, joint_length=PREFERENCE,
                                    variable="t"):
    """The paper's Algorithm 1 into a document: polynomials -> factorization -> mechanism
    document (make_mechanism).  Returns the Motion driver."""
    mechanism = mechanism_from_polynomials(polynomials, variable)
    return make_mechanism(mechanism, target_document(doc), scale=scale,
                          joint_length=joint_length)


# --- new mechanism from poses -----------------------------------------------------------------

def parse_poses(text):
    """Poses typed as text, one per line: 8 Study parameters p0..p7 (integers and fractions
    stay exact, decimals are floats).  ValueError names the bad line."""
    poses = []
    for k, line in enumerate(text.splitlines(), start=1):
        if not line.strip().strip("[](){},;"):
            continue
        try:
            values = _numbers(line)
        except ValueError as exc:
            raise ValueError(f"pose line {k}: {exc}") from None
        if len(values) != 8:
            raise ValueError(f"pose line {k}: a pose needs 8 Study parameters p0..p7, got "
                             f"{len(values)}")
        poses.append(values)
    return poses


def pose_text(pose, digits=12):
    """One line of text with the 8 Study parameters of a pose (exact numbers as p/q,
    floats to `digits` significant digits; parse_poses reads it back)."""
    arr = pose.array() if isinstance(pose, DualQuaternion) else pose
    out = []
    for c in arr:
        if isinstance(c, (Fraction, int)):
            out.append(_format_number(Fraction(c)))
        else:
            x = float(c)
            text = f"{x:.{digits}g}"
            out.append("0.0" if x == 0 else text if ("." in text or "e" in text)
                       else text + ".0")
    return ", ".join(out)


def poses_from_placements(placements, unit=None):
    """(poses, unit): DualQuaternion poses of FreeCAD Placements, translations divided by
    `unit` (mm).  unit=None: the largest distance between two of the placements' origins
    (so that the kinematics is well scaled); make_mechanism(..., scale=unit) then puts the
    mechanism back at the placements' size and position."""
    placements = list(placements)
    origins = [np.array([p.Base.x, p.Base.y, p.Base.z], dtype=float) for p in placements]
    if unit is None:
        dists = [float(np.linalg.norm(a - b)) for i, a in enumerate(origins)
                 for b in origins[:i]]
        unit = max(dists, default=0.0)
        if unit <= 1e-9:
            unit = max([float(np.linalg.norm(o)) for o in origins] + [0.0])
        if unit <= 1e-9:
            unit = 1.0
    if not (unit > 0 and math.isfinite(unit)):
        raise ValueError(f"the unit must be a positive number of mm, got {unit!r}")
    poses = []
    for p, origin in zip(placements, origins):
        x, y, z, w = p.Rotation.Q  # FreeCAD: scalar last
        poses.append(DualQuaternion.from_rotation_translation((w, x, y, z), origin / unit))
    return poses, float(unit)


def pose_families(poses):
    """The interpolation solutions of 4 poses: a list of CubicFamily (one or two); [] for
    2 or 3 poses (one quadratic).  InterpolationError (a ValueError) with the reason."""
    if len(poses) == 4:
        return MotionInterpolation.interpolate(poses, all_solutions=True)
    if len(poses) in (2, 3):
        return []
    raise ValueError(f"need 2, 3 or 4 poses, got {len(poses)}")


def interpolate_poses(poses, family=0, lam=0):
    """Motion polynomial through 2 poses (the two-pose Bennett rule of
    kinematics.interpolation), 3 poses (quadratic) or 4 poses (cubic of family `family`,
    member `lam`)."""
    if len(poses) == 4:
        families = pose_families(poses)
        if not 0 <= family < len(families):
            raise ValueError(f"family {family} does not exist; there are {len(families)}")
        return families[family].curve(lam)
    return MotionInterpolation.interpolate(poses)


def mechanism_from_poses(poses, family=0, lam=0):
    """(RationalMechanism, curve) of the motion through the poses."""
    curve = interpolate_poses(poses, family, lam)
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(curve)), curve


def make_mechanism_from_poses(poses, family=0, lam=0, doc=None, scale=None,
                              joint_length=PREFERENCE):
    """Poses -> interpolation -> factorization -> mechanism document.  Returns the Motion."""
    mechanism, _ = mechanism_from_poses(poses, family, lam)
    return make_mechanism(mechanism, target_document(doc), scale=scale,
                          joint_length=joint_length)


def curve_path(curve, samples=241):
    """(samples, 3) points of the origin's path under C(t), t over the whole real line
    (both ends: t = inf, the first pose), in the mechanism's units."""
    phi = np.linspace(-math.pi / 2, math.pi / 2, samples)
    with np.errstate(over="ignore"):
        ts = np.tan(phi)
    ts[0], ts[-1] = -np.inf, np.inf
    return np.asarray(curve.evaluate(ts).translation(), dtype=float)


# --- mechanism documents ----------------------------------------------------------------------

def target_document(doc=None):
    """Where a new mechanism goes: `doc`, else the active document unless it already holds
    a mechanism, else a new document."""
    if doc is not None:
        return doc
    active = App.ActiveDocument
    if active is not None and not motions(active):
        return active
    return App.newDocument("Mechanism")


def _quantity(value, alias):
    value = getattr(value, "Value", value)
    if isinstance(value, str) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"Design cell {alias} is not a number: {value!r}")
    return float(value)


def connection_points_mm(doc, motion=None):
    """(N, 2) array of the Design sheet's cp0_i, cp1_i (mm)."""
    motion, links, sheet = mechanism_parts(doc, motion)
    if sheet is None:
        raise ValueError(f"{motion.Label}: the mechanism has no Design spreadsheet")
    n = len(motion.LinkNames)
    return np.array([[_quantity(sheet.get(f"cp{w}_{i}"), f"cp{w}_{i}") for w in (0, 1)]
                     for i in range(n)])


def nearest_motion_pose(doc, placement, motion=None):
    """Where the mechanism's tool frame reaches a FreeCAD Placement (mm, base frame), or
    comes nearest to it: kinematics' NearestMotionPose (RationalMechanism.t_from_pose) with
    the driving angle in radians, translation_distance and length in mm."""
    motion, _, _ = mechanism_parts(doc, motion)
    scale = float(motion.Scale)
    (pose,), _ = poses_from_placements([placement], unit=scale)
    found = motion.Proxy.mechanism(motion).t_from_pose(pose)
    return dataclasses.replace(found, translation_distance=found.translation_distance * scale,
                               length=found.length * scale)


def go_to_pose(doc, placement, motion=None):
    """Move the mechanism to the driving angle where its tool frame comes nearest to
    `placement` (nearest_motion_pose); returns that NearestMotionPose."""
    found = nearest_motion_pose(doc, placement, motion)
    set_angle(doc, math.degrees(float(found.angle)), motion)
    return found


def sheet_dh(doc, motion=None):
    """(N, 3) array of the Design sheet's d_i, a_i (mm) and alpha_i (radians), the
    convention of kinematics.dh_table."""
    motion, links, sheet = mechanism_parts(doc, motion)
    if sheet is None:
        raise ValueError(f"{motion.Label}: the mechanism has no Design spreadsheet")
    return np.array([[_quantity(sheet.get(f"d_{i}"), f"d_{i}"),
                      _quantity(sheet.get(f"a_{i}"), f"a_{i}"),
                      math.radians(_quantity(sheet.get(f"alpha_{i}"), f"alpha_{i}"))]
                     for i in range(len(motion.LinkNames))])


def mechanism_from_sheet(doc, motion=None):
    """The linkage of the Design sheet's DH cells (a_i, alpha_i, d_i; mm and degrees) at the
    mechanism's scale: kinematics.dh_table.mechanism_from_dh, in the mechanism's units.
    ValueError naming the condition the table violates (a table edited by hand may no
    longer move)."""
    motion, _, _ = mechanism_parts(doc, motion)
    return mechanism_from_dh(sheet_dh(doc, motion), scale=float(motion.Scale))


def physical_mechanism(doc, motion=None, check=False):
    """A copy of the document's mechanism whose connection points are the Design sheet's
    (mm / scale): the line model of the CAD links, which the collision check tests.
    check=True: ValueError unless the mechanism is complete and up to date
    (mechanism_document.current_mechanism)."""
    motion, _, sheet = (current_mechanism if check else mechanism_parts)(doc, motion)
    try:
        mechanism = RationalMechanism.from_dict(json.loads(motion.MechanismData))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{motion.Label}: mechanism data is not valid JSON: {exc}") from None
    if sheet is not None:
        mechanism.set_connection_points(connection_points_mm(doc, motion)
                                        / float(motion.Scale))
    return mechanism


def document_section(doc, motion=None):
    """What a mechanism file's "document" section holds of a mechanism document
    (kinematics.mechanism.DOCUMENT_FIELDS): Motion.Scale, the Design sheet's joint_length,
    joint_style, physical and bed cells (mm; cells an older document lacks are left out)
    and its connection points (mm).  ValueError for a cell that is not a number (text for
    joint_style) or without a Design sheet."""
    motion, _, sheet = mechanism_parts(doc, motion)
    if sheet is None:
        raise ValueError(f"{motion.Label}: the mechanism has no Design spreadsheet")
    section = {"scale": float(motion.Scale)}
    for alias in (["joint_length", "joint_style"]
                  + [name for name, _, _ in PHYSICAL_DEFAULTS + BED_DEFAULTS]):
        if sheet.getCellFromAlias(alias):
            value = sheet.get(alias)
            if alias == "joint_style":
                if not isinstance(value, str):
                    raise ValueError(f"Design cell joint_style is not text: {value!r}")
                section[alias] = value
            else:
                section[alias] = _quantity(value, alias)
    section["connection_points"] = connection_points_mm(doc, motion).tolist()
    return section


def set_connection_point_mm(doc, link, which, value, recompute=True, motion=None):
    """Set Design cell cp{which}_{link} to `value` mm (and recompute)."""
    motion, links, sheet = mechanism_parts(doc, motion)
    if sheet is None:
        raise ValueError(f"{motion.Label}: the mechanism has no Design spreadsheet")
    if not (0 <= int(link) < len(links)) or which not in (0, 1):
        raise ValueError(f"no connection point cp{which}_{link} in this mechanism")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError("a connection point must be a finite number")
    alias = f"cp{which}_{int(link)}"
    with transaction(doc, "Set connection point"):
        sheet.set(sheet.getCellFromAlias(alias), f"={value:.9f} mm")
        if recompute:
            doc.recompute()


def store_physical_model(doc, motion=None):
    """Write the Design sheet's connection points into Motion.MechanismData (mechanism
    units), so that saved mechanism files and later checks use them.  One undo step."""
    motion, _, _ = mechanism_parts(doc, motion)
    data = json.dumps(physical_mechanism(doc, motion).to_dict())
    if data != motion.MechanismData:
        with transaction(doc, "Store physical model"):
            motion.MechanismData = data
    return motion


def links_of_segment(kind, index, num_links):
    """Links that carry a segment of the physical model: link segment i -> link i, joint
    segment j -> links j-1 and j."""
    if kind == "link":
        return [index % num_links]
    return sorted({(index - 1) % num_links, index % num_links})


def collision_report(doc, mechanism=None, motion=None):
    """Collisions of the document's physical model (see physical_mechanism; ValueError for a
    mechanism that is incomplete or out of date): a list of dicts with t, angle (degrees of
    joint 0), segments ((kind, i), (kind, j)), links (indices of the links involved), point
    (mm, base frame) and text (one line for a list).  `mechanism`: test this physical model
    instead (a panel's pending one)."""
    motion, _, _ = mechanism_parts(doc, motion)
    m = (mechanism if mechanism is not None
         else physical_mechanism(doc, motion, check=True))
    out = []
    for rec in m.collision_check(records=True):
        (ka, ia), (kb, ib) = rec["segments"]
        links = sorted(set(links_of_segment(ka, ia, m.num_joints))
                       | set(links_of_segment(kb, ib, m.num_joints)))
        angle = math.degrees(float(rec["angle"]))
        point = np.asarray(rec["point"], dtype=float) * float(motion.Scale)
        text = (f"{angle:7.2f}\N{DEGREE SIGN}  {ka} {ia} \N{LEFT RIGHT ARROW} {kb} {ib}  "
                f"(links {', '.join(map(str, links))})")
        if "interval" in rec:
            lo, hi = (math.degrees(m.angle_from_t(x)) for x in rec["interval"])
            text += f", touching from {lo:.1f}\N{DEGREE SIGN} to {hi:.1f}\N{DEGREE SIGN}"
        out.append({"t": float(rec["t"]), "angle": angle, "segments": ((ka, ia), (kb, ib)),
                    "links": links, "point": point.tolist(), "text": text})
    return out


def set_angle(doc, angle, motion=None):
    """Move the mechanism: Motion.Angle = angle (degrees of joint 0), recompute.  Angles in
    [0, 360] are kept (360, the end of a turn, is the pose of 0), others wrapped into
    [0, 360): the motion is periodic, and the property would clamp them.  ValueError for an
    angle that is not a finite number."""
    motion, _, _ = mechanism_parts(doc, motion)
    try:
        angle = float(angle)
    except (TypeError, ValueError):
        raise ValueError(f"the angle must be a number of degrees, got {angle!r}") from None
    if not math.isfinite(angle):
        raise ValueError(f"the angle must be a finite number of degrees, got {angle}")
    with transaction(doc, "Move mechanism"):
        motion.Angle = angle if 0.0 <= angle <= 360.0 else angle % 360.0
        doc.recompute()
    return motion


def mechanism_source(doc, selection=()):
    """What 'Save mechanism file' writes: the mechanism of a selected object (motion_of: its
    driver, a link, a pin, its sheet or anything in its Assembly) or a selected standalone
    line model, else the document's only Motion, else its only line model; None if there is
    none (or several mechanisms and none selected)."""
    for obj in selection:
        motion = motion_of(obj)
        if motion is not None:
            return motion
        if proxy_type(obj) == LINE_MODEL_TYPE:
            return obj
    if doc is None:
        return None
    found = motions(doc)
    if len(found) == 1:
        return found[0]
    if found:
        return None            # several mechanisms: select one
    models = [o for o in doc.Objects if proxy_type(o) == LINE_MODEL_TYPE]
    return models[0] if len(models) == 1 else None


def suggested_scale(mechanism, joint_length=41.0):
    """(scale, size): the scale (mm per unit) make_mechanism takes for scale=None
    (mechanism_document.automatic_scale, with the default cells) and the size (mm) the
    linkage then has across (the largest extent of its home line model along x, y or z).
    With collision_free=True the search starts at this scale and may grow it."""
    scale = automatic_scale(mechanism, joint_length)
    return scale, home_extent(mechanism) * scale


def scale_for(mechanism, scale=None):
    """The scale make_mechanism will use (None: suggested_scale's)."""
    return suggested_scale(mechanism)[0] if scale is None else float(scale)
