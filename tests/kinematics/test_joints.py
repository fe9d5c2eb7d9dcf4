# SPDX-License-Identifier: GPL-3.0-or-later
"""The joints of the printed links (kinematics.bodies): hubs, bores, pockets and the pin (or
screw and nut) that holds each joint, checked in the base frame on the paper's designs for
every joint style.

Each joint j is read along its axis in the base frame (kinematics.clearance.link_home_frames:
a point p of link i is at origin_i + R_i p): link j-1 (the first link: its hub_next, its
pocket for the tip or nut, and the pin it carries) and link j (the second: its hub_own and
its head pocket) must stack coaxially with the axial gap between the hubs, the head and the
tip (or nut) flush with the end faces, half the gap of play under each, so that no part can
slide further than the axial gap; the head and the snap lip (or the nut) must be wider than
the bore.  The ISO values of the screw table are checked against the standards (ISO 4762
socket head cap screws, ISO 273 medium clearance holes, DIN 974-1 counterbores, ISO 4032
hexagon nuts).
"""

import math
import os
import re
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))

from kinematics.bodies import (JOINT_STYLES, MIN_BORE_LENGTH, MIN_WALL,  # noqa: E402
                               SCREW_LENGTHS, SCREWS, LinkDimensions, LinkLayout,
                               PhysicalParameters, WEDGE_MIN, _channel_flare, _channel_reach,
                               _knuckle_depth,
                               check_dimensions,
                               link_dimensions, pocket_frame, screw_length)
from kinematics.clearance import body_model, link_home_frames  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)

EPS = 1e-8           # mm: rounding of positions of a few hundred mm through the frames
JOINT_LENGTHS = (41.0, 25.0)     # the CAD default and a short one (shorter screws)


# --- designs ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def paper_mechanisms():
    return {"bennett": (bennett_mechanism(), BENNETT_DEMO_SCALE),
            "6r": (six_r_mechanism(), SIX_R_DEMO_SCALE)}


class Design:
    """A paper example's links at a joint length and style: mechanism, scale, dims (the
    LinkDimensions), layouts, frames (origins, rotations), axes (unit joint directions)."""

    def __init__(self, mechanism, scale, joint_length, style, **physical):
        design = mechanism.get_design(scale, joint_length)
        self.mechanism, self.scale, self.joint_length = mechanism, scale, joint_length
        self.physical = PhysicalParameters(joint_style=style, **physical)
        self.dims = link_dimensions(design.dh, design.connection_points, self.physical)
        self.layouts = [LinkLayout(d) for d in self.dims]
        self.frames = link_home_frames(mechanism, scale)
        self.axes = mechanism.joint_axes()[:, :3]
        self.n = len(self.dims)

    def base(self, link, p):
        """A point of link `link` (its local frame) in the base frame."""
        origins, rotations = self.frames
        return origins[link] + rotations[link] @ np.asarray(p, dtype=float)


@pytest.fixture(scope="module", params=[(name, length, style) for name in ("bennett", "6r")
                                        for length in JOINT_LENGTHS for style in JOINT_STYLES],
                ids=lambda p: f"{p[0]}-{p[1]:g}mm-{p[2]}")
def design(request, paper_mechanisms):
    name, length, style = request.param
    mechanism, scale = paper_mechanisms[name]
    return Design(mechanism, scale, length, style)


class JointView:
    """Joint j of a Design read along its axis: t(P) the signed position (mm) of a base
    point from the first link's outer end towards the second's, radial(P) its distance from
    the axis; first/second the two links' layouts."""

    def __init__(self, design, j):
        self.design, self.j = design, j
        self.i_first, self.i_second = (j - 1) % design.n, j
        self.first = design.layouts[self.i_first]
        self.second = design.layouts[self.i_second]
        self.point = design.frames[0][j]             # DH origin of link j: on axis j
        self.g = design.axes[j]
        f_out = self.along(self.on_first(self.first.hub_next[0]))
        s_out = self.along(self.on_second(self.second.hub_own[0]))
        self.sign = 1.0 if s_out > f_out else -1.0
        self.origin = f_out

    def on_first(self, p):
        return self.design.base(self.i_first, p)

    def on_second(self, p):
        return self.design.base(self.i_second, p)

    def along(self, P):
        return float((P - self.point) @ self.g)

    def t(self, P):
        return self.sign * (self.along(P) - self.origin)

    def radial(self, P):
        rel = P - self.point
        return float(np.linalg.norm(rel - (rel @ self.g) * self.g))


def joints(design):
    return [JointView(design, j) for j in range(design.n)]


def pocket_circumradius(kind, size):
    return size if kind == "round" else size / math.sqrt(3)


# --- the ISO table ----------------------------------------------------------------------------

