# SPDX-License-Identifier: GPL-3.0-or-later
"""Layout of the printed parts: links, and the pin (or screw and nut) of every joint (mm).

FreeCAD-free.  This is the one description of the parts' shapes: freecad_rl.link_geometry
builds the OCC solids from it, and kinematics.clearance builds the capsules (a segment and a
radius) that contain those solids.

Local frame of link i (its DH frame): origin at the foot of the common normal on joint axis i,
z along axis i, x along the common normal towards axis i+1.  Axis i+1 then passes through
(a, 0, 0) with direction u = (0, -sin alpha, cos alpha).

A joint j is the joint segment from the connection point of its first link (link j-1) to that
of its second (link j).  The two links' hubs share it, stacked, with the axial gap between
them at its middle.  Both hubs are bored through (radial clearance) and each has a pocket at
its outer end, open to the outside.  A separate part holds them together:

* joint_style "pin" (the default, printed): a pin pushed in from the second link's end.  Its
  head sits in that hub's pocket, its split tip goes through both bores and its snap lip
  springs out into the first link's pocket.
* joint_style "M3" / "M4": a socket head cap screw (ISO 4762) in a clearance hole (ISO 273,
  medium) with its head in a counterbore of the second link and a hexagon nut (ISO 4032) in
  a hexagonal trap of the first link.  The trap stops the nut turning, so the screw and
  nut move with the first link.

Head and tip (or nut) are flush with the hubs' end faces; between them and the pocket floors
is half the axial gap of play, so every part of a joint can slide along the axis by at most
the axial gap: the joint holds.

So link i has, at joint i, the hub with the head pocket, and at joint i+1 the hub with the
tip (or nut) pocket; it carries the pin of joint i+1 (the part moves with the link).  An arm
(a rod with rounded ends) joins the two hubs, with a sphere (knuckle) at each end on the
joint axis: at the hub's end face when the arm leaves sideways or inward, sunk into the hub
when it leaves outward, as deep as it must to stay joined to the hub round the pocket's
channel, with no edge sharper than WEDGE_MIN where the channel cuts it and its keel joined
to the hub's base (_knuckle_depth; at most half the hub).  The
pockets continue outward as channels along the axis as far as the link reaches, cutting
through whatever of the arm is in the way, so that every pin goes in straight (a printed
pin's tip pocket under an arm that leaves its face outward has none: the tip stops at the
face, against the arm).

Positions along the axes (signed, mm): on axis i, link i's connection point is at z = cp0,
link i-1's at z = cp1_prev - d (d = d_i); on axis i+1, measured from (a, 0, 0), link i's is at
w = cp1 and link i+1's at w = d_next + cp0_next.
"""

import bisect
import math

import numpy as np

from .snap_fit import SnapFit, required_lever, required_slot_width

__all__ = ["LinkDimensions", "PhysicalParameters", "PHYSICAL_DEFAULTS", "JOINT_STYLES",
           "SCREWS", "SCREW_LENGTHS", "LinkLayout", "PinLayout", "check_dimensions",
           "link_dimensions", "screw_length", "MIN_WALL", "KNUCKLE_FACTOR", "BORE_OVERRUN",
           "MIN_BORE_LENGTH", "MAX_LENGTH", "MIN_FEATURE", "PIN_FLAT_ANGLE", "pin_flat",
           "PrintHalf", "LapJoint", "LapScrew", "SplitLayout", "LAP_SCREW", "LAP_LENGTH",
           "LAP_MIN_LENGTH",
           "KEEL_LIMIT", "PRINT_SLOPE", "CHANNEL_GAP", "MEMBRANE", "SHALLOW_EXIT", "FLOOR_GAP",
           "KEEL_FOOT_INSET", "keel_width", "pocket_reach_down"]

#: Largest length (mm, either sign) of any dimension: 10 m.  Beyond it OCC's booleans slow
#: to a halt (and no printer prints it).
MAX_LENGTH = 1e4
#: Smallest radius, clearance, gap, height or lip (mm) of a printed feature.
MIN_FEATURE = 0.05

#: Thinnest wall (mm) left between a bore or pocket and the outside of its hub (two
#: nozzle widths), and the thinnest prong of a pin's split tip.
MIN_WALL = 0.8
#: Radius of the spheres at the arm's ends, relative to the arm radius.
KNUCKLE_FACTOR = 1.15
#: An arm that leaves the end face of a hub with a channel at less than this angle (degrees)
#: to the axis has its root cut by the channel (LinkLayout.shallow_exits).
SHALLOW_EXIT = 65.0
#: Room (mm) between the hardware's pocket and the floor of a shallow exit's channel
#: (PrintHalf.floor), and how far inside the keel's sides on the bed the keel's foot under
#: it stands.
FLOOR_GAP = 0.05
KEEL_FOOT_INSET = 0.05
#: A channel past an end face reaches on past an arm that leaves it inward when the cosine
#: of the arm's angle to the face's normal is below minus this (_channel_reach).
REACH_MIN_COSINE = 0.15
#: How much wider (mm) than the arm's capsule the channels past the hubs' end faces are.
CHANNEL_GAP = 0.3
#: How far (mm) a bore runs past the faces it cuts through, so that it cuts cleanly.
BORE_OVERRUN = 0.5
#: Shortest length (mm) of bore left under a pocket.
MIN_BORE_LENGTH = 1.0
#: Sharpest edge (degrees, through the material) that a channel's side may leave where it
#: cuts an arm over the end face (_knuckle_depth).
WEDGE_MIN = 80.0
#: The snap tip of a pin (mm): the lip's cylindrical part, the whole tip (lip and lead-in
#: cone), how much thinner than the pin the cone ends, and the shortest slot (from the
#: lip's inner face to the slot's root: with the default cells the strain is then 1.0 % and
#: the push-in force under 20 N; longer where the strain needs it, see kinematics.snap_fit).  The slot's width is snap_fit.required_slot_width.
SNAP_LIP_LENGTH = 0.8
SNAP_TIP_LENGTH = 2.4
SNAP_LEAD_IN = 0.4
SNAP_SLOT_LENGTH = 12.0
#: The least slope (degrees from the horizontal) of a downward-facing surface of a printed
#: part.  Measured: PrusaSlicer 2.5's automatic supports (threshold 0, 0.2 mm layers) take
#: some faces at exactly 45 degrees (teardrop roofs, keels), none at 50.
PRINT_SLOPE = 50.0
#: A printed pin lies on a flat along its axis, pin_radius * cos(PIN_FLAT_ANGLE) from the
#: axis (degrees), with the same flat on top and the slot between its prongs vertical.
#: What is left of a round section of radius rho >= pin_radius under the axis then slopes
#: at least PIN_FLAT_ANGLE from the horizontal (its normal is acos(f / rho) from straight
#: down), and the head's and lip's faces across the axis stand vertical: nothing needs
#: support; the slot's edges meet the flats square (no knife edges).
PIN_FLAT_ANGLE = PRINT_SLOPE

