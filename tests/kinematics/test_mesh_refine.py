# SPDX-License-Identifier: GPL-3.0-or-later
"""kinematics.mesh_refine on a closed cylinder meshed as OCC can mesh a narrow curved strip:
its side joins vertices far apart round the circle (a twisted prism), its caps are flat."""

import math

import numpy as np
import pytest

from kinematics.mesh_checks import load_mesh
from kinematics.mesh_refine import refine_to_surface

RADIUS, HEIGHT, SIDES, TWIST = 4.0, 3.0, 6, math.pi / 6
SIDE, BOTTOM, TOP = 0, 1, 2


def _twisted_cylinder():
    """Vertices on the cylinder of RADIUS about z, 0 <= z <= HEIGHT: a ring of SIDES at each
    end, the top turned by TWIST, and each cap's centre; outward-wound triangles and labels."""
    angles = 2 * math.pi * np.arange(SIDES) / SIDES
    bottom = [(RADIUS * math.cos(a), RADIUS * math.sin(a), 0.0) for a in angles]
    top = [(RADIUS * math.cos(a + TWIST), RADIUS * math.sin(a + TWIST), HEIGHT) for a in angles]
    vertices = np.array(bottom + top + [(0.0, 0.0, 0.0), (0.0, 0.0, HEIGHT)])
    low, high = 2 * SIDES, 2 * SIDES + 1
    triangles, labels = [], []
    for i in range(SIDES):
        j = (i + 1) % SIDES
        triangles += [(i, j, SIDES + i), (j, SIDES + j, SIDES + i)]
        labels += [SIDE, SIDE]
        triangles.append((low, j, i))
        labels.append(BOTTOM)
        triangles.append((high, SIDES + i, SIDES + j))
        labels.append(TOP)
    return vertices, np.array(triangles), np.array(labels)


def _onto_cylinder(point, patches):
    """The side's surface (and the rims where it meets a cap); None on the flat caps."""
    if SIDE not in patches:
        return None
    radial = math.hypot(point[0], point[1])
    return np.array([point[0] * RADIUS / radial, point[1] * RADIUS / radial, point[2]])


def _edge_midpoint_errors(vertices, triangles, labels):
    errors = []
    for t, (a, b, c) in enumerate(triangles):
        for u, v in ((a, b), (b, c), (c, a)):
            middle = (vertices[u] + vertices[v]) / 2
            target = _onto_cylinder(middle, (labels[t],))
            errors.append(0.0 if target is None else float(np.linalg.norm(target - middle)))
    return np.array(errors)


def test_the_twisted_cylinder_strays_far_from_its_surface():
    """The control: the starting mesh's chords lie up to about a millimetre inside."""
    vertices, triangles, labels = _twisted_cylinder()
    assert _edge_midpoint_errors(vertices, triangles, labels).max() > 0.5


def test_refined_mesh_lies_within_the_tolerance_and_stays_closed():
    vertices, triangles, labels = _twisted_cylinder()
    tolerance = 0.01
    out_v, out_t, out_l = refine_to_surface(vertices, triangles, labels, _onto_cylinder,
                                            tolerance)
    assert len(out_t) > len(triangles)
    assert _edge_midpoint_errors(out_v, out_t, out_l).max() <= tolerance
    np.testing.assert_array_equal(out_v[:len(vertices)], vertices)
    # every new vertex is on the cylinder (on the side, or on a rim)
    new = out_v[len(vertices):]
    np.testing.assert_allclose(np.hypot(new[:, 0], new[:, 1]), RADIUS, atol=1e-12)
    # closed, consistently wound, outward: load_mesh refuses anything else
    mesh = load_mesh((out_v, out_t))
    # the caps stayed flat and kept their labels
    for label, z in ((BOTTOM, 0.0), (TOP, HEIGHT)):
        np.testing.assert_allclose(out_v[out_t[out_l == label]][..., 2], z)
    # nearer the exact volume (the inscribed hexagonal prism's is 2.6 r^2 h)
    exact = math.pi * RADIUS ** 2 * HEIGHT
    assert abs(mesh.volume - exact) < 0.01 * exact
    assert abs(load_mesh((vertices, triangles)).volume - exact) > 0.1 * exact


def test_a_surface_out_of_reach_is_refused():
    vertices, triangles, labels = _twisted_cylinder()

    def away(point, patches):
        return point + np.array([0.0, 0.0, 1.0])

    with pytest.raises(ValueError, match="does not come within"):
        refine_to_surface(vertices, triangles, labels, away, 0.01)


def test_a_mesh_already_within_the_tolerance_is_returned_as_it_is():
    vertices, triangles, labels = _twisted_cylinder()
    out_v, out_t, out_l = refine_to_surface(vertices, triangles, labels, _onto_cylinder, 10.0)
    np.testing.assert_array_equal(out_v, vertices)
    np.testing.assert_array_equal(out_t, triangles)
    np.testing.assert_array_equal(out_l, labels)
