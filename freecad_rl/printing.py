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
import Mesh
import MeshPart
import Part
from scipy.spatial import ConvexHull

from kinematics.bodies import LAP_SCREW, MEMBRANE, PRINT_SLOPE, SCREWS, LinkLayout
from kinematics.mesh_refine import refine_to_surface
from kinematics.print_layout import (MIN_BASE_AREA, STABILITY_MARGIN, Orientation, bed_fit,
                                     choose_orientations, pack_plates, rotation_down,
                                     smallest_footprint, support_area, support_volume)

from .clearance_doc import physical_parts as _physical_parts, printed_parts
from .link_geometry import half_solids, teardrop_roofs
from .mechanism_document import (BED_DEFAULTS, PIN_TYPE, current_mechanism, joint_pins,
                                 mechanism_parts)
from .proxies import proxy_type
from .workflow import _quantity
from .writing import freecad_error_text

__all__ = ["PrintPart", "PrintJob", "prepare_print", "print_frame", "bed_size",
           "hardware_list", "joint_axis", "explode_pins", "assembly_instructions", "insertion_angles", "pin_layout",
           "print_mesh", "PLA_DENSITY", "STL_LINEAR_DEFLECTION"]

#: Largest distance (mm) of the STL triangles from the exact surface (print_mesh refines OCC's
#: mesh to within twice this), and their largest turn (radians) round a curved face.
STL_LINEAR_DEFLECTION = 0.01
STL_ANGULAR_DEFLECTION = 0.1
#: Mesh accuracy (mm) of the orientation search (the exported STL is finer).
ORIENTATION_DEFLECTION = 0.1
#: How close (mm) to the mesh's lowest point a flat face counts as the base (the mesh's
#: vertices are exact to about 1e-6 mm); the part is then moved so that it is at z = 0.
BASE_TOLERANCE = 1e-4
#: Density of PLA (g/cm^3), for the filament estimate of a solid part.
PLA_DENSITY = 1.24


def bed_size(doc, motion=None):
    """(bed_x, bed_y, bed_z) in mm from the Design cells (the defaults where a document has
    none of them)."""
    _, _, sheet = mechanism_parts(doc, motion)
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
    return _topology(MeshPart.meshFromShape(Shape=shape, LinearDeflection=deflection,
                                            AngularDeflection=0.3, Relative=False))


def _topology(mesh):
    """(vertices (V, 3) mm, facets (F, 3) vertex indices) of a Mesh.Mesh."""
    points, facets = mesh.Topology
    return np.array([[p.x, p.y, p.z] for p in points]), np.array(facets, dtype=int)


def _center_of_mass(shape):
    solids = shape.Solids
    total = sum(s.Volume for s in solids)
    c = sum((s.CenterOfMass * s.Volume for s in solids[1:]), solids[0].CenterOfMass
            * solids[0].Volume)
    return np.array([c.x, c.y, c.z]) / total


def pin_layout(pin):
    """The kinematics.bodies.PinLayout of a pin feature (in its carrier link's frame)."""
    return LinkLayout(pin.Proxy.dimensions(pin)).pin


def _bore_axes(obj):
    if proxy_type(obj) == PIN_TYPE:
        return [pin_layout(obj).axis()[1]]
    return [end - start for start, end, _ in LinkLayout(obj.Proxy.dimensions(obj)).bores]


def _holes(obj):
    """(start, end, radius) of a link's bores, pockets (the circle round a hex trap) and
    channels."""
    if proxy_type(obj) == PIN_TYPE:
        return []
    layout = LinkLayout(obj.Proxy.dimensions(obj))
    return (list(layout.bores) + [channel[:3] for channel in layout.channels if channel]
            + [(floor, outer, size if kind == "round" else size / math.sqrt(3))
               for floor, outer, kind, size in layout.pockets])


def _with_roofs(obj, shape, rotation):
    """A one-piece link's local solid with the teardrop roofs of its print orientation
    (rotation: the part's frame to the bed's), or the solid unchanged when they would split
    it."""
    up = np.asarray(rotation, dtype=float).T @ np.array([0.0, 0.0, 1.0])
    prisms = teardrop_roofs(obj.Proxy.dimensions(obj), up)
    if not prisms:
        return shape
    cut = shape.cut(prisms[0].fuse(prisms[1:]) if len(prisms) > 1 else prisms[0])
    solids = cut.Solids
    if len(solids) != 1 or not solids[0].isValid():
        App.Console.PrintWarning(f"Rational Linkages: {obj.Label}: the teardrop roofs of its "
                                 "holes would split it; printed with round holes\n")
        return shape
    cleaned = solids[0].removeSplitter()
    return cleaned if cleaned.isValid() else solids[0]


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


