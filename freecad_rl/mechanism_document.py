# SPDX-License-Identifier: GPL-3.0-or-later
"""The parametric mechanism document: Design spreadsheet, link features, Assembly, Motion.

make_mechanism(mechanism) creates
* a Spreadsheet labelled "Design": one row per link (aliases d_i, a_i, alpha_i, cp0_i, cp1_i,
  mm and degrees), and the cells joint_length, scale, joint_style (text: pin, M3 or M4), the
  physical parameters of the parts (kinematics.bodies.PHYSICAL_DEFAULTS) and the printer's
  bed (bed_x, bed_y, bed_z);
* link features Link0..Link{N-1} (loop order) and pin features Pin0..Pin{N-1} (pin j holds
  joint j and moves with link j-1), whose dimensions are bound by expressions to those cells
  and whose solids are built by freecad_rl.link_geometry;
* an App::Part labelled "Assembly" holding everything of the mechanism: the sheet, the
  driver, the links, the pins, the joint axes (a line model), the tool path and the tool
  frame;
* a driver labelled "Motion" (property Angle: degrees of joint 0, 0 = home; Sheet: its
  Design sheet): on recompute it places every link and pin exactly from the kinematics.
  Placement-only changes never rebuild a part.

A document may hold several mechanisms: every object knows its own (the Motion driver holds
its sheet and the names of its parts, every link and pin its driver, motion_of), and every
function taking (doc, motion=None) acts on the given driver's mechanism, or the only one
(find_motion).  Documents from before the Sheet link find their sheet by the cells their
links are bound to.
"""

import json
import math
import re

import numpy as np

import FreeCAD as App
import Part

from kinematics import DualQuaternion, RationalMechanism
from kinematics.mechanism import check_document
from kinematics.bodies import (JOINT_STYLES, MAX_LENGTH, PHYSICAL_DEFAULTS, LinkDimensions,
                              LinkLayout, PhysicalParameters, link_dimensions)
from kinematics.physical import dh_frames

from .proxies import (DesignError, FeatureProxy, IconViewProvider, proxy_type,
                      restore_traceback_limit)
from . import preferences
from .link_geometry import link_solid, pin_solid
from .line_model import TYPE as LINE_MODEL_TYPE, make_line_model
from .undo import transaction
from .writing import freecad_error_text

__all__ = ["make_mechanism", "printable_scale", "mechanism_parts", "joint_pins", "find_motion",
           "motions", "motion_of", "selected_motion", "design_sheet", "mechanism_assembly",
           "invalid_objects", "current_mechanism", "check_bound_cells", "upgrade_document",
           "proxy_type", "LINK_TYPE", "PIN_TYPE", "MOTION_TYPE", "PHYSICAL_DEFAULTS",
           "BED_DEFAULTS", "pose_placement", "MIN_SIZE_MM", "MAX_SIZE_MM", "automatic_scale",
           "home_extent", "hide_origin", "apply_design", "tool_frame_shape", "tool_offset"]

LINK_TYPE = "RationalLinkages::Link"
PIN_TYPE = "RationalLinkages::Pin"
MOTION_TYPE = "RationalLinkages::Motion"
#: Printable size (mm) of the home configuration's bounding box for scale=None.
PRINTABLE_SIZE_MM = 150.0
#: With scale=None and collision_free=True: the search may grow the scale up to this factor.
AUTOMATIC_SCALE_RANGE = 3.0
#: make_mechanism's default for joint_length and margin: the user's preference.
PREFERENCE = object()
#: Sizes (mm) a linkage may have: the home line model's extent at the scale given.
MIN_SIZE_MM = 1.0
MAX_SIZE_MM = MAX_LENGTH
#: The part sizes that follow a large linkage (mm cells): above the size_for_radii preference
#: (mm across), they grow in proportion to the linkage's size.  The fits (clearance,
#: axial_gap, snap_lip) are the printer's tolerances and stay.
SIZE_FOLLOWING_CELLS = ("hub_radius", "pin_radius", "arm_radius", "pin_head_radius",
                        "pin_head_height")
#: The printer's build volume (mm): cells of the Design sheet.
BED_DEFAULTS = (("bed_x", 220.0, "printer bed width"), ("bed_y", 220.0, "printer bed depth"),
                ("bed_z", 250.0, "printer build height"))
PIN_COLOR = (0.75, 0.75, 0.78)
LINK_COLORS = [(0.85, 0.33, 0.10), (0.00, 0.45, 0.74), (0.47, 0.67, 0.19),
               (0.93, 0.69, 0.13), (0.49, 0.18, 0.56), (0.30, 0.75, 0.93)]

# link property -> (type, group, tooltip, expression template; {i}, {p}, {n} = index, prev, next)
_LINK_PROPERTIES = (
    ("NormalLength", "App::PropertyLength", "DH",
     "a_i: length of the common normal of joint axes i and i+1", "a_{i}"),
    ("Twist", "App::PropertyAngle", "DH", "alpha_i: twist from axis i to axis i+1", "alpha_{i}"),
    ("Offset", "App::PropertyDistance", "DH", "d_i: offset along axis i", "d_{i}"),
    ("OffsetNext", "App::PropertyDistance", "DH", "d_(i+1): offset along axis i+1", "d_{n}"),
    ("CP0", "App::PropertyDistance", "Connection",
     "cp0_i: where this link meets joint i, along axis i", "cp0_{i}"),
    ("CP1", "App::PropertyDistance", "Connection",
     "cp1_i: where this link meets joint i+1, along axis i+1", "cp1_{i}"),
    ("CP1Prev", "App::PropertyDistance", "Connection",
     "cp1_(i-1): where the previous link meets joint i", "cp1_{p}"),
    ("CP0Next", "App::PropertyDistance", "Connection",
     "cp0_(i+1): where the next link meets joint i+1", "cp0_{n}"),
    ("HubRadius", "App::PropertyLength", "Physical", "outer radius of the hubs", "hub_radius"),
    ("PinRadius", "App::PropertyLength", "Physical", "radius of the pin", "pin_radius"),
    ("Clearance", "App::PropertyLength", "Physical", "radial pin clearance", "clearance"),
    ("AxialGap", "App::PropertyLength", "Physical", "gap between the hubs of a joint",
     "axial_gap"),
    ("ArmRadius", "App::PropertyLength", "Physical", "radius of the arm", "arm_radius"),
    ("JointStyle", "App::PropertyString", "Physical",
     "how the joints are held: pin (printed snap pins), M3 or M4 (screw and nut)",
     "joint_style"),
    ("PinHeadRadius", "App::PropertyLength", "Physical", "radius of a pin's head",
     "pin_head_radius"),
    ("PinHeadHeight", "App::PropertyLength", "Physical", "height of a pin's head",
     "pin_head_height"),
    ("SnapLip", "App::PropertyLength", "Physical",
     "how far a pin's snap lip stands out over the pin", "snap_lip"),
)
_DIMENSION_OF = {"NormalLength": "a", "Twist": "alpha", "Offset": "d", "OffsetNext": "d_next",
                 "CP0": "cp0",
                 "CP1": "cp1", "CP1Prev": "cp1_prev", "CP0Next": "cp0_next",
                 "HubRadius": "hub_radius", "PinRadius": "pin_radius",
                 "Clearance": "clearance", "AxialGap": "axial_gap", "ArmRadius": "arm_radius",
                 "JointStyle": "joint_style", "PinHeadRadius": "pin_head_radius",
                 "PinHeadHeight": "pin_head_height", "SnapLip": "snap_lip"}