def test_screw_table_has_the_iso_values():
    """ISO 4762 (thread d, head diameter dk, head height k), ISO 273 medium series
    (clearance hole), DIN 974-1 (counterbore for ISO 4762 heads), ISO 4032 (nut width
    across flats s, height m)."""
    iso = {"M3": (3.0, 3.4, 5.5, 3.0, 6.5, 5.5, 2.4),
           "M4": (4.0, 4.5, 7.0, 4.0, 8.0, 7.0, 3.2)}
    keys = ("thread", "hole", "head_diameter", "head_height", "counterbore", "nut_width",
            "nut_height")
    assert set(SCREWS) == set(iso) and set(JOINT_STYLES) == {"pin", *iso}
    for style, values in iso.items():
        assert SCREWS[style] == dict(zip(keys, values)), style


def test_screw_lengths_and_the_choice_of_one():
    """SCREW_LENGTHS is the increasing ISO 4762 series; screw_length is the shortest of at
    least the length needed (a standard length itself included); beyond the longest it is
    a ValueError that says so."""
    assert list(SCREW_LENGTHS) == sorted(set(SCREW_LENGTHS))
    assert SCREW_LENGTHS[:5] == (6, 8, 10, 12, 16) and SCREW_LENGTHS[-1] == 120
    for needed in list(np.linspace(0.1, 120.0, 397)) + [float(x) for x in SCREW_LENGTHS]:
        expected = min(x for x in SCREW_LENGTHS if x >= needed - 1e-9)
        assert screw_length(needed) == expected
    for needed in (120.01, 121.0, 500.0):
        with pytest.raises(ValueError, match=r"no standard screw .*\(longest 120 mm\)"):
            screw_length(needed)


# --- the joints of the paper designs ------------------------------------------------------------

def test_joint_parts_lie_on_the_joint_axis(design):
    """Every end of a hub, bore, pocket, knuckle centre and pin part at a joint lies on the
    joint's axis in the base frame (both links' frames agree)."""
    for jv in joints(design):
        a, b, pin = jv.first, jv.second, jv.first.pin
        points = [jv.on_first(p) for p in (a.hub_next[0], a.hub_next[1], *a.bores[1][:2],
                                            *a.pockets[1][:2], a.knuckles[1])]
        points += [jv.on_second(p) for p in (b.hub_own[0], b.hub_own[1], *b.bores[0][:2],
                                             *b.pockets[0][:2], b.knuckles[0])]
        parts = [pin.head[:2], pin.shaft[:2], (pin.tip,)]
        parts += [pin.lip[:2], pin.lead_in[:2]] if pin.style == "pin" else [pin.nut[:2]]
        points += [jv.on_first(p) for part in parts for p in part]
        for P in points:
            assert jv.radial(P) <= EPS, (jv.j, P)
        point, direction = pin.axis()
        assert abs(float((design.base(jv.i_first, point + direction) - jv.on_first(point))
                         @ jv.g)) == pytest.approx(1.0)


def test_hubs_stack_with_the_axial_gap(design):
    """The hubs of a joint have the hub radius, do not overlap, and are apart by exactly the
    axial gap, at the middle of the joint segment, which is the design's joint length; the
    knuckles (the arms' ends) are in their hubs."""
    gap = design.physical.axial_gap
    for jv in joints(design):
        f_out, f_in = (jv.t(jv.on_first(p)) for p in jv.first.hub_next[:2])
        s_out, s_in = (jv.t(jv.on_second(p)) for p in jv.second.hub_own[:2])
        assert jv.first.hub_next[2] == jv.second.hub_own[2] == design.physical.hub_radius
        assert f_out == pytest.approx(0.0, abs=EPS)
        assert s_out == pytest.approx(design.joint_length, abs=1e-6)
        assert 0 < f_in < s_in < s_out
        assert s_in - f_in == pytest.approx(gap, abs=EPS)
        assert (f_in + s_in) / 2 == pytest.approx(s_out / 2, abs=EPS)
        # (at the end face itself when the arm leaves sideways or inward: depth 0)
        assert -EPS <= jv.t(jv.on_first(jv.first.knuckles[1])) < f_in
        assert s_in < jv.t(jv.on_second(jv.second.knuckles[0])) <= s_out + EPS


def catch_faces(jv):
    """t of the outer and inner face of the part that catches at the first link: the pin's
    tip and snap lip, or the nut."""
    pin = jv.first.pin
    if pin.style == "pin":
        return jv.t(jv.on_first(pin.tip)), jv.t(jv.on_first(pin.lip[0]))
    return jv.t(jv.on_first(pin.nut[0])), jv.t(jv.on_first(pin.nut[1]))


