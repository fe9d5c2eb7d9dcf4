# SPDX-License-Identifier: GPL-3.0-or-later
"""kinematics.mesh_checks on meshes whose answers are known in closed form (trimesh.creation
boxes and tubes, mm), and its grid ray caster against a brute-force oracle."""

import math

import numpy as np
import pytest
import trimesh

from kinematics.mesh_checks import _first_hits, bed_base, load_mesh, wall_thickness


def _box(extents, center=(0.0, 0.0, 0.0)):
    box = trimesh.creation.box(extents)
    box.apply_translation(center)
    return box


def _loaded(mesh):
    """The mesh as load_mesh reads it from (vertices, faces)."""
    return load_mesh((mesh.vertices, mesh.faces))


def _on_bed(mesh):
    mesh.apply_translation((0.0, 0.0, -mesh.bounds[0, 2]))
    return mesh


def _signed_area(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_cube_is_ten_thick_everywhere():
    # a ray from beside an edge still runs straight through to the opposite face
    cube = _loaded(_box((10, 10, 10)))
    result = wall_thickness(cube, samples=2000)
    assert result.points.shape == (2000, 3)
    np.testing.assert_allclose(result.thickness, 10.0, atol=1e-9)
    assert result.min_thickness == pytest.approx(10.0, abs=1e-9)
    np.testing.assert_allclose(result.weights, 600.0 / 2000)
    assert result.area_below(10.001) == pytest.approx(600.0)
    assert result.area_below(9.999) == 0.0
    assert result.thin_regions(9.999).shape == (0, 3)


def test_samples_are_repeatable():
    cube = _loaded(_box((10, 5, 2)))
    first, again = wall_thickness(cube, 500, seed=3), wall_thickness(cube, 500, seed=3)
    np.testing.assert_array_equal(first.points, again.points)
    np.testing.assert_array_equal(first.thickness, again.thickness)


def test_thin_tube_wall():
    r_min, r_max, height = 4.5, 5.0, 10.0
    tube = trimesh.creation.annulus(r_min, r_max, height, sections=64)
    result = wall_thickness(_loaded(tube), samples=20000)
    side_area = 2 * math.pi * (r_min + r_max) * height
    assert result.area_below(0.8) == pytest.approx(side_area, rel=0.1)
    on_end = np.abs(result.points[:, 2]) > height / 2 - 1e-9
    assert on_end.any()
    np.testing.assert_allclose(result.thickness[on_end], height, atol=1e-9)
    # the side walls are two parallel 64-gons 0.5 cos(pi/64) apart
    assert np.all(np.abs(result.thickness[~on_end] - 0.5) < 0.01)
    assert result.min_thickness == pytest.approx(0.5 * math.cos(math.pi / 64), abs=1e-6)
    thin = result.thin_regions(0.8)
    assert len(thin) == np.count_nonzero(~on_end)
    assert np.all(np.abs(thin[:, 2]) < height / 2)


def test_thickness_of_a_slanted_fine_box():
    """~50k triangles at a slant: every sample reads the box's size across its face."""
    extents = np.array([30.0, 20.0, 10.0])
    box = _box(extents)
    for _ in range(6):
        box = box.subdivide()
    assert len(box.faces) == 49152
    rotation = trimesh.transformations.random_rotation_matrix(np.random.default_rng(7).random(3))
    box.apply_transform(rotation)
    result = wall_thickness(box, samples=20000)
    # in the box's own frame a sample lies on the face across the axis it is farthest along
    local = result.points @ rotation[:3, :3]
    across = np.abs(local / (extents / 2)).argmax(axis=1)
    np.testing.assert_allclose(result.thickness, extents[across], atol=1e-6)


def test_a_small_thin_area_is_counted_to_a_tenth():
    """A 1 mm long equilateral prism beside a large box: its three 60 degree edges read
    thinner than 0.4 mm on a band 0.4 / tan(60 degrees) wide on both faces at each edge
    (a ray square to one face meets the other x tan(60 degrees) from the edge), 1.39 mm^2
    in all, where the first samples (3 per mm^2) give only about 4 samples: the dense
    resampling counts it within 10 % with every seed."""
    side, length, limit = 10.0, 1.0, 0.4
    corners = [(100.0, 0.0), (100.0 + side, 0.0), (100.0 + side / 2, side * math.sqrt(3) / 2)]
    prism = trimesh.Trimesh([(x, y, z) for z in (0.0, length) for x, y in corners],
                            [(0, 2, 1), (3, 4, 5), (0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4),
                             (2, 0, 3), (2, 3, 5)])
    prism.fix_normals()
    mesh = _loaded(trimesh.util.concatenate([_box((40, 40, 20)), prism]))
    expected = 3 * 2 * length * limit / math.tan(math.radians(60))
    areas = [wall_thickness(mesh, seed=seed).area_below(limit) for seed in range(5)]
    print(f"[thin area] {expected:.3f} mm^2 expected, by seed " + " ".join(f"{a:.3f}" for a in areas))
    assert all(abs(area - expected) < 0.1 * expected for area in areas), areas
    result = wall_thickness(mesh, seed=0)
    # the faces sampled densely stand for their area, in place of their first samples
    assert result.weights.sum() == pytest.approx(mesh.area, abs=mesh.area / 20000)
    on_prism = result.points[:, 0] > 50
    assert result.weights[on_prism].max() < result.weights[~on_prism].min() / 10


def test_base_of_a_box():
    box = _loaded(_on_bed(_box((20, 20, 10))))
    base = bed_base(box)
    assert base.area == pytest.approx(400.0, rel=0.01)
    assert base.components == 1
    assert base.largest_area == pytest.approx(400.0, rel=0.01)
    assert base.com_inside_mm == pytest.approx(10.0)
    assert base.tip_angle_deg == pytest.approx(math.degrees(math.atan(10.0 / 5.0)))
    assert len(base.outline) == 1
    assert _signed_area(base.outline[0]) == pytest.approx(400.0)
    assert _signed_area(base.hull) == pytest.approx(400.0)


def test_base_of_a_tube_has_a_hole():
    tube = _on_bed(trimesh.creation.annulus(3.0, 5.0, 5.0, sections=32))
    base = bed_base(_loaded(tube))
    assert base.components == 1
    outer, hole = base.outline
    assert _signed_area(outer) == pytest.approx(32 / 2 * 25 * math.sin(2 * math.pi / 32))
    assert _signed_area(hole) == pytest.approx(-32 / 2 * 9 * math.sin(2 * math.pi / 32))
    assert base.area == pytest.approx(_signed_area(outer) + _signed_area(hole))
    assert base.com_inside_mm == pytest.approx(5.0 * math.cos(math.pi / 32))
    assert base.tip_angle_deg == pytest.approx(math.degrees(math.atan2(base.com_inside_mm, 2.5)))


def test_base_of_two_boxes():
    boxes = trimesh.util.concatenate([_box((20, 20, 10), (0, 0, 5)),
                                      _box((20, 20, 10), (30, 0, 5))])
    base = bed_base(_loaded(boxes))
    assert base.components == 2
    assert base.area == pytest.approx(800.0)
    assert base.largest_area == pytest.approx(400.0)
    # the centre of mass, at x = 15, lies 5 mm beside either box
    assert base.com_inside_mm == pytest.approx(-5.0)
    assert base.tip_angle_deg == pytest.approx(-math.degrees(math.atan(5.0 / 5.0)))


def test_boxes_touching_at_a_corner_are_one_piece():
    boxes = trimesh.util.concatenate([_box((10, 10, 10), (0, 0, 5)),
                                      _box((10, 10, 10), (10, 10, 5))])
    boxes.merge_vertices()
    assert bed_base(boxes).components == 1


def test_no_base_when_standing_on_an_edge():
    box = _box((10, 10, 10))
    box.apply_transform(trimesh.transformations.rotation_matrix(math.radians(30), (1, 0, 0)))
    base = bed_base(_on_bed(box))
    assert (base.area, base.components, base.largest_area, base.outline) == (0.0, 0, 0.0, [])
    assert base.com_inside_mm == -math.inf
    assert base.tip_angle_deg == -90.0


def test_open_or_inverted_meshes_are_refused():
    box = _box((10, 10, 10))
    with pytest.raises(ValueError, match="watertight"):
        load_mesh((box.vertices, box.faces[1:]))
    with pytest.raises(ValueError, match="inside out"):
        load_mesh((box.vertices, box.faces[:, ::-1]))
    with pytest.raises(ValueError, match="no faces"):
        load_mesh((box.vertices, np.zeros((0, 3), dtype=int)))


def test_load_stl(tmp_path):
    path = tmp_path / "part.stl"
    _box((20, 20, 10), (0, 0, 5)).export(path)
    mesh = load_mesh(path)
    assert mesh.volume == pytest.approx(4000.0)
    assert bed_base(load_mesh(str(path))).area == pytest.approx(400.0)


@pytest.mark.parametrize("mesh", [trimesh.creation.icosphere(2, 3.0),
                                  # close shells: a triangle listed in a cell is often hit
                                  # beyond it, after a nearer one in the next cell
                                  trimesh.util.concatenate([trimesh.creation.icosphere(2, 3.0),
                                                            trimesh.creation.icosphere(2, 2.9)]),
                                  trimesh.creation.annulus(2.0, 3.0, 4.0, sections=40),
                                  trimesh.creation.box((1, 2, 3))],
                         ids=["sphere", "shells", "tube", "box"])
def test_rays_against_brute_force(mesh):
    rng = np.random.default_rng(11)
    mesh = mesh.copy()
    mesh.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
    low, high = mesh.bounds
    origins = low + rng.random((2000, 3)) * (high - low)
    directions = rng.normal(size=(2000, 3))
    directions[:200] = np.eye(3)[rng.integers(0, 3, 200)] * rng.choice([-1, 1], (200, 1))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    np.testing.assert_allclose(_first_hits(mesh.triangles, origins, directions),
                               _brute_first_hits(mesh.triangles, origins, directions),
                               atol=1e-9)


def _brute_first_hits(triangles, origins, directions):
    """Every ray against every triangle: its plane, then barycentric coordinates."""
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    hits = np.full(len(origins), np.inf)
    for r, (o, d) in enumerate(zip(origins, directions)):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((triangles[:, 0] - o) * normals).sum(axis=1) / (normals @ d)
        ahead = np.isfinite(t) & (t > 0)
        bary = trimesh.triangles.points_to_barycentric(triangles[ahead], o + t[ahead, None] * d)
        inside = (bary > -1e-9).all(axis=1)
        if inside.any():
            hits[r] = t[ahead][inside].min()
    return hits
