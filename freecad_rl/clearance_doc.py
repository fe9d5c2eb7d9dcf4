# SPDX-License-Identifier: GPL-3.0-or-later
"""Clearance of a mechanism document's printed parts, and the collision-free search on it.

One source of truth: the parts' capsules come from the dimensions the link features are
built from (their properties, bound to the Design sheet), placed by the links' home frames
and the document's kinematics (Motion.MechanismData, Motion.Scale).
"""

import itertools
import json
import math

import numpy as np

import FreeCAD as App
import Part

from kinematics import RationalMechanism
from kinematics.bodies import JOINT_STYLES, PHYSICAL_DEFAULTS, PhysicalParameters
from kinematics.clearance import body_model, clearance
from kinematics.collision_free import collision_free_design

from . import preferences
from .mechanism_document import PREFERENCE, current_mechanism, joint_pins, mechanism_parts
from .undo import transaction
from .workflow import _quantity, connection_points_mm

__all__ = ["printed_parts", "physical_parts", "clearance_report", "make_collision_free",
           "document_mechanism", "document_body_model", "sheet_physical_parameters",
           "solid_sweep"]


def printed_parts(doc, motion=None):
    """Every object of the document's mechanism that is printed: the links in loop order,
    then the pins in joint order (none when the joints are screws: those are bought)."""
    motion, links, _ = mechanism_parts(doc, motion)
    return list(links) + [pin for pin in joint_pins(doc, motion) if pin.JointStyle == "pin"]


def physical_parts(doc, motion=None):
    """(part, joints) of every solid part of the mechanism: the links (link i at joints i
    and i+1), then the pins, screws included (pin j at joint j)."""
    motion, links, _ = mechanism_parts(doc, motion)
    n = len(links)
    return ([(link, {link.LinkIndex, (link.LinkIndex + 1) % n}) for link in links]
            + [(pin, {pin.JointIndex}) for pin in joint_pins(doc, motion)])


def document_mechanism(doc, motion=None):
    """The document's kinematics (the Motion driver's RationalMechanism, shared: do not
    modify it) and scale (mm per unit)."""
    motion, _, _ = mechanism_parts(doc, motion)
    return motion.Proxy.mechanism(motion), float(motion.Scale)


def _margin(margin):
    """A margin (mm) as given, or the user's preference for PREFERENCE."""
    return preferences.defaults()["margin"] if margin is PREFERENCE else float(margin)


def clearance_report(doc, margin=PREFERENCE, motion=None):
    """Certified clearance of the printed parts over the full cycle (a
    kinematics.clearance.ClearanceResult): .min_clearance (mm), .lower_bound (mm, proven),
    .pairs (part labels, min clearance in mm, angle in degrees, interference intervals in
    degrees), computed from the document's current cells; `margin` (mm) defaults to the
    user's preference.  ValueError for a mechanism that is incomplete or out of date."""
    mechanism, scale, model = document_body_model(doc, motion)
    return clearance(mechanism, scale, model, margin=_margin(margin))


def document_body_model(doc, motion=None):
    """(mechanism, scale in mm per unit, kinematics.clearance.CapsuleModel of the printed
    parts, labelled as in the document) from the current cells; ValueError for a mechanism
    that is incomplete or out of date."""
    motion, links, _ = current_mechanism(doc, motion)
    mechanism, scale = document_mechanism(doc, motion)
    pins = {pin.JointIndex: pin.Label for pin in joint_pins(doc, motion)}
    model = body_model(mechanism, scale, [link.Proxy.dimensions(link) for link in links],
                       labels=[link.Label for link in links],
                       pin_labels=[pins.get(j, f"Pin{j}") for j in range(len(links))])
    return mechanism, scale, model


def sheet_physical_parameters(sheet):
    """PhysicalParameters from the Design sheet's cells (mm; joint_style text)."""
    style = str(sheet.get("joint_style")).strip()
    if style not in JOINT_STYLES:
        raise ValueError(f"joint_style must be one of {', '.join(JOINT_STYLES)} (got "
                         f"{style!r})")
    return PhysicalParameters(joint_style=style,
                              **{name: _quantity(sheet.get(name), name)
                                 for name, _, _ in PHYSICAL_DEFAULTS})


def make_collision_free(doc, margin=PREFERENCE, progress=None, motion=None):
    """Search connection points and hub stacking so that every pair of printed parts keeps
    `margin` mm (default: the user's preference) over the cycle
    (kinematics.collision_free), write them into the Design
    sheet and the mechanism data, recompute: one undo step.  progress(fraction, text) as for
    collision_free_design (return False to cancel: SearchCancelled, the document untouched).
    Returns the CollisionFreeDesign; ValueError (best clearance, a scale that works) when no
    design at this scale reaches the margin, or for a mechanism that is incomplete or out
    of date.  On an error the document is left as it was."""
    motion, links, sheet = current_mechanism(doc, motion)
    mechanism, scale = document_mechanism(doc, motion)
    result = collision_free_design(mechanism, scale, sheet_physical_parameters(sheet),
                                   margin=_margin(margin), joint_length=None,
                                   connection_points=connection_points_mm(doc, motion),
                                   progress=progress)
    cells = [(sheet, sheet.getCellFromAlias(f"cp{which}_{i}"))
             for i in range(len(links)) for which in (0, 1)]
    with transaction(doc, "Make collision-free", cells=cells,
                     properties=[(motion, "MechanismData")]):
        for i, (cp0, cp1) in enumerate(result.connection_points):
            for which, value in ((0, cp0), (1, cp1)):
                sheet.set(sheet.getCellFromAlias(f"cp{which}_{i}"), f"={value:.9f} mm")
        doc.recompute()
        updated = RationalMechanism.from_dict(mechanism.to_dict())  # the shared one stays
        updated.set_connection_points(np.asarray(result.connection_points) / scale)
        motion.MechanismData = json.dumps(updated.to_dict())
    return result