def test_head_and_tip_are_flush_with_play_under_them(design):
    """The head's outer face is flush with the second link's end face and the tip (or the
    nut's outer face) with the first link's; each sits in its pocket, between the pocket's
    floor and the end face, half the axial gap from the floor; the pockets run out past the
    end faces, but a printed pin's tip pocket with no channel (under an arm that leaves
    that face outward: the arm is the tip's stop), which ends at the face."""
    play = design.physical.axial_gap / 2
    for jv in joints(design):
        pin = jv.first.pin
        end_first = 0.0
        end_second = jv.t(jv.on_second(jv.second.hub_own[0]))
        head_out, head_in = (jv.t(jv.on_first(p)) for p in pin.head[:2])
        catch_out, catch_in = catch_faces(jv)
        head_floor, head_pocket_out = (jv.t(jv.on_second(p)) for p in jv.second.pockets[0][:2])
        catch_floor, catch_pocket_out = (jv.t(jv.on_first(p)) for p in jv.first.pockets[1][:2])
        assert head_out == pytest.approx(end_second, abs=EPS)
        assert catch_out == pytest.approx(end_first, abs=EPS)
        assert head_floor < head_in < head_out <= head_pocket_out - 0.5
        if pin.style == "pin" and jv.first.channels[1] is None:
            assert catch_pocket_out == pytest.approx(catch_out, abs=EPS)
        else:
            assert catch_pocket_out + 0.5 <= catch_out + EPS
        assert catch_out < catch_in < catch_floor
        assert head_in - head_floor == pytest.approx(play, abs=EPS)
        assert catch_floor - catch_in == pytest.approx(play, abs=EPS)
        assert head_out - head_in == pytest.approx(
            design.physical.pin_head_height if pin.style == "pin"
            else SCREWS[pin.style]["head_height"], abs=EPS)


def test_joint_holds_axially(design):
    """Along the axis each part of the joint -- first link A, second link B, pin (or screw
    with its nut) C -- can move only until it meets another (the rest held): A towards B
    until the hubs meet, A away until its pocket floor meets the lip (nut), B towards A
    until the hubs meet, B away until its pocket floor meets the head, C either way until
    its lip (nut) or head meets a floor.  Every such travel is positive (the joint turns
    freely) and at most the axial gap, which is under 1 mm; pushing the pin along, A and B
    still part by at most the axial gap."""
    gap = design.physical.axial_gap
    assert 0 < gap < 1.0
    for jv in joints(design):
        a_face = jv.t(jv.on_first(jv.first.hub_next[1]))
        b_face = jv.t(jv.on_second(jv.second.hub_own[1]))
        a_floor = jv.t(jv.on_first(jv.first.pockets[1][0]))      # faces towards B
        b_floor = jv.t(jv.on_second(jv.second.pockets[0][0]))    # faces towards A
        c_catch = catch_faces(jv)[1]                             # lip or nut, faces B
        c_head = jv.t(jv.on_first(jv.first.pin.head[1]))         # faces A
        travels = {"A to B": b_face - a_face, "A away": a_floor - c_catch,
                   "B to A": b_face - a_face, "B away": c_head - b_floor,
                   "C to B": a_floor - c_catch, "C to A": c_head - b_floor}
        for name, travel in travels.items():
            assert 0 < travel <= gap + EPS, (jv.j, name, travel)
        assert (a_floor - c_catch) + (c_head - b_floor) <= gap + EPS      # A, B apart


def test_bores_heads_and_lips(design):
    """The bores run through both hubs with the style's radius (pin + clearance, or ISO 273
    hole / 2); the shaft turns in them; the head and the lip (or the nut) are wider than
    the bore, so they catch, and narrower than their pockets, so they fit."""
    phys = design.physical
    style = phys.joint_style
    for jv in joints(design):
        pin = jv.first.pin
        bore_first, bore_second = jv.first.bores[1], jv.second.bores[0]
        expected = (phys.pin_radius + phys.clearance if style == "pin"
                    else SCREWS[style]["hole"] / 2)
        assert bore_first[2] == pytest.approx(expected) and bore_second[2] == bore_first[2]
        bore = bore_first[2]
        f = sorted(jv.t(jv.on_first(p)) for p in bore_first[:2])
        s = sorted(jv.t(jv.on_second(p)) for p in bore_second[:2])
        hub_f = sorted(jv.t(jv.on_first(p)) for p in jv.first.hub_next[:2])
        hub_s = sorted(jv.t(jv.on_second(p)) for p in jv.second.hub_own[:2])
        assert f[0] < hub_f[0] and f[1] > hub_f[1] and s[0] < hub_s[0] and s[1] > hub_s[1]
        assert pin.shaft[2] < bore < pin.head[2]
        head_kind, head_size = jv.second.pockets[0][2:]
        catch_kind, catch_size = jv.first.pockets[1][2:]
        assert head_kind == "round"
        if style == "pin":
            assert pin.shaft[2] == phys.pin_radius
            assert pin.head[2] == phys.pin_head_radius
            assert head_size == pytest.approx(phys.pin_head_radius + phys.clearance)
            assert pin.lip[2] == pytest.approx(phys.pin_radius + phys.snap_lip)
            assert pin.lip[2] > bore                       # snap_lip > clearance: it catches
            assert catch_kind == "round" and pin.lip[2] < catch_size
            assert pin.lead_in[2] == pin.lip[2] and pin.lead_in[3] < pin.shaft[2]
        else:
            iso = SCREWS[style]
            assert pin.shaft[2] == iso["thread"] / 2 and pin.head[2] == iso["head_diameter"] / 2
            assert head_size == iso["counterbore"] / 2
            assert catch_kind == "hex"
            assert catch_size == pytest.approx(iso["nut_width"] + 2 * phys.clearance)
            assert pin.nut[2] == iso["nut_width"]
            assert pin.nut[2] / 2 > bore                    # the nut's flats rest on the floor
        assert pin.head[2] < pocket_circumradius(head_kind, head_size)