#: Why a part is printed the way it is (PrintPart.reason).
REASON_HALF = ("lies on its flat, hub and arm horizontal: bores and pockets get teardrop "
               "roofs, the arm a keel, every surface slopes at least {slope:g} deg or faces "
               "up (printed in two halves joined by a screwed lap: no orientation of the "
               "whole link prints without support)")
REASON_PIN = ("lies on its flat with the slot vertical: no support, the layers run along "
              "the pin and the prongs bend in their plane")
REASON_ONE_PIECE = ("one piece ({why}): the stable orientation with the least support of "
                    "{count} tried")


class PrintPart:
    """A printed part ready for the bed: label, source (the document object), half (None,
    or "a" / "b": the half of a split link that holds joint i / joint i+1), shape (a copy
    in print orientation: on z = 0, turned about z to fit the bed, footprint centred on
    x = y = 0), kind ("link" or "pin"), mesh (its STL mesh, print_mesh), orientation
    (kinematics.print_layout.Orientation), reason (text: why it is printed so), base_area
    (mm^2, exact), size (x, y, z mm, of the mesh: OCC's BoundBox is loose), volume (mm^3),
    fits (the bed), vertical_bores, support_area (mm^2, our mesh estimate), snap (the
    kinematics.snap_fit.SnapFit of a printed pin, else None) and slice (the
    kinematics.slicer.SliceResult once export sliced it, else None)."""

    def __init__(self, source, shape, mesh, orientation, base_area, fits, reason, half=None):
        self.label = source.Label + (half or "")
        self.source = source
        self.half = half
        self.kind = "pin" if proxy_type(source) == PIN_TYPE else "link"
        self.shape = shape
        self.mesh = mesh
        self.orientation = orientation
        self.reason = reason
        self.base_area = float(base_area)
        box = mesh.BoundBox
        self.size = (box.XLength, box.YLength, box.ZLength)
        self.volume = float(shape.Volume)
        self.fits = bool(fits)
        self.vertical_bores = orientation.vertical_bores
        self.support_area = orientation.support_area
        self.snap = pin_layout(source).snap if self.kind == "pin" else None
        self.slice = None

    @property
    def mass(self):
        """Grams of PLA for the part printed solid (an upper bound of the filament)."""
        return self.volume * 1e-3 * PLA_DENSITY

    def text(self):
        x, y, z = self.size
        if self.slice is not None:
            estimate = f"PrusaSlicer: {self.slice.text()}"
        else:
            estimate = (f"our estimate: support {self.support_area:.0f} mm^2, "
                        f"{self.mass:.1f} g PLA solid")
        snap = f", {self.snap.text()}" if self.snap is not None else ""
        return (f"{self.label}: {x:.0f} x {y:.0f} x {z:.0f} mm, base {self.base_area:.0f} "
                f"mm^2, {estimate}{snap}" + ("" if self.fits else ", DOES NOT FIT THE BED"))


def print_mesh(shape, label):
    """The STL mesh of a shape: OCC's mesh (STL_LINEAR_DEFLECTION, STL_ANGULAR_DEFLECTION)
    refined where it strays further than 2 STL_LINEAR_DEFLECTION from the exact surface
    (kinematics.mesh_refine: OCC can join vertices far apart round a narrow curved strip).
    ValueError naming `label` if it is not a closed manifold."""
    mesh = MeshPart.meshFromShape(Shape=shape, LinearDeflection=STL_LINEAR_DEFLECTION,
                                  AngularDeflection=STL_ANGULAR_DEFLECTION, Relative=False,
                                  Segments=True)
    points, facets = _topology(mesh)
    labels = np.full(len(facets), -1, dtype=int)
    for k in range(mesh.countSegments()):
        labels[list(mesh.getSegment(k))] = k      # segment k: the facets of shape.Faces[k]
    if (labels < 0).any() or mesh.countSegments() != len(shape.Faces):
        raise ValueError(f"{label}: the mesh's facets do not map onto the solid's faces")
    vertices, triangles, _ = refine_to_surface(points, facets, labels, _SurfaceProjection(shape),
                                               2 * STL_LINEAR_DEFLECTION)
    if len(triangles) > len(facets):
        mesh = Mesh.Mesh([[App.Vector(*vertices[i]) for i in t] for t in triangles])
    if not mesh.isSolid() or mesh.hasNonManifolds() or mesh.hasSelfIntersections():
        raise ValueError(f"{label}: the STL mesh is not a closed manifold")
    return mesh


