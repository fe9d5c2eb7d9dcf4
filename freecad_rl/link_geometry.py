# SPDX-License-Identifier: GPL-3.0-or-later
"""Solid of one printable link, built from its design parameters (mm, degrees).

The layout (where the hubs, pin, bore, arm and knuckles are in the link's DH frame) is
kinematics.bodies.LinkLayout: the clearance check's capsules come from the same layout, so
the solids and the check cannot disagree about where a part is.
"""

import FreeCAD as App
import Part

from kinematics.bodies import LinkDimensions, LinkLayout, check_dimensions, MIN_WALL

__all__ = ["LinkDimensions", "link_solid", "check_dimensions", "MIN_WALL"]


def _vector(p):
    return App.Vector(*(float(c) for c in p))


def _cylinder(start, end, radius):
    """Cylinder of `radius` on the segment from start to end (numpy 3-vectors)."""
    base, top = _vector(start), _vector(end)
    axis = top - base
    return Part.makeCylinder(radius, axis.Length, base, axis.normalize())


def _clean(shape):
    """removeSplitter() where it keeps the shape valid (it merges coplanar faces), else the
    shape as it is."""
    cleaned = shape.removeSplitter()
    return cleaned if cleaned.isValid() else shape


def link_solid(dim):
    """The link as one closed solid in its local frame (see kinematics.bodies)."""
    layout = LinkLayout(dim)
    # knuckles a little wider than the arm: equal radii would make the sphere and the
    # cylinder tangent along a circle, which OCC's booleans handle badly
    parts = [_cylinder(*layout.pin), _cylinder(*layout.hub_next)]
    parts += [Part.makeSphere(layout.knuckle_radius, _vector(c)) for c in layout.knuckles]
    start, end, radius = layout.arm
    if float(((end - start) ** 2).sum()) > 1e-18:
        parts.append(_cylinder(start, end, radius))
    body = _clean(_cylinder(*layout.hub_own).fuse(parts).cut(_cylinder(*layout.bore)))
    solids = body.Solids
    if len(solids) != 1:
        raise ValueError(f"the link is not one solid ({len(solids)} pieces): its arm does not "
                         "join the hubs; check the connection points")
    solid = solids[0]
    if not solid.isValid() or solid.Volume <= 0 or not all(shell.isClosed()
                                                           for shell in solid.Shells):
        raise ValueError("the link dimensions give an invalid solid")
    return solid