def test_pockets_leave_walls_and_bore(design):
    """Every pocket fits inside its hub with MIN_WALL round it and leaves at least
    MIN_BORE_LENGTH of bore between its floor and the hub's inner end."""
    hub = design.physical.hub_radius
    for jv in joints(design):
        for kind, size in (jv.second.pockets[0][2:], jv.first.pockets[1][2:]):
            assert pocket_circumradius(kind, size) + MIN_WALL <= hub + 1e-12
        head_floor = jv.t(jv.on_second(jv.second.pockets[0][0]))
        catch_floor = jv.t(jv.on_first(jv.first.pockets[1][0]))
        b_face = jv.t(jv.on_second(jv.second.hub_own[1]))
        a_face = jv.t(jv.on_first(jv.first.hub_next[1]))
        assert head_floor - b_face >= MIN_BORE_LENGTH - EPS
        assert a_face - catch_floor >= MIN_BORE_LENGTH - EPS


def test_screw_length_and_nut_trap(design):
    """Screw joints: the length is a standard one, long enough from under the head to the
    nut's outer face and the next shorter one would not be; the screw ends past the nut
    and inside the first link's channel; the nut sits in its hex trap (corners aligned,
    inside every flat) and cannot turn in it (its corners reach past the trap's flats)."""
    style = design.physical.joint_style
    if style == "pin":
        return
    c = design.physical.clearance
    iso = SCREWS[style]
    for jv in joints(design):
        pin = jv.first.pin
        head_in = jv.t(jv.on_first(pin.head[1]))
        nut_out, _ = catch_faces(jv)
        needed = head_in - nut_out
        assert pin.length in SCREW_LENGTHS
        assert pin.length >= needed - EPS
        shorter = [x for x in SCREW_LENGTHS if x < pin.length]
        assert not shorter or shorter[-1] < needed
        tail = jv.t(jv.on_first(pin.tip))
        assert tail == pytest.approx(head_in - pin.length, abs=EPS)
        assert np.linalg.norm(pin.shaft[1] - pin.head[1]) == pytest.approx(pin.length)
        assert tail <= nut_out + EPS
        assert jv.t(jv.on_first(jv.first.pockets[1][1])) < tail
        # the nut in its trap
        floor, outer, _, across = jv.first.pockets[1]
        axis, x, y = pocket_frame(floor, outer)
        n_axis, n_x, n_y = pocket_frame(pin.nut[1], pin.nut[0])
        np.testing.assert_allclose(n_axis, axis, atol=1e-12)
        np.testing.assert_allclose(n_x, x, atol=1e-12)
        corner = pin.nut[2] / math.sqrt(3)
        for k in range(6):
            p = corner * (math.cos(k * math.pi / 3) * n_x + math.sin(k * math.pi / 3) * n_y)
            for m in range(6):                     # the trap's flats face 30 + 60 m deg
                normal = (math.cos(math.pi / 6 + m * math.pi / 3) * x
                          + math.sin(math.pi / 6 + m * math.pi / 3) * y)
                assert p @ normal < across / 2
        assert corner > (iso["nut_width"] + 2 * c) / 2


# --- capsules ------------------------------------------------------------------------------------

def point_segment_distance(p, a, b):
    ab = b - a
    s = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + np.outer(s, ab)), axis=1)


def circle(centre, axis, radius, count=36):
    axis = axis / np.linalg.norm(axis)
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    phi = np.linspace(0, 2 * math.pi, count, endpoint=False)
    return centre + radius * (np.outer(np.cos(phi), u) + np.outer(np.sin(phi), v))


def surface(start, end, r0, r1=None):
    """Points on the lateral surface and rims of a cylinder (cone: r1 at `end`)."""
    r1 = r0 if r1 is None else r1
    return np.concatenate([circle(start + f * (end - start), end - start, r0 + f * (r1 - r0))
                           for f in np.linspace(0, 1, 9)])