class _SurfaceProjection:
    """project(point, patches) for kinematics.mesh_refine on a solid's faces: onto the face
    (one patch) or onto the edges two faces share (two patches); None on a plane, a line or
    where faces meet only at a vertex."""

    def __init__(self, shape):
        self.faces = shape.Faces
        self.shared = {}

    def __call__(self, point, patches):
        vector = App.Vector(*map(float, point))
        if len(patches) == 1:
            surface = self.faces[patches[0]].Surface
            if isinstance(surface, Part.Plane):
                return None
            u, v = surface.parameter(vector)
            return _array(surface.value(u, v))
        if len(patches) != 2:
            return None
        best = None
        for curve in self._shared_curves(*patches):
            near = _array(curve.value(curve.parameter(vector)))
            if best is None or np.linalg.norm(near - point) < np.linalg.norm(best - point):
                best = near
        return best

    def _shared_curves(self, i, j):
        if (i, j) not in self.shared:
            edges = [e for e in self.faces[i].Edges
                     if any(e.isSame(g) for g in self.faces[j].Edges)]
            self.shared[i, j] = [e.Curve for e in edges if not isinstance(e.Curve, Part.Line)]
        return self.shared[i, j]


def _array(vector):
    return np.array([vector.x, vector.y, vector.z])


def _stand(local, rotation, level):
    """A copy of `local` turned by `rotation` (3 x 3, the part's frame to the bed's) and
    moved down by `level`, then onto its base faces at z = 0 if it has some."""
    turn = App.Rotation(_matrix(rotation))
    shape = local.copy()
    shape.rotate(App.Vector(0, 0, 0), turn.Axis, math.degrees(turn.Angle))  # rigid
    shape.translate(App.Vector(0, 0, -level))
    base = _base_faces(shape)
    if base:
        shape.translate(App.Vector(0, 0, -min(f.CenterOfMass.z for f in base)))
    return shape


def _searched(obj, local, why):
    """(shape on the bed, Orientation, base area, reason) of a one-piece link or a pin:
    the first of its candidate orientations that stands stably on the exact solid."""
    # on a copy: a triangulation left on `local` would be reused, mixed with finer ones
    vertices, triangles = _mesh_arrays(local.copy(), ORIENTATION_DEFLECTION)
    com = _center_of_mass(local)
    if proxy_type(obj) == PIN_TYPE:
        candidates = choose_orientations(vertices, triangles, com,
                                         directions=[pin_layout(obj).print_down()])
    else:
        candidates = choose_orientations(vertices, triangles, com, _bore_axes(obj),
                                         holes=_holes(obj))
    for orientation in candidates:
        rotation = orientation.rotation()
        # the mesh's vertices lie on the surface: its lowest is the solid's to within the
        # mesh accuracy, which every flat depth but 0 exceeds (OCC's BoundBox is looser)
        level = float((vertices @ rotation.T)[:, 2].min()) + orientation.flat_depth
        part = local if proxy_type(obj) == PIN_TYPE else _with_roofs(obj, local.copy(),
                                                                     rotation)
        if orientation.flat_depth > 0:
            # the flat is cut in the part's own frame (OCC meshes a boolean of the turned
            # solid badly): keep what lies above `level` once turned
            turn = App.Rotation(_matrix(rotation))
            box = part.BoundBox
            size = 2 * box.DiagonalLength + 10
            keep = Part.makeBox(size, size, size, App.Vector(-size / 2, -size / 2, level))
            centre = turn.multVec(box.Center)
            keep.translate(App.Vector(centre.x, centre.y, 0))
            keep.rotate(App.Vector(0, 0, 0), turn.Axis, -math.degrees(turn.Angle))
            solids = part.common(keep).Solids
            if len(solids) != 1:
                continue
            part = solids[0]
        shape = _stand(part, rotation, level)
        area, inside = _base_check(shape, _center_of_mass(shape))
        if area >= MIN_BASE_AREA and inside >= STABILITY_MARGIN:
            reason = (REASON_PIN if proxy_type(obj) == PIN_TYPE
                      else REASON_ONE_PIECE.format(why=why, count=len(candidates)))
            return shape, orientation, area, reason
    raise ValueError(f"{obj.Label}: no orientation stands stably on a flat base of "
                     f"{MIN_BASE_AREA:g} mm^2")


