# SPDX-License-Identifier: GPL-3.0-or-later
"""Print preparation on triangle meshes (kinematics.print_layout): the rotation that puts a
direction down, support areas of meshes built here (boxes, tessellated cylinders and discs,
prisms of Gamma and T outlines, tilted boxes) with areas known from their dimensions, the choice
of stable orientations, the certified bed fit and the packing of plates.

The meshes are checked before use: closed (every edge used once each way) and outward
(positive signed volume), so that a wrong mesh cannot make a test pass.
"""

import math

import numpy as np
import pytest

from kinematics.print_layout import (MIN_BASE_AREA, MIN_TIP_ANGLE, OVERHANG_ANGLE,
                                     STABILITY_MARGIN,
                                     bed_fit, choose_orientations, pack_plates,
                                     rotation_down, support_area,
                                     support_volume, hole_walls)

DOWN = np.array([0.0, 0.0, -1.0])


# --- meshes -----------------------------------------------------------------------------------

def check_mesh(vertices, triangles):
    """Assert the mesh is closed and outward; return it as arrays."""
    vertices, triangles = np.asarray(vertices, dtype=float), np.asarray(triangles, dtype=int)
    directed = [(int(t[k]), int(t[(k + 1) % 3])) for t in triangles for k in range(3)]
    assert len(set(directed)) == len(directed)                   # each directed edge once
    assert set(directed) == {(b, a) for a, b in directed}         # and its reverse too
    assert signed_volume(vertices, triangles) > 0                 # outward normals
    return vertices, triangles


def signed_volume(vertices, triangles):
    p = vertices[triangles]
    return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)


def center_of_mass(vertices, triangles):
    """Centre of mass of the solid of uniform density (tetrahedra to the origin)."""
    p = vertices[triangles]
    vol = np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])) / 6
    return (vol[:, None] * p.sum(axis=1) / 4).sum(axis=0) / vol.sum()


def box(size, corner=(0.0, 0.0, 0.0)):
    """Axis-aligned box from `corner` with edge lengths `size`."""
    lo = np.asarray(corner, dtype=float)
    hi = lo + np.asarray(size, dtype=float)
    v = np.array([[(lo, hi)[i & 1][0], (lo, hi)[i >> 1 & 1][1], (lo, hi)[i >> 2 & 1][2]]
                  for i in range(8)])
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2),
             (1, 3, 7, 5)]
    t = [tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))]
    return check_mesh(v, t)


def cylinder(radius, height, segments=48):
    """Tessellated cylinder on the z axis from z = 0 to `height` (a regular polygon prism)."""
    phi = 2 * math.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(phi), radius * np.sin(phi)], axis=1)
    return prism(ring, height)


def ear_clip(polygon):
    """Triangles (index triples) of a simple counter-clockwise polygon."""
    pts = np.asarray(polygon, dtype=float)
    left = list(range(len(pts)))
    out = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    while len(left) > 3:
        for k in range(len(left)):
            i, j, m = left[k - 1], left[k], left[(k + 1) % len(left)]
            if cross(pts[i], pts[j], pts[m]) <= 1e-12:
                continue                                          # reflex or flat corner
            if any(cross(pts[i], pts[j], pts[q]) >= 0 and cross(pts[j], pts[m], pts[q]) >= 0
                   and cross(pts[m], pts[i], pts[q]) >= 0
                   for q in left if q not in (i, j, m)):
                continue                                          # another vertex inside
            out.append((i, j, m))
            left.pop(k)
            break
        else:
            raise AssertionError("not a simple counter-clockwise polygon")
    out.append(tuple(left))
    return out


def prism(polygon, height):
    """The counter-clockwise polygon (x, y) extruded from z = 0 to `height`."""
    pts = np.asarray(polygon, dtype=float)
    n = len(pts)
    v = np.concatenate([np.c_[pts, np.zeros(n)], np.c_[pts, np.full(n, float(height))]])
    caps = ear_clip(pts)
    t = [(a, c, b) for a, b, c in caps] + [(a + n, b + n, c + n) for a, b, c in caps]
    for i in range(n):
        j = (i + 1) % n
        t += [(i, j, j + n), (i, j + n, i + n)]
    return check_mesh(v, t)


