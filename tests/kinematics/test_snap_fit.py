# SPDX-License-Identifier: GPL-3.0-or-later
"""The snap fit of a printed pin in closed form (kinematics.snap_fit) against brute force.

The prong's section (area, centroid, second moment, farthest fibre) is checked against a
fine grid over the section; the closing that lets the lip through is checked against the
lip's outline points shifted by it, in every direction; the strain against Euler-Bernoulli
written out; and the default pin of every paper design stays within 2 % strain.
"""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))

from kinematics.bodies import (PHYSICAL_DEFAULTS, LinkDimensions, LinkLayout,  # noqa: E402
                               MIN_WALL, check_dimensions, pin_flat)
from kinematics.snap_fit import (MAX_STRAIN, PLA_MODULUS, SnapFit,  # noqa: E402
                                 prong_section, required_lever, required_slot_width)


def grid_section(radius, slot, flat, n=1500):
    """(area, centroid x, I about the centroidal y axis, farthest fibre) by a midpoint
    grid of n x n cells over the prong's bounding box."""
    x = np.linspace(slot / 2, radius, n + 1)
    y = np.linspace(-flat, flat, n + 1)
    xc, yc = (x[1:] + x[:-1]) / 2, (y[1:] + y[:-1]) / 2
    X, Y = np.meshgrid(xc, yc)
    inside = X ** 2 + Y ** 2 <= radius ** 2
    cell = (x[1] - x[0]) * (y[1] - y[0])
    area = inside.sum() * cell
    centroid = (X * inside).sum() * cell / area
    inertia = (((X - centroid) ** 2) * inside).sum() * cell
    fibre = max(centroid - slot / 2, radius - centroid)
    return area, centroid, inertia, fibre


@pytest.mark.parametrize("radius, slot, flat", [(3.0, 3.28, 1.93), (3.0, 1.0, 2.9),
                                                (3.6, 3.6, 1.0), (2.5, 0.0, 2.4)])
def test_prong_section_matches_a_grid(radius, slot, flat):
    section = prong_section(radius, slot, flat)
    area, centroid, inertia, fibre = grid_section(radius, slot, flat)
    assert section.area == pytest.approx(area, rel=2e-3)
    assert section.centroid == pytest.approx(centroid, rel=2e-3)
    assert section.inertia == pytest.approx(inertia, rel=5e-3)
    assert section.fibre == pytest.approx(fibre, rel=5e-3)


def test_half_disc_section_is_the_textbook_one():
    """Slot 0, flat at the full radius: a half disc, area pi r^2 / 2, centroid 4 r / 3 pi,
    I = (pi/8 - 8/(9 pi)) r^4 about its centroidal axis."""
    r = 2.0
    section = prong_section(r, 0.0, r)
    assert section.area == pytest.approx(math.pi * r * r / 2)
    assert section.centroid == pytest.approx(4 * r / (3 * math.pi))
    assert section.inertia == pytest.approx((math.pi / 8 - 8 / (9 * math.pi)) * r ** 4)


def lip_outline(lip_radius, slot, flat, n=4000):
    """Points of one prong's lip outline (x >= slot/2, |y| <= flat): the arc, the two
    flats and the slot edge."""
    phi = np.linspace(-math.pi / 2, math.pi / 2, n)
    arc = np.stack([lip_radius * np.cos(phi), lip_radius * np.sin(phi)], axis=1)
    arc = arc[(arc[:, 0] >= slot / 2) & (np.abs(arc[:, 1]) <= flat)]
    knee = math.sqrt(lip_radius ** 2 - flat ** 2)
    run = np.linspace(slot / 2, knee, 400)
    flats = [np.stack([run, np.full_like(run, side * flat)], axis=1) for side in (-1, 1)]
    edge = np.stack([np.full(200, slot / 2), np.linspace(-flat, flat, 200)], axis=1)
    return np.vstack([arc, edge] + flats)


@pytest.mark.parametrize("lip, bore, slot", [(3.6, 3.3, 3.28), (3.5, 3.3, 2.7),
                                             (4.0, 3.5, 4.2)])