def _halves(obj):
    """[(half letter, shape on the bed, Orientation, base area)] of a split link: each half
    lies on its own flat (kinematics.bodies.SplitLayout), no search needed."""
    dim = obj.Proxy.dimensions(obj)
    layout = LinkLayout(dim)
    out = []
    for letter, solid, half in zip("ab", half_solids(dim), layout.split.halves):
        rotation = rotation_down(half.down())
        level = float(rotation[2] @ half.bed_point())
        shape = _stand(solid, rotation, level)
        area, inside = _base_check(shape, _center_of_mass(shape))
        if area < MIN_BASE_AREA or inside < STABILITY_MARGIN:
            raise ValueError(f"{obj.Label}{letter}: its flat ({area:.0f} mm^2, centre of "
                             f"mass {inside:.1f} mm inside) does not hold it stably")
        vertices, triangles = _mesh_arrays(shape.copy(), ORIENTATION_DEFLECTION)
        down = np.array([0.0, 0.0, -1.0])
        orientation = Orientation(half.down(), 0.0, area, inside,
                                  support_area(vertices, triangles, down), 0,
                                  support_volume=support_volume(vertices, triangles, down))
        out.append((letter, shape, orientation, area))
    return out


def _finish(obj, shape, orientation, area, bed, reason, half=None):
    """The PrintPart of a part standing on the bed: meshed, turned about z to fit the bed
    in the least room, its footprint centred on x = y = 0."""
    label = obj.Label + (half or "")
    mesh = print_mesh(shape, label)
    # the mesh's vertices lie on the surface, its edges within STL_LINEAR_DEFLECTION of it
    slack = 2 * STL_LINEAR_DEFLECTION
    footprint = np.array([[p.x, p.y] for p in mesh.Topology[0]])
    fits, angle, _ = bed_fit(footprint, bed[0] - slack, bed[1] - slack)
    smallest = smallest_footprint(footprint, bed[0] - slack, bed[1] - slack) if fits else None
    if smallest is not None:
        angle = smallest[0]       # the turn that takes least room on a plate
    if fits and angle:
        shape.rotate(App.Vector(0, 0, 0), App.Vector(0, 0, 1), -math.degrees(angle))
        mesh.rotate(0.0, 0.0, -angle)
    box = mesh.BoundBox
    fits = fits and box.ZLength <= bed[2] - slack
    centre = App.Vector(-(box.XMin + box.XMax) / 2, -(box.YMin + box.YMax) / 2, 0)
    shape.translate(centre)
    mesh.translate(centre.x, centre.y, 0.0)
    return PrintPart(obj, shape, mesh, orientation, area, fits, reason, half)


def print_frame(part):
    """App.Placement from the part's own frame (its link's DH frame) to its print
    orientation (part.shape, part.mesh): every step of the preparation moves the shape
    rigidly, so the shape's Placement holds them all."""
    return App.Placement(part.shape.Placement)


def prepare_part(obj, bed):
    """The PrintParts of one printed link or pin (see PrintPart): two for a link printed in
    halves, else one; ValueError when a part has no stable orientation on a flat base of
    MIN_BASE_AREA."""
    if not obj.isValid() or obj.Shape.isNull():
        raise ValueError(f"{obj.Label} is not valid (see the report view)")
    if proxy_type(obj) != PIN_TYPE:
        layout = LinkLayout(obj.Proxy.dimensions(obj))
        if layout.split is not None:
            reason = REASON_HALF.format(slope=PRINT_SLOPE)
            return [_finish(obj, shape, orientation, area, bed, reason, letter)
                    for letter, shape, orientation, area in _halves(obj)]
        why = layout.split_reason
    else:
        why = None
    local = obj.Shape.copy()
    local.Placement = App.Placement()      # the part in its link's DH frame
    shape, orientation, area, reason = _searched(obj, local, why)
    return [_finish(obj, shape, orientation, area, bed, reason)]