#: A link whose arm is long enough is printed as two halves, each lying on a flat parallel
#: to its hub's axis and to the arm (LinkLayout.split).  They are joined by a lap in the
#: middle of the arm held by two screws across it: ISO 4762 socket head cap screws M2 in
#: ISO 273 medium clearance holes, heads in slots as wide as DIN 974-1 counterbores in one
#: half, ISO 4032 nuts in slots in the other (LapScrew).
LAP_SCREW = {"name": "M2", "thread": 2.0, "hole": 2.4, "head_diameter": 3.8,
             "head_height": 2.0, "counterbore": 4.4, "nut_width": 4.0, "nut_height": 1.6}
#: The lap's length along the arm (mm; shorter down to LAP_MIN_LENGTH where the arm is
#: short, the screws a quarter of it either side of its middle: 6 mm apart keep a wall
#: between the slots of an M2 nut and the next), the room between the lap and a hub, the least
#: thread a lap screw has in its nut.
LAP_LENGTH = 16.0
LAP_MIN_LENGTH = 12.0
LAP_HUB_GAP = 1.0
LAP_ENGAGEMENT = 1.2
#: Play (mm, each side) of an M2 nut between the walls of its slot: less than the corners'
#: overhang (0.31 mm), so that the nut cannot turn.
NUT_SLOT_PLAY = 0.15
#: Thickness (mm) of the sacrificial membranes over the lap screws' holes: MIN_WALL, like
#: every wall (a 2.4 mm drill or the screw goes through it at assembly).
MEMBRANE = MIN_WALL

#: Joint styles: a printed pin, or a metric screw and nut.
JOINT_STYLES = ("pin", "M3", "M4")

#: ISO dimensions (mm) of the screw joints: thread, clearance hole (ISO 273, medium series),
#: socket head cap screw head (ISO 4762: diameter dk, height k), counterbore for that head
#: (DIN 974-1), hexagon nut (ISO 4032: width across flats s, height m).
SCREWS = {
    "M3": {"thread": 3.0, "hole": 3.4, "head_diameter": 5.5, "head_height": 3.0,
           "counterbore": 6.5, "nut_width": 5.5, "nut_height": 2.4},
    "M4": {"thread": 4.0, "hole": 4.5, "head_diameter": 7.0, "head_height": 4.0,
           "counterbore": 8.0, "nut_width": 7.0, "nut_height": 3.2},
}
#: Nominal lengths (mm) of socket head cap screws (ISO 4762 / DIN 912 series).
SCREW_LENGTHS = (6, 8, 10, 12, 16, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 90,
                 100, 110, 120)

#: Physical link parameters (mm) and their meaning, in the order of the Design sheet
#: (joint_style, a text cell, comes first: see JOINT_STYLES).  Fits are what FDM printers
#: need: 0.3 mm radial clearance, 0.4 mm axial play.
PHYSICAL_DEFAULTS = (
    ("hub_radius", 8.0, "outer radius of the joint hubs"),
    ("pin_radius", 3.0, "radius of the printed pins (joint_style pin)"),
    ("clearance", 0.3, "radial clearance of pins, heads and nuts in their holes"),
    ("axial_gap", 0.4, "axial play between the two hubs of a joint"),
    ("arm_radius", 4.0, "radius of the arm between the hubs"),
    ("pin_head_radius", 4.2, "radius of a printed pin's head"),
    ("pin_head_height", 2.0, "height of a printed pin's head"),
    ("snap_lip", 0.6, "how far the snap lip of a pin's split tip stands out over the pin"),
)


class PhysicalParameters:
    """The physical cells shared by every link: joint_style (JOINT_STYLES) and the mm values
    of PHYSICAL_DEFAULTS (their defaults unless given)."""

    FIELDS = ("joint_style",) + tuple(name for name, _, _ in PHYSICAL_DEFAULTS)

    def __init__(self, **values):
        unknown = sorted(set(values) - set(self.FIELDS))
        if unknown:
            raise ValueError(f"unknown physical parameters: {', '.join(unknown)}")
        self.joint_style = str(values.get("joint_style", JOINT_STYLES[0]))
        for name, default, _ in PHYSICAL_DEFAULTS:
            setattr(self, name, float(values.get(name, default)))

    def as_dict(self):
        return {name: getattr(self, name) for name in self.FIELDS}


class LinkDimensions:
    """Plain container of the numbers a link solid (and the pin it carries) is built from
    (mm, degrees; joint_style a string)."""

    FIELDS = ("a", "alpha", "d", "cp0", "cp1", "cp1_prev", "d_next", "cp0_next",
              "joint_style") + PhysicalParameters.FIELDS[1:]

    def __init__(self, **values):
        missing = [f for f in self.FIELDS if f not in values]
        if missing:
            raise ValueError(f"missing link dimensions: {', '.join(missing)}")
        for f in self.FIELDS:
            setattr(self, f, str(values[f]) if f == "joint_style" else float(values[f]))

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


def screw_length(needed):
    """Shortest standard screw length (SCREW_LENGTHS, mm) of at least `needed` mm;
    ValueError when none is long enough."""
    k = bisect.bisect_left(SCREW_LENGTHS, needed - 1e-9)
    if k == len(SCREW_LENGTHS):
        raise ValueError(f"no standard screw is {needed:.4g} mm long (longest "
                         f"{SCREW_LENGTHS[-1]} mm): shorten the joint segments")
    return float(SCREW_LENGTHS[k])


