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
                              check_dimensions, keel_width, pocket_frame,
                              pocket_reach_down)

__all__ = ["LinkDimensions", "link_solid", "half_solids", "pin_solid", "teardrop_roofs",
           "check_dimensions", "MIN_WALL", "TEARDROP_TILT"]

#: Width (mm, along the lap face) of the chamfer on the lap face's top edge (_lap_chamfer).
LAP_CHAMFER = 0.6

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


def _channel(start, end, half_width, across, reach, flare):
    """A channel past an end face (bodies.LinkLayout.channels): `half_width` round the
    axis from start to end, two sides square to `across`, the one towards +across `reach`
    from the axis at `start` and `flare` mm farther per mm towards `end`."""
    length = float(np.linalg.norm(end - start))
    side = np.cross((end - start) / length, across)
    h = half_width
    if flare == 0.0:
        return _section_prism([(-h, -h), (reach, -h), (reach, h), (-h, h)], start, end,
                              across, side)
    sections = []
    for centre, far in ((start, reach), (end, reach + flare * length)):
        corners = [_vector(centre + across * a + side * b)
                   for a, b in ((-h, -h), (far, -h), (far, h), (-h, h))]
        sections.append(Part.makePolygon(corners + [corners[0]]))
    return Part.makeLoft(sections, True, True)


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
    `half` (a bodies.PrintHalf), or None when the hole keeps MIN_WALL over the bed.  The
    slot is as wide as the hole is closer than MIN_WALL to the bed: |x| < sqrt(r^2 -
    (flat - MIN_WALL)^2) (the whole hole where its bottom is within MIN_WALL of the bed's
    plane), so the hole leaves no thin wedge over the flat and the bed beside the slot
    stays whole; the slot's walls meet the hole at 90 degrees plus their angle on it."""
    if radius + MIN_WALL <= half.flat:
        return None
    over = half.flat - MIN_WALL
    width = radius if over <= 0.0 else min(radius, math.sqrt(radius * radius - over * over) + 0.05)
    axis = (end - start) / np.linalg.norm(end - start)
    side = half.horizontal(axis)
    depth = half.flat + 1.0
    return _section_prism([(-width, 0.0), (width, 0.0), (width, -depth), (-width, -depth)],
                          start, end, side, half.up)


