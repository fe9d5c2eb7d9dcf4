# SPDX-License-Identifier: GPL-3.0-or-later
"""The snap fit of a printed pin in closed form (mm, N, MPa): how far its split tip must
close to pass the bore, the strain that takes, and the force to push it in.

Geometry (the pin's cross-section, x across the slot, y along it, the axis at the origin):
the tip is split by a slot of width s into two prongs; the snap lip (radius r_lip) stands
out over the shaft (radius r), the bore has radius r_b < r_lip; the pin is printed lying on
a flat at y = -f (f < r), so every section is cut there.  A prong is the region

    x >= s/2,  y >= -f,  x^2 + y^2 <= rho^2      (rho = r on the shaft, r_lip on the lip)

Interference, in every direction.  Closing a prong by delta (a shift towards the other one)
moves a lip point (x, y) to (x - delta, y); its distance from the axis squared is
rho^2 - 2 x delta + delta^2 on the arc, largest where x is smallest: at the slot's edge,
x = s/2, y = sqrt(r_lip^2 - s^2/4) (the flat's corners, at |y| = f, are nearer).  The lip
passes the bore iff that corner does:

    (s/2 - delta)^2 + r_lip^2 - s^2/4 <= r_b^2
    <=>  delta >= delta_min = (s - sqrt(s^2 - 4 g)) / 2,   g = r_lip^2 - r_b^2,

which needs s >= 2 sqrt(g): a narrower slot cannot let the lip through however far the
prongs close (the lip still interferes by sqrt(r_lip^2 - s^2/4) - r_b at the slot's edges).

Strain.  A prong is a cantilever of length L (from the slot's root to the lip's inner face,
the shortest lever: the bore first presses there) with the tip deflection delta imposed.
Euler-Bernoulli: M(root) = 3 E I delta / L^2, so the largest strain is

    eps = M c / (E I) = 3 c delta / L^2,

c the distance from the section's centroid to its farthest fibre across the slot; it does
not depend on E or I.  The section's area, centroid and second moment I (about the
centroidal axis along y) are integrals of x^k h(x) over [s/2, r], h(x) the section's
height sqrt(r^2 - x^2) + min(f, sqrt(r^2 - x^2)), with the antiderivatives of
x^k sqrt(r^2 - x^2) (k = 0, 1, 2) below: exact, no sampling.

Force.  Each prong pushes on the bore with P = 3 E I delta / L^3.  Over the lead-in cone
(half-angle phi to the axis, friction mu) the axial force is 2 P (tan phi + mu) /
(1 - mu tan phi); sliding on through the bores it is 2 mu P.  PLA: E = 3500 MPa, a safe
strain of 2 % for a snap that is assembled once (MAX_STRAIN), mu = 0.3.
"""

import math

__all__ = ["ProngSection", "SnapFit", "prong_section", "required_slot_width",
           "required_lever", "PLA_MODULUS", "MAX_STRAIN", "DESIGN_STRAIN", "FRICTION",
           "SLOT_MARGIN"]

#: Young's modulus of printed PLA (MPa = N/mm^2).
PLA_MODULUS = 3500.0
#: Largest elastic strain a PLA snap may take (assembled once).
MAX_STRAIN = 0.02
#: Strain the design aims at (below MAX_STRAIN, for the scatter of printed parts).
DESIGN_STRAIN = 0.017
#: Friction coefficient PLA on PLA.
FRICTION = 0.3
#: Slot width (mm) beyond the narrowest that lets the lip through, so that the prongs do
#: not have to close the slot completely.
SLOT_MARGIN = 0.4


def _root_terms(r, x):
    """Antiderivatives of x^k sqrt(r^2 - x^2) at x, k = 0, 1, 2 (|x| <= r)."""
    x = max(-r, min(r, x))
    root = math.sqrt(max(0.0, r * r - x * x))
    angle = math.asin(x / r)
    return ((x * root + r * r * angle) / 2.0,
            -root ** 3 / 3.0,
            (x * (2.0 * x * x - r * r) * root + r ** 4 * angle) / 8.0)


class ProngSection:
    """One prong's cross-section (mm): area (mm^2), centroid (x, mm from the axis),
    inertia (mm^4, about the centroidal axis along the slot), fibre (mm, farthest fibre
    from the centroid across the slot)."""

    def __init__(self, area, centroid, inertia, fibre):
        self.area, self.centroid, self.inertia, self.fibre = area, centroid, inertia, fibre


