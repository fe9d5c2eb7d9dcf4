# SPDX-License-Identifier: GPL-3.0-or-later
"""Layout of one printed link: where its hubs, pin, bore and arm are (mm), FreeCAD-free.

This is the one description of a link's shape: freecad_rl.link_geometry builds the OCC solid
from it, and kinematics.clearance builds the capsules (a segment and a radius) that contain
that solid.

Local frame of link i (its DH frame): origin at the foot of the common normal on joint axis i,
z along axis i, x along the common normal towards axis i+1.  Axis i+1 then passes through
(a, 0, 0) with direction u = (0, -sin alpha, cos alpha).

On each joint axis the joint segment runs from the connection point of the first link of
that joint (link j-1) to that of the second (link j); the two links' hubs share it, stacked
without overlap and separated by an axial gap at its middle.  The second link carries a pin
through the first link's bore (radial clearance).  So link i has, at joint i, a solid hub
with the pin, and at joint i+1 a hub with the bore.  An arm (a rod with rounded ends) joins
the two connection points, with a sphere (knuckle) at each end.

Positions along the axes (signed, mm): on axis i, link i's connection point is at z = cp0,
link i-1's at z = cp1_prev - d (d = d_i); on axis i+1, measured from (a, 0, 0), link i's is at
w = cp1 and link i+1's at w = d_next + cp0_next.
"""

import math

import numpy as np

__all__ = ["LinkDimensions", "PhysicalParameters", "PHYSICAL_DEFAULTS", "LinkLayout",
           "check_dimensions", "link_dimensions", "MIN_WALL", "KNUCKLE_FACTOR", "BORE_OVERRUN",
           "MIN_HUB_LENGTH"]

#: Thinnest wall (mm) left between a bore and the outside of its hub.
MIN_WALL = 0.8
#: Radius of the spheres at the arm's ends, relative to the arm radius.
KNUCKLE_FACTOR = 1.15
#: How far (mm) the bore runs past both end faces of its hub, so that it cuts cleanly.
BORE_OVERRUN = 0.5
#: Shortest hub (mm): a joint segment must hold two of them and the axial gap.
MIN_HUB_LENGTH = 0.5

#: Physical link parameters (mm) and their meaning, in the order of the Design sheet.
PHYSICAL_DEFAULTS = (
    ("hub_radius", 8.0, "outer radius of the joint hubs"),
    ("pin_radius", 3.0, "radius of the joint pins"),
    ("clearance", 0.25, "radial clearance between pin and bore"),
    ("axial_gap", 0.5, "axial gap between the two hubs of a joint"),
    ("arm_radius", 4.0, "radius of the arm between the hubs"),
)


class PhysicalParameters:
    """The physical cells shared by every link (mm): hub_radius, pin_radius, clearance,
    axial_gap, arm_radius; defaults from PHYSICAL_DEFAULTS."""

    FIELDS = tuple(name for name, _, _ in PHYSICAL_DEFAULTS)

    def __init__(self, **values):
        unknown = sorted(set(values) - set(self.FIELDS))
        if unknown:
            raise ValueError(f"unknown physical parameters: {', '.join(unknown)}")
        for name, default, _ in PHYSICAL_DEFAULTS:
            setattr(self, name, float(values.get(name, default)))

    def as_dict(self):
        return {name: getattr(self, name) for name in self.FIELDS}


class LinkDimensions:
    """Plain container of the numbers a link solid is built from (mm, degrees)."""

    FIELDS = ("a", "alpha", "d", "cp0", "cp1", "cp1_prev", "d_next", "cp0_next",
              "hub_radius", "pin_radius", "clearance", "axial_gap", "arm_radius")

    def __init__(self, **values):
        missing = [f for f in self.FIELDS if f not in values]
        if missing:
            raise ValueError(f"missing link dimensions: {', '.join(missing)}")
        for f in self.FIELDS:
            setattr(self, f, float(values[f]))

    def key(self):
        """The dimensions as a tuple (equal tuples give equal solids)."""
        return tuple(getattr(self, f) for f in self.FIELDS)


def link_dimensions(dh, connection_points, physical):
    """LinkDimensions of every link of a design: dh (N, 3) rows (d mm, a mm, alpha rad),
    connection_points (N, 2) mm, physical a PhysicalParameters.  Link i reads row i, cp1 of
    link i-1 and d, cp0 of link i+1 (the cells its features are bound to)."""
    dh = np.asarray(dh, dtype=float)
    cp = np.asarray(connection_points, dtype=float)
    n = len(dh)
    out = []
    for i in range(n):
        p, q = (i - 1) % n, (i + 1) % n
        out.append(LinkDimensions(
            a=dh[i, 1], alpha=math.degrees(dh[i, 2]), d=dh[i, 0], cp0=cp[i, 0], cp1=cp[i, 1],
            cp1_prev=cp[p, 1], d_next=dh[q, 0], cp0_next=cp[q, 0], **physical.as_dict()))
    return out