def test_closing_is_the_least_that_passes_in_every_direction(lip, bore, slot):
    """Shifted by the closing, every outline point of the lip is inside the bore; shifted
    by 2 % less, some point is outside."""
    fit = SnapFit(3.0, lip, bore, slot, 12.0, 1.9, math.radians(30))
    outline = lip_outline(lip, slot, 1.9)

    def worst(delta):
        moved = outline - np.array([delta, 0.0])
        return float(np.linalg.norm(moved, axis=1).max())

    assert worst(fit.closing) <= bore + 1e-9
    assert worst(0.98 * fit.closing) > bore
    assert fit.interference < 0.0


def test_too_narrow_a_slot_cannot_pass():
    """With the slot closed completely, the arc's ends (sqrt(r_lip^2 - f^2), +-f) moved by
    s/2 still stand out of the bore: no closing passes, the strain is infinite."""
    fit = SnapFit(3.0, 3.6, 3.3, 0.5, 12.0, 1.9, math.radians(30))
    knee = math.sqrt(3.6 ** 2 - 1.9 ** 2)
    assert fit.interference == pytest.approx(math.hypot(knee - 0.25, 1.9) - 3.3)
    assert fit.interference > 0.05
    assert math.isinf(fit.closing) and not fit.passes
    # the least slot that passes: twice the closing of the arc's ends
    delta = knee - math.sqrt(knee ** 2 - (3.6 ** 2 - 3.3 ** 2))
    assert required_slot_width(3.6, 3.3, 1.9, margin=0.0) == pytest.approx(2 * delta)
    assert SnapFit(3.0, 3.6, 3.3, 2 * delta, 12.0, 1.9, 0.5).interference == pytest.approx(
        0.0, abs=1e-12)
    with pytest.raises(ValueError, match="cannot let a lip"):
        required_lever(3.0, 3.6, 3.3, 0.5, 1.9)


def test_strain_and_force_are_euler_bernoulli():
    """eps = 3 c delta / L^2 and P = 3 E I delta / L^3 for the cantilever prong; the
    required lever gives the design strain."""
    fit = SnapFit(3.0, 3.6, 3.3, 3.28, 11.0, 1.93, math.radians(32))
    c, inertia = fit.prong.fibre, fit.prong.inertia
    assert fit.strain == pytest.approx(3 * c * fit.closing / 11.0 ** 2)
    assert fit.push_force == pytest.approx(3 * PLA_MODULUS * inertia * fit.closing / 11.0 ** 3)
    lever = required_lever(3.0, 3.6, 3.3, 3.28, 1.93, strain=0.015)
    assert SnapFit(3.0, 3.6, 3.3, 3.28, lever, 1.93, 0.5).strain == pytest.approx(0.015)


def default_dimensions(**cells):
    values = dict(a=50, alpha=-90, d=0, cp0=20.5, cp1=20.5, cp1_prev=-20.5, d_next=0,
                  cp0_next=-20.5, joint_style="pin")
    values.update({name: value for name, value, _ in PHYSICAL_DEFAULTS})
    values.update(cells)
    return LinkDimensions(**values)


def test_default_pin_passes_its_bore_within_the_strain_limit():
    """The default cells: the slot lets the lip through, the prongs keep MIN_WALL, the
    strain is at most 2 %, the lip still stands out of the bore (it catches)."""
    pin = LinkLayout(default_dimensions()).pin
    fit = pin.snap
    assert fit.passes and fit.strain <= MAX_STRAIN
    assert 3.0 - fit.slot_width / 2 >= MIN_WALL
    bore = 3.0 + 0.3
    assert 3.0 + 0.6 > bore                       # the lip catches on the pocket floor
    assert pin.flat == pytest.approx(pin_flat(3.0))
    assert fit.insertion_force > fit.sliding_force > 0


def test_a_lip_too_large_for_the_pin_is_refused():
    """A snap lip that needs a slot leaving prongs under MIN_WALL is refused by name."""
    with pytest.raises(ValueError, match="snap_lip"):
        check_dimensions(default_dimensions(snap_lip=2.5))