_PHYSICAL_VALUES = dict(((name, value) for name, value, _ in PHYSICAL_DEFAULTS),
                        joint_style=JOINT_STYLES[0])


def home_extent(mechanism):
    """Largest extent (mechanism units) of the home line model along x, y or z."""
    points = np.array([p for seg in mechanism.segments() for p in seg[2:]])
    return float(np.ptp(points, axis=0).max())


def printable_scale(mechanism):
    """Scale (mm per unit) that makes the home line model about PRINTABLE_SIZE_MM across."""
    return PRINTABLE_SIZE_MM / max(home_extent(mechanism), 1e-12)


def automatic_scale(mechanism, joint_length=41.0, cells=None):
    """The scale (mm per unit) make_mechanism takes for scale=None (and as the start of its
    search with collision_free=True): printable_scale, less if a part would not fit the
    bed (the smallest of bed_x, bed_y, bed_z: BED_DEFAULTS or `cells`) in any orientation.
    `cells` as for make_mechanism."""
    cells = {} if cells is None else cells
    bed = _bed_size(cells)
    physical = _physical(cells)
    scale = printable_scale(mechanism)
    if _largest_part(mechanism, scale, joint_length, physical) > bed:
        scale = _largest_fitting_scale(mechanism, joint_length, 0.0, scale, bed, physical)
    return scale


def _bed_size(cells):
    """Smallest edge (mm) of the printer's bed: the cells', else BED_DEFAULTS."""
    return min(cells.get(name, value) for name, value, _ in BED_DEFAULTS)


def _physical(cells):
    """bodies.PhysicalParameters of the cells (defaults for those not given)."""
    return PhysicalParameters(**{k: cells[k] for k in PhysicalParameters.FIELDS if k in cells})


def check_scale(mechanism, scale):
    """ValueError unless `scale` (mm per unit) is a finite positive number that makes the
    linkage MIN_SIZE_MM to MAX_SIZE_MM across (its home line model), naming the scales that
    would."""
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) \
            or not math.isfinite(scale) or scale <= 0:
        raise ValueError(f"scale must be a finite positive number of mm per unit, got "
                         f"{scale!r}")
    extent = home_extent(mechanism)
    if not extent > 0:
        raise ValueError("the mechanism has no extent: its joint axes coincide")
    size = extent * scale
    if not MIN_SIZE_MM <= size <= MAX_SIZE_MM:
        raise ValueError(f"scale {scale:g} mm per unit makes the linkage {size:.3g} mm "
                         f"across; it must be {MIN_SIZE_MM:g} to {MAX_SIZE_MM:g} mm: use a "
                         f"scale from {MIN_SIZE_MM / extent:.4g} to {MAX_SIZE_MM / extent:.4g} "
                         f"(about {PRINTABLE_SIZE_MM / extent:.4g} for "
                         f"{PRINTABLE_SIZE_MM:g} mm)")


def pose_placement(pose, scale):
    """FreeCAD Placement of a unit pose (DualQuaternion), translation times scale (mm)."""
    w, x, y, z = (float(c) for c in pose.primal)
    v = pose.translation() * scale
    return App.Placement(App.Vector(*v), App.Rotation(x, y, z, w))


def _same_placement(p, q, tol=1e-12):
    """Equal placements (translations within tol mm, rotations within tol)."""
    if (p.Base - q.Base).Length > tol:
        return False
    dot = sum(a * b for a, b in zip(p.Rotation.Q, q.Rotation.Q))
    return abs(abs(dot) - 1.0) <= tol


# --- Design spreadsheet -------------------------------------------------------------------

_COLUMNS = (("B", "d", "d_i [mm]"), ("C", "a", "a_i [mm]"), ("D", "alpha", "alpha_i [deg]"),
            ("E", "cp0", "cp0_i [mm]"), ("F", "cp1", "cp1_i [mm]"))
#: Design sheet column widths (pixels): names, values, descriptions (the widest texts).
_COLUMN_WIDTHS = (("A", 130), ("B", 110), ("C", 430), ("D", 110), ("E", 110), ("F", 110))


def _fixed(x):
    """x to 9 decimals, "0" for what rounds to zero (no "-0.000000000")."""
    text = f"{x:.9f}"
    return "0" if float(text) == 0 else text


def _plain(x):
    """x to 15 significant digits (what a cell typed by hand holds), "0" for zero."""
    return "0" if x == 0 else f"{x:.15g}"


def _design_cell_contents(design):
    """{alias: content} of the DH and connection-point cells of a design (mm, degrees);
    "=" makes negative values quantities too (a leading "-" alone reads as text)."""
    contents = {}
    for i, ((d, a, alpha), (cp0, cp1)) in enumerate(zip(design.dh, design.connection_points)):
        contents.update({f"d_{i}": f"={_fixed(d)} mm", f"a_{i}": f"={_fixed(a)} mm",
                         f"alpha_{i}": f"={_fixed(math.degrees(alpha))} deg",
                         f"cp0_{i}": f"={_fixed(cp0)} mm", f"cp1_{i}": f"={_fixed(cp1)} mm"})
    return contents