class _Hardware:
    """Sizes (mm) of the part that holds a joint, from the style and the physical cells."""

    def __init__(self, dim):
        c = dim.clearance
        if dim.joint_style == "pin":
            self.shaft_radius = dim.pin_radius
            self.bore_radius = dim.pin_radius + c
            self.head_radius = dim.pin_head_radius
            self.head_height = dim.pin_head_height
            self.head_pocket = ("round", dim.pin_head_radius + c)
            self.catch_radius = dim.pin_radius + dim.snap_lip   # the snap lip
            self.catch_height = SNAP_TIP_LENGTH
            self.catch_pocket = ("round", self.catch_radius + c)
        else:
            iso = SCREWS[dim.joint_style]
            self.shaft_radius = iso["thread"] / 2
            self.bore_radius = iso["hole"] / 2
            self.head_radius = iso["head_diameter"] / 2
            self.head_height = iso["head_height"]
            self.head_pocket = ("round", iso["counterbore"] / 2)
            across_flats = iso["nut_width"]
            self.catch_radius = across_flats / math.sqrt(3)     # the nut's corners
            self.catch_height = iso["nut_height"]
            self.catch_pocket = ("hex", across_flats + 2 * c)

    @staticmethod
    def pocket_radius(pocket):
        """Radius (mm) of the circle round a pocket."""
        kind, size = pocket
        return size if kind == "round" else size / math.sqrt(3)


def check_dimensions(dim):
    """Raise ValueError naming the first dimension that cannot give valid printable parts.
    Every length is finite and at most MAX_LENGTH mm either way; pin and arm radius,
    clearance, axial gap, head height and snap lip at least MIN_FEATURE mm (hub and head
    radii must exceed what they hold)."""
    for f in LinkDimensions.FIELDS:
        if f == "joint_style":
            continue
        value = getattr(dim, f)
        if not math.isfinite(value):
            raise ValueError(f"{f} is not a finite number")
        if f != "alpha" and abs(value) > MAX_LENGTH:
            raise ValueError(f"{f} is {value:.4g} mm: every length must be within "
                             f"{MAX_LENGTH:g} mm (10 m) either way")
    if dim.joint_style not in JOINT_STYLES:
        raise ValueError(f"joint_style must be one of {', '.join(JOINT_STYLES)} (got "
                         f"{dim.joint_style!r})")
    if dim.a < 0:
        raise ValueError(f"a must not be negative (got {dim.a:g} mm)")
    for name in ("pin_radius", "arm_radius", "pin_head_height", "snap_lip"):
        if getattr(dim, name) < MIN_FEATURE:
            raise ValueError(f"{name} must be positive, at least {MIN_FEATURE:g} mm (got "
                             f"{getattr(dim, name):g} mm)")
    if dim.clearance < MIN_FEATURE:
        raise ValueError(f"clearance must be positive, at least {MIN_FEATURE:g} mm: the pin "
                         f"turns in its bore (got {dim.clearance:g} mm)")
    if dim.axial_gap < MIN_FEATURE:
        raise ValueError(f"axial_gap must be positive, at least {MIN_FEATURE:g} mm: the hubs "
                         f"of a joint turn against each other (got {dim.axial_gap:g} mm)")
    hw = _Hardware(dim)
    if dim.joint_style == "pin":
        if dim.snap_lip <= dim.clearance:
            raise ValueError(f"snap_lip ({dim.snap_lip:g} mm) must exceed the clearance "
                             f"({dim.clearance:g} mm), or the lip cannot catch")
        slot = required_slot_width(hw.catch_radius, hw.bore_radius, pin_flat(dim.pin_radius))
        if dim.pin_radius - slot / 2 < MIN_WALL:
            raise ValueError(f"snap_lip ({dim.snap_lip:g} mm) needs a slot of {slot:.2f} mm "
                             f"to pass the bore, which leaves prongs thinner than "
                             f"{MIN_WALL:g} mm on a pin of radius {dim.pin_radius:g} mm: "
                             f"make snap_lip smaller or pin_radius larger")
        if dim.pin_head_radius <= hw.bore_radius + 0.5:
            raise ValueError(f"pin_head_radius ({dim.pin_head_radius:g} mm) must exceed "
                             f"pin_radius + clearance + 0.5 mm ({hw.bore_radius + 0.5:g} mm)")
    widest = max(hw.pocket_radius(hw.head_pocket), hw.pocket_radius(hw.catch_pocket))
    if dim.hub_radius < widest + MIN_WALL:
        raise ValueError(f"hub_radius ({dim.hub_radius:g} mm) must exceed the widest pocket "
                         f"+ {MIN_WALL:g} mm wall ({widest + MIN_WALL:g} mm)")
    deepest = max(hw.head_height, hw.catch_height) + dim.axial_gap / 2
    for name, first, second in (("joint i", dim.cp1_prev - dim.d, dim.cp0),
                                ("joint i+1", dim.cp1, dim.d_next + dim.cp0_next)):
        hub = (abs(second - first) - dim.axial_gap) / 2
        if hub < deepest + MIN_BORE_LENGTH:
            raise ValueError(f"the joint segment of {name} ({abs(second - first):g} mm) is "
                             f"too short: each hub needs {deepest + MIN_BORE_LENGTH:g} mm "
                             f"for its pocket and bore, plus the axial gap")
        if dim.joint_style != "pin":
            screw_length(abs(second - first) - hw.head_height)


class _JointStack:
    """Positions (signed, along one joint axis, mm) of the parts of a joint whose first link
    ends at `first` and second at `second` (see module docstring)."""

    def __init__(self, first, second, dim, hw):
        toward = 1.0 if second > first else -1.0       # from the first link to the second
        middle = (first + second) / 2
        play = dim.axial_gap / 2
        self.toward = toward
        self.hub_first = (first, middle - toward * play)
        self.hub_second = (second, middle + toward * play)
        self.head = (second, second - toward * hw.head_height)           # outer, inner face
        self.catch = (first, first + toward * hw.catch_height)          # outer, inner face
        self.head_floor = second - toward * (hw.head_height + play)
        self.catch_floor = first + toward * (hw.catch_height + play)
        self.hub_length = abs(middle - first) - play
        if dim.joint_style == "pin":
            self.tail = first
        else:
            length = screw_length(abs(second - first) - hw.head_height)
            self.tail = self.head[1] - toward * length


