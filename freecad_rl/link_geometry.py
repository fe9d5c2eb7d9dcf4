# SPDX-License-Identifier: GPL-3.0-or-later
"""Solids of the printed parts, built from their design parameters (mm, degrees): the link,
and the pin (or screw and nut) of the joint it carries.

The layout (where hubs, bores, pockets, arm, knuckles and the pin are, in the link's DH
frame) is kinematics.bodies.LinkLayout: the clearance check's capsules come from the same
layout, so the solids and the check cannot disagree about where a part is.
"""

import math

import numpy as np

import FreeCAD as App
import Part

from kinematics.bodies import (LinkDimensions, LinkLayout, MIN_WALL, PRINT_SLOPE,
                              check_dimensions, pocket_frame)

__all__ = ["LinkDimensions", "link_solid", "half_solids", "pin_solid", "teardrop_roofs",
           "check_dimensions", "MIN_WALL", "TEARDROP_TILT"]

#: Holes whose axis is more than this far from vertical (degrees) get a teardrop roof when
#: printed (teardrop_roofs); a hole nearer vertical has a roof at least 90 minus this
#: steep.
TEARDROP_TILT = 40.0


def _vector(p):
    return App.Vector(*(float(c) for c in p))


def _cylinder(start, end, radius):
    """Cylinder of `radius` on the segment from start to end (numpy 3-vectors)."""
    base, top = _vector(start), _vector(end)
    axis = top - base
    return Part.makeCylinder(radius, axis.Length, base, axis.normalize())


def _hex_prism(start, end, across_flats, corner=None):
    """Hexagonal prism from start to end (numpy 3-vectors), a corner on pocket_frame's x."""
    axis, x, y = pocket_frame(start, end, corner)
    r = across_flats / math.sqrt(3)
    corners = [_vector(start + r * (math.cos(k * math.pi / 3) * x + math.sin(k * math.pi / 3) * y))
               for k in range(6)]
    face = Part.Face(Part.makePolygon(corners + [corners[0]]))
    return face.extrude(_vector(end) - _vector(start))


def _pocket(floor, outer, kind, size, corner=None):
    return (_cylinder(floor, outer, size) if kind == "round"
            else _hex_prism(floor, outer, size, corner))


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


def _section_prism(outline, start, end, x, y):
    """Prism of a polygon outline ((u, v) pairs, mm, in the plane of x and y through
    `start`) from start to end."""
    corners = [_vector(start + x * a + y * b) for a, b in outline]
    face = Part.Face(Part.makePolygon(corners + [corners[0]]))
    return face.extrude(_vector(end) - _vector(start))


def _channel(start, end, half_width, across):
    """A channel past an end face (bodies.LinkLayout.channels): a square prism of
    `half_width` round the axis from start to end, two sides square to `across`."""
    axis = (end - start) / np.linalg.norm(end - start)
    h = half_width
    return _section_prism([(-h, -h), (h, -h), (h, h), (-h, h)], start, end, across,
                          np.cross(axis, across))


def _teardrop(start, end, radius, up, limit):
    """The roof prism of a round hole (start, end, radius) printed with `up` up, or None
    when the hole is within TEARDROP_TILT of vertical: the hole's two tangent planes that
    slope PRINT_SLOPE from the horizontal, up to their apex radius / cos(PRINT_SLOPE) above
    the axis, cut off flat at `limit` (a short bridge) if that is lower.  Only removes
    material."""
    axis = (end - start) / np.linalg.norm(end - start)
    if abs(float(axis @ up)) > math.cos(math.radians(TEARDROP_TILT)):
        return None
    e = up - axis * float(axis @ up)
    e /= np.linalg.norm(e)
    side = np.cross(axis, e)
    slope = math.radians(PRINT_SLOPE)
    # the tangent points, where the circle's tangent slopes PRINT_SLOPE: that far round
    # from the top
    tx, ty = radius * math.sin(slope), radius * math.cos(slope)
    apex = radius / math.cos(slope)
    top = min(apex, limit)
    if top <= ty + 1e-6:
        return None
    half = tx * (apex - top) / (apex - ty)
    outline = [(-tx, ty), (0.0, 0.0), (tx, ty), (half, top)]
    if half > 1e-6:
        outline.append((-half, top))
    return _section_prism(outline, start, end, side, e)