def _make_design_sheet(doc, design, cells):
    sheet = doc.addObject("Spreadsheet::Sheet", "Design")
    sheet.Label = "Design"
    sheet.set("A1", "Rational linkage design (DH parameters and connection points)")
    sheet.mergeCells("A1:F1")
    sheet.set("A2", "i")
    for col, _, header in _COLUMNS:
        sheet.set(f"{col}2", header)
    contents = _design_cell_contents(design)
    for i in range(len(design.dh)):
        row = 3 + i
        sheet.set(f"A{row}", str(i))
        for col, key, _ in _COLUMNS:
            sheet.set(f"{col}{row}", contents[f"{key}_{i}"])
            sheet.setAlias(f"{col}{row}", f"{key}_{i}")
    row = 4 + len(design.dh)
    sheet.set(f"A{row}", "Parameters")
    params = [("joint_length", f"={_plain(cells.get('joint_length', design.joint_length))} mm",
               "joint segment length the connection points were fitted to"),
              ("scale", f"={design.scale:.12g}", "mm per unit of the kinematics (informative)")]
    _add_parameter_cells(sheet, row + 1, params + _part_parameters(cells))
    for column, width in _COLUMN_WIDTHS:
        sheet.setColumnWidth(column, width)
    sheet.recompute()  # aliases must have values before expressions can bind to them
    return sheet


def _part_parameters(cells=None):
    """(alias, cell content, description) of the joint style, physical and bed cells: the
    values of `cells` (see make_mechanism), else the defaults."""
    cells = {} if cells is None else cells
    return ([("joint_style", cells.get("joint_style", JOINT_STYLES[0]),
              "joint: pin (printed snap pins), M3 or M4 (screw and nut)")]
            + [(name, f"={_plain(cells.get(name, value))} mm", text)
               for name, value, text in PHYSICAL_DEFAULTS + BED_DEFAULTS])


def _add_parameter_cells(sheet, first_row, params):
    """Rows of name (column A), value with its alias (B) and description (C)."""
    for k, (name, value, text) in enumerate(params):
        r = first_row + k
        sheet.set(f"A{r}", name)
        sheet.set(f"B{r}", value)
        sheet.setAlias(f"B{r}", name)
        sheet.set(f"C{r}", text)


# --- link feature -------------------------------------------------------------------------

_CELL_BINDING = re.compile(r"^\s*(\w+)\.(\w+)\s*$")          # Sheet.alias
_LENGTH_PROPERTIES = ("App::PropertyLength", "App::PropertyDistance")


def check_bound_cells(obj):
    """ValueError naming the Design cell when a cell that one of obj's dimension properties
    is bound to (expression Sheet.alias) does not hold what the property needs: a length for
    a length (an angle for an angle; a plain number counts as mm or degrees), finite and
    within MAX_LENGTH mm (angles within 360 degrees).  Without this FreeCAD would take
    "=5 deg" for 5 mm, and text or an overflowed value for whatever the property held."""
    for prop, expression in obj.ExpressionEngine:
        _check_binding(obj, prop, expression)


def _check_binding(obj, prop, expression):
    """check_bound_cells for one property (nothing if it is not bound to one cell)."""
    match = _CELL_BINDING.match(expression)
    kind = obj.getTypeIdOfProperty(prop) if match else None
    if kind not in _LENGTH_PROPERTIES + ("App::PropertyAngle",):
        return
    sheet = obj.Document.getObject(match.group(1))
    if sheet is not None and sheet.isDerivedFrom("Spreadsheet::Sheet"):
        _check_cell(sheet, match.group(2),
                    "angle" if kind == "App::PropertyAngle" else "length")


def _check_cell(sheet, alias, kind):
    """ValueError unless Design cell `alias` holds a `kind` ("length" or "angle")."""
    value = sheet.get(alias)
    name = f"Design cell {alias}"
    if isinstance(value, str):
        raise ValueError(f"{name} is not a number: {value!r}")
    unit = getattr(value, "Unit", None)
    number = float(getattr(value, "Value", value))
    expected, wanted = ((App.Units.Length, "a length (mm)") if kind == "length"
                        else (App.Units.Angle, "an angle (deg)"))
    if unit is not None and unit != App.Units.Unit() and unit != expected:
        raise ValueError(f"{name} is {value.UserString}: it must be {wanted}")
    if not math.isfinite(number):
        raise ValueError(f"{name} is not a finite number ({number})")
    limit, text = (MAX_LENGTH, f"{MAX_LENGTH:g} mm") if kind == "length" else (360.0, "360 deg")
    if abs(number) > limit:
        raise ValueError(f"{name} is {number:.4g} {'mm' if kind == 'length' else 'deg'} "
                         f"(content {sheet.getContents(sheet.getCellFromAlias(alias))!r}): "
                         f"it must be within {text} either way")

class ViewProviderLink(IconViewProvider):
    ICON = "Link.svg"


class LinkFeature(FeatureProxy):
    """Proxy of a printable link (Part::FeaturePython)."""

    TYPE = LINK_TYPE
    VIEW_PROVIDER = ViewProviderLink

    @staticmethod
    def add_properties(obj):
        _add_link_properties(obj)
        _report_cell_errors()     # from now on, a Design cell in error is named at recompute

    def dimensions(self, obj):
        """LinkDimensions from the properties (mm, degrees)."""
        return LinkDimensions(**{dim: getattr(obj, prop) if dim == "joint_style"
                                 else float(getattr(obj, prop).Value)
                                 for prop, dim in _DIMENSION_OF.items()})

    @staticmethod
    def build(dim):
        return link_solid(dim)

    @staticmethod
    def _numbered(obj, text):
        """The layout's "joint i" / "joint i+1" as the joints' numbers in the loop."""
        motion = getattr(obj, "Motion", None)
        n = len(motion.LinkNames) if motion is not None and motion.LinkNames else None
        if n is None:
            return text
        i = obj.LinkIndex
        return text.replace("joint i+1", f"joint {(i + 1) % n}").replace("joint i", f"joint {i}")

    def execute(self, obj):
        """Rebuild the solid if a dimension changed; a bad dimension or cell is a
        DesignError (one line in the report view, the object invalid)."""
        restore_traceback_limit()
        try:
            dim = self.dimensions(obj)
            key = dim.key()
            if key == getattr(self, "_built_key", None) and not obj.Shape.isNull():
                return  # only the placement changed (current_mechanism checks the cells)
            check_bound_cells(obj)
            solid = self.build(dim)
        except ValueError as exc:
            raise DesignError(f"{obj.Label}: {self._numbered(obj, str(exc))}") from None
        except Part.OCCError as exc:
            raise DesignError(f"{obj.Label}: OCC could not build the solid "
                              f"({freecad_error_text(exc)}): check the Design cells") from None
        placement = obj.Placement
        obj.Shape = solid
        obj.Placement = placement
        self._built_key = key