def test_pin_capsule_contains_the_pin(design):
    """The capsule of every pin contains sample points of its head, shaft, lip and lead-in
    (or the screw's head and shaft and the nut's hexagon corners), on their rims and sides;
    and it is not loose: some point is on its surface."""
    for layout in design.layouts:
        pin = layout.pin
        start, end, radius = pin.capsule()
        pts = [surface(*pin.head), surface(*pin.shaft)]
        if pin.style == "pin":
            pts += [surface(*pin.lip), surface(*pin.lead_in)]
        else:
            axis, x, y = pocket_frame(pin.nut[1], pin.nut[0])
            corner = pin.nut[2] / math.sqrt(3)
            pts += [np.array([face + corner * (math.cos(k * math.pi / 3) * x
                                               + math.sin(k * math.pi / 3) * y)
                              for face in pin.nut[:2] for k in range(6)])]
        pts = np.concatenate(pts)
        dist = point_segment_distance(pts, start, end)
        assert dist.max() <= radius + 1e-9
        assert dist.max() == pytest.approx(radius, abs=1e-6)


def test_body_model_pins(paper_mechanisms):
    """body_model: capsules Pin0..Pin{N-1}, one each, pin j carried by link j-1, at that
    link's placed PinLayout capsule; a pair is checked exactly when the two capsules are on
    different links and do not meet at a joint by design (link j's hub_own against link
    j-1's hub_next, link j's hub_own and arm against pin j).  So pin j is never checked
    against link j's hub_own or arm, nor against link j-1, but is checked against every
    capsule of the links that do not share joint j, against link j's other hub and against
    the next pin."""
    for name, (mechanism, scale) in paper_mechanisms.items():
        for style in ("pin", "M3"):
            d = Design(mechanism, scale, 41.0, style)
            model = body_model(mechanism, scale, d.dims)
            n = d.n
            pairs = {frozenset(map(int, p)) for p in model.pairs}
            labels = sorted({nm[0] for nm in model.names if nm[1] == "pin"})
            assert labels == sorted(f"Pin{j}" for j in range(n))

            def caps(link, part=None):
                return [k for k, (lk, nm) in enumerate(zip(model.link, model.names))
                        if lk == link and (part is None or nm[1] == part)]

            for j in range(n):
                pin = [k for k, nm in enumerate(model.names) if nm == (f"Pin{j}", "pin")]
                assert len(pin) == 1
                (p,) = pin
                assert model.link[p] == (j - 1) % n
                start, end, radius = d.layouts[(j - 1) % n].pin.capsule()
                np.testing.assert_allclose(model.start[p], d.base((j - 1) % n, start))
                np.testing.assert_allclose(model.end[p], d.base((j - 1) % n, end))
                assert model.radius[p] == radius
                for b in caps(j, "hub_own") + caps(j, "arm") + caps((j - 1) % n):
                    assert frozenset((p, b)) not in pairs, (name, j, model.names[b])
                for k in range(n):
                    if k not in (j, (j - 1) % n):
                        assert all(frozenset((p, b)) in pairs for b in caps(k)), (name, j, k)
                assert all(frozenset((p, b)) in pairs for b in caps(j, "hub_next"))
                assert all(frozenset((p, b)) in pairs for b in caps(j, "pin"))
            # every other pair of capsules on different links is checked
            contact = set()
            for j in range(n):
                for mine, theirs in (("hub_own", "hub_next"), ("hub_own", "pin"),
                                     ("arm", "pin")):
                    contact |= {frozenset((a, b)) for a in caps(j, mine)
                                for b in caps((j - 1) % n, theirs)}
            expected = {frozenset((a, b)) for a in range(len(model.link))
                        for b in range(a + 1, len(model.link)) if model.link[a] != model.link[b]}
            assert pairs == expected - contact
            assert len(model.pairs) == len(pairs)          # no pair twice


# --- check_dimensions ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def valid_cells(paper_mechanisms):
    """The cells of link 0 of the Bennett design (joint length 41, pin style)."""
    mechanism, scale = paper_mechanisms["bennett"]
    dim = Design(mechanism, scale, 41.0, "pin").dims[0]
    return {f: getattr(dim, f) for f in LinkDimensions.FIELDS}


def with_cells(cells, **changes):
    return LinkDimensions(**{**cells, **changes})


def joint_i_segment(cells, length):
    """Changes that make joint i's segment `length` mm (moving cp0)."""
    return {"cp0": cells["cp1_prev"] - cells["d"] + length}


def joint_next_segment(cells, length):
    """Changes that make joint i+1's segment `length` mm (moving cp0_next)."""
    return {"cp0_next": cells["cp1"] - cells["d_next"] - length}


def test_valid_cells_pass(valid_cells):
    dim = with_cells(valid_cells)
    check_dimensions(dim)
    LinkLayout(dim)