def _slot_down(start, end, radius, half):
    """The slot under a hole (start, end, radius) straight down through the bed plane of
    `half` (a bodies.PrintHalf), or None when the hole keeps MIN_WALL over the bed: a hole
    wider than that would leave a thin wedge between itself and the flat."""
    if radius + MIN_WALL <= half.flat:
        return None
    axis = (end - start) / np.linalg.norm(end - start)
    side = half.horizontal(axis)
    depth = half.flat + 1.0
    return _section_prism([(-radius, 0.0), (radius, 0.0), (radius, -depth), (-radius, -depth)],
                          start, end, side, half.up)


def teardrop_roofs(dim, up):
    """Teardrop roof prisms (see _teardrop) of a link printed in one piece with `up`
    (unit 3-vector in the link's frame) up, one per bore or pocket more than TEARDROP_TILT
    from vertical, cut off flat where they would leave less than MIN_WALL of the hub.  They
    only remove material: every capsule of the clearance model still contains the part,
    and the pin still bears on the round lower part of the hole."""
    layout = LinkLayout(dim)
    limit = dim.hub_radius - MIN_WALL
    holes = list(layout.bores) + [channel[:3] for channel in layout.channels] + [
        (floor, outer, size if kind == "round" else size / math.sqrt(3))
        for floor, outer, kind, size in layout.pockets]
    prisms = [_teardrop(start, end, radius, np.asarray(up, dtype=float), limit)
              for start, end, radius in holes]
    return [p for p in prisms if p is not None]


def _bed_cut(half, size):
    """A box of side `size` under the bed plane of `half` (a bodies.PrintHalf)."""
    axis = half.down()
    _, x, y = pocket_frame(np.zeros(3), axis)
    corner = half.bed_point() - x * (size / 2) - y * (size / 2)
    return _oriented_box((size, size, size), corner, x, y, axis)


def _arm_piece(dim, half):
    """The half's piece of the arm: a rod of arm_radius with a keel down to the bed plane
    whose sides are the rod's tangents at PRINT_SLOPE (bodies.SplitLayout), on half.arm."""
    start, end = half.arm
    axis = (end - start) / np.linalg.norm(end - start)
    side = half.horizontal(axis)
    r = dim.arm_radius
    rod = _cylinder(start, end, r)
    slope = math.radians(PRINT_SLOPE)
    tx, ty = r * math.sin(slope), r * math.cos(slope)     # tangent points, under the axis
    if half.flat <= ty:
        return rod
    apex = r / math.cos(slope)
    below = min(0.5, (apex - half.flat) / 2)               # past the bed plane (cut off)
    width = (apex - half.flat - below) / math.tan(slope)
    keel = _section_prism([(0.0, 0.0), (tx, -ty), (width, -half.flat - below),
                           (-width, -half.flat - below), (-tx, -ty)],
                          start, end, side, half.up)
    return rod.fuse(keel)


def _lap_cut(layout, half):
    """The box of the lap's other side: what `half` leaves to the other half in the lap."""
    lap = layout.split.lap
    big = 4 * layout.knuckle_radius + 4
    a = lap.direction
    across = np.cross(lap.normal, a)
    side = -half.keep                     # the side it leaves, along lap.normal
    corner = lap.centre - a * (lap.length / 2) - across * (big / 2)
    if side < 0:
        corner = corner - lap.normal * big
    return _oriented_box((lap.length, big, big), corner, a, across, lap.normal)