def upright_prism(profile, depth):
    """The counter-clockwise profile (x, z) extruded along y over [-depth, 0] (a proper
    rotation of `prism`, so the triangles stay outward)."""
    v, t = prism(profile, depth)
    turn = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # (x, y, z) -> (x, -z, y)
    return check_mesh(v @ turn.T, t)


def rotation_about_y(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_mesh_helpers():
    """The meshes built here have the volumes and centres of mass of their solids."""
    v, t = box((10, 20, 30), (1, 2, 3))
    assert signed_volume(v, t) == pytest.approx(6000.0)
    np.testing.assert_allclose(center_of_mass(v, t), (6, 12, 18), atol=1e-12)
    v, t = cylinder(5.0, 40.0, 48)
    assert signed_volume(v, t) == pytest.approx(24 * 25 * math.sin(2 * math.pi / 48) * 40)
    v, t = upright_prism([(0, 0), (10, 0), (10, 30), (30, 30), (30, 40), (0, 40)], 15)
    assert signed_volume(v, t) == pytest.approx((10 * 40 + 20 * 10) * 15)


# --- rotation_down ------------------------------------------------------------------------------

def rotation_angle(R):
    return math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2)))


@pytest.mark.parametrize("case", ["random", "down", "up", "near up", "near down"])
def test_rotation_down_is_the_smallest_proper_rotation(case):
    """R is orthonormal with det 1, turns d onto (0, 0, -1), by the angle between them."""
    rng = np.random.default_rng(3)
    ds = {"random": rng.normal(size=(100, 3)) * rng.uniform(0.01, 100, size=(100, 1)),
          "down": [(0.0, 0.0, -1.0), (0.0, 0.0, -7.5)],
          "up": [(0.0, 0.0, 1.0), (0.0, 0.0, 3.0)],
          "near up": [(1e-5, 0.0, 1.0), (0.0, -3e-7, 1.0), (1e-13, 1e-13, 1.0)],
          "near down": [(1e-5, 0.0, -1.0), (0.0, 1e-13, -1.0)]}[case]
    for d in np.asarray(ds, dtype=float):
        R = rotation_down(d)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        unit = d / np.linalg.norm(d)
        # within 1e-12 of +-1 in cosine (1.5e-6 rad) the exact identity or half turn is used
        np.testing.assert_allclose(R @ unit, DOWN, atol=1e-12 if case == "random" else 2e-6)
        assert rotation_angle(R) == pytest.approx(math.acos(np.clip(unit @ DOWN, -1, 1)),
                                                  abs=1e-6)


# --- support_area -------------------------------------------------------------------------------

def test_box_on_a_face_needs_no_support():
    """A box stands on any of its faces without support (the bottom is on the bed, the
    sides are vertical); the same with the box and `down` turned together."""
    v, t = box((10, 20, 30))
    for d in np.vstack([np.eye(3), -np.eye(3)]):
        assert support_area(v, t, d) == 0.0
    rot = random_rotation(np.random.default_rng(5))
    assert support_area(v @ rot.T, t, rot @ DOWN) == pytest.approx(0.0, abs=1e-9)


def test_overhang_underside_needs_support():
    """A Gamma (a stem with an arm sticking out at its top) and a T standing on their stems:
    the support is the area of the arms' undersides; upside down, on the top of the arm
    (the Gamma) or of the bar (the T), nothing needs support."""
    depth = 15.0
    gamma = upright_prism([(0, 0), (10, 0), (10, 30), (30, 30), (30, 40), (0, 40)], depth)
    assert support_area(*gamma, DOWN) == pytest.approx(20 * depth)       # arm 20 x depth
    assert support_area(*gamma, -DOWN) == pytest.approx(0.0)
    tee = upright_prism([(-5, 0), (5, 0), (5, 40), (20, 40), (20, 50), (-20, 50), (-20, 40),
                         (-5, 40)], depth)
    assert support_area(*tee, DOWN) == pytest.approx(2 * 15 * depth)     # two 15 x depth
    assert support_area(*tee, -DOWN) == pytest.approx(0.0)
    # lying on its side (along the extrusion) the prism needs none either
    assert support_area(*tee, (0.0, 1.0, 0.0)) == pytest.approx(0.0)
    # the same with the part and the direction turned together
    rot = random_rotation(np.random.default_rng(8))
    assert support_area(tee[0] @ rot.T, tee[1], rot @ DOWN) == pytest.approx(2 * 15 * depth)


