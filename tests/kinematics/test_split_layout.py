# SPDX-License-Identifier: GPL-3.0-or-later
"""How a link is printed in two halves (kinematics.bodies.SplitLayout), on the paper's
designs and every joint style: each half lies on a flat with its hub and the arm
horizontal, the two halves' up vectors at most 90 degrees apart, each keeping the side of
the lap below it (its lap face faces up), the lap clear of the hubs, the lap screws and
nuts inside the arm's capsule (so the clearance model still contains every part), with
enough thread in the nut; the keel's limit is the root it claims to be."""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))

from kinematics.bodies import (FLOOR_GAP, JOINT_STYLES, KEEL_LIMIT, KNUCKLE_FACTOR,  # noqa: E402
                               LAP_LENGTH, LAP_MIN_LENGTH, LAP_SCREW, MIN_WALL, PRINT_SLOPE, SCREW_LENGTHS,
                               LinkDimensions, LinkLayout, PhysicalParameters, _keel_limit,
                               link_dimensions, pocket_frame)
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)


@pytest.fixture(scope="module", params=[(name, style) for name in ("bennett", "six_r")
                                        for style in JOINT_STYLES])
def layouts(request):
    name, style = request.param
    mechanism, scale = ((bennett_mechanism(), BENNETT_DEMO_SCALE) if name == "bennett"
                        else (six_r_mechanism(), SIX_R_DEMO_SCALE))
    design = mechanism.get_design(scale, 41.0)
    dims = link_dimensions(design.dh, design.connection_points,
                           PhysicalParameters(joint_style=style))
    return [(d, LinkLayout(d)) for d in dims]


def unit(v):
    return np.asarray(v, dtype=float) / np.linalg.norm(v)


def segment_distance(p, a, b):
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def test_every_link_of_the_paper_designs_splits(layouts):
    for _, layout in layouts:
        assert layout.split is not None, layout.split_reason


def test_each_half_lies_with_its_hub_and_the_arm_horizontal(layouts):
    for dim, layout in layouts:
        own, nxt = layout.split.halves
        arm = unit(layout.knuckles[1] - layout.knuckles[0])
        for half, hub in ((own, layout.hub_own), (nxt, layout.hub_next)):
            axis = unit(hub[1] - hub[0])
            assert abs(float(half.up @ axis)) < 1e-9 and abs(float(half.up @ arm)) < 1e-9
            assert np.linalg.norm(half.up) == pytest.approx(1.0)
            # the bed plane is `flat` under the hub's axis and the arm (both through the
            # knuckle), deep enough for the bore's wall, shallow enough for the slopes
            bore = layout.bores[0 if half is own else 1][2]
            assert half.flat >= bore + MIN_WALL
            assert half.flat <= dim.hub_radius * math.cos(math.radians(PRINT_SLOPE))
            assert half.flat <= KEEL_LIMIT * dim.arm_radius
            assert float((half.knuckle - half.bed_point()) @ half.up) == pytest.approx(
                half.flat)
        assert float(own.up @ nxt.up) >= -1e-12        # at most 90 degrees apart


def test_each_half_keeps_the_side_of_the_lap_below_it(layouts):
    """The lap's normal m: the own half keeps -m, the next half +m; each kept side is the
    one towards its own bed (so its lap face faces up) and the screws cross the lap at
    most 45 degrees from the horizontal in both halves."""
    for _, layout in layouts:
        own, nxt = layout.split.halves
        lap = layout.split.lap
        assert abs(float(lap.normal @ lap.direction)) < 1e-9
        assert own.keep == -1 and nxt.keep == 1
        assert float(own.down() @ lap.normal) <= 1e-12       # own's bed side is -m
        assert float(nxt.down() @ lap.normal) >= -1e-12      # next's bed side is +m
        for half in (own, nxt):
            assert abs(float(lap.normal @ half.up)) <= math.sqrt(0.5) + 1e-12


def test_the_lap_is_clear_of_the_hubs(layouts):
    for dim, layout in layouts:
        lap = layout.split.lap
        for hub in (layout.hub_own, layout.hub_next):
            outer, inner, radius = hub
            for end in (lap.centre - lap.direction * lap.length / 2,
                        lap.centre + lap.direction * lap.length / 2):
                # the lap's cross-section disc at its ends keeps out of the hub cylinder
                assert segment_distance(end, outer, inner) > radius
        assert LAP_MIN_LENGTH <= lap.length <= LAP_LENGTH