def hardware_list(doc, motion=None):
    """What to buy: a list of (description, count): the screws and nuts of screw joints
    and the lap screws that join the halves of split links (kinematics.bodies.LAP_SCREW,
    two per link)."""
    counts = {}

    def add(text, count=1):
        counts[text] = counts.get(text, 0) + count

    for pin in joint_pins(doc, motion):
        style = pin.JointStyle
        if style not in SCREWS:
            continue
        length = pin_layout(pin).length
        add(f"socket head cap screw ISO 4762 {style} x {length:g} mm")
        add(f"hexagon nut ISO 4032 {style}")
    _, links, _ = mechanism_parts(doc, motion)
    for link in links:
        split = LinkLayout(link.Proxy.dimensions(link)).split
        if split is None:
            continue
        for screw in split.lap.screws:
            add(f"socket head cap screw ISO 4762 {LAP_SCREW['name']} x {screw.length:g} mm")
            add(f"hexagon nut ISO 4032 {LAP_SCREW['name']}")
    return sorted(counts.items())


class PrintJob:
    """Everything printed for a mechanism: motion (its Motion driver), parts (PrintPart,
    links then pins), bed (mm), plates (lists of (part index, x, y, turned) from
    print_layout.pack_plates, parts that fit the bed only), hardware (hardware_list),
    plate_files (names, once export_plates wrote them), plate_slices (PrusaSlicer's
    results per plate, once export.slice_parts ran) and warnings (text, one per
    problem)."""

    def __init__(self, motion, parts, bed, hardware):
        self.motion = motion
        self.parts = parts
        self.bed = bed
        self.hardware = hardware
        self.plate_files = []       # written by export.export_plates
        self.plate_slices = []      # export.slice_parts: a SliceResult per plate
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


def prepare_print(doc, progress=None, motion=None):
    """PrintJob of the printed parts of the document's mechanism (of `motion` if given); its
    warnings (parts that do not fit the bed) also go to the report view.  progress(fraction,
    text) is called per part (return False to stop: RuntimeError "cancelled").  ValueError
    for a mechanism that is incomplete or out of date (current_mechanism)."""
    motion, _, _ = current_mechanism(doc, motion)
    bed = bed_size(doc, motion)
    objects = printed_parts(doc, motion)
    parts = []
    for k, obj in enumerate(objects):
        if progress is not None and progress(k / max(len(objects), 1),
                                             f"orienting {obj.Label}") is False:
            raise RuntimeError("cancelled")
        try:
            parts.extend(prepare_part(obj, bed))
        except Part.OCCError as exc:
            raise ValueError(f"{obj.Label}: OCC failed to orient it for printing "
                             f"({freecad_error_text(exc)})") from None
    job = PrintJob(motion, parts, bed, hardware_list(doc, motion))
    for text in job.warnings:
        App.Console.PrintWarning(f"Rational Linkages: {text}\n")
    return job


def joint_axis(pin):
    """(point, unit direction from the tip to the head) of a pin feature's joint axis in the
    base frame, as it is placed now."""
    point, direction = pin_layout(pin).axis()   # head -> tip
    placement = pin.Placement
    p = placement.multVec(App.Vector(*point))
    d = placement.Rotation.multVec(App.Vector(*(-direction)))
    return p, d


def explode_pins(doc, gap=10.0, motion=None):
    """Pull every pin out of its joint along the axis, head first, by its own length plus
    `gap` mm (an exploded view: the placements are set without a recompute; the next
    recompute of the Motion driver puts the pins back).  Returns the moved pins."""
    pins = joint_pins(doc, motion)
    for pin in pins:
        _, direction = joint_axis(pin)
        shift = pin_layout(pin).overall_length() + gap
        placement = App.Placement(pin.Placement)
        placement.move(direction * shift)
        pin.Placement = placement
    return pins