def test_support_volume_is_the_column_under_each_overhang():
    """The Gamma's arm (20 x depth) is 30 mm over the bed: the support under it is the
    column 20 x depth x 30; the T's two arms 40 mm up: 2 x 15 x depth x 40.  Upside down,
    none."""
    depth = 15.0
    gamma = upright_prism([(0, 0), (10, 0), (10, 30), (30, 30), (30, 40), (0, 40)], depth)
    assert support_volume(*gamma, DOWN) == pytest.approx(20 * depth * 30)
    assert support_volume(*gamma, -DOWN) == pytest.approx(0.0)
    tee = upright_prism([(-5, 0), (5, 0), (5, 40), (20, 40), (20, 50), (-20, 50), (-20, 40),
                         (-5, 40)], depth)
    assert support_volume(*tee, DOWN) == pytest.approx(2 * 15 * depth * 40)
    # a flat 2 mm deep lowers the columns by 2 mm
    assert support_volume(*tee, DOWN, flat_depth=2.0) == pytest.approx(2 * 15 * depth * 38)


def test_hole_walls_are_left_out_of_the_support():
    """A tube lying on its side (outer radius 10, bore radius 4, along x): the bore's roof
    faces down, so it counts as support, unless the bore is named as a hole (its roof gets
    a teardrop when printed); the tube's own underside still counts."""
    n = 64
    v, t = cylinder(10.0, 30.0, n)
    bore, tb = cylinder(4.0, 30.0, n)
    # the bore as a second, inward-facing surface (its end caps stand vertical once turned)
    t = np.vstack([t, tb[:, ::-1] + len(v)])
    v = np.vstack([v, bore])
    turn = rotation_about_y(math.radians(90.0))
    v = v @ turn.T
    axis_start, axis_end = turn @ np.array([0.0, 0.0, 0.0]), turn @ np.array([0.0, 0.0, 30.0])
    walls = hole_walls(v, t, [(axis_start, axis_end, 4.0)])
    assert walls.sum() > 0
    with_bore = support_area(v, t, DOWN)
    without = support_area(v, t, DOWN, exclude=walls)
    # the bore's roof: the quarter of its wall within 45 degrees of the top
    roof = 2 * math.pi * 4.0 * 30.0 / 4
    assert with_bore - without == pytest.approx(roof, rel=0.08)
    assert without > 0.0          # the tube's underside is not a hole wall


@pytest.mark.parametrize("tilt", [30.0, 60.0])
def test_overhang_angle_threshold(tilt):
    """A box a x b x c tilted about y: its bottom (a x b) faces down at `tilt` from the
    horizontal, one side (b x c) at 90 - tilt.  Only the one below OVERHANG_ANGLE (45) counts;
    nothing is on the bed (the box stands on an edge)."""
    assert OVERHANG_ANGLE == 45.0
    a, b, c = 12.0, 7.0, 20.0
    v, t = box((a, b, c), (-a / 2, -b / 2, -c / 2))
    v = v @ rotation_about_y(math.radians(tilt)).T
    expected = a * b if tilt < OVERHANG_ANGLE else b * c
    assert support_area(v, t, DOWN) == pytest.approx(expected)


def test_flat_depth_takes_the_flat_off_the_support():
    """Surfaces within flat_depth (+ the contact layer) of the lowest point are on the bed:
    a tilted box's bottom counts as support, unless the flat is deeper than the face."""
    v, t = box((10.0, 10.0, 10.0))
    v = v @ rotation_about_y(math.radians(2.0)).T          # bottom spans 10 sin 2 deg = 0.35 mm
    assert support_area(v, t, DOWN) == pytest.approx(100.0)
    assert support_area(v, t, DOWN, flat_depth=0.5) == pytest.approx(0.0)


# --- choose_orientations ------------------------------------------------------------------------

