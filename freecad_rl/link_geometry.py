# SPDX-License-Identifier: GPL-3.0-or-later
"""Solids of the printed parts, built from their design parameters (mm, degrees): the link,
and the pin (or screw and nut) of the joint it carries.

The layout (where hubs, bores, pockets, arm, knuckles and the pin are, in the link's DH
frame) is kinematics.bodies.LinkLayout: the clearance check's capsules come from the same
layout, so the solids and the check cannot disagree about where a part is.
"""

import math

import FreeCAD as App
import Part

from kinematics.bodies import (LinkDimensions, LinkLayout, MIN_WALL, check_dimensions,
                              pocket_frame)

__all__ = ["LinkDimensions", "link_solid", "pin_solid", "check_dimensions", "MIN_WALL"]


def _vector(p):
    return App.Vector(*(float(c) for c in p))


def _cylinder(start, end, radius):
    """Cylinder of `radius` on the segment from start to end (numpy 3-vectors)."""
    base, top = _vector(start), _vector(end)
    axis = top - base
    return Part.makeCylinder(radius, axis.Length, base, axis.normalize())


def _hex_prism(start, end, across_flats):
    """Hexagonal prism from start to end (numpy 3-vectors), a corner on pocket_frame's x."""
    axis, x, y = pocket_frame(start, end)
    r = across_flats / math.sqrt(3)
    corners = [_vector(start + r * (math.cos(k * math.pi / 3) * x + math.sin(k * math.pi / 3) * y))
               for k in range(6)]
    face = Part.Face(Part.makePolygon(corners + [corners[0]]))
    return face.extrude(_vector(end) - _vector(start))


def _pocket(floor, outer, kind, size):
    return _cylinder(floor, outer, size) if kind == "round" else _hex_prism(floor, outer, size)


def _clean(shape):
    """removeSplitter() where it keeps the shape valid (it merges coplanar faces), else the
    shape as it is."""
    cleaned = shape.removeSplitter()
    return cleaned if cleaned.isValid() else shape


def _one_solid(shape, what):
    solids = shape.Solids
    if len(solids) != 1:
        raise ValueError(f"the {what} is not one solid ({len(solids)} pieces): check the "
                         "connection points")
    solid = solids[0]
    if not solid.isValid() or solid.Volume <= 0 or not all(shell.isClosed()
                                                           for shell in solid.Shells):
        raise ValueError(f"the dimensions give an invalid {what} solid")
    return solid


def link_solid(dim):
    """The link as one closed solid in its local frame (see kinematics.bodies)."""
    layout = LinkLayout(dim)
    # knuckles a little wider than the arm: equal radii would make the sphere and the
    # cylinder tangent along a circle, which OCC's booleans handle badly
    parts = [_cylinder(*layout.hub_next)]
    parts += [Part.makeSphere(layout.knuckle_radius, _vector(c)) for c in layout.knuckles]
    start, end, radius = layout.arm
    if float(((end - start) ** 2).sum()) > 1e-18:
        parts.append(_cylinder(start, end, radius))
    holes = [_cylinder(*bore) for bore in layout.bores]
    holes += [_pocket(*pocket) for pocket in layout.pockets]
    body = _cylinder(*layout.hub_own).fuse(parts).cut(holes[0].fuse(holes[1:]))
    return _one_solid(_clean(body), "link")


def _oriented_box(size, corner, x, y, axis):
    """Box of size (along x, along y, along axis) from `corner` (numpy 3-vectors)."""
    box = Part.makeBox(*size)
    m = App.Matrix(x[0], y[0], axis[0], corner[0], x[1], y[1], axis[1], corner[1],
                   x[2], y[2], axis[2], corner[2], 0, 0, 0, 1)
    box.transformShape(m)
    return box


def pin_solid(dim):
    """The pin of joint i+1 of link i in link i's local frame: one solid for joint_style
    "pin", a compound of the screw and its nut for a screw style."""
    pin = LinkLayout(dim).pin
    if pin.style == "pin":
        start, end, r0, r1 = pin.lead_in
        base, top = _vector(start), _vector(end)
        cone = Part.makeCone(r0, r1, (top - base).Length, base, (top - base).normalize())
        body = _cylinder(*pin.head).fuse([_cylinder(*pin.shaft), _cylinder(*pin.lip), cone])
        inner, tip, width = pin.slot
        axis, x, y = pocket_frame(inner, tip)
        across = 2 * pin.radius + 2.0
        length = float(((tip - inner) ** 2).sum()) ** 0.5
        slot = _oriented_box((width, across, length), inner - x * (width / 2) - y * (across / 2),
                             x, y, axis)
        return _one_solid(_clean(body.cut(slot)), "pin")
    screw = _one_solid(_cylinder(*pin.head).fuse(_cylinder(*pin.shaft)), "screw")
    outer, inner, _ = pin.nut
    nut = _hex_prism(*pin.nut).cut(_cylinder(outer, inner, pin.shaft[2]))
    return Part.Compound([screw, _one_solid(nut, "nut")])
