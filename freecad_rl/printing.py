# SPDX-License-Identifier: GPL-3.0-or-later
"""Print preparation of a mechanism document's printed parts (links and pins): orientation
on the bed with a flat base, support area, bed fit, plate layout, hardware and parts list.

The geometry on meshes is kinematics.print_layout; here the OCC side: the part's solid is
turned so, the flat is cut, its area and the stability are checked on the exact solid, and
the part is stood on z = 0, turned about z to fit the bed, its footprint centred on x = y = 0.
"""

import math

import numpy as np

import FreeCAD as App
import MeshPart
import Part
from scipy.spatial import ConvexHull

from kinematics.bodies import LinkLayout, SCREWS
from kinematics.print_layout import (MIN_BASE_AREA, STABILITY_MARGIN, bed_fit,
                                     choose_orientations, pack_plates)

from .clearance_doc import printed_parts
from .mechanism_document import BED_DEFAULTS, PIN_TYPE, joint_pins, mechanism_parts
from .proxies import proxy_type
from .workflow import _quantity

__all__ = ["PrintPart", "PrintJob", "prepare_print", "bed_size", "hardware_list",
           "PLA_DENSITY"]

#: Mesh accuracy (mm) of the orientation search (the exported STL is finer).
ORIENTATION_DEFLECTION = 0.1
#: How close (mm) to the mesh's lowest point a flat face counts as the base (the mesh's
#: vertices are exact to about 1e-6 mm); the part is then moved so that it is at z = 0.
BASE_TOLERANCE = 1e-4
#: Density of PLA (g/cm^3), for the filament estimate of a solid part.
PLA_DENSITY = 1.24


def bed_size(doc):
    """(bed_x, bed_y, bed_z) in mm from the Design cells (the defaults where a document has
    none of them)."""
    _, _, sheet = mechanism_parts(doc)
    out = []
    for name, default, _ in BED_DEFAULTS:
        value = default
        if sheet is not None and sheet.getCellFromAlias(name):
            value = _quantity(sheet.get(name), name)
            if value <= 0:
                raise ValueError(f"Design cell {name} must be positive (got {value:g} mm)")
        out.append(value)
    return tuple(out)


def _matrix(rotation, offset=(0.0, 0.0, 0.0)):
    r = np.asarray(rotation, dtype=float)
    return App.Matrix(r[0, 0], r[0, 1], r[0, 2], offset[0], r[1, 0], r[1, 1], r[1, 2], offset[1],
                      r[2, 0], r[2, 1], r[2, 2], offset[2], 0, 0, 0, 1)


def _mesh_arrays(shape, deflection):
    mesh = MeshPart.meshFromShape(Shape=shape, LinearDeflection=deflection,
                                  AngularDeflection=0.3, Relative=False)
    points, facets = mesh.Topology
    return np.array([[p.x, p.y, p.z] for p in points]), np.array(facets, dtype=int)


def _center_of_mass(shape):
    solids = shape.Solids
    total = sum(s.Volume for s in solids)
    c = sum((s.CenterOfMass * s.Volume for s in solids[1:]), solids[0].CenterOfMass
            * solids[0].Volume)
    return np.array([c.x, c.y, c.z]) / total


def _bore_axes(obj):
    layout = LinkLayout(obj.Proxy.dimensions(obj))
    if proxy_type(obj) == PIN_TYPE:
        return [layout.pin.axis()[1]]
    return [end - start for start, end, _ in layout.bores]


def _base_faces(shape):
    """The horizontal plane faces of the shape within BASE_TOLERANCE of z = 0."""
    return [f for f in shape.Faces if f.Surface.TypeId == "Part::GeomPlane"
            and abs(f.Surface.Axis.z) > 1 - 1e-9 and abs(f.CenterOfMass.z) < BASE_TOLERANCE]


def _base_check(shape, com):
    """(area of the faces at z = 0 in mm^2, how far the centre of mass is inside their
    convex hull in mm)."""
    faces = _base_faces(shape)
    if not faces:
        return 0.0, -math.inf
    points = np.array([[v.x, v.y] for f in faces for e in f.Edges
                       for v in e.discretize(Deflection=0.05)])
    hull = ConvexHull(points)
    inside = -float((hull.equations[:, :2] @ com[:2] + hull.equations[:, 2]).max())
    return sum(f.Area for f in faces), inside


class PrintPart:
    """A printed part ready for the bed: label, source (the document object), shape (a copy
    in print orientation: on z = 0, turned about z to fit the bed, footprint centred on
    x = y = 0), orientation (kinematics.print_layout.Orientation), base_area (mm^2, exact),
    size (x, y, z mm), volume (mm^3), fits (the bed), vertical_bores, support_area (mm^2)."""

    def __init__(self, source, shape, orientation, base_area, fits):
        self.label = source.Label
        self.source = source
        self.shape = shape
        self.orientation = orientation
        self.base_area = float(base_area)
        box = shape.BoundBox
        self.size = (box.XLength, box.YLength, box.ZLength)
        self.volume = float(shape.Volume)
        self.fits = bool(fits)
        self.vertical_bores = orientation.vertical_bores
        self.support_area = orientation.support_area

    @property
    def mass(self):
        """Grams of PLA for the part printed solid (an upper bound of the filament)."""
        return self.volume * 1e-3 * PLA_DENSITY

    def text(self):
        x, y, z = self.size
        return (f"{self.label}: {x:.0f} x {y:.0f} x {z:.0f} mm, base {self.base_area:.0f} "
                f"mm^2, {self.vertical_bores} vertical bore(s), support "
                f"{self.support_area:.0f} mm^2, {self.mass:.1f} g PLA"
                + ("" if self.fits else ", DOES NOT FIT THE BED"))