def assert_orientations_valid(orientations, vertices, triangles, bore_axes=()):
    """Every orientation stands (base and stability) and reports its own support, vertical
    bores and tip angle; the list is ordered by tilting MIN_TIP_ANGLE before tipping, then
    less support volume (rounded to 1 mm^3), then a shallower flat."""
    assert orientations
    for o in orientations:
        assert np.linalg.norm(o.down) == pytest.approx(1.0)
        assert o.base_area >= MIN_BASE_AREA and o.stability >= STABILITY_MARGIN
        assert o.support_area == pytest.approx(support_area(vertices, triangles, o.down,
                                                            o.flat_depth))
        assert o.support_volume == pytest.approx(support_volume(vertices, triangles, o.down,
                                                                o.flat_depth))
        assert o.support_volume >= 0.0
        vertical = sum(abs(float(np.asarray(a) @ o.down)) / np.linalg.norm(a)
                       > math.cos(math.radians(0.5)) for a in bore_axes)
        assert o.vertical_bores == vertical
        np.testing.assert_allclose(o.rotation() @ o.down, DOWN, atol=1e-12)
        assert 0.0 < o.tip_angle <= 90.0
    for first, second in zip(orientations, orientations[1:]):
        sturdy = (first.tip_angle >= MIN_TIP_ANGLE, second.tip_angle >= MIN_TIP_ANGLE)
        assert sturdy[0] >= sturdy[1]
        if sturdy[0] == sturdy[1]:
            assert round(first.support_volume) <= round(second.support_volume)


def test_cylinder_stands_on_an_end_with_its_bore_vertical():
    """A cylinder (r 5, h 40, tessellated) with its bore on the z axis: the first orientation
    stands on an end face (down -z or +z, flat 0) with the bore vertical and no support;
    its base is the end polygon (area n/2 r^2 sin(2 pi/n)) and its stability the polygon's
    inner radius r cos(pi/n) (the centre of mass on the axis)."""
    n, r = 48, 5.0
    v, t = cylinder(r, 40.0, n)
    com = center_of_mass(v, t)
    found = choose_orientations(v, t, com, bore_axes=[(0.0, 0.0, 1.0)])
    assert_orientations_valid(found, v, t, [(0.0, 0.0, 1.0)])
    first = found[0]
    assert first.vertical_bores == 1 and first.flat_depth == 0.0
    assert abs(first.down[2]) == pytest.approx(1.0)
    assert first.support_area == 0.0
    assert first.base_area == pytest.approx(n / 2 * r * r * math.sin(2 * math.pi / n))
    assert first.stability == pytest.approx(r * math.cos(math.pi / n))
    # both ends are offered, and nothing else has the bore vertical
    ends = [o for o in found if o.vertical_bores]
    assert sorted(round(float(o.down[2])) for o in ends) == [-1, 1]


def test_box_stands_on_a_face_given_its_normal():
    """A box 10 x 20 x 30 with a bore along x: first on a 20 x 30 face (flat 0, no support,
    base 600 mm^2, the centre of mass 10 mm inside the nearest edge: half the short side)."""
    v, t = box((10, 20, 30))
    found = choose_orientations(v, t, (5, 10, 15), bore_axes=[(1.0, 0.0, 0.0)])
    assert_orientations_valid(found, v, t, [(1.0, 0.0, 0.0)])
    first = found[0]
    assert first.flat_depth == 0.0 and first.support_area == 0.0
    assert first.vertical_bores == 1 and abs(first.down[0]) == pytest.approx(1.0)
    assert first.base_area == pytest.approx(600.0)
    assert first.stability == pytest.approx(10.0)


@pytest.mark.parametrize("size", [(10, 20, 30), (60, 40, 1.5)])
def test_box_without_bores_stands_on_a_face(size):
    """A box 10 x 20 x 30, or a plate 60 x 40 x 1.5 (centre of mass at the centre) has
    faces to stand on, stable with no support: the first orientation should be one of them
    (flat 0, no support)."""
    v, t = box(size)
    found = choose_orientations(v, t, np.asarray(size) / 2, samples=100)
    assert_orientations_valid(found, v, t)
    assert found[0].flat_depth == 0.0 and found[0].support_area == 0.0


def test_box_without_bores_gets_valid_orientations():
    """Without bore axes every orientation the box gets still stands and is ordered."""
    v, t = box((10, 20, 30))
    found = choose_orientations(v, t, (5, 10, 15), samples=100)
    assert_orientations_valid(found, v, t)
    assert all(o.vertical_bores == 0 for o in found)