@pytest.mark.parametrize("changes, match", [
    ({"joint_style": "M5"}, r"joint_style must be one of pin, M3, M4 \(got 'M5'\)"),
    ({"joint_style": "PIN"}, r"joint_style .*'PIN'"),
    ({"snap_lip": 0.3}, r"^snap_lip \(0\.3 mm\) must exceed the clearance"),
    ({"snap_lip": 0.2}, r"^snap_lip"),
    ({"snap_lip": 0.0}, r"^snap_lip must be positive"),
    ({"pin_head_radius": 3.8}, r"^pin_head_radius \(3\.8 mm\)"),      # pin + clearance + 0.5
    ({"pin_head_radius": 2.0}, r"^pin_head_radius"),
    ({"hub_radius": 5.25}, r"^hub_radius \(5\.25 mm\) must exceed the widest pocket"),
    ({"snap_lip": 1.5, "pin_radius": 5.0, "pin_head_radius": 6.0, "hub_radius": 7.5},
     r"^hub_radius"),                                                # tip pocket 6.8 widest
    ({"snap_lip": 2.5}, r"^snap_lip \(2\.5 mm\) needs a slot"),      # prongs too thin
    ({"joint_style": "M4", "hub_radius": 5.15}, r"^hub_radius"),     # hex corners 4.39
    ({"joint_style": "M3", "hub_radius": 4.3}, r"^hub_radius"),      # hex corners 3.52
    ({"clearance": 0.0}, r"^clearance must be positive"),
    ({"axial_gap": -0.1}, r"^axial_gap must be positive"),
    ({"pin_radius": 0.0}, r"^pin_radius must be positive"),
    ({"arm_radius": -1.0}, r"^arm_radius must be positive"),
    ({"pin_head_height": 0.0}, r"^pin_head_height must be positive"),
    ({"a": -1.0}, r"^a must not be negative"),
    ({"a": math.nan}, r"^a is not a finite number"),
    ({"hub_radius": math.inf}, r"^hub_radius is not a finite number"),
    ({"cp0": -math.inf}, r"^cp0 is not a finite number"),
    ({"alpha": math.nan}, r"^alpha is not a finite number"),
    ({"axial_gap": math.nan}, r"^axial_gap is not a finite number"),
])
def test_bad_cells_are_named(valid_cells, changes, match):
    """Each bad cell is a ValueError whose message names it; LinkLayout refuses it too."""
    dim = with_cells(valid_cells, **changes)
    with pytest.raises(ValueError, match=match):
        check_dimensions(dim)
    with pytest.raises(ValueError, match=match):
        LinkLayout(dim)


def test_thresholds_are_where_the_parts_need_them(valid_cells):
    """Just past each limit the cells pass: the limits are those of the parts (pin head
    over the bore plus 0.5 mm, widest pocket plus MIN_WALL, each hub's pocket depth plus
    play plus MIN_BORE_LENGTH, a snap slot that leaves MIN_WALL prongs) and not stricter;
    the pin cells do not matter for screws."""
    c = valid_cells
    for ok in ({"snap_lip": c["clearance"] + 0.01},
               {"pin_head_radius": c["pin_radius"] + c["clearance"] + 0.51},
               {"hub_radius": c["pin_head_radius"] + c["clearance"] + MIN_WALL + 0.01},
               {"snap_lip": 1.5, "pin_radius": 5.0, "pin_head_radius": 6.0,
                "hub_radius": 5 + 1.5 + 0.3 + MIN_WALL + 0.01},
               {"joint_style": "M4", "hub_radius": 7.6 / math.sqrt(3) + MIN_WALL + 0.01},
               {"joint_style": "M3", "hub_radius": 6.1 / math.sqrt(3) + MIN_WALL + 0.01},
               {"joint_style": "M3", "pin_head_radius": 1.0, "snap_lip": 0.1,
                "pin_radius": 9.0}):
        LinkLayout(with_cells(c, **ok))


@pytest.mark.parametrize("style", JOINT_STYLES)
@pytest.mark.parametrize("which", ["joint i", "joint i+1"])
def test_short_joint_segment_is_named(valid_cells, style, which):
    """A joint segment shorter than two hubs of (deepest pocket + half the gap of play +
    MIN_BORE_LENGTH) plus the axial gap is refused naming the joint, either way round; just
    longer it passes."""
    c = {**valid_cells, "joint_style": style}
    if style == "pin":
        deepest = max(c["pin_head_height"], 2.4)            # head, or the snap tip
    else:
        deepest = max(SCREWS[style]["head_height"], SCREWS[style]["nut_height"])
    limit = 2 * (deepest + c["axial_gap"] / 2 + MIN_BORE_LENGTH) + c["axial_gap"]
    segment = joint_i_segment if which == "joint i" else joint_next_segment
    for sign in (1.0, -1.0):
        with pytest.raises(ValueError, match=rf"^the joint segment of {re.escape(which)} "
                                             rf"\({limit - 0.05:g} mm\) is too short"):
            check_dimensions(with_cells(c, **segment(c, sign * (limit - 0.05))))
        LinkLayout(with_cells(c, **segment(c, sign * (limit + 0.05))))