class ViewProviderPin(IconViewProvider):
    ICON = "Pin.svg"


class PinFeature(LinkFeature):
    """Proxy of the pin (or screw and nut) of one joint (Part::FeaturePython).  Its
    dimension properties are those of the link that carries it (LinkIndex, the first link
    of the joint): the pin is built in that link's frame and moves with it."""

    TYPE = PIN_TYPE
    VIEW_PROVIDER = ViewProviderPin

    @staticmethod
    def add_properties(obj):
        _add_link_properties(obj)
        if not hasattr(obj, "JointIndex"):
            obj.addProperty("App::PropertyInteger", "JointIndex", "Pin",
                            "the joint this pin holds")
        obj.setEditorMode("JointIndex", 1)

    @staticmethod
    def build(dim):
        return pin_solid(dim)


def _add_link_properties(obj):
    for name, type_name, group, tooltip, template in _LINK_PROPERTIES:
        if not hasattr(obj, name):
            obj.addProperty(type_name, name, group, tooltip)
            if template in _PHYSICAL_VALUES:   # migration: a document from before the cell
                value = _PHYSICAL_VALUES[template]
                setattr(obj, name, value if isinstance(value, str) else f"{value} mm")
    extra = (("LinkIndex", "App::PropertyInteger", "Link",
              "position of the link in the loop (of a pin: the link that carries it)"),
             ("HomeFrame", "App::PropertyPlacement", "Link",
              "the link's DH frame at home (t = infinity) in the base frame"),
             ("Motion", "App::PropertyLink", "Link", "the driver that places this part"))
    for name, type_name, group, tooltip in extra:
        if not hasattr(obj, name):
            obj.addProperty(type_name, name, group, tooltip)
    for name in ("LinkIndex", "HomeFrame"):
        obj.setEditorMode(name, 1)
    obj.setEditorMode("Motion", 2)


# --- motion driver ------------------------------------------------------------------------

class ViewProviderMotion(IconViewProvider):
    ICON = "Animate.svg"


class MotionDriver(FeatureProxy):
    """Proxy of the Motion driver (App::FeaturePython): places the links for Angle."""

    TYPE = MOTION_TYPE
    VIEW_PROVIDER = ViewProviderMotion

    @staticmethod
    def add_properties(obj):
        _add_motion_properties(obj)

    def onDocumentRestored(self, obj):
        super().onDocumentRestored(obj)
        assembly = mechanism_assembly(obj)
        if assembly is not None:
            hide_origin(assembly)
        if obj.Sheet is None:     # migration: a document from before the Sheet link
            sheet = _bound_sheet(self.links(obj))
            if sheet is not None:
                obj.Sheet = sheet
                obj.purgeTouched()
        if not obj.PinNames:
            App.Console.PrintWarning(
                f"Rational Linkages: {obj.Document.Label} is from before joints had separate "
                "pins; freecad_rl.upgrade_document(App.ActiveDocument) adds the pins and the "
                "Design cells for them\n")

    def execute(self, obj):
        """Place the parts for Angle; a bad angle or mechanism data is a DesignError."""
        restore_traceback_limit()
        angle = float(obj.Angle)
        try:
            if not math.isfinite(angle):
                raise ValueError(f"{obj.Label}: Angle must be a finite number of degrees "
                                 f"(got {angle})")
            m = self.mechanism(obj)
        except ValueError as exc:
            raise DesignError(str(exc)) from None
        t = m.t_from_angle(math.radians(angle))
        poses = m.link_poses(t)
        for link in self.links(obj) + self.pins(obj):
            placement = pose_placement(poses[link.LinkIndex], obj.Scale).multiply(link.HomeFrame)
            if not _same_placement(placement, link.Placement):
                link.Placement = placement
        tool_frame = obj.Document.getObject(obj.ToolFrameName)
        if tool_frame is not None:
            placement = pose_placement(m.tool_pose(t), obj.Scale)
            if not _same_placement(placement, tool_frame.Placement):
                tool_frame.Placement = placement

    @staticmethod
    def links(obj):
        """The link features in loop order (by name: the links depend on the driver, not the
        other way round, so that one recompute first places and then checks them)."""
        return [o for o in (obj.Document.getObject(n) for n in obj.LinkNames) if o is not None]

    @staticmethod
    def pins(obj):
        """The pin features in joint order (by name, as the links)."""
        return [o for o in (obj.Document.getObject(n) for n in obj.PinNames) if o is not None]


def _add_motion_properties(obj):
    props = (("Angle", "App::PropertyAngle", "Motion",
              "angle of the driving joint 0 in degrees (0 = home configuration)"),
             ("MechanismData", "App::PropertyString", "Mechanism",
              "kinematics of the linkage (versioned JSON)"),
             ("Scale", "App::PropertyFloat", "Mechanism", "mm per unit of the kinematics"),
             ("LinkNames", "App::PropertyStringList", "Mechanism",
              "names of the link features, in loop order"),
             ("PinNames", "App::PropertyStringList", "Mechanism",
              "names of the pin features, in joint order"),
             ("ToolFrameName", "App::PropertyString", "Mechanism",
              "name of the tool frame marker"),
             ("ToolPathName", "App::PropertyString", "Mechanism",
              "name of the tool path polygon"),
             ("Sheet", "App::PropertyLink", "Mechanism",
              "the Design spreadsheet of this mechanism"))
    for name, type_name, group, tooltip in props:
        if not hasattr(obj, name):
            obj.addProperty(type_name, name, group, tooltip)
    for name in ("MechanismData", "Scale", "LinkNames", "PinNames", "ToolFrameName",
                 "ToolPathName", "Sheet"):
        obj.setEditorMode(name, 1)


# --- construction ---------------------------------------------------------------------------

def _tool_path_shape(mechanism, scale, samples=361):
    angles = np.linspace(0.0, 2 * math.pi, samples)
    ts = mechanism.t_from_angle(angles)
    origins = mechanism.tool_pose(np.asarray(ts)).translation() * scale
    points = [App.Vector(*p) for p in origins]
    return Part.makePolygon(points + [points[0]])


def tool_frame_shape(length):
    """A coordinate frame marker: three lines of `length` (mm) along its x, y and z axes."""
    edges = [Part.LineSegment(App.Vector(0, 0, 0), App.Vector(*(np.eye(3)[k] * length))).toShape()
             for k in range(3)]
    return Part.Compound(edges)