def test_thin_disc_prints_with_its_bore_horizontal():
    """A disc (r 15, 1.8 thick) with a bore across it, along x: on its rim (bore vertical)
    even the deepest flat (1.5 mm: a chord of 2 sqrt(15^2 - 13.5^2) = 13.1 mm) leaves the
    centre of mass only 0.9 mm inside.  So it lies flat, with the bore horizontal."""
    v, t = cylinder(15.0, 1.8, 48)
    axis = [(1.0, 0.0, 0.0)]
    found = choose_orientations(v, t, center_of_mass(v, t), bore_axes=axis)
    assert_orientations_valid(found, v, t, axis)
    assert all(o.vertical_bores == 0 for o in found)
    assert all(abs(o.down[2]) > math.cos(math.radians(15)) for o in found)  # lying flat


def gamma_tower():
    """A tall Gamma: a stem 6 wide and 60 tall with a bar 65 x 10 at its top, reaching far
    out to one side (extruded 10 along y)."""
    profile = [(-3, 0), (3, 0), (3, 60), (60, 60), (60, 70), (-5, 70), (-5, 60), (-3, 60)]
    return upright_prism(profile, 10.0)


def test_top_heavy_part_is_not_stood_on_its_stem():
    """The Gamma tower's centre of mass lies 17.7 mm beside its stem's axis (stem 360 mm^2
    at x = 0, bar 650 mm^2 at x = 27.5, by area), outside the stem's 6 x 10 end: standing on
    it would topple, so no orientation puts the tower near down -z.  With a centre of mass
    placed over the stem's centre 10 mm up (3 mm inside its 6 mm side: it tilts
    atan(3 / 10) = 16.7 deg before it tips) that stand is offered: the test is not vacuous.
    20 mm up it would tip at atan(3 / 20) = 8.5 deg, less than MIN_TIP_ANGLE: it is offered
    after every orientation that does not tip so soon."""
    v, t = gamma_tower()
    com = center_of_mass(v, t)
    assert com[0] == pytest.approx(650 * 27.5 / 1010)
    found = choose_orientations(v, t, com)
    assert_orientations_valid(found, v, t)
    assert all(float(o.down @ DOWN) < math.cos(math.radians(30)) for o in found)
    balanced = choose_orientations(v, t, (0.0, -5.0, 10.0))
    assert any(float(o.down @ DOWN) > math.cos(math.radians(10)) for o in balanced)
    stand = [o for o in balanced if float(o.down @ DOWN) > math.cos(math.radians(10))]
    assert stand[0].tip_angle == pytest.approx(math.degrees(math.atan2(3.0, 10.0)), abs=0.5)
    tall = choose_orientations(v, t, (0.0, -5.0, 20.0))
    stems = [k for k, o in enumerate(tall) if float(o.down @ DOWN) > math.cos(math.radians(10))]
    assert stems and all(tall[k].tip_angle < MIN_TIP_ANGLE for k in stems)
    # every orientation that stands sturdier comes first (those have no more vertical bores)
    sturdy = [k for k, o in enumerate(tall) if o.tip_angle >= MIN_TIP_ANGLE]
    assert sturdy and max(sturdy) < min(stems)


def test_min_base_is_respected():
    """A raised min_base removes every orientation whose base is smaller."""
    v, t = box((10, 20, 30))
    axes = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
    found = choose_orientations(v, t, (5, 10, 15), bore_axes=axes, min_base=250.0,
                                samples=50)
    assert found and all(o.base_area >= 250.0 for o in found)
    # the 10 x 20 = 200 mm^2 ends are not among the exact faces offered
    assert not any(abs(o.down[2]) == pytest.approx(1.0) for o in found)
    assert any(abs(o.down[0]) == pytest.approx(1.0) for o in found)      # 600 mm^2 faces


# --- bed_fit --------------------------------------------------------------------------------------

def rectangle(width, depth, turn=0.0):
    pts = np.array([(0, 0), (width, 0), (width, depth), (0, depth)], dtype=float)
    c, s = math.cos(turn), math.sin(turn)
    return pts @ np.array([[c, s], [-s, c]])