def assembly_instructions(doc, motion=None):
    """Assembly order as text lines: the joints along the chain, the loop closed last, each
    with a driving angle at which its pin goes in straight (insertion_angles)."""
    motion, links, _ = current_mechanism(doc, motion)
    pins = joint_pins(doc, motion)
    n = len(links)
    style = pins[0].JointStyle if pins else "pin"
    lines = [f"Assembly of {doc.Label} ({n} links, {n} joints)", ""]
    if style == "pin":
        lines.append("Print the links and pins (parts.txt).  Each joint j is the hub of "
                     "Link(j-1) with the small pocket against the hub of Link(j) with the "
                     "wide pocket; Pin j goes in tip first from the wide pocket, until "
                     "its split tip snaps into the small pocket.")
    else:
        length = pin_layout(pins[0]).length if pins else 0
        lines.append(f"Print the links; get {n} {style} socket head cap screws (lengths in "
                     f"parts.txt, e.g. {length:g} mm) and {n} {style} hex nuts.  Each joint j "
                     f"is the hub of Link(j-1) with the hexagonal nut trap against the hub of "
                     f"Link(j) with the counterbore; press the nut into the trap, push the "
                     f"screw in from the counterbore, tighten until the joint turns freely "
                     f"without axial play.")
    split = [link for link in links if LinkLayout(link.Proxy.dimensions(link)).split]
    if split:
        name = LAP_SCREW["name"]
        lines += ["", f"First join the halves of each link ({', '.join(l.Label for l in split)}"
                  f"): run a {LAP_SCREW['hole']:g} mm drill (or the screw) through the {MEMBRANE:g} "
                  f"mm membranes of the two lap holes, slide an {name} nut into each slot "
                  f"across the arm of the b half, lay the laps together and drive two {name} "
                  f"screws from the slots of the a half."]
    lines.append("")
    clear = insertion_angles(doc, motion=motion)
    order = list(range(1, n)) + [0]
    for k, j in enumerate(order, start=1):
        first, second = links[(j - 1) % n].Label, links[j].Label
        holder = pins[j].Label if pins else f"joint {j}"
        text = (f"{k}. Joint {j}: {first} + {second}, "
                + (f"push {holder} in from {second}'s side" if style == "pin"
                   else f"screw through {second} into the nut in {first}"))
        ways = clear.get(j, [])
        text += (" (it goes in straight with the loop at home, 0 deg)." if 0.0 in ways else
                 f" (it goes in straight with joint 0 at {ways[0]:g} deg)." if ways else
                 " (no straight way in was found: tilt it in).")
        if j == 0:
            text += (f" Close the loop last: turn the chain until the hubs of {first} and "
                     f"{second} line up (as in the renders), then put in the last "
                     + ("pin." if style == "pin" else "screw."))
        lines.append(text)
    lines.append("")
    lines.append(f"Then turn joint 0 (between {links[n - 1].Label} and {links[0].Label}): the "
                 "whole loop moves with one degree of freedom.")
    return lines


#: Driving angles (degrees) at which insertion_angles tries each pin's way in.
INSERTION_ANGLES = tuple(range(0, 360, 30))


def insertion_angles(doc, angles=INSERTION_ANGLES, motion=None):
    """For every joint j, the driving angles (of `angles`, degrees) at which pin j can be
    pushed straight in: the cylinder its head sweeps from outside down into its seat (head
    radius, from the seat out by the pin's length plus 5 mm) meets no part but the pin.
    Returns {j: [angles]}; the assembly is put back where it was."""
    motion, _, _ = current_mechanism(doc, motion)
    parts = [part for part, _ in _physical_parts(doc, motion)]
    pins = joint_pins(doc, motion)
    start_angle = float(motion.Angle)
    clear = {pin.JointIndex: [] for pin in pins}
    try:
        for angle in angles:
            motion.Angle = float(angle)
            doc.recompute()
            for pin in pins:
                layout = pin_layout(pin)
                point, direction = joint_axis(pin)
                way = Part.makeCylinder(layout.head[2], layout.overall_length() + 5.0, point,
                                        direction)
                if all(way.common(other.Shape).Volume < 1e-6 for other in parts
                       if other is not pin):
                    clear[pin.JointIndex].append(float(angle))
    finally:
        motion.Angle = start_angle
        doc.recompute()
    return clear