def tool_offset(placement, scale):
    """A tool-frame offset for RationalMechanism.set_tool from a FreeCAD Placement relative
    to the tool link (mm; translation divided by `scale`, mm per unit)."""
    w = placement.Rotation.Q[3]
    x, y, z = placement.Rotation.Q[:3]
    base = placement.Base
    return DualQuaternion.from_rotation_translation(
        (w, x, y, z), np.array([base.x, base.y, base.z]) / float(scale))


def make_mechanism(mechanism, doc=None, scale=None, joint_length=PREFERENCE,
                   collision_free=False, margin=PREFERENCE, progress=None, cells=None,
                   tool=None):
    """Build the parametric mechanism document (see module docstring); one undo step.

    Defaults (PREFERENCE) come from the Rational Linkages preferences (preferences.defaults:
    joint length, margin, and the Design cells, which `cells` overrides one by one).

    `scale` in mm per unit of the kinematics (None: automatic_scale, the linkage about 150
    mm across, less if a part would not fit the bed in any orientation);
    `joint_length` (mm) refits the joint segments of the physical model (None: keep them).
    `cells`: Design cells instead of the defaults, as in a mechanism file's document section
    (kinematics.mechanism.DOCUMENT_FIELDS, checked alike): joint_style, the physical
    parameters and bed_x, bed_y, bed_z (mm), and, with joint_length=None, the joint_length
    cell (mm); not scale or connection_points (give scale=, and the connection points in
    the mechanism).
    collision_free=True first searches connection points and hub stacking so that every pair
    of printed parts keeps `margin` mm over the cycle (kinematics.collision_free; progress
    as there); with scale=None at about the smallest scale from the printable one up to
    AUTOMATIC_SCALE_RANGE times it (and no larger than the bed allows) that works.
    ValueError when none does.
    ValueError for a scale that is not finite and positive or that makes the linkage
    smaller than MIN_SIZE_MM or larger than MAX_SIZE_MM (check_scale).  On any error the
    document is left as it was (undo on or off).
    `tool`: the tool frame (None: the mechanism's own, by default C(t) itself):
    "curve", "common_normal_middle" (RationalMechanism.set_tool) or an App.Placement
    relative to the tool link (mm); the tool path, ToolFrame and exports follow it.
    Returns the Motion driver; its Links, the Design sheet and the Assembly are in the doc.
    """
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("make_mechanism needs a kinematics.RationalMechanism, got "
                         f"{type(mechanism).__name__}")
    preferred = preferences.defaults()
    if joint_length is PREFERENCE:
        joint_length = preferred["joint_length"]
    if margin is PREFERENCE:
        margin = preferred["margin"]
    given = set(cells or {})
    cells = _check_cells(mechanism, cells, joint_length)
    if mechanism.document is not None:   # a file's section: the document holds it now
        mechanism = RationalMechanism.from_dict(mechanism.to_dict(document=False))
    automatic = scale is None
    if not automatic:
        check_scale(mechanism, scale)
    if tool is not None:
        if isinstance(tool, App.Placement) and automatic:
            raise ValueError("a tool frame given as a Placement (mm) needs scale=")
        mechanism = RationalMechanism.from_dict(mechanism.to_dict())  # the caller's stays
        mechanism.set_tool(tool_offset(tool, scale) if isinstance(tool, App.Placement)
                           else tool)
    bed = _bed_size(cells)
    if automatic:
        scale = automatic_scale(mechanism, joint_length, cells)
    cells = size_following_cells(cells, home_extent(mechanism) * scale,
                                 preferred["size_for_radii"], fixed=given)
    physical = _physical(cells)
    design = mechanism.get_design(scale, joint_length)  # validates scale and joint_length
    if collision_free:
        from kinematics.collision_free import collision_free_design
        upper = (_largest_fitting_scale(mechanism, joint_length, scale,
                                        AUTOMATIC_SCALE_RANGE * scale, bed, physical)
                 if automatic else None)
        found = collision_free_design(
            mechanism, scale, physical=physical, margin=margin, joint_length=joint_length,
            progress=progress, scale_range=(scale, max(upper, scale)) if automatic else None)
        scale = found.scale
        mechanism = RationalMechanism.from_dict(mechanism.to_dict())  # the caller's stays
        mechanism.set_connection_points(found.connection_points / scale)
        design = mechanism.get_design(scale, None)
        if automatic and _largest_part(mechanism, scale, None, physical) > bed:
            raise ValueError(f"the smallest collision-free scale ({scale:.4g} mm per unit) "
                             f"gives parts longer than the {bed:g} mm bed: give a scale, or "
                             "edit the design")
    check_scale(mechanism, scale)
    doc = doc or App.ActiveDocument or App.newDocument("Mechanism")
    with transaction(doc, "Create mechanism"):     # nothing is left behind on an error
        motion = _build(mechanism, doc, scale, design, cells)
        doc.recompute()
    return motion


def size_following_cells(cells, size, size_for_radii, fixed=()):
    """`cells` with SIZE_FOLLOWING_CELLS (but those named in `fixed`) times
    max(1, size / size_for_radii): a linkage `size` mm across that is larger than
    `size_for_radii` mm gets proportionally thicker hubs, pins and arms."""
    factor = max(1.0, size / size_for_radii)
    return {name: value * factor if name in SIZE_FOLLOWING_CELLS and name not in fixed
            else value for name, value in cells.items()}


def _check_cells(mechanism, cells, joint_length):
    """make_mechanism's `cells` over the preferred ones (preferences.cells), checked
    (kinematics.mechanism.check_document): a dict."""
    cells = check_document({**preferences.cells(), **(cells or {})}, mechanism.num_joints)
    for name in ("scale", "connection_points"):
        if name in cells:
            raise ValueError(f"cells: {name} is not a cell make_mechanism takes (give "
                             + ("scale=" if name == "scale" else
                                "the connection points in the mechanism") + ")")
    if joint_length is not None:
        cells.pop("joint_length", None)   # the cell says what the segments are refitted to
    return cells


def _add_pins(doc, motion, sheet, links, assembly):
    """Create the pin features Pin0..Pin{N-1} (pin j on joint j, carried by link j-1),
    bound to the Design cells, in the Assembly; returns them."""
    n = len(links)
    pins = []
    for j in range(n):
        pin = doc.addObject("Part::FeaturePython", f"Pin{j}")
        pin.Label = f"Pin{j}"
        PinFeature(pin)
        carrier = links[(j - 1) % n]
        pin.JointIndex = j
        pin.LinkIndex = carrier.LinkIndex
        pin.HomeFrame = carrier.HomeFrame
        pin.Placement = carrier.Placement
        pin.Motion = motion
        _bind_to_sheet(pin, sheet, carrier.LinkIndex, n)
        if assembly is not None:
            assembly.addObject(pin)
        pin.Visibility = True
        if App.GuiUp:
            ViewProviderPin(pin.ViewObject)
            pin.ViewObject.ShapeColor = PIN_COLOR
        pins.append(pin)
    motion.PinNames = [pin.Name for pin in pins]
    return pins