def half_solids(dim):
    """The two printed halves of a split link (bodies.LinkLayout.split), one closed solid
    each in the link's frame: (the half with hub_own, the half with hub_next).  Each is its
    hub and its piece of the arm, cut flat on its bed plane, less its bore and pocket (with
    teardrop roofs and, where the pocket is wider than the flat allows, a slot to the bed),
    its side of the lap and the lap screws' holes (a counterbore in the first half, nut
    traps in the second).  ValueError for a link printed in one piece."""
    layout = LinkLayout(dim)
    if layout.split is None:
        raise ValueError(f"this link is printed in one piece ({layout.split_reason})")
    limit = dim.hub_radius - MIN_WALL
    size = 4 * layout.diameter() + 10
    out = []
    for k, half in enumerate(layout.split.halves):
        hub = layout.hub_own if k == 0 else layout.hub_next
        bore = layout.bores[k]
        floor, outer, kind, pocket_size = layout.pockets[k]
        corner = layout.trap_corner if k == 1 else None
        pocket_radius = pocket_size if kind == "round" else pocket_size / math.sqrt(3)
        body = _cylinder(*hub).fuse(_arm_piece(dim, half))
        # the channel past the face needs no roof: the half's only material there is the
        # arm, horizontal and narrower than the channel
        holes = [_cylinder(*bore), _pocket(floor, outer, kind, pocket_size, corner),
                 _channel(*layout.channels[k]), _bed_cut(half, size), _lap_cut(layout, half)]
        holes += [_teardrop(bore[0], bore[1], bore[2], half.up, limit),
                  _teardrop(floor, outer, pocket_radius, half.up, limit),
                  _slot_down(floor, outer, pocket_radius, half)]
        for screw in layout.split.lap.screws:
            holes.append(_cylinder(*screw.hole))
            holes.append(_teardrop(screw.hole[0], screw.hole[1], screw.hole[2], half.up,
                                   math.inf))
            if k == 0:
                holes.append(_cylinder(*screw.counterbore))
                holes.append(_teardrop(*screw.counterbore, half.up, math.inf))
            else:
                floor_t, outer_t, flats = screw.trap
                holes.append(_hex_prism(floor_t, outer_t, flats, screw.corner))
                holes.append(_teardrop(floor_t, outer_t, flats / math.sqrt(3), half.up,
                                       math.inf))
        holes = [h for h in holes if h is not None]
        solid = body.cut(holes[0].fuse(holes[1:]))
        out.append(_one_solid(_clean(solid), f"half of the link at {half.side} joint"))
    return tuple(out)


def link_solid(dim):
    """The link as one closed solid in its local frame (see kinematics.bodies): the two
    printed halves joined at the lap (half_solids), or for a link printed in one piece its
    hubs, arm and knuckles less its bores and pockets."""
    layout = LinkLayout(dim)
    if layout.split is not None:
        first, second = half_solids(dim)
        # no removeSplitter here: on the lap's shared faces it can leave an invalid solid
        return _one_solid(first.fuse(second), "link")
    # knuckles a little wider than the arm: equal radii would make the sphere and the
    # cylinder tangent along a circle, which OCC's booleans handle badly
    parts = [_cylinder(*layout.hub_next)]
    parts += [Part.makeSphere(layout.knuckle_radius, _vector(c)) for c in layout.knuckles]
    start, end, radius = layout.arm
    if float(((end - start) ** 2).sum()) > 1e-18:
        parts.append(_cylinder(start, end, radius))
    holes = [_cylinder(*bore) for bore in layout.bores]
    holes += [_pocket(*pocket, layout.trap_corner if k == 1 else None)
              for k, pocket in enumerate(layout.pockets)]
    holes += [_channel(*channel) for channel in layout.channels]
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
        # the flat it lies on to print, and the same on top: all beyond pin.flat along y
        head = pin.head[0]
        span = pin.overall_length() + 2.0
        flats = [_oriented_box((across, pin.radius + 1.0, span),
                               head - axis * 1.0 - x * (across / 2) + y * offset, x, y, axis)
                 for offset in (-(pin.radius + 1.0 + pin.flat), pin.flat)]
        return _one_solid(_clean(body.cut(slot.fuse(flats))), "pin")
    screw = _one_solid(_cylinder(*pin.head).fuse(_cylinder(*pin.shaft)), "screw")
    outer, inner, _ = pin.nut
    nut = _hex_prism(*pin.nut, pin.trap_corner).cut(_cylinder(outer, inner, pin.shaft[2]))
    return Part.Compound([screw, _one_solid(nut, "nut")])