def prong_section(radius, slot_width, flat):
    """ProngSection of {x >= slot_width/2, y >= -flat, x^2 + y^2 <= radius^2} (mm)."""
    r, a, f = float(radius), float(slot_width) / 2.0, float(flat)
    if not (0.0 <= a < r and 0.0 < f):
        raise ValueError(f"a prong needs 0 <= slot/2 < radius and a positive flat (got "
                         f"radius {r:g}, slot {2 * a:g}, flat {f:g} mm)")
    knee = math.sqrt(max(0.0, r * r - f * f))   # where the flat meets the circle
    moments = [0.0, 0.0, 0.0]

    def add(lo, hi, factor, with_flat):
        if hi <= lo:
            return
        upper, lower = _root_terms(r, hi), _root_terms(r, lo)
        for k in range(3):
            moments[k] += factor * (upper[k] - lower[k])
            if with_flat:
                moments[k] += f * (hi ** (k + 1) - lo ** (k + 1)) / (k + 1)

    # x in [a, knee]: height sqrt(r^2 - x^2) + f; x in [knee, r]: 2 sqrt(r^2 - x^2)
    add(a, max(a, knee), 1.0, True)
    add(max(a, knee), r, 2.0, False)
    area = moments[0]
    centroid = moments[1] / area
    inertia = moments[2] - centroid * centroid * area
    return ProngSection(area, centroid, inertia, max(centroid - a, r - centroid))


def required_slot_width(lip_radius, bore_radius, margin=SLOT_MARGIN):
    """Slot width (mm) that lets the lip through the bore (2 sqrt(g), see the module
    docstring) plus `margin`."""
    g = lip_radius ** 2 - bore_radius ** 2
    return 2.0 * math.sqrt(max(0.0, g)) + margin


def _closing(lip_radius, bore_radius, slot_width):
    """delta_min (mm), or math.inf when the slot is too narrow."""
    g = lip_radius ** 2 - bore_radius ** 2
    if g <= 0.0:
        return 0.0
    disc = slot_width ** 2 - 4.0 * g
    return math.inf if disc < 0.0 else (slot_width - math.sqrt(disc)) / 2.0


def required_lever(pin_radius, lip_radius, bore_radius, slot_width, flat,
                   strain=DESIGN_STRAIN):
    """Shortest cantilever (mm) whose strain stays at `strain`: sqrt(3 c delta / strain)."""
    delta = _closing(lip_radius, bore_radius, slot_width)
    if not math.isfinite(delta):
        raise ValueError(f"a slot of {slot_width:g} mm cannot let a lip of radius "
                         f"{lip_radius:g} mm through a bore of radius {bore_radius:g} mm")
    section = prong_section(pin_radius, slot_width, flat)
    return math.sqrt(3.0 * section.fibre * delta / strain)


class SnapFit:
    """The snap fit of one pin: closing (delta, mm per prong), interference (mm: how far
    the lip's worst point stands out of the bore with the slot fully closed; <= 0 when it
    passes), strain (largest elastic strain, a fraction), prong (ProngSection), lever
    (mm), push_force (N per prong at delta), insertion_force (N, axial, over the lead-in),
    sliding_force (N, axial, through the bores), passes (slot wide enough and strain at
    most MAX_STRAIN)."""

    def __init__(self, pin_radius, lip_radius, bore_radius, slot_width, lever, flat,
                 lead_in_angle, modulus=PLA_MODULUS, friction=FRICTION):
        self.slot_width = float(slot_width)
        self.lever = float(lever)
        half = self.slot_width / 2.0
        self.interference = math.sqrt(max(0.0, lip_radius ** 2 - half ** 2)) - bore_radius
        self.closing = _closing(lip_radius, bore_radius, self.slot_width)
        self.prong = prong_section(pin_radius, self.slot_width, flat)
        if math.isfinite(self.closing):
            self.strain = 3.0 * self.prong.fibre * self.closing / self.lever ** 2
            self.push_force = (3.0 * modulus * self.prong.inertia * self.closing
                               / self.lever ** 3)
        else:
            self.strain = self.push_force = math.inf
        t = math.tan(lead_in_angle)
        self.insertion_force = 2.0 * self.push_force * (t + friction) / (1.0 - friction * t)
        self.sliding_force = 2.0 * friction * self.push_force
        self.passes = self.interference <= 0.0 and self.strain <= MAX_STRAIN

    def text(self):
        return (f"snap: prongs close {self.closing:.2f} mm, strain {100 * self.strain:.1f} %"
                f", push-in {self.insertion_force:.0f} N (then {self.sliding_force:.0f} N)")