class LinkLayout:
    """Where the parts of one link are, in its local frame (mm; see module docstring).

    hub_own (joint i) and hub_next (joint i+1) are (outer end, inner end, radius) with the
    ends 3-vectors (numpy): cylinders on those segments; bores (start, end, radius) the holes
    through them; pockets (floor, outer, kind, size) the pockets at their outer ends, from the
    floor out past the end face, kind "round" (size its radius) or "hex" (size across flats,
    a corner towards the x axis of the pocket's frame, see `pocket_frame`).  knuckles: the two
    sphere centres (the ends of the arm, on the joint axes inside the hubs), knuckle_radius
    their radius; arm (start, end, radius); channels (start, end, half width, across,
    reach, flare): square holes from each end face out along the pocket, CHANNEL_GAP wider
    (each way) than the arm's capsule (as wide as the hub where the arm leaves sideways or
    inward), two sides square to `across` (the arm's direction seen along the axis), the
    one towards the arm `reach` from the axis at the face (_channel_reach; else half width)
    and `flare` mm farther per mm out (_channel_flare; 0 where the arm leaves outward); None at
    a printed pin's tip pocket where the arm leaves that face outward (the tip stops at the
    face: that pocket ends at the face).  The link solid is (hub_own + hub_next + arm + knuckles) - bores - pockets -
    channels (from the end face out); split (a SplitLayout, or None with split_reason saying why) how it is
    printed; trap_corner the direction of a corner of the nut trap (None: pocket_frame's).
    pin: the PinLayout of joint i+1, which this link carries.
    """

    def __init__(self, dim):
        check_dimensions(dim)
        hw = _Hardware(dim)
        rad = math.radians(dim.alpha)
        z = np.array([0.0, 0.0, 1.0])
        u = np.array([0.0, -math.sin(rad), math.cos(rad)])
        foot = np.array([dim.a, 0.0, 0.0])
        self.knuckle_radius = KNUCKLE_FACTOR * dim.arm_radius
        own = _JointStack(dim.cp1_prev - dim.d, dim.cp0, dim, hw)       # this link second
        nxt = _JointStack(dim.cp1, dim.d_next + dim.cp0_next, dim, hw)  # this link first

        def on_own(s):
            return z * s

        def on_next(w):
            return foot + u * w

        self.hub_own = (on_own(own.hub_second[0]), on_own(own.hub_second[1]), dim.hub_radius)
        self.hub_next = (on_next(nxt.hub_first[0]), on_next(nxt.hub_first[1]),
                         dim.hub_radius)
        # outward from the hub of the second link is +toward, from that of the first -toward
        self.bores = [
            (on_own(own.hub_second[0] + own.toward * BORE_OVERRUN),
             on_own(own.hub_second[1] - own.toward * BORE_OVERRUN), hw.bore_radius),
            (on_next(nxt.hub_first[0] - nxt.toward * BORE_OVERRUN),
             on_next(nxt.hub_first[1] + nxt.toward * BORE_OVERRUN), hw.bore_radius)]
        # the arm's ends: on the axes, sunk into the hubs as far as the arm needs to stay
        # joined to its hub round the channel past the end face (_knuckle_depth)
        ends = (on_own(dim.cp0), on_next(dim.cp1))
        out_own, out_next = z * own.toward, -u * nxt.toward
        channel_own = max(_Hardware.pocket_radius(hw.head_pocket),
                          self.knuckle_radius + CHANNEL_GAP)
        channel_next = max(_Hardware.pocket_radius(hw.catch_pocket),
                           self.knuckle_radius + CHANNEL_GAP)
        # a printed pin's tip comes from inside and stops flush with the face: under an arm
        # that leaves that face outward its pocket ends at the face, with no channel (the
        # channel would cut the arm's keel off the bed there).  The arm over the face is
        # the tip's stop, with the lip `play` past the pocket's floor (snapped); a pocket
        # run on past the face would leave wedges of the arm round its end.  That arm's
        # knuckle stays on the face: the face cuts its sphere through the centre, square
        tip_open = dim.joint_style == "pin" and float((ends[0] - ends[1]) @ out_next) > 0.0
        keel = keel_width(dim.arm_radius, half_flat(dim))
        depth_own = _knuckle_depth(ends[1] - ends[0], out_own, channel_own, dim.arm_radius,
                                   keel)
        depth_next = 0.0 if tip_open else _knuckle_depth(ends[0] - ends[1], out_next,
                                                         channel_next, dim.arm_radius, keel)
        self.knuckles = (on_own(dim.cp0 - own.toward * min(depth_own, own.hub_length / 2)),
                         on_next(dim.cp1 + nxt.toward * min(depth_next, nxt.hub_length / 2)))
        self.arm = (self.knuckles[0], self.knuckles[1], dim.arm_radius)
        # the pockets open into channels along the axis, out as far as this link reaches,
        # so the pin goes in straight (and the tail of a screw has room)
        tail_out = max(0.0, -nxt.toward * (nxt.tail - nxt.hub_first[0]))
        reach_own = max(0.0, float((self.knuckles[1] - self.knuckles[0]) @ out_own))
        reach_next = max(0.0, float((self.knuckles[0] - self.knuckles[1]) @ out_next))
        margin = self.knuckle_radius + BORE_OVERRUN
        catch_out = 0.0 if tip_open else max(reach_next, tail_out) + margin
        self.pockets = [
            (on_own(own.head_floor),
             on_own(own.hub_second[0] + own.toward * (reach_own + margin))) + hw.head_pocket,
            (on_next(nxt.catch_floor), on_next(nxt.hub_first[0] - nxt.toward * catch_out))
            + hw.catch_pocket]
        # past the end faces the channels are wider than the arm's capsule: the
        # arm's end (on the axis at the face) is cut away there entirely, not hollowed
        # into a thin crown round a narrower channel
        # square in section, two sides across the arm: the arm's piece past the face is cut
        # square, with no thin wedge where a round channel would graze the arm's sides.  An
        # arm that leaves sideways or inward (its end on the face) is cut back to the hub's
        # radius past the face, and on towards the arm as far as it stands over the face
        # (_channel_reach): its part over the face would otherwise be a sliver grazing the
        # face, or a wedge where the channel's side cuts it obliquely; one that leaves
        # outward keeps the narrow channel (it leaves through the face, sunk by
        # _knuckle_depth for that channel)
        self.channels = []
        for start, outer, narrow, arm, axis, knuckle_arm, none in (
                (on_own(own.hub_second[0]), self.pockets[0][1], channel_own,
                 ends[1] - ends[0], out_own, self.knuckles[1] - self.knuckles[0], False),
                (on_next(nxt.hub_first[0]), self.pockets[1][1], channel_next,
                 ends[0] - ends[1], out_next, self.knuckles[0] - self.knuckles[1], tip_open)):
            across = _across(knuckle_arm, axis)
            if none:
                self.channels.append(None)
            elif float(arm @ axis) > 0.0:
                self.channels.append((start, outer, narrow, across, narrow, 0.0))
            else:
                wide = max(narrow, dim.hub_radius)
                self.channels.append((start, outer, wide, across,
                                      _channel_reach(arm, axis, self.knuckle_radius, wide),
                                      _channel_flare(knuckle_arm, axis)))
        self.split, self.split_reason = _split(self, dim, hw, z, u)
        self.trap_corner = (None if self.split is None or dim.joint_style == "pin"
                            else self.split.halves[1].horizontal(u))
        self.pin = PinLayout(dim.joint_style, hw, nxt, on_next, self.trap_corner)

    def shallow_exits(self):
        """[(hub index: 0 own, 1 next; angle, degrees)] of the hubs whose arm leaves the end
        face that a channel runs out from at less than SHALLOW_EXIT to the axis: the
        channel (the pin's straight path) then runs along the arm's root, over the keel,
        and a printed half keeps the keel's foot under it (PrintHalf.floor)."""
        out = []
        for k, (hub, channel) in enumerate(zip((self.hub_own, self.hub_next), self.channels)):
            if channel is None:
                continue
            outward = (hub[0] - hub[1]) / np.linalg.norm(hub[0] - hub[1])
            arm = self.knuckles[1 - k] - self.knuckles[k]
            length = float(np.linalg.norm(arm))
            if length < 1e-9:
                continue
            angle = math.degrees(math.acos(max(-1.0, min(1.0, float(arm @ outward) / length))))
            if angle < SHALLOW_EXIT:
                out.append((k, angle))
        return out

    def capsules(self):
        """Capsules that contain the solids: name -> (start, end, radius).

        A capsule (the points within `radius` of its segment) contains the cylinder of the
        same segment and radius; the arm's capsule has the knuckle radius, so it contains the
        arm cylinder and both knuckle spheres.  Bores and pockets only remove material.
        "pin" is the pin (or screw and nut) this link carries: a part of its own.
        """
        return {"hub_own": self.hub_own, "hub_next": self.hub_next,
                "arm": (self.arm[0], self.arm[1], self.knuckle_radius),
                "pin": self.pin.capsule()}

    def diameter(self):
        """An upper bound (mm) of the largest distance between two points of the link or of
        its pin: the largest over pairs of capsule ends of their distance plus both radii.
        A part this long or shorter fits a box of that side in any orientation."""
        caps = list(self.capsules().values())
        ends = [(p, r) for start, end, r in caps for p in (start, end)]
        return max(float(np.linalg.norm(p - q)) + r + s for p, r in ends for q, s in ends)