class SolidSweep:
    """What FreeCAD's own solids (OCC) say over the cycle: overlap (largest common volume of
    two parts, mm^3) and overlap_angle; gap (smallest distance of two parts that share no
    joint, mm) and gap_angle; angles (the driving angles checked, degrees)."""

    def __init__(self):
        self.overlap, self.overlap_angle = 0.0, None
        self.gap, self.gap_angle = math.inf, None
        self.angles = []


#: Distance (mm) between two parts' boundaries below which they are taken to meet.
_TOUCHING = 1e-7


def _grown(box, by):
    """A copy of the BoundBox `box` enlarged by `by` mm on every side."""
    grown = App.BoundBox(box)
    grown.enlarge(by)
    return grown


def _boundary_gap(a, b, near):
    """The distance (mm) between the boundaries of solids a and b where it is below `near`
    (else some value of at least `near`, or inf).  Exact: the distance of two boundaries is
    that of their closest pair of faces, whose bounding boxes then lie within `near` of each
    other, so leaving out the faces whose boxes lie farther than `near` from all of the
    other solid's kept faces loses nothing (and saves most of OCC's face pairs)."""
    def near_the_box(shape, other):
        """(face, its box, that box grown by `near`) of the faces of shape near other's box."""
        limit, kept = other.BoundBox, []
        for face in shape.Faces:
            box = face.BoundBox
            grown = _grown(box, near)
            if grown.intersect(limit):
                kept.append((face, box, grown))
        return kept

    faces_a, faces_b = near_the_box(a, b), near_the_box(b, a)
    faces_a = [fa for fa in faces_a if any(fa[2].intersect(fb[1]) for fb in faces_b)]
    faces_b = [fb for fb in faces_b if any(fb[2].intersect(fa[1]) for fa in faces_a)]
    if not (faces_a and faces_b):
        return math.inf
    faces_a, faces_b = [fa[0] for fa in faces_a], [fb[0] for fb in faces_b]
    return Part.Compound(faces_a).distToShape(Part.Compound(faces_b))[0]


def _one_inside(a, b):
    """Whether solid a lies inside b or b inside a, for solids whose boundaries do not meet
    (then they are apart, or one holds the other whole: a vertex of it tells)."""
    for inner, outer in ((a, b), (b, a)):
        if not inner.Vertexes or outer.isInside(inner.Vertexes[0].Point, 0.0, True):
            return True
    return False


def solid_sweep(doc, step=2.0, near=5.0, extra_angles=(), motion=None, progress=None):
    """Check the printed parts' OCC solids at every `step` degrees of the driving joint and
    at extra_angles (a sampled cross-check of clearance_report, which is certified): common
    volume of every pair of solid parts (links and pins) that overlaps, and the distance of
    the pairs that share no joint.  Pairs whose bounding boxes stay `near` mm apart are
    skipped (they neither overlap nor come closer), and so are, after the first angle, pairs
    that move as one (a pin and the link that carries it: what they share cannot change).
    Distances are exact where they are below `near` (see _boundary_gap); the common volume
    is computed for the pairs that share a joint (near by design) and wherever two others
    meet.  The assembly is put back where it was.  progress(done, total) is called after
    each angle (return False to stop: RuntimeError "cancelled").
    Returns a SolidSweep; ValueError for a mechanism that is incomplete or out of date."""
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a function (done, total) or None, got "
                         f"{progress!r:.40}")
    motion, _, _ = current_mechanism(doc, motion)
    parts, joints = zip(*physical_parts(doc, motion))
    if not (isinstance(step, (int, float)) and math.isfinite(step) and 0 < step <= 360):
        raise ValueError(f"step must be between 0 and 360 degrees, got {step!r}")
    start_angle = float(motion.Angle)
    n = len(parts)
    result = SolidSweep()
    try:
        grid = [k * step for k in range(int(math.ceil(360.0 / step - 1e-9)))]
        angles = grid + [float(a) for a in extra_angles]
        for angle in angles:
            motion.Angle = angle
            doc.recompute()
            result.angles.append(angle)
            shapes = [p.Shape for p in parts]
            for i, j in itertools.combinations(range(n), 2):
                if result.angles[1:] and parts[i].LinkIndex == parts[j].LinkIndex:
                    continue
                if not _grown(shapes[i].BoundBox, near).intersect(shapes[j].BoundBox):
                    continue
                if joints[i] & joints[j]:   # near by design: only whether they overlap
                    gap = None
                else:
                    gap = _boundary_gap(shapes[i], shapes[j], near)
                    if gap > _TOUCHING and not _one_inside(shapes[i], shapes[j]):
                        if gap < result.gap:
                            result.gap, result.gap_angle = gap, angle
                        continue
                volume = shapes[i].common(shapes[j]).Volume
                if volume > result.overlap:
                    result.overlap, result.overlap_angle = volume, angle
                if gap is not None and 0.0 < result.gap:
                    result.gap, result.gap_angle = 0.0, angle
            if progress is not None and progress(len(result.angles), len(angles)) is False:
                raise RuntimeError("cancelled")
    finally:
        motion.Angle = start_angle
        doc.recompute()
    return result