def check_dimensions(dim):
    """Raise ValueError naming the first dimension that cannot give a valid printable solid."""
    for f in LinkDimensions.FIELDS:
        if not math.isfinite(getattr(dim, f)):
            raise ValueError(f"{f} is not a finite number")
    if dim.a < 0:
        raise ValueError(f"a must not be negative (got {dim.a:g} mm)")
    if dim.pin_radius <= 0:
        raise ValueError(f"pin_radius must be positive (got {dim.pin_radius:g} mm)")
    if dim.clearance <= 0:
        raise ValueError(f"clearance must be positive: the pin turns in its bore (got "
                         f"{dim.clearance:g} mm)")
    if dim.axial_gap <= 0:
        raise ValueError(f"axial_gap must be positive: the hubs of a joint turn against each "
                         f"other (got {dim.axial_gap:g} mm)")
    if dim.arm_radius <= 0:
        raise ValueError(f"arm_radius must be positive (got {dim.arm_radius:g} mm)")
    if dim.hub_radius < dim.pin_radius + dim.clearance + MIN_WALL:
        raise ValueError(f"hub_radius ({dim.hub_radius:g} mm) must exceed pin_radius + "
                         f"clearance + {MIN_WALL:g} mm wall "
                         f"({dim.pin_radius + dim.clearance + MIN_WALL:g} mm)")
    for name, first, second in (("joint i", dim.cp1_prev - dim.d, dim.cp0),
                                ("joint i+1", dim.cp1, dim.d_next + dim.cp0_next)):
        length = abs(second - first)
        if length <= dim.axial_gap + 2 * MIN_HUB_LENGTH:
            raise ValueError(f"the joint segment of {name} ({length:g} mm) is too short for "
                             f"two hubs and the axial gap ({dim.axial_gap:g} mm)")


class LinkLayout:
    """Where the parts of one link are, in its local frame (mm; see module docstring).

    Each of hub_own, pin, hub_next, bore, arm is (start, end, radius) with start and end
    3-vectors (numpy): cylinders on those segments.  knuckles: the two sphere centres (the
    ends of the arm) and knuckle_radius their radius.  The solid is
    (hub_own + pin + hub_next + arm + knuckles) - bore.
    """

    def __init__(self, dim):
        check_dimensions(dim)
        z = np.array([0.0, 0.0, 1.0])
        rad = math.radians(dim.alpha)
        u = np.array([0.0, -math.sin(rad), math.cos(rad)])
        foot = np.array([dim.a, 0.0, 0.0])
        half_gap = dim.axial_gap / 2
        # joint i: this link is the second one; solid hub from its connection point to the
        # middle, then the pin across the gap and through the first link's hub.
        z_own, z_other = dim.cp0, dim.cp1_prev - dim.d
        toward = 1.0 if z_other > z_own else -1.0
        z_hub_end = (z_own + z_other) / 2 - toward * half_gap
        self.hub_own = (z * z_own, z * z_hub_end, dim.hub_radius)
        self.pin = (z * z_hub_end, z * z_other, dim.pin_radius)
        # joint i+1: this link is the first one; hub from its connection point to the middle,
        # bored for the next link's pin.
        w_own, w_other = dim.cp1, dim.d_next + dim.cp0_next
        toward_next = 1.0 if w_other > w_own else -1.0
        w_hub_end = (w_own + w_other) / 2 - toward_next * half_gap
        self.hub_next = (foot + u * w_own, foot + u * w_hub_end, dim.hub_radius)
        self.bore = (foot + u * (w_own - toward_next * BORE_OVERRUN),
                     foot + u * (w_hub_end + toward_next * BORE_OVERRUN),
                     dim.pin_radius + dim.clearance)
        self.knuckle_radius = KNUCKLE_FACTOR * dim.arm_radius
        self.knuckles = (z * z_own, foot + u * w_own)
        self.arm = (self.knuckles[0], self.knuckles[1], dim.arm_radius)

    def capsules(self):
        """Capsules that contain the solid: name -> (start, end, radius).

        A capsule (the points within `radius` of its segment) contains the cylinder of the
        same segment and radius; the arm's capsule has the knuckle radius, so it contains the
        arm cylinder and both knuckle spheres.  The bore only removes material.
        """
        return {"hub_own": self.hub_own, "pin": self.pin, "hub_next": self.hub_next,
                "arm": (self.arm[0], self.arm[1], self.knuckle_radius)}