class PrintHalf:
    """One printed half of a split link, in the link's frame (mm): side "own" (it holds
    hub_own, joint i) or "next" (hub_next, joint i+1); up (unit vector: straight up when it
    is printed), flat (the bed plane lies `flat` below the plane of its hub's axis and the
    arm, which both lie horizontal), knuckle (the arm's end on the hub's axis, a point of
    that plane), arm (start, end) of its piece of the arm, keep (+1 or -1: the side of the
    lap plane, along LapJoint.normal, that it keeps in the lap); floor: None, or the depth
    (mm under that plane) down to which the channel past its hub's end face cuts where the
    arm's keel crosses it (a shallow exit, see keel_foot): below it the keel's foot stays,
    as wide as the keel is on the bed, and joins the arm's keel to the hub's base."""

    def __init__(self, side, up, flat, knuckle, arm, keep, floor=None):
        self.side, self.up, self.flat, self.knuckle = side, up, float(flat), knuckle
        self.arm, self.keep = arm, keep
        self.floor = None if floor is None else float(floor)

    def keel_foot(self, arm_radius):
        """(half width, top depth) of the keel's foot kept under a shallow exit's channel
        (mm: KEEL_FOOT_INSET inside the keel's sides on the bed, so its sides stand
        vertical inside the keel, and `floor` under the axis plane), or None."""
        if self.floor is None:
            return None
        return keel_width(arm_radius, self.flat) - KEEL_FOOT_INSET, self.floor

    def down(self):
        return -self.up

    def bed_point(self):
        """A point of the bed plane."""
        return self.knuckle - self.up * self.flat

    def horizontal(self, axis):
        """The unit vector across `axis` that lies horizontal when this half is printed."""
        v = np.cross(np.asarray(axis, dtype=float), self.up)
        return v / np.linalg.norm(v)


