# SPDX-License-Identifier: GPL-3.0-or-later
"""The snap fit of a printed pin in closed form (mm, N, MPa): how far its split tip must
close to pass the bore, the strain that takes, and the force to push it in.

Geometry (the pin's cross-section, x across the slot, y along it, the axis at the origin):
the tip is split by a slot of width s into two prongs; the snap lip (radius r_lip) stands
out over the shaft (radius r), the bore has radius r_b < r_lip.  The pin is printed lying
on a flat at y = -f and has the same flat on top (f < r_b), so that the slot's edges are
square, not knife edges.  A prong is the region

    x >= s/2,  |y| <= f,  x^2 + y^2 <= rho^2      (rho = r on the shaft, r_lip on the lip)

Interference, in every direction.  Closing a prong by delta (a shift towards the other one)
moves a lip point (x, y) to (x - delta, y).  On the arc its distance from the axis squared
is r_lip^2 - 2 x delta + delta^2, largest where x is smallest: at the arc's ends,
X = sqrt(r_lip^2 - f^2), y = +-f.  On the flats (|y| = f, s/2 <= x <= X) it is
(x - delta)^2 + f^2, at most that of the arc's ends while delta <= (X + s/2) / 2, which
holds for every closing the slot allows (delta <= s/2 < X).  So the lip passes the bore iff
the arc's ends do:

    r_lip^2 - 2 X delta + delta^2 <= r_b^2
    <=>  delta >= delta_min = X - sqrt(X^2 - g),   g = r_lip^2 - r_b^2,

and the prongs can close that far only if the slot is at least 2 delta_min wide (else they
meet first).

Strain.  A prong is a cantilever of length L (from the slot's root to the lip's inner face,
the shortest lever: the bore first presses there) with the tip deflection delta imposed.
Euler-Bernoulli: M(root) = 3 E I delta / L^2, so the largest strain is

    eps = M c / (E I) = 3 c delta / L^2,

c the distance from the section's centroid to its farthest fibre across the slot; it does
not depend on E or I.  The section's area, centroid and second moment I (about the
centroidal axis along y) are integrals of x^k h(x) over [s/2, r], h(x) the section's
height 2 min(f, sqrt(r^2 - x^2)), with the antiderivatives of x^k sqrt(r^2 - x^2)
(k = 0, 1, 2) below: exact, no sampling.

Force.  Each prong pushes on the bore with P = 3 E I delta / L^3.  Over the lead-in cone
(half-angle phi to the axis, friction mu) the axial force is 2 P (tan phi + mu) /
(1 - mu tan phi); sliding on through the bores it is 2 mu P.  PLA: E = 3500 MPa, a safe
strain of 2 % for a snap that is assembled once (MAX_STRAIN), mu = 0.3.
"""

import math

__all__ = ["ProngSection", "SnapFit", "prong_section", "required_closing",
           "required_slot_width",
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
#: Slot width (mm) beyond twice the closing, so that the prongs do not have to close the
#: slot completely.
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
    """ProngSection of {x >= slot_width/2, |y| <= flat, x^2 + y^2 <= radius^2} (mm)."""
    r, a, f = float(radius), float(slot_width) / 2.0, float(flat)
    if not (0.0 <= a < r and 0.0 < f):
        raise ValueError(f"a prong needs 0 <= slot/2 < radius and a positive flat (got "
                         f"radius {r:g}, slot {2 * a:g}, flat {f:g} mm)")
    knee = max(a, math.sqrt(max(0.0, r * r - f * f)))   # where the flats meet the circle
    # x in [a, knee]: height 2 f; x in [knee, r]: 2 sqrt(r^2 - x^2)
    upper, lower = _root_terms(r, r), _root_terms(r, knee)
    moments = [2.0 * f * (knee ** (k + 1) - a ** (k + 1)) / (k + 1)
               + 2.0 * (upper[k] - lower[k]) for k in range(3)]
    area = moments[0]
    centroid = moments[1] / area
    inertia = moments[2] - centroid * centroid * area
    return ProngSection(area, centroid, inertia, max(centroid - a, r - centroid))


def required_closing(lip_radius, bore_radius, flat):
    """delta_min (mm): how far each prong must close for the lip to pass the bore (module
    docstring); math.inf when the flats are no lower than the bore (it cannot pass)."""
    g = lip_radius ** 2 - bore_radius ** 2
    if g <= 0.0:
        return 0.0
    if flat >= bore_radius:
        return math.inf
    x = math.sqrt(max(0.0, lip_radius ** 2 - flat ** 2))
    return x - math.sqrt(x * x - g)


def required_slot_width(lip_radius, bore_radius, flat, margin=SLOT_MARGIN):
    """Slot width (mm) that lets the prongs close by required_closing, plus `margin`."""
    return 2.0 * required_closing(lip_radius, bore_radius, flat) + margin


def required_lever(pin_radius, lip_radius, bore_radius, slot_width, flat,
                   strain=DESIGN_STRAIN):
    """Shortest cantilever (mm) whose strain stays at `strain`: sqrt(3 c delta / strain)."""
    delta = required_closing(lip_radius, bore_radius, flat)
    if not math.isfinite(delta) or 2.0 * delta > slot_width:
        raise ValueError(f"a slot of {slot_width:g} mm cannot let a lip of radius "
                         f"{lip_radius:g} mm through a bore of radius {bore_radius:g} mm")
    section = prong_section(pin_radius, slot_width, flat)
    return math.sqrt(3.0 * section.fibre * delta / strain)


class SnapFit:
    """The snap fit of one pin: closing (delta_min, mm per prong; math.inf when the slot
    is too narrow for it), interference (mm: how far the lip's worst point stands out of the
    bore with the slot fully closed; <= 0 when it passes), strain (largest elastic strain,
    a fraction), prong (ProngSection), lever (mm), push_force (N per prong at delta),
    insertion_force (N, axial, over the lead-in), sliding_force (N, axial, through the
    bores), passes (it can pass, at a strain of at most MAX_STRAIN)."""

    def __init__(self, pin_radius, lip_radius, bore_radius, slot_width, lever, flat,
                 lead_in_angle, modulus=PLA_MODULUS, friction=FRICTION):
        self.slot_width = float(slot_width)
        self.lever = float(lever)
        half = self.slot_width / 2.0
        x = math.sqrt(max(0.0, lip_radius ** 2 - flat ** 2))
        # fully closed (each prong by half the slot): the arc's ends at (x - half, f)
        self.interference = math.hypot(max(0.0, x - half), flat) - bore_radius
        closing = required_closing(lip_radius, bore_radius, flat)
        self.closing = closing if closing <= half else math.inf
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