def box_at(points, angle):
    """(width, depth) of the axis-aligned box of the points turned by -angle, i.e. measured
    along (cos a, sin a) and (-sin a, cos a)."""
    c, s = math.cos(angle), math.sin(angle)
    u = points @ np.array([c, s])
    v = points @ np.array([-s, c])
    return float(u.max() - u.min()), float(v.max() - v.min())


def assert_real_fit(result, points, bed_x, bed_y, slack=1e-9):
    fits, angle, size = result
    assert fits and angle is not None
    w, d = box_at(points, angle)
    assert w <= bed_x + slack and d <= bed_y + slack
    assert size == pytest.approx((w, d))
    return angle


def test_long_strip_fits_diagonally():
    """100 x 10 on an 80 x 80 bed: at 45 deg its box is 110 / sqrt 2 = 77.8 mm square."""
    pts = rectangle(100, 10)
    assert box_at(pts, math.pi / 4) == pytest.approx((110 / math.sqrt(2),) * 2)
    angle = assert_real_fit(bed_fit(pts, 80, 80), pts, 80, 80)
    assert 0 < angle < math.pi and not math.isclose(angle, math.pi / 2)


def test_too_long_strip_does_not_fit():
    """120 x 10 on 80 x 80: width >= 120 |cos a| and depth >= 120 |sin a|, both <= 80 would
    need cos^2 + sin^2 <= 8/9.  The smallest box reported is the strip's own (120 x 10)."""
    pts = rectangle(120, 10)
    fits, angle, smallest = bed_fit(pts, 80, 80)
    assert not fits and angle is None
    assert smallest[0] * smallest[1] == pytest.approx(1200.0)


def test_axis_aligned_fits():
    """79.9 x 39.9 on 80 x 40 fits only within 0.1 / 79.9 rad of 0 (mod pi) and 39.9 x 79.9
    only that close to pi / 2 (beyond, the tilted long side adds more than the 0.1 mm left)."""
    pts = rectangle(79.9, 39.9)
    angle = assert_real_fit(bed_fit(pts, 80, 40), pts, 80, 40)
    assert min(angle, math.pi - angle) < 2e-3
    pts = rectangle(39.9, 79.9)
    angle = assert_real_fit(bed_fit(pts, 80, 40), pts, 80, 40)
    assert abs(angle - math.pi / 2) < 2e-3
    # a roomy fit at the first angle tried
    pts = rectangle(30, 20)
    assert bed_fit(pts, 80, 40)[:2] == (True, 0.0)


def test_fit_between_grid_angles_is_found_and_a_near_miss_is_refused():
    """The 100 x 10 strip turned by 0.5 deg: its only fit on a bed 0.01 mm wider than its
    smallest square box (77.78 mm at 45 deg, where the width falls and the depth rises) is
    about 45.5 deg, between the 1 deg grid angles; on a bed 0.01 mm narrower it cannot fit
    (max(width, depth) is smallest where they are equal, at 45 deg)."""
    side = 110 / math.sqrt(2)
    pts = rectangle(100, 10, math.radians(0.5))
    angle = assert_real_fit(bed_fit(pts, side + 0.01, side + 0.01), pts, side + 0.01,
                            side + 0.01, slack=1e-4)
    assert math.degrees(angle) % 90 == pytest.approx(45.5, abs=0.01)
    fits, angle, _ = bed_fit(pts, side - 0.01, side - 0.01)
    assert not fits and angle is None


def test_fit_of_a_polygon_footprint():
    """A footprint given by many points (a disc of radius 30 and a tab) is fitted by its
    hull: any answer it gives is checked at its angle."""
    phi = np.linspace(0, 2 * math.pi, 200, endpoint=False)
    disc = np.stack([30 * np.cos(phi), 30 * np.sin(phi)], axis=1)
    pts = np.concatenate([disc, [(45.0, -2.0), (45.0, 2.0)], disc * 0.5])
    assert_real_fit(bed_fit(pts, 80, 61), pts, 80, 61)
    assert not bed_fit(pts, 59, 59)[0]                          # the disc alone is 60 wide


# --- pack_plates ----------------------------------------------------------------------------------