def test_too_long_screw_is_refused(valid_cells):
    """A joint segment needing a screw over 120 mm (the segment less the head height) is a
    ValueError saying so; for a pin it is fine."""
    c = valid_cells
    for style in ("M3", "M4"):
        needed = 121.0 + SCREWS[style]["head_height"]
        with pytest.raises(ValueError, match="no standard screw"):
            check_dimensions(with_cells(c, joint_style=style, **joint_i_segment(c, needed)))
        with pytest.raises(ValueError, match="no standard screw"):
            check_dimensions(with_cells(c, joint_style=style, **joint_next_segment(c, needed)))
        fits = 120.0 + SCREWS[style]["head_height"]
        assert LinkLayout(with_cells(c, joint_style=style,
                                     **joint_i_segment(c, fits))).pin.length in SCREW_LENGTHS
    LinkLayout(with_cells(c, **joint_i_segment(c, 300.0)))


def test_missing_and_unknown_cells_are_named():
    with pytest.raises(ValueError, match="unknown physical parameters: hub_radiu$"):
        PhysicalParameters(hub_radiu=8.0)
    with pytest.raises(ValueError, match="missing link dimensions: .*cp0_next"):
        LinkDimensions(a=1, alpha=0, d=0, cp0=0, cp1=0, cp1_prev=0, d_next=0)


# --- knuckles ----------------------------------------------------------------------------------

def test_knuckle_depth_zero_sideways_or_inward():
    """An arm that leaves sideways or back into the hub needs no depth (its lower half is
    in the hub), nor does an arm of no length; straight out it is as deep as the hub
    allows (infinite)."""
    out = np.array([0.0, 0.0, 1.0])
    for arm in ((1.0, 0.0, 0.0), (0.0, -3.0, 0.0), (1.0, 0.0, -0.2), (0.0, 0.0, -5.0),
                (2.0, 1.0, -1.0)):
        assert _knuckle_depth(np.array(arm), out, 4.0, 3.0) == 0.0
    assert _knuckle_depth(np.zeros(3), out, 4.0, 3.0) == 0.0
    assert _knuckle_depth(np.array([0.0, 0.0, 2.0]), out, 4.0, 3.0) == math.inf


def test_channel_reach_covers_the_arm_where_it_stands_over_the_face():
    """Brute force over the capsule's surface (knuckle on the face, on the axis, radius K):
    every point over the face lies within the channel's reach of the axis, and the reach
    is the closed form K / |c| + CHANNEL_GAP; an arm within a few degrees of sideways (or
    leaving outward) gets the half width."""
    out = np.array([0.0, 0.0, 1.0])
    knuckle, half_width = 4.6, 8.0
    phi = np.linspace(0.0, 2 * math.pi, 181)
    for degrees in (100.0, 110.0, 120.0, 135.0, 150.0):
        a = math.radians(degrees)
        direction = np.array([math.sin(a), 0.0, math.cos(a)])
        reach = _channel_reach(60.0 * direction, out, knuckle, half_width)
        assert reach == pytest.approx(max(half_width, knuckle / -math.cos(a) + 0.3))
        normal = np.cross(direction, [0.0, 1.0, 0.0])
        binormal = np.cross(direction, normal)
        points = [t * direction + knuckle * (math.cos(p) * normal + math.sin(p) * binormal)
                  for t in np.linspace(0.0, 60.0, 601) for p in phi]
        sphere = np.random.default_rng(0).normal(size=(4000, 3))      # the knuckle's cap
        sphere *= knuckle / np.linalg.norm(sphere, axis=1)[:, None]
        points = np.vstack([np.array(points), sphere])
        over = points[:, 2] > 1e-9
        radial = np.hypot(points[over, 0], points[over, 1])
        assert radial.max() <= reach
    for degrees in (60.0, 90.0, 98.0):       # outward, sideways, nearly sideways
        a = math.radians(degrees)
        arm = 60.0 * np.array([math.sin(a), 0.0, math.cos(a)])
        assert _channel_reach(arm, out, knuckle, half_width) == half_width


def test_knuckle_depth_grows_as_the_arm_points_out():
    """From sideways towards the axis the depth grows (and becomes positive), the arm's
    length does not matter."""
    out = np.array([0.0, 0.0, 1.0])
    angles = np.radians(np.arange(89.0, 0.5, -1.0))     # from the axis
    depths = [_knuckle_depth(np.array([math.sin(a), 0.0, math.cos(a)]), out, 5.3, 4.0)
              for a in angles]
    assert all(b >= a for a, b in zip(depths, depths[1:]))
    positive = [d for d in depths if d > 0]
    assert positive and all(b > a for a, b in zip(positive, positive[1:]))
    assert depths[-1] > 50.0
    for a in angles[::10]:
        arm = np.array([math.sin(a), 0.0, math.cos(a)])
        assert _knuckle_depth(37.0 * arm, out, 5.3, 4.0) == pytest.approx(
            _knuckle_depth(arm, out, 5.3, 4.0))