def teardrop_roofs(dim, up):
    """Teardrop roof prisms (see _teardrop) of a link printed in one piece with `up`
    (unit 3-vector in the link's frame) up, one per bore or pocket more than TEARDROP_TILT
    from vertical, cut off flat where they would leave less than MIN_WALL of the hub.  They
    only remove material: every capsule of the clearance model still contains the part,
    and the pin still bears on the round lower part of the hole."""
    layout = LinkLayout(dim)
    limit = dim.hub_radius - MIN_WALL
    holes = list(layout.bores) + [channel[:3] for channel in layout.channels if channel] + [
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


def _keel_foot(half, width, top):
    """The foot of the half's keel kept under a shallow exit's channel
    (bodies.PrintHalf.keel_foot): a prism along its piece of the arm, `width` either side
    of the arm's axis (inside the keel from the bed up: its sides stand vertical, and meet
    the floor and the bed square), from `top` under the axis plane down past the bed."""
    start, end = half.arm
    axis = (end - start) / np.linalg.norm(end - start)
    low = -half.flat - 1.0
    return _section_prism([(-width, -top), (width, -top), (width, low), (-width, low)],
                          start, end, half.horizontal(axis), half.up)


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
    width = keel_width(r, half.flat + below)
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


def _screw_slot(screw, slot):
    """The box of a lap screw's head or nut slot (bodies.LapScrew): `width` along the arm,
    through the arm along screw.corner, from the floor outwards."""
    floor, outer, width = slot
    axis = (outer - floor) / np.linalg.norm(outer - floor)
    depth = float(np.linalg.norm(outer - floor))
    corner = floor - screw.along * (width / 2) - screw.corner * screw.reach
    return _oriented_box((width, 2 * screw.reach, depth), corner, screw.along, screw.corner,
                         axis)


def _lap_relief(dim, layout, half):
    """The prism that blunts the edge where `half`'s lap face meets its bed, or None where
    the lap face leaves through the keel's side instead (an obtuse edge there).

    In the arm's section (s across it, horizontal; u up; the arm's axis at the origin, the
    bed at u = -flat) the half keeps k.p < 0 in the lap, k = (k_s, k_u) unit, k_u >= 0 (the
    lap face faces up).  The lap line meets the bed's plane at s0 = k_u flat / k_s at the
    angle alpha = acos(k_u) < 90 degrees: a wedge, thinner than MIN_WALL out to s1, MIN_WALL
    / tan alpha from its tip (or, where s0 lies past the keel's bottom corner, a sliver
    between that corner and the lap face).  The prism cuts the half off square to the bed
    at s1, so it ends there in a face square to the bed MIN_WALL high, then the lap face
    (edges of 90 and 180 - alpha degrees).  None where s1 lies past the keel's corner (the
    lap face stands at least MIN_WALL over it) or the lap face is square to the bed."""
    lap = layout.split.lap
    a = lap.direction
    side = half.horizontal(a)
    kept = -half.keep * lap.normal
    k_s, k_u = float(kept @ side), float(kept @ half.up)
    r, flat = dim.arm_radius, half.flat
    slope = math.radians(PRINT_SLOPE)
    if flat > r * math.cos(slope):
        bottom = (r / math.cos(slope) - flat) / math.tan(slope)   # the keel's bottom, each way
    else:
        bottom = math.sqrt(max(0.0, r * r - flat * flat))
    if k_u < 1e-6 or abs(k_s) < 1e-6:
        return None
    s0 = k_u * flat / k_s
    inward = -math.copysign(1.0, k_s)                           # along s into the kept side
    width = MIN_WALL * k_u / math.sqrt(1.0 - k_u * k_u)
    s1 = s0 + inward * width
    if abs(s1) >= bottom:
        return None        # the lap face stands at least MIN_WALL over the keel's corner
    top = -k_s * s1 / k_u + 0.5                                 # past the lap line
    outline = [(s0 - inward, -flat - 1.0), (s1, -flat - 1.0), (s1, top), (s0 - inward, top)]
    start, end = _lap_span(lap, half)
    return _section_prism(outline, start, end, side, half.up)


def _lap_span(lap, half):
    """(start, end) along the arm of a prism that cuts `half` over the lap: the lap's
    length, and on past its end where the half has no arm."""
    ahead = 1.0 if half.keep < 0 else -1.0
    ends = sorted([-lap.length / 2 * ahead, (lap.length / 2 + 1.0) * ahead])
    return lap.centre + lap.direction * ends[0], lap.centre + lap.direction * ends[1]


def _lap_chamfer(dim, layout, half):
    """The prism of a 45-degree chamfer LAP_CHAMFER wide on the edge where `half`'s lap face
    leaves the round top of the arm.

    The lap plane holds the arm's axis, so it meets the rod square, but the half's section
    there is a half disc: square to the lap face it is sqrt(2 r e) thin at e from the rim (a
    ray from the face grazes the rod).  Cut at 45 degrees from r - LAP_CHAMFER on the lap
    line, the half is at least sqrt(r^2 - (r - LAP_CHAMFER)^2) thick square to the lap face,
    and the chamfer faces up (it lies between the lap face's normal and the upward line)."""
    lap = layout.split.lap
    side = half.horizontal(lap.direction)
    kept = -half.keep * lap.normal
    k = np.array([float(kept @ side), float(kept @ half.up)])
    d = np.array([-k[1], k[0]]) if k[0] > 0 else np.array([k[1], -k[0]])   # up the lap line
    r, c, far = dim.arm_radius, LAP_CHAMFER, dim.arm_radius
    start = (r - c) * d
    outline = [start + 0.5 * k, start, start + far * (d - k), (r + far) * d + 0.5 * k]
    return _section_prism([tuple(p) for p in outline], *_lap_span(lap, half), side, half.up)


def half_solids(dim):
    """The two printed halves of a split link (bodies.LinkLayout.split), one closed solid
    each in the link's frame: (the half with hub_own, the half with hub_next).  Each is its
    hub and its piece of the arm, cut flat on its bed plane, less its bore and pocket (with
    teardrop roofs and, where the pocket is wider than the flat allows, a slot to the bed),
    its side of the lap (its edge on the bed blunted: _lap_relief) and the lap screws'
    holes and slots (for the heads in the first half, for the nuts in the second).  ValueError for a link printed in one piece."""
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
        channel = _channel(*layout.channels[k]) if layout.channels[k] else None
        foot = half.keel_foot(dim.arm_radius)
        if channel is not None and foot is not None:
            channel = channel.cut(_keel_foot(half, *foot))
        # the nut trap's flats face down (pocket_reach_down): no slot to the bed while
        # they keep MIN_WALL over it
        flats_clear = (kind == "hex"
                       and pocket_reach_down(layout.pockets[k]) + MIN_WALL <= half.flat)
        holes = [_cylinder(*bore), _pocket(floor, outer, kind, pocket_size, corner),
                 channel,
                 _bed_cut(half, size), _lap_cut(layout, half)]
        holes += [_teardrop(bore[0], bore[1], bore[2], half.up, limit),
                  _teardrop(floor, outer, pocket_radius, half.up, limit),
                  None if flats_clear else _slot_down(floor, outer, pocket_radius, half)]
        holes += [_lap_relief(dim, layout, half), _lap_chamfer(dim, layout, half)]
        for screw in layout.split.lap.screws:
            holes.append(_cylinder(*screw.hole))
            holes.append(_teardrop(screw.hole[0], screw.hole[1], screw.hole[2], half.up,
                                   math.inf))
            holes.append(_screw_slot(screw, screw.head_slot if k == 0 else screw.nut_slot))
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
    holes += [_channel(*channel) for channel in layout.channels if channel]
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