def _bind_to_sheet(obj, sheet, i, n):
    """Bind the dimension properties of link i's features (the link, the pin it carries)
    to the Design cells."""
    for name, _, _, _, template in _LINK_PROPERTIES:
        obj.setExpression(name, f"{sheet.Name}.{template.format(i=i, p=(i - 1) % n, n=(i + 1) % n)}")


def _largest_part(mechanism, scale, joint_length, physical):
    """Upper bound (mm) of the longest printed part at `scale` with the physical cells
    `physical` (bodies.LinkLayout.diameter); 0 where those cells give no valid link
    (nothing to fit)."""
    design = mechanism.get_design(scale, joint_length)
    try:
        dims = link_dimensions(design.dh, design.connection_points, physical)
        return max(LinkLayout(d).diameter() for d in dims)
    except ValueError:
        return 0.0


def _largest_fitting_scale(mechanism, joint_length, low, high, bed, physical, steps=30):
    """About the largest scale in [low, high] whose parts all fit a `bed` mm cube in any
    orientation (bisection; the parts grow with the scale)."""
    if _largest_part(mechanism, high, joint_length, physical) <= bed:
        return high
    low = max(low, high * 1e-3)
    for _ in range(steps):
        middle = (low + high) / 2
        if _largest_part(mechanism, middle, joint_length, physical) <= bed:
            low = middle
        else:
            high = middle
    return low


def hide_origin(assembly):
    """Hide an App::Part's Origin and its axes and planes (so that Fit All fits the parts;
    in the GUI their view objects, and the objects' own Visibility for headless
    documents)."""
    origin = getattr(assembly, "Origin", None)
    if origin is None:
        return
    for obj in [origin] + list(origin.OriginFeatures):
        if obj.Visibility:
            obj.Visibility = False
        vobj = getattr(obj, "ViewObject", None) if App.GuiUp else None
        if vobj is not None and vobj.Visibility:
            vobj.Visibility = False


def _home_frames(mechanism, scale):
    """Each link's DH frame at home (t = infinity) in the base frame: Placements, mm."""
    axes = mechanism.joint_axes()
    origins, xs = dh_frames(axes)
    frames = []
    for z, x, origin in zip(axes[:, :3], xs, origins):
        y = np.cross(z, x)
        frames.append(App.Placement(App.Matrix(x[0], y[0], z[0], origin[0] * scale,
                                               x[1], y[1], z[1], origin[1] * scale,
                                               x[2], y[2], z[2], origin[2] * scale,
                                               0, 0, 0, 1)))
    return frames


def apply_design(motion, mechanism, design):
    """Make an existing mechanism document that of `mechanism` (same number of joints) with
    `design` (its get_design at the Motion's Scale): the Motion's data, the Design cells of
    the DH parameters and connection points, the parts' home frames, the tool path and the
    joint axes.  Only what differs is written; nothing is recomputed (inside a recompute,
    the objects written here come after the caller: they depend on the Motion or its sheet).
    ValueError for another number of joints or another scale."""
    links = MotionDriver.links(motion)
    sheet = design_sheet(motion)
    scale = float(motion.Scale)
    if mechanism.num_joints != len(links) or sheet is None:
        raise ValueError(f"{motion.Label}: the mechanism has {len(links)} links; a "
                         f"{mechanism.num_joints}R linkage needs a new mechanism document")
    if abs(design.scale - scale) > 1e-12 * scale:
        raise ValueError(f"the design is at {design.scale:g} mm per unit, the mechanism at "
                         f"{scale:g}")
    data = json.dumps(mechanism.to_dict())
    if motion.MechanismData != data:
        motion.MechanismData = data
    for alias, content in _design_cell_contents(design).items():
        cell = sheet.getCellFromAlias(alias)
        if sheet.getContents(cell) != content:
            sheet.set(cell, content)
    frames = _home_frames(mechanism, scale)
    for part in links + MotionDriver.pins(motion):
        if not _same_placement(part.HomeFrame, frames[part.LinkIndex]):
            part.HomeFrame = frames[part.LinkIndex]
    tool_path = motion.Document.getObject(motion.ToolPathName) if motion.ToolPathName else None
    if tool_path is not None:
        tool_path.Shape = _tool_path_shape(mechanism, scale)
    assembly = mechanism_assembly(motion)
    for obj in assembly.Group if assembly is not None else ():
        if proxy_type(obj) == LINE_MODEL_TYPE and obj.MechanismData != data:
            obj.MechanismData = data
            obj.Scale = scale


def _build(mechanism, doc, scale, design, cells):
    assembly = doc.addObject("App::Part", "Assembly")
    assembly.Label = "Assembly"
    hide_origin(assembly)
    sheet = _make_design_sheet(doc, design, cells)
    motion = doc.addObject("App::FeaturePython", "Motion")
    motion.Label = "Motion"
    MotionDriver(motion)
    motion.MechanismData = json.dumps(mechanism.to_dict())
    motion.Scale = scale
    motion.Sheet = sheet
    assembly.addObject(sheet)
    assembly.addObject(motion)
    # first of the shapes: Coin bounds the Assembly in the frame of its first shape, and the
    # tool path's is the identity (a link's turned frame would make Fit All fit a box up
    # to twice as large)
    tool_path = doc.addObject("Part::Feature", "ToolPath")
    tool_path.Label = "ToolPath"
    tool_path.Shape = _tool_path_shape(mechanism, scale)
    assembly.addObject(tool_path)
    motion.ToolPathName = tool_path.Name
    N = mechanism.num_joints
    links = []
    for i, home_frame in enumerate(_home_frames(mechanism, scale)):
        link = doc.addObject("Part::FeaturePython", f"Link{i}")
        link.Label = f"Link{i}"
        LinkFeature(link)
        link.HomeFrame = home_frame
        link.Placement = link.HomeFrame
        link.LinkIndex = i
        link.Motion = motion
        _bind_to_sheet(link, sheet, i, N)
        assembly.addObject(link)
        links.append(link)
    motion.LinkNames = [link.Name for link in links]
    _add_pins(doc, motion, sheet, links, assembly)
    tool_frame = doc.addObject("Part::Feature", "ToolFrame")
    tool_frame.Label = "ToolFrame"
    tool_frame.Shape = tool_frame_shape(0.2 * PRINTABLE_SIZE_MM)
    motion.ToolFrameName = tool_frame.Name
    joint_axes = make_line_model(mechanism, doc, scale=scale, name="JointAxes")
    joint_axes.Label = "JointAxes"
    joint_axes.setExpression("Angle", f"{motion.Name}.Angle")
    for obj in (tool_frame, joint_axes):
        assembly.addObject(obj)
    for obj in [assembly, tool_frame, tool_path, joint_axes] + links:
        obj.Visibility = True  # headless documents must show up when opened in the GUI
    if App.GuiUp:
        ViewProviderMotion(motion.ViewObject)
        for k, link in enumerate(links):
            ViewProviderLink(link.ViewObject)
            link.ViewObject.ShapeColor = LINK_COLORS[k % len(LINK_COLORS)]
        tool_path.ViewObject.LineColor = (0.0, 0.3, 0.9)
        tool_path.ViewObject.LineWidth = 2.0
        tool_frame.ViewObject.LineColor = (0.0, 0.3, 0.9)
        tool_frame.ViewObject.LineWidth = 3.0
    return motion