def test_knuckle_depth_keeps_the_arm_joined_with_no_wedge():
    """Geometric check in 3D of the three rules of _knuckle_depth: the arm (radius w)
    starts on the axis, the returned depth under the end face, the channel's side towards
    the arm (square to the arm's direction seen along the axis) r from the axis.  Its
    surface lines (found by sampling the arm's circle): the deepest one at distance
    r + MIN_BORE_LENGTH from the axis is at least MIN_BORE_LENGTH under the face; every one
    whose edge with the channel's side is sharper than WEDGE_MIN crosses that side under
    the face; the keel's foot (`keel` beside the arm's axis, away from the axis) reaches
    MIN_WALL past the side at the face.  The depth is the least that does all three: one
    holds with equality (or the depth is 0)."""
    rng = np.random.default_rng(12)
    tight = {"joined": 0, "no wedge": 0, "keel": 0, "zero": 0}
    ring = circle(np.zeros(3), np.array([0.0, 0.0, 1.0]), 1.0, 3600)
    for _ in range(400):
        outward = rng.normal(size=3)
        outward /= np.linalg.norm(outward)
        side = np.cross(outward, rng.normal(size=3))
        side /= np.linalg.norm(side)
        angle = rng.uniform(math.radians(2), math.radians(89.5))    # from the axis
        direction = math.cos(angle) * outward + math.sin(angle) * side
        r, w = rng.uniform(1.5, 6.0), rng.uniform(1.5, 6.0)
        keel = rng.uniform(0.0, w) if rng.random() < 0.7 else 0.0
        depth = _knuckle_depth(rng.uniform(5, 100) * direction, outward, r, w, keel)
        assert 0.0 <= depth < math.inf
        face = rng.normal(size=3) * 50                             # the end face's centre
        start = face - depth * outward
        # the arm's surface lines are start + w m + s direction, m a unit normal of it
        normal = np.cross(direction, outward)
        normal /= np.linalg.norm(normal)
        m = ring[:, :1] * np.cross(normal, direction) + ring[:, 1:2] * normal
        deepest = m[np.argmin(m @ outward)]

        def height_at(offset, distance):
            """Height over the face where the line start + offset + s direction is
            `distance` from the axis along `side`."""
            base = start + offset - face
            s = (distance - base @ side) / (direction @ side)
            return float((base + s * direction) @ outward)

        joined = height_at(w * deepest, r + MIN_BORE_LENGTH)
        assert joined <= -MIN_BORE_LENGTH + 1e-9
        edges = np.degrees(np.arccos(np.clip(m @ side, -1.0, 1.0)))  # through the material
        crossings = [height_at(w * line, r) for line in m[edges < WEDGE_MIN]]
        assert max(crossings, default=-1.0) <= 1e-9
        foot = start + keel * deepest - face                        # the keel's far edge
        at_face = float((foot - direction * (foot @ outward) / (direction @ outward)) @ side)
        if keel > 0.0:
            assert at_face >= r + MIN_WALL - 1e-9
        if depth == 0.0:
            tight["zero"] += 1
        elif joined == pytest.approx(-MIN_BORE_LENGTH, abs=1e-9):
            tight["joined"] += 1
        elif keel > 0.0 and at_face == pytest.approx(r + MIN_WALL, abs=1e-9):
            tight["keel"] += 1
        else:
            # the limit line (an edge of exactly WEDGE_MIN) crosses on the face: the
            # sampled lines next to it within one sample's spacing of it
            assert max(crossings) == pytest.approx(0.0, abs=0.02 * w / math.sin(angle))
            tight["no wedge"] += 1
    assert all(count > 10 for count in tight.values()), tight      # every case exercised


def test_channel_flare_stands_square_to_an_inward_arm():
    """The side towards an arm that leaves inward moves out by tan asin |c| per mm: the
    side's normal (in the plane of the axis and the arm) is the arm's direction, so it
    meets the arm at 90 degrees; no flare for an arm that leaves outward or sideways."""
    out = np.array([0.0, 0.0, 1.0])
    for degrees in (91.0, 95.0, 99.0, 120.0):
        a = math.radians(degrees)
        arm = 50.0 * np.array([math.sin(a), 0.0, math.cos(a)])
        flare = _channel_flare(arm, out)
        wall_normal = np.array([1.0, 0.0, -flare])       # the side x = reach + flare z
        wall_normal /= np.linalg.norm(wall_normal)
        np.testing.assert_allclose(wall_normal, arm / 50.0, atol=1e-12)
    for degrees in (30.0, 89.0, 90.0):
        a = math.radians(degrees)
        assert _channel_flare(np.array([math.sin(a), 0.0, math.cos(a)]), out) == 0.0