class LapScrew:
    """One screw across the lap (mm, the link's frame): point (on the arm's axis, in the lap
    plane), axis (unit, from the head to the nut: the lap's normal), along (unit, the arm's
    direction), corner (unit, axis x along: the nut has a corner there, its flats face
    +-along), hole (start, end, radius) through both halves (closed by a MEMBRANE at the
    floors of the slots), head_slot (floor, outer, width) in the "own" half and nut_slot
    (floor, outer, width) in the "next" half, head (outer face, inner face, radius), nut
    (outer face, inner face, across flats), length (nominal, mm), engagement (mm of thread
    in the nut).

    The head and the nut sit in slots cut straight across the arm: `width` along `along`,
    from the floor (square to the axis) outwards, and through the arm along `corner`.  Their
    walls are planes square to the arm, which meet its round surface and keels square; a
    round counterbore would leave a feather edge where it leaves the round arm obliquely.
    The nut slides in from the side, and its flats against the walls stop it turning."""

    def __init__(self, point, axis, along, reach, length, head_out, nut_out):
        iso = LAP_SCREW
        self.point, self.axis, self.along = point, axis, along
        corner = np.cross(axis, along)
        self.corner = corner / np.linalg.norm(corner)
        self.length = float(length)
        head_in = head_out - iso["head_height"]
        nut_in = nut_out - iso["nut_height"]
        self.head = (point - axis * head_out, point - axis * head_in, iso["head_diameter"] / 2)
        self.nut = (point + axis * nut_out, point + axis * nut_in, iso["nut_width"])
        # sacrificial membranes: the hole stops MEMBRANE short of the slots' floors, so that
        # those print as whole faces (a floor round a hole gets support); the screw (or a
        # drill) goes through them at assembly
        self.hole = (point - axis * (head_in - MEMBRANE), point + axis * (nut_in - MEMBRANE),
                     iso["hole"] / 2)
        self.head_slot = (point - axis * head_in, point - axis * reach, iso["counterbore"])
        self.nut_slot = (point + axis * nut_in, point + axis * reach,
                         iso["nut_width"] + 2 * NUT_SLOT_PLAY)
        self.reach = float(reach)
        self.engagement = float(-head_in + self.length - nut_in)


class LapJoint:
    """The lap that joins the two halves of a split link (mm, the link's frame): centre (on
    the arm's axis), direction (unit, along the arm from hub_own to hub_next), normal (unit,
    across the arm: the "own" half keeps the side of -normal in the lap, the "next" half the
    side of +normal), length (along the arm), screws (LapScrew, two)."""

    def __init__(self, centre, direction, normal, length, screws):
        self.centre, self.direction, self.normal = centre, direction, normal
        self.length, self.screws = float(length), screws


class SplitLayout:
    """How a link is printed in two halves: halves (PrintHalf "own", PrintHalf "next") and
    lap (LapJoint).

    Each half lies on a flat parallel to its hub's axis and to the arm (both horizontal, at
    the same height: the arm's end is on the axis), `flat` below them: a lying cylinder of
    radius R cut there keeps only surface that slopes at least PRINT_SLOPE while
    flat <= R cos(PRINT_SLOPE); the arm is a rod of arm_radius with a PRINT_SLOPE keel down
    to the flat (inside the arm's capsule while flat <= KEEL_LIMIT arm radii).  Bores and pockets lie
    horizontal and get teardrop roofs; a pocket too wide for the flat opens into a slot to
    the bed.  The lap's normal is n_own - n_next (the halves' up vectors, their angle at most
    90 degrees), so each half keeps the side of the lap plane below it: the lap faces face up
    in both halves, the screws cross them at most 45 degrees from horizontal.
    """

    def __init__(self, halves, lap):
        self.halves, self.lap = halves, lap


def _keel_limit(slope_deg, capsule_factor):
    """Deepest flat (in arm radii under the arm's axis) that a keel of `slope_deg` under a
    rod of radius 1 reaches inside a capsule of radius capsule_factor: the keel's sides are
    the rod's tangents at that slope, meeting at A = 1 / cos(slope) under the axis; at depth
    h they are (A - h) / tan(slope) off the middle, and the corner lies on the capsule where
    (A - h)^2 / T^2 + h^2 = k^2 (T = tan(slope), k = capsule_factor): the larger root."""
    a = 1.0 / math.cos(math.radians(slope_deg))
    t2 = math.tan(math.radians(slope_deg)) ** 2
    k2 = capsule_factor ** 2
    return (a + math.sqrt(a * a - (1.0 + t2) * (a * a - k2 * t2))) / (1.0 + t2)


#: Deepest flat (arm radii) under a lying arm whose PRINT_SLOPE keel stays inside the arm's
#: capsule (KNUCKLE_FACTOR arm radii).
KEEL_LIMIT = _keel_limit(PRINT_SLOPE, KNUCKLE_FACTOR)


def half_flat(dim):
    """How far (mm) under the plane of its hub's axis and the arm a printed half's bed lies:
    as deep as the arm's keel stays inside its capsule (KEEL_LIMIT) and the hub's flat
    leaves PRINT_SLOPE walls, less 0.02 mm."""
    return (min(KEEL_LIMIT * dim.arm_radius,
                dim.hub_radius * math.cos(math.radians(PRINT_SLOPE))) - 0.02)


def keel_width(arm_radius, flat):
    """Half width (mm) `flat` under the axis of a PRINT_SLOPE keel under a rod of
    `arm_radius` (see _keel_limit): (A - flat) / tan(slope), A = arm_radius / cos(slope)."""
    slope = math.radians(PRINT_SLOPE)
    return max(0.0, (arm_radius / math.cos(slope) - flat) / math.tan(slope))


def pocket_reach_down(pocket):
    """How far (mm) a pocket (floor, outer, kind, size) of a printed half reaches under its
    axis: a round one its radius; the nut trap, which has a corner horizontal in its half
    (LinkLayout.trap_corner) and so its flats down, half its width across flats."""
    _, _, kind, size = pocket
    return size / 2 if kind == "hex" else size