def test_lap_screws_and_nuts_are_inside_the_arms_capsule(layouts):
    """Every corner of a lap screw's head and of its nut lies within the arm's capsule
    radius of the arm's segment: the clearance model contains them."""
    for _, layout in layouts:
        start, end, _ = layout.arm
        cap = layout.knuckle_radius
        for screw in layout.split.lap.screws:
            axis, x, y = pocket_frame(screw.head[1], screw.head[0])
            for face in screw.head[:2]:
                for k in range(64):
                    phi = 2 * math.pi * k / 64
                    p = face + screw.head[2] * (math.cos(phi) * x + math.sin(phi) * y)
                    assert segment_distance(p, start, end) <= cap + 1e-9
            axis, x, y = pocket_frame(screw.nut[1], screw.nut[0], screw.corner)
            r = screw.nut[2] / math.sqrt(3)
            for face in screw.nut[:2]:
                for k in range(6):
                    p = face + r * (math.cos(k * math.pi / 3) * x + math.sin(k * math.pi / 3) * y)
                    assert segment_distance(p, start, end) <= cap + 1e-9
            assert screw.length in SCREW_LENGTHS
            assert screw.engagement >= 1.2
            # the screw's tail stays inside the nut's outer face
            tail = screw.head[1] + screw.axis * screw.length
            assert float((tail - screw.nut[0]) @ screw.axis) <= 1e-9
            # material under the head and under the nut
            assert float((screw.head[1] - screw.point) @ -screw.axis) >= MIN_WALL
            assert float((screw.nut[1] - screw.point) @ screw.axis) >= MIN_WALL
            # the slots run across the arm: the nut's flats face their walls (the arm's
            # direction), a corner points along the slot
            assert abs(float(screw.corner @ screw.along)) < 1e-9
            assert abs(float(screw.corner @ screw.axis)) < 1e-9
            assert abs(float(screw.along @ layout.split.lap.direction)) == pytest.approx(1.0)
            nut_corners = screw.nut[2] / math.sqrt(3) * 2
            assert screw.nut[2] < screw.nut_slot[2] < nut_corners     # it cannot turn
            assert screw.head_slot[2] > 2 * screw.head[2]
            # the slots go through the arm's capsule along their length
            assert screw.reach > cap


def test_keel_limit_is_the_root_it_claims():
    """At KEEL_LIMIT the keel's bottom corners lie on the capsule; deeper they would
    leave it."""
    slope = math.radians(PRINT_SLOPE)
    apex = 1.0 / math.cos(slope)

    def corner(h):
        return math.hypot((apex - h) / math.tan(slope), h)

    assert corner(KEEL_LIMIT) == pytest.approx(KNUCKLE_FACTOR)
    assert corner(KEEL_LIMIT + 0.01) > KNUCKLE_FACTOR
    assert _keel_limit(45.0, 1.15) == pytest.approx(
        (math.sqrt(2) + math.sqrt(2 * 1.15 ** 2 - 2)) / 2)


def test_a_short_arm_is_printed_in_one_piece_and_says_why():
    values = dict(a=20, alpha=-90, d=0, cp0=20.5, cp1=20.5, cp1_prev=-20.5, d_next=0,
                  cp0_next=-20.5, joint_style="pin")
    values.update(PhysicalParameters().as_dict())
    layout = LinkLayout(LinkDimensions(**values))
    assert layout.split is None and "lap" in layout.split_reason
    assert LAP_SCREW["name"] == "M2"


def test_a_shallow_exit_keeps_the_keels_foot_where_the_pocket_leaves_a_wall(layouts):
    """Under a shallow exit's channel (LinkLayout.shallow_exits) the keel's foot stays
    (PrintHalf.floor) wherever the pocket, with FLOOR_GAP, leaves MIN_WALL over the bed: the
    nut trap's flats face down (a corner horizontal), a round pocket reaches its radius.
    The foot stands inside the keel on the bed and under the pocket."""
    for dim, layout in layouts:
        shallow = {hub for hub, _ in layout.shallow_exits()}
        for k, half in enumerate(layout.split.halves):
            if k not in shallow:
                assert half.floor is None
                continue
            _, _, kind, size = layout.pockets[k]
            if kind == "hex":
                corner = layout.trap_corner
                assert abs(float(corner @ half.up)) < 1e-9   # flats face up and down
            reach = size / 2 if kind == "hex" else size
            room = half.flat - reach - FLOOR_GAP
            if room < MIN_WALL:
                assert half.floor is None
                continue
            assert half.floor == pytest.approx(reach + FLOOR_GAP)
            width, top = half.keel_foot(dim.arm_radius)
            slope = math.radians(PRINT_SLOPE)
            keel = (dim.arm_radius / math.cos(slope) - half.flat) / math.tan(slope)
            assert 0 < width < keel and top == half.floor
            assert half.flat - top >= MIN_WALL


def test_the_6r_with_m3_screws_keeps_a_foot_under_every_shallow_exit():
    """The collision-free 6R of make demo with M3 screws has three shallow exits (Link0's
    first hub, Link2's and Link3's second): each keeps its keel's foot."""
    from kinematics.collision_free import collision_free_design
    physical = PhysicalParameters(joint_style="M3")
    mechanism = six_r_mechanism()
    found = collision_free_design(mechanism, SIX_R_DEMO_SCALE, physical)
    dims = link_dimensions(mechanism.get_design(found.scale, 41.0).dh,
                           found.connection_points, physical)
    floors = []
    for i, dim in enumerate(dims):
        layout = LinkLayout(dim)
        for hub, _ in layout.shallow_exits():
            floors.append((i, hub, layout.split.halves[hub].floor))
    assert [(i, hub) for i, hub, _ in floors] == [(0, 0), (2, 1), (3, 1)]
    assert all(floor is not None for _, _, floor in floors)