def prepare_part(obj, bed):
    """PrintPart of one printed link or pin (see PrintPart); ValueError when it has no
    stable orientation on a flat base of MIN_BASE_AREA."""
    if not obj.isValid() or obj.Shape.isNull():
        raise ValueError(f"{obj.Label} is not valid (see the report view)")
    local = obj.Shape.copy()
    local.Placement = App.Placement()      # the part in its link's DH frame
    # on a copy: a triangulation left on `local` would be reused, mixed with finer ones
    vertices, triangles = _mesh_arrays(local.copy(), ORIENTATION_DEFLECTION)
    com = _center_of_mass(local)
    for orientation in choose_orientations(vertices, triangles, com, _bore_axes(obj)):
        rotation = orientation.rotation()
        # the mesh's vertices lie on the surface: its lowest is the solid's to within the
        # mesh accuracy, which every flat depth but 0 exceeds (OCC's BoundBox is looser)
        level = float((vertices @ rotation.T)[:, 2].min()) + orientation.flat_depth
        turn = App.Rotation(_matrix(rotation))
        shape = local.copy()
        if orientation.flat_depth > 0:
            # the flat is cut in the part's own frame (OCC meshes a boolean of the turned
            # solid badly): keep what lies above `level` once turned
            box = local.BoundBox
            size = 2 * box.DiagonalLength + 10
            keep = Part.makeBox(size, size, size, App.Vector(-size / 2, -size / 2, level))
            centre = turn.multVec(box.Center)
            keep.translate(App.Vector(centre.x, centre.y, 0))
            keep.rotate(App.Vector(0, 0, 0), turn.Axis, -math.degrees(turn.Angle))
            solids = shape.common(keep).Solids
            if len(solids) != 1:
                continue
            shape = solids[0]
        shape.rotate(App.Vector(0, 0, 0), turn.Axis, math.degrees(turn.Angle))  # rigid
        shape.translate(App.Vector(0, 0, -level))
        base = _base_faces(shape)
        if base:
            shape.translate(App.Vector(0, 0, -min(f.CenterOfMass.z for f in base)))
        area, inside = _base_check(shape, _center_of_mass(shape))
        if area >= MIN_BASE_AREA and inside >= STABILITY_MARGIN:
            break
    else:
        raise ValueError(f"{obj.Label}: no orientation stands stably on a flat base of "
                         f"{MIN_BASE_AREA:g} mm^2")
    # mesh vertices are within the mesh accuracy of the surface: fit with that much less
    footprint = (vertices @ rotation.T)[:, :2]
    slack = 2 * ORIENTATION_DEFLECTION
    fits, angle, _ = bed_fit(footprint, bed[0] - slack, bed[1] - slack)
    if fits:
        shape.rotate(App.Vector(0, 0, 0), App.Vector(0, 0, 1), -math.degrees(angle))
    fits = fits and shape.BoundBox.ZLength <= bed[2] + 1e-9
    box = shape.BoundBox
    shape.translate(App.Vector(-box.Center.x, -box.Center.y, 0))
    return PrintPart(obj, shape, orientation, area, fits)


def hardware_list(doc):
    """What to buy for screw joints: a list of (description, count); empty for pins."""
    counts = {}
    for pin in joint_pins(doc):
        style = pin.JointStyle
        if style not in SCREWS:
            continue
        length = LinkLayout(pin.Proxy.dimensions(pin)).pin.length
        for text in (f"socket head cap screw ISO 4762 {style} x {length:g} mm",
                     f"hexagon nut ISO 4032 {style}"):
            counts[text] = counts.get(text, 0) + 1
    return sorted(counts.items())


class PrintJob:
    """Everything printed for a mechanism: parts (PrintPart, links then pins), bed (mm),
    plates (lists of (part index, x, y, turned) from print_layout.pack_plates, parts that
    fit the bed only), hardware (hardware_list) and warnings (text, one per problem)."""

    def __init__(self, parts, bed, hardware):
        self.parts = parts
        self.bed = bed
        self.hardware = hardware
        self.warnings = []
        for p in parts:
            if not p.fits:
                x, y, z = p.size
                self.warnings.append(
                    f"{p.label} ({x:.0f} x {y:.0f} x {z:.0f} mm) does not fit the "
                    f"{bed[0]:g} x {bed[1]:g} x {bed[2]:g} mm bed in any orientation about z")
        fitting = [k for k, p in enumerate(parts) if p.fits]
        layout = pack_plates([parts[k].size[:2] for k in fitting], bed[0], bed[1])
        self.plates = [[(fitting[k], x, y, turned) for k, x, y, turned in plate]
                       for plate in layout]

    def plate_of(self, index):
        """Number (from 1) of the plate a part is on, or None."""
        for number, plate in enumerate(self.plates, start=1):
            if any(k == index for k, _, _, _ in plate):
                return number
        return None


def prepare_print(doc, progress=None):
    """PrintJob of the document's printed parts.  progress(fraction, text) is called per
    part (return False to stop: RuntimeError "cancelled")."""
    mechanism_parts(doc)
    doc.recompute()
    bed = bed_size(doc)
    objects = printed_parts(doc)
    parts = []
    for k, obj in enumerate(objects):
        if progress is not None and progress(k / max(len(objects), 1),
                                             f"orienting {obj.Label}") is False:
            raise RuntimeError("cancelled")
        parts.append(prepare_part(obj, bed))
    return PrintJob(parts, bed, hardware_list(doc))