def upgrade_document(doc, motion=None):
    """Bring a mechanism document from before separate joint pins up to date, one undo step:
    the Design cells it lacks (joint_style, pin sizes, bed) are added below the others with
    their defaults, the links' new properties are bound to them, and the pin features are
    created.  Returns the number of pins added (0 for a current document).  On an error the
    document is left as it was."""
    motion, links, sheet = mechanism_parts(doc, motion)
    if MotionDriver.pins(motion):
        return 0
    if sheet is None:
        raise ValueError(f"{motion.Label}: the mechanism has no Design spreadsheet")
    n = len(links)
    missing = [p for p in _part_parameters() if not sheet.getCellFromAlias(p[0])]
    row = max(int(sheet.getCellFromAlias(name)[1:]) for name in
              ("joint_length", "scale", "hub_radius", "arm_radius")
              if sheet.getCellFromAlias(name))
    while any(sheet.getContents(f"{col}{row + 1}") for col in "ABC"):
        row += 1       # below whatever the user wrote under the parameters
    cells = [(sheet, f"{col}{row + 1 + k}") for k in range(len(missing)) for col in "ABC"]
    with transaction(doc, "Upgrade mechanism", cells=cells,
                     properties=[(motion, "PinNames"), (motion, "Sheet")], expressions=links):
        if motion.Sheet is None:
            motion.Sheet = sheet
        _add_parameter_cells(sheet, row + 1, missing)
        sheet.recompute()
        for link in links:
            _bind_to_sheet(link, sheet, link.LinkIndex, n)
        _add_pins(doc, motion, sheet, links, mechanism_assembly(motion))
        doc.recompute()
    return n


# --- which mechanism ------------------------------------------------------------------------

def motions(doc):
    """The Motion drivers of a document (one per mechanism), in document order."""
    return [] if doc is None else [o for o in doc.Objects if proxy_type(o) == MOTION_TYPE]


def same_object(a, b):
    """Whether a and b are the same document object (None is no object)."""
    return a is not None and b is not None and a.Document == b.Document and a.Name == b.Name


def _bound_sheet(objects):
    """The spreadsheet the first of `objects` (links or pins) has its NormalLength bound to
    (expression Sheet.a_i), or None."""
    for obj in objects:
        for prop, expression in obj.ExpressionEngine:
            match = _CELL_BINDING.match(expression) if prop == "NormalLength" else None
            sheet = obj.Document.getObject(match.group(1)) if match else None
            if sheet is not None and sheet.isDerivedFrom("Spreadsheet::Sheet"):
                return sheet
    return None


def design_sheet(motion):
    """The Design spreadsheet of a Motion driver's mechanism, or None (deleted): its Sheet
    link, in older documents the sheet its links are bound to."""
    sheet = getattr(motion, "Sheet", None)
    if sheet is not None:
        return sheet
    return _bound_sheet(MotionDriver.links(motion) + MotionDriver.pins(motion))


def mechanism_assembly(motion):
    """The App::Part that holds a Motion driver's mechanism (in older documents the one that
    holds its links), or None."""
    for obj in [motion] + MotionDriver.links(motion) + MotionDriver.pins(motion):
        group = obj.getParentGeoFeatureGroup()
        if group is not None:
            return group
    return None


def motion_of(obj):
    """The Motion driver of the mechanism `obj` belongs to (the driver itself, a link, a pin,
    the Design sheet, the Assembly or anything in it), or None."""
    if obj is None:
        return None
    kind = proxy_type(obj)
    if kind == MOTION_TYPE:
        return obj
    if kind in (LINK_TYPE, PIN_TYPE):
        return getattr(obj, "Motion", None)
    for motion in motions(obj.Document):
        if same_object(obj, design_sheet(motion)) or \
                same_object(obj, mechanism_assembly(motion)):
            return motion
    group = obj.getParentGeoFeatureGroup()
    return motion_of(group) if group is not None else None


def selected_motion(doc):
    """In the GUI: the Motion driver of the first selected object of `doc` that belongs to a
    mechanism; None headless or when nothing of a mechanism is selected."""
    if not App.GuiUp or doc is None:
        return None
    import FreeCADGui as Gui
    for obj in Gui.Selection.getSelection(doc.Name):
        motion = motion_of(obj)
        if motion is not None:
            return motion
    return None


def find_motion(doc):
    """The Motion driver to act on in `doc`: its only mechanism, or with several the selected
    one (selected_motion); None if the document has none.  ValueError when it has several
    and none is selected."""
    found = motions(doc)
    if len(found) <= 1:
        return found[0] if found else None
    chosen = selected_motion(doc)
    if chosen is not None:
        return chosen
    raise ValueError(f"document {doc.Label!r} holds {len(found)} mechanisms ("
                     + ", ".join(m.Label for m in found) + "): select one of them, or pass "
                     "its Motion driver (motion=...)")