def assert_valid_packing(plates, sizes, bed_x, bed_y, gap):
    placed = [item[0] for plate in plates for item in plate]
    assert sorted(placed) == list(range(len(sizes)))           # each exactly once
    for plate in plates:
        assert plate
        rects = []
        for k, x, y, turned in plate:
            w, d = sizes[k][::-1] if turned else sizes[k]
            assert x >= gap - 1e-9 and y >= gap - 1e-9
            assert x + w <= bed_x - gap + 1e-9 and y + d <= bed_y - gap + 1e-9
            rects.append((x, y, w, d))
        for i, (x1, y1, w1, d1) in enumerate(rects):
            for x2, y2, w2, d2 in rects[i + 1:]:
                apart = (x1 + w1 + gap <= x2 + 1e-9 or x2 + w2 + gap <= x1 + 1e-9
                         or y1 + d1 + gap <= y2 + 1e-9 or y2 + d2 + gap <= y1 + 1e-9)
                assert apart, ((x1, y1, w1, d1), (x2, y2, w2, d2))


def test_random_packings_are_valid():
    """Random rectangles on random beds: inside the plate's margin, apart by the gap, each
    placed once (a turned one with its sides swapped)."""
    rng = np.random.default_rng(2024)
    turned_seen = plates_seen = 0
    for _ in range(40):
        bed_x, bed_y = rng.uniform(120, 300, size=2)
        gap = rng.uniform(0, 8)
        n = int(rng.integers(1, 40))
        sizes = [(float(rng.uniform(1, bed_x - 2 * gap)), float(rng.uniform(1, 0.5 * bed_y)))
                 if rng.random() < 0.8 else
                 (float(rng.uniform(1, 0.3 * bed_x)), float(rng.uniform(1, bed_y - 2 * gap)))
                 for _ in range(n)]
        plates = pack_plates(sizes, bed_x, bed_y, gap)
        assert_valid_packing(plates, sizes, bed_x, bed_y, gap)
        turned_seen += sum(item[3] for plate in plates for item in plate)
        plates_seen += len(plates) > 1
    assert turned_seen and plates_seen                         # both cases exercised


def test_part_fitting_only_turned_is_turned():
    """150 x 10 on a 100 x 200 bed (gap 5) fits only turned."""
    plates = pack_plates([(150.0, 10.0)], 100.0, 200.0, 5.0)
    assert len(plates) == 1 and len(plates[0]) == 1
    k, x, y, turned = plates[0][0]
    assert k == 0 and turned
    assert_valid_packing(plates, [(150.0, 10.0)], 100.0, 200.0, 5.0)


def test_oversized_part_is_named():
    """A part larger than the bed (either way) is a ValueError naming its index; one that
    fits the bed but not with the margins gets a plate of its own, centred."""
    with pytest.raises(ValueError, match=r"part 2 \("):
        pack_plates([(10, 10), (20, 20), (105, 10), (5, 5)], 100, 100, 5)
    with pytest.raises(ValueError, match=r"part 0 \("):
        pack_plates([(101, 101)], 100, 100, 5)
    plates = pack_plates([(10, 10), (95, 10), (5, 5)], 100, 100, 5)
    alone = [plate for plate in plates if any(k == 1 for k, _, _, _ in plate)]
    assert len(alone) == 1 and len(alone[0]) == 1
    _, x, y, turned = alone[0][0]
    w, h = (10, 95) if turned else (95, 10)
    assert x == pytest.approx((100 - w) / 2) and y == pytest.approx((100 - h) / 2)
    assert sorted(k for plate in plates for k, _, _, _ in plate) == [0, 1, 2]
    plates = pack_plates([(90, 90)], 100, 100, 5)
    assert plates == [[(0, 5, 5, False)]]


def test_several_plates():
    """Squares of 60 on a 100 x 100 bed (gap 5): two side by side need 135 mm, so one per
    plate; squares of 40 go four to a plate (5 + 40 + 5 + 40 + 5 = 95), so nine need three."""
    sizes = [(60.0, 60.0)] * 5
    plates = pack_plates(sizes, 100, 100, 5)
    assert len(plates) == 5 and all(len(p) == 1 for p in plates)
    assert_valid_packing(plates, sizes, 100, 100, 5)
    sizes = [(40.0, 40.0)] * 9
    plates = pack_plates(sizes, 100, 100, 5)
    assert len(plates) == 3
    assert_valid_packing(plates, sizes, 100, 100, 5)
    assert pack_plates([], 100, 100, 5) == []