def _across(direction, axis):
    """Unit vector square to `axis` nearest to `direction` (any if they are parallel)."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    v = np.asarray(direction, dtype=float)
    v = v - axis * float(v @ axis)
    if np.linalg.norm(v) < 1e-9:
        v = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    return v / np.linalg.norm(v)


def _hub_reach(hub, knuckle, direction):
    """How far (mm) along `direction` from `knuckle` a hub (outer, inner, radius) reaches."""
    outer, inner, radius = hub
    axis = (inner - outer) / np.linalg.norm(inner - outer)
    across = math.sqrt(max(0.0, 1.0 - float(axis @ direction) ** 2))
    return max(float((p - knuckle) @ direction) for p in (outer, inner)) + radius * across


def _split(layout, dim, hw, z, u):
    """(SplitLayout, None) of a link, or (None, the reason it is printed in one piece)."""
    k_own, k_next = layout.knuckles
    arm = k_next - k_own
    length = float(np.linalg.norm(arm))
    if length < 1e-9:
        return None, "the arm has no length"
    a = arm / length

    def across(axis):
        """Unit normal of the plane of `axis` and the arm (any, if they are parallel)."""
        n = np.cross(axis, a)
        if np.linalg.norm(n) < 1e-9:
            n = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
        return n / np.linalg.norm(n)

    n_own, n_next = across(z), across(u)
    if float(n_own @ n_next) < 0.0:
        n_next = -n_next
    flat = half_flat(dim)
    if flat < hw.bore_radius + MIN_WALL:
        return None, (f"the bore ({hw.bore_radius:g} mm) is too wide for a flat "
                      f"{flat:.2f} mm under the axis")
    start = _hub_reach(layout.hub_own, k_own, a) + LAP_HUB_GAP
    end = length - _hub_reach(layout.hub_next, k_next, -a) - LAP_HUB_GAP
    lap_length = min(LAP_LENGTH, end - start)
    if lap_length < LAP_MIN_LENGTH:
        return None, (f"the arm leaves {max(0.0, end - start):.1f} mm between the hubs, "
                      f"less than the {LAP_MIN_LENGTH:g} mm a lap needs")
    centre = k_own + a * ((start + end) / 2)
    normal = n_own - n_next
    if np.linalg.norm(normal) < 1e-3:
        normal = np.cross(a, n_own)
    normal /= np.linalg.norm(normal)
    cap = layout.knuckle_radius
    iso = LAP_SCREW
    head_out = math.sqrt(cap ** 2 - (iso["head_diameter"] / 2) ** 2) - 0.05
    nut_out = math.sqrt(cap ** 2 - (iso["nut_width"] / math.sqrt(3)) ** 2) - 0.05
    head_in, nut_in = head_out - iso["head_height"], nut_out - iso["nut_height"]
    if min(head_in, nut_in) < MIN_WALL:
        return None, f"the arm ({dim.arm_radius:g} mm) is too thin for M2 lap screws"
    fitting = [n for n in SCREW_LENGTHS if -head_in + n <= nut_out
               and -head_in + n - nut_in >= LAP_ENGAGEMENT]
    if not fitting:
        return None, f"no standard M2 screw fits the lap of a {dim.arm_radius:g} mm arm"
    floors = [None, None]
    for k, _ in layout.shallow_exits():
        depth = pocket_reach_down(layout.pockets[k]) + FLOOR_GAP
        # a MIN_WALL floor over the bed, and a foot at least MIN_WALL wide
        if flat - depth >= MIN_WALL and keel_width(dim.arm_radius, flat) > KEEL_FOOT_INSET \
                + MIN_WALL / 2:
            floors[k] = depth
    halves = (PrintHalf("own", n_own, flat, k_own, (k_own, centre + a * (lap_length / 2)), -1,
                        floors[0]),
              PrintHalf("next", n_next, flat, k_next, (centre - a * (lap_length / 2), k_next),
                        +1, floors[1]))
    screws = [LapScrew(centre + a * offset, normal, a, cap + 1.0, fitting[-1], head_out,
                       nut_out) for offset in (-lap_length / 4, lap_length / 4)]
    return SplitLayout(halves, LapJoint(centre, a, normal, lap_length, screws)), None


def _channel_reach(arm, outward, knuckle_radius, half_width):
    """How far (mm) from the axis towards an arm that leaves its hub's end face sideways or
    inward (its end on the face, on the axis) the channel past that face reaches: past the
    arm's capsule over the face, or `half_width` if that is farther.

    With c = cos, s = sin of the arm's angle to `outward` (c <= 0) and K the capsule's
    radius, a capsule point t along the arm is at most t c + K s over the face and at most
    t s + K |c| from the axis: over the face while t < K s / |c|, so out to K s^2 / |c| +
    K |c| = K / |c| from the axis.  Beyond that the capsule is under the face and the
    channel's side cuts nothing of it.  An arm within a few degrees of sideways stands over
    the face for most of its length: where |c| < REACH_MIN_COSINE (or K / |c| exceeds half
    the arm) the channel stops at half_width, and its side cuts the arm almost square (a
    wedge of 90 degrees less asin |c|, at least 81 degrees).  The test does not depend on
    half_width, so a wider hub never cuts more of the arm here."""
    length = float(np.linalg.norm(arm))
    c = float(arm @ outward) / length if length > 1e-12 else 0.0
    if c > -REACH_MIN_COSINE or knuckle_radius / -c > length / 2:
        return half_width
    return max(half_width, knuckle_radius / -c + CHANNEL_GAP)


def _channel_flare(arm, outward):
    """How far (mm per mm out from the face) the side towards an arm that leaves inward
    moves away from the axis: tan asin |c| (c the cosine of the arm's angle to `outward`),
    so that the side stands square to the arm and cuts it with edges of 90 degrees, not
    90 less asin |c| (where the arm stands over the face beyond the reach, _channel_reach).
    The channel only widens outward: the pin's straight path stays clear."""
    length = float(np.linalg.norm(arm))
    c = float(arm @ outward) / length if length > 1e-12 else 0.0
    if c >= 0.0:
        return 0.0
    return -c / math.sqrt(max(1e-12, 1.0 - c * c))


def _knuckle_depth(arm, outward, channel_radius, arm_radius, keel=0.0):
    """How deep (mm) under its hub's end face an arm must start: arm the vector along the
    arm, outward the unit vector out of the end face, channel_radius the distance from the
    axis of the channel's side towards the arm.  The larger of two depths:

    * joined: beside the channel, a strip of the arm MIN_BORE_LENGTH wide still lies
      inside the hub.  The arm's surface line at offset e (mm, from its axis, in its plane
      with the axis, away from the axis) crosses the cylinder r from the axis at
      r c / s - e / s - depth above the face (c, s the cosine and sine of the arm's angle
      to `outward`); with e = w (the arm's radius, its deepest line) and r = channel_radius
      + MIN_BORE_LENGTH it must be MIN_BORE_LENGTH under the face;
    * no wedge: the channel's side (parallel to the axis) meets the arm's surface line at
      angle phi round the arm (offset e = w cos phi) at an edge of acos(c cos phi) through
      the material, acute for cos phi > 0.  Every line whose edge would be sharper than
      WEDGE_MIN (cos phi > cos(WEDGE_MIN) / c) crosses the side under the face (r =
      channel_radius, e = w cos(WEDGE_MIN) / c), inside the hub: the edges left over the
      face are at least WEDGE_MIN;
    * keel joined: the foot of the arm's keel (`keel` mm either side of the arm's axis on
      the bed of a printed half, keel_width) reaches MIN_WALL past the channel's side at
      the face (x = depth tan + keel / cos there), so that it is joined to the hub's base
      (on the bed under the face) in one piece."""
    length = float(np.linalg.norm(arm))
    if length < 1e-12:
        return 0.0
    c = float(arm @ outward) / length
    sin = math.sqrt(max(0.0, 1.0 - c * c))
    if c <= 0.0:
        return 0.0          # the arm leaves sideways or inward: its lower half is in the hub
    w = arm_radius
    if sin < 1e-9:
        return math.inf     # straight out along the axis: as deep as the hub allows
    joined = MIN_BORE_LENGTH + ((channel_radius + MIN_BORE_LENGTH) * c - w) / sin
    sharpest = w * min(1.0, math.cos(math.radians(WEDGE_MIN)) / c)
    no_wedge = (channel_radius * c - sharpest) / sin
    keel_joined = ((channel_radius + MIN_WALL) * c - keel) / sin if keel > 0.0 else 0.0
    return max(0.0, joined, no_wedge, keel_joined)


def pin_flat(shaft_radius):
    """Distance (mm) from the axis of the flat a printed pin lies on (PIN_FLAT_ANGLE)."""
    return shaft_radius * math.cos(math.radians(PIN_FLAT_ANGLE))


def pocket_frame(floor, outer, corner=None):
    """Unit vectors (axis, x, y) of a pocket or nut from `floor` to `outer`: x is the
    direction across the axis that hexagons put a corner on (the same for the nut and its
    trap): `corner` (made square to the axis) if given."""
    axis = np.asarray(outer, dtype=float) - np.asarray(floor, dtype=float)
    axis /= np.linalg.norm(axis)
    if corner is not None:
        helper = np.asarray(corner, dtype=float)
    else:
        helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = helper - axis * float(helper @ axis)
    x /= np.linalg.norm(x)
    return axis, x, np.cross(axis, x)


class PinLayout:
    """The part that holds one joint, in the frame of the link that carries it (mm).

    style "pin": head (outer face, inner face, radius), shaft (start, end, radius) from the
    head to the lip, lip (start, end, radius) the snap lip's cylinder, lead_in (start, end,
    start radius, end radius) the cone to the tip, slot (inner end, tip, width): the slot that
    splits the tip, across the pocket frame's x; flat (mm from the axis, towards
    print_down()): the pin is cut flat there to lie on the bed, and as far the other way;
    snap the snap_fit.SnapFit of its tip.  The solid is head + shaft + lip + lead_in - slot
    - what lies farther than `flat` from the axis along print_down().  Screw styles ("M3", "M4"): head, shaft (the screw, to its tail), nut (outer
    face, inner face, width across flats; corner on the pocket frame's x), length (the
    screw's nominal length, mm).
    """

    def __init__(self, style, hw, stack, on_axis, trap_corner=None):
        self.style = style
        self.trap_corner = trap_corner
        toward = stack.toward
        head_out, head_in = stack.head
        catch_out, catch_in = stack.catch
        self.head = (on_axis(head_out), on_axis(head_in), hw.head_radius)
        self.radius = max(hw.head_radius, hw.catch_radius, hw.shaft_radius)
        if style == "pin":
            self.shaft = (on_axis(head_in), on_axis(catch_in), hw.shaft_radius)
            lip_end = catch_in - toward * SNAP_LIP_LENGTH
            self.lip = (on_axis(catch_in), on_axis(lip_end), hw.catch_radius)
            self.lead_in = (on_axis(lip_end), on_axis(catch_out), hw.catch_radius,
                            hw.shaft_radius - SNAP_LEAD_IN)
            self.flat = pin_flat(hw.shaft_radius)
            width = required_slot_width(hw.catch_radius, hw.bore_radius, self.flat)
            lever = max(SNAP_SLOT_LENGTH, required_lever(hw.shaft_radius, hw.catch_radius,
                                                         hw.bore_radius, width, self.flat))
            slot_length = min(lever + hw.catch_height, abs(head_in - catch_out) / 2)
            self.slot = (on_axis(catch_out + toward * slot_length),
                         on_axis(catch_out - toward * BORE_OVERRUN), width)
            self.tip = on_axis(catch_out)
            lead = math.atan2(hw.catch_radius - (hw.shaft_radius - SNAP_LEAD_IN),
                              SNAP_TIP_LENGTH - SNAP_LIP_LENGTH)
            self.snap = SnapFit(hw.shaft_radius, hw.catch_radius, hw.bore_radius, width,
                                slot_length - hw.catch_height, self.flat, lead)
        else:
            self.shaft = (on_axis(head_in), on_axis(stack.tail), hw.shaft_radius)
            self.nut = (on_axis(catch_out), on_axis(catch_in),
                        SCREWS[style]["nut_width"])
            self.length = abs(stack.tail - head_in)
            self.tip = on_axis(stack.tail)

    def print_down(self):
        """Unit vector (the carrier link's frame) that points down onto the bed when a
        printed pin lies on its flat: minus the y of pocket_frame(slot inner end, tip), so
        that the slot (across that frame's x) is vertical."""
        _, _, y = pocket_frame(self.slot[0], self.slot[1])
        return -y

    def capsule(self):
        """(start, end, radius) of a capsule that contains the part."""
        return (self.head[0], self.tip, self.radius)

    def overall_length(self):
        """Length (mm) from the head's outer face to the tip (a screw's tail)."""
        return float(np.linalg.norm(self.tip - self.head[0]))

    def axis(self):
        """(point, unit direction) of the joint axis, from the head to the tip."""
        direction = self.tip - self.head[0]
        return self.head[0], direction / np.linalg.norm(direction)