def mechanism_parts(doc, motion=None):
    """(motion, links, sheet) of a mechanism: of `motion` if given, else of find_motion(doc)
    (the only one, or the selected one); sheet None if it was deleted.  ValueError if there
    is none (or several and none chosen)."""
    if motion is None:
        motion = find_motion(doc)
        if motion is None:
            raise ValueError(f"document {doc.Label!r} has no Rational Linkages mechanism")
    elif proxy_type(motion) != MOTION_TYPE:
        raise ValueError(f"{getattr(motion, 'Label', motion)!r} is not a Motion driver")
    return motion, MotionDriver.links(motion), design_sheet(motion)


def joint_pins(doc, motion=None):
    """The pin features of the mechanism in a document, in joint order (pin j holds joint
    j); ValueError if there is no mechanism."""
    motion, _, _ = mechanism_parts(doc, motion)
    return MotionDriver.pins(motion)


# --- is it complete and up to date ----------------------------------------------------------

_BINDING_ERROR = re.compile(r"in property binding '[^']*\.(\w+)'")


def _error_text(obj):
    """Why an object is invalid, one line, without its label; for FreeCAD's own errors of a
    property bound to a Design cell (text in a number cell) what is wrong with the cell."""
    why = obj.getStatusString()
    prefix = f"{obj.Label}: "
    why = why[len(prefix):] if why.startswith(prefix) else why
    binding = _BINDING_ERROR.search(why)
    if binding is not None:
        try:
            _check_binding(obj, binding.group(1),
                           dict(obj.ExpressionEngine).get(binding.group(1), ""))
        except ValueError as exc:
            return f"{exc} ({binding.group(1)})"
    return " ".join(why.split())


class _CellErrorReport:
    """Document observer: after a recompute, the links and pins that a Design cell put in
    error get one line per cell in the report view, naming the cell and what it must hold
    (_error_text).  FreeCAD's own message names only the property binding ("Failed to
    convert to Quantity in property binding 'Mechanism#Pin2.HubRadius'"), and the feature's
    execute, which says it for a number out of range, does not run then."""

    def slotRecomputedDocument(self, doc):  # noqa: N802 - FreeCAD's name
        broken = {}
        for obj in doc.Objects:
            if proxy_type(obj) not in (LINK_TYPE, PIN_TYPE) or "Invalid" not in obj.State \
                    or not _BINDING_ERROR.search(obj.getStatusString()):
                continue
            broken.setdefault(_error_text(obj), []).append(obj.Label)
        for text, labels in broken.items():
            report_error(f"{doc.Label}: {text}, so {', '.join(labels)} "
                         f"{'is' if len(labels) == 1 else 'are'} in error")


def report_error(text):
    """One line in the report view (FreeCAD's console: nothing shows headless)."""
    App.Console.PrintError(text + "\n")


_CELL_ERROR_REPORT = []


def _report_cell_errors():
    """Register _CellErrorReport once."""
    if not _CELL_ERROR_REPORT:
        _CELL_ERROR_REPORT.append(_CellErrorReport())
        App.addDocumentObserver(_CELL_ERROR_REPORT[0])


def invalid_objects(objects):
    """(label, reason) of the objects that are in error: invalid (the reason is FreeCAD's
    status text, without the label, or what is wrong with the Design cell a property is
    bound to), not recomputed (still touched after a recompute: what they depend on failed)
    or, for a part, without a shape."""
    out = []
    for obj in objects:
        state = obj.State
        if "Invalid" in state or not obj.isValid():
            out.append((obj.Label, _error_text(obj)))
        elif "Touched" in state:
            out.append((obj.Label, "not recomputed (it depends on something in error)"))
        elif hasattr(obj, "Shape") and obj.Shape.isNull():
            out.append((obj.Label, "has no shape"))
    return out


def _design_aliases(n):
    return ([f"{key}_{i}" for i in range(n) for _, key, _ in _COLUMNS]
            + ["joint_length", "scale", "joint_style"]
            + [name for name, _, _ in PHYSICAL_DEFAULTS + BED_DEFAULTS])


def _sheet_errors(sheet, n):
    """(alias, error text) of the Design cells that are in error or refer to themselves
    (FreeCAD keeps their old value then)."""
    address = {sheet.getCellFromAlias(a): a for a in _design_aliases(n)
               if sheet.getCellFromAlias(a)}
    out = []
    refers = {}
    for cell, alias in address.items():
        value = sheet.get(alias)
        if isinstance(value, str) and value.startswith("ERR:"):
            out.append((alias, " ".join(value[4:].split())))
        content = sheet.getContents(cell)
        if content.startswith("="):
            names = re.findall(r"[A-Za-z_]\w*", content)
            refers[alias] = {address.get(name, name) for name in names
                             if name in address or name in address.values()}
    for alias in refers:
        seen, todo = set(), list(refers[alias])
        while todo:
            name = todo.pop()
            if name not in seen:
                seen.add(name)
                todo += refers.get(name, ())
        if alias in seen:
            out.append((alias, "circular reference (it depends on itself)"))
    return out


def current_mechanism(doc, motion=None):
    """(motion, links, sheet) of a mechanism (see mechanism_parts) that is complete and up to
    date after a recompute; else ValueError naming what is wrong: a deleted link, pin or
    Design sheet, a Design cell in error, a part in error or not recomputed.  Everything
    that exports, checks or saves a mechanism asks this first, so that it never works on
    stale or partial parts."""
    motion, links, sheet = mechanism_parts(doc, motion)
    doc.recompute()
    problems = []
    if sheet is None:
        problems.append("its Design spreadsheet was deleted")
    missing = [name for name in list(motion.LinkNames) + list(motion.PinNames)
               if doc.getObject(name) is None]
    if missing:
        problems.append(f"{', '.join(missing)} {'was' if len(missing) == 1 else 'were'} "
                        "deleted")
    if sheet is not None and ("Invalid" in sheet.State or "Touched" in sheet.State):
        cells = _sheet_errors(sheet, len(motion.LinkNames))
        problems += ([f"Design cell {alias}: {text}" for alias, text in cells] if cells
                     else [f"{sheet.Label}: {sheet.getStatusString()}"])
    parts = [motion] + links + MotionDriver.pins(motion)
    bad = invalid_objects(parts)
    problems += [f"{label}: {why}" for label, why in bad]
    failed = {label for label, _ in bad}
    for part in parts[1:]:
        if part.Label not in failed:
            try:
                check_bound_cells(part)
            except ValueError as exc:
                problems.append(f"{part.Label}: {exc}")
    if problems:
        raise ValueError(f"the mechanism {motion.Label} is incomplete or out of date: "
                         + "; ".join(problems) + ". Fix it (or undo) and recompute.")
    return motion, links, sheet
