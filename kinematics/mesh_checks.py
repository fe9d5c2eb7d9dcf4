# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of a printed part's triangle mesh, independent of FreeCAD (trimesh, numpy, scipy).

Conventions: lengths in mm, areas in mm^2, angles in degrees.  A mesh is a part as exported:
closed, outward normals, standing on the bed z = 0 with up = +z (the checks use the mesh's
lowest z as the bed, so a part need not be placed exactly on z = 0).

- wall_thickness: the local wall thickness at surface samples, by inward rays.
- bed_base: the flat the part stands on, and how far it can tilt before it tips over.

Rays are cast by a uniform grid in numpy (_first_hits): trimesh's own ray engines need rtree
or embree, which the workbench does not install.
"""

import math
import os
from dataclasses import dataclass, field

import numpy as np
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull

__all__ = ["load_mesh", "wall_thickness", "ThicknessResult", "bed_base", "BaseResult"]

#: How far inside the surface (mm) a thickness ray starts, so that it misses its own face.
RAY_OFFSET = 1e-4
#: A base face's normal has z below this (it faces straight down).
DOWN_NORMAL_Z = -0.999


def load_mesh(path_or_arrays):
    """The closed mesh of an STL file (a path) or of `(vertices, faces)` ((V, 3) mm and (F, 3)
    vertex indices), with coincident vertices merged.  ValueError if it is empty, not
    watertight (every edge shared by exactly two faces), not consistently wound, or inside
    out (negative volume)."""
    if isinstance(path_or_arrays, (str, os.PathLike)):
        mesh = trimesh.load_mesh(os.fspath(path_or_arrays))
    else:
        vertices, faces = path_or_arrays
        mesh = trimesh.Trimesh(np.asarray(vertices, dtype=float),
                               np.asarray(faces, dtype=np.int64), process=True)
    if len(mesh.faces) == 0:
        raise ValueError("the mesh has no faces")
    if not mesh.is_watertight:
        raise ValueError("the mesh is not watertight: some edge is not shared by exactly two faces")
    if not mesh.is_winding_consistent:
        raise ValueError("the mesh is not consistently wound: its normals do not all point out")
    if mesh.volume <= 0:
        raise ValueError("the mesh is inside out (its normals point in)")
    return mesh


@dataclass(frozen=True)
class ThicknessResult:
    """Wall thickness at surface samples: `thickness[i]` (mm) at `points[i]` ((N, 3) mm);
    inf where the ray found no wall (on a closed mesh only by round-off).  Sample i stands
    for `weights[i]` mm^2 of surface (they sum to the mesh's area)."""
    thickness: np.ndarray
    points: np.ndarray
    weights: np.ndarray

    @property
    def min_thickness(self):
        """The smallest sampled thickness (mm)."""
        return float(self.thickness.min())

    def area_below(self, limit_mm):
        """Surface area (mm^2) whose thickness is below `limit_mm`: the weights of the
        samples below it."""
        return float(self.weights[self.thickness < limit_mm].sum())

    def thin_regions(self, limit_mm):
        """The sample points ((k, 3) mm) whose thickness is below `limit_mm`."""
        return self.points[self.thickness < limit_mm]


#: Samples thinner than this (mm) mark where wall_thickness samples REFINE_FACTOR times
#: as densely: their faces and the faces that share a vertex with those.
REFINE_BELOW = 1.0
REFINE_FACTOR = 16
#: Most rings of faces round a thin band that wall_thickness samples densely.
MAX_REFINE_ROUNDS = 12


def wall_thickness(mesh, samples=20000, seed=0):
    """The "inward ray" thickness of a closed mesh at about `samples` surface points spread
    evenly by area (_even_samples, from `seed`): from each point a ray goes inward, along
    minus its face's normal, starting RAY_OFFSET mm inside; the distance from the point to
    the first wall the ray hits (for a solid, the opposite wall) is the local thickness.
    Where a sample is thinner than REFINE_BELOW, the faces round its face are sampled
    again REFINE_FACTOR times as densely, and those samples stand for them (each for less
    area); so are the faces round every dense sample thinner than that, ring by ring
    (at most MAX_REFINE_ROUNDS), so that a thin band is sampled densely to its ends and
    an area of about 1 mm^2 is counted from some 100 samples.

    This is a sampling estimate, not a certificate: a thin spot smaller than the sample
    spacing can be missed.  Sharp convex edges (under 90 degrees) and chamfer tips read thin by
    construction (a ray from just beside such an edge soon leaves through the adjacent face),
    which is why a requirement should count the area below a limit rather than the minimum."""
    triangles, normals = mesh.triangles, mesh.face_normals
    areas = np.asarray(mesh.area_faces, dtype=float)
    rng = np.random.default_rng(seed)
    points, faces = _even_samples(triangles, areas, samples, rng)
    thickness = _thickness(triangles, normals, points, faces)
    weights = np.full(len(points), areas.sum() / samples)
    density = REFINE_FACTOR * samples / areas.sum()     # dense samples per mm^2
    refined = np.zeros(len(areas), dtype=bool)
    thin = faces[thickness < REFINE_BELOW]
    for _ in range(MAX_REFINE_ROUNDS):
        # the faces round the thin samples (sharing a vertex with their faces), not yet
        # sampled densely: the next ring of a thin band, until it ends
        near = np.zeros(len(mesh.vertices), dtype=bool)
        near[mesh.faces[np.unique(thin)].ravel()] = True
        chosen = np.flatnonzero(near[mesh.faces].any(axis=1) & ~refined)
        if len(chosen) == 0:
            break
        refined[chosen] = True
        now = np.zeros(len(areas), dtype=bool)
        now[chosen] = True
        dense = max(1, int(round(density * areas[chosen].sum())))
        extra, local = _even_samples(triangles[chosen], areas[chosen], dense, rng)
        extra_faces = chosen[local]
        extra_thickness = _thickness(triangles, normals, extra, extra_faces)
        keep = ~now[faces]         # their coarse samples give way to the dense ones
        points = np.vstack([points[keep], extra])
        faces = np.concatenate([faces[keep], extra_faces])
        thickness = np.concatenate([thickness[keep], extra_thickness])
        weights = np.concatenate([weights[keep],
                                  np.full(len(extra), areas[chosen].sum() / dense)])
        thin = extra_faces[extra_thickness < REFINE_BELOW]
    return ThicknessResult(thickness=thickness, points=points, weights=weights)


def _thickness(triangles, normals, points, faces):
    """Inward-ray thickness (mm) at `points` on the faces `faces` (see wall_thickness)."""
    inward = -normals[faces]
    return _first_hits(triangles, points + RAY_OFFSET * inward, inward) + RAY_OFFSET


#: Steps of the R2 low-discrepancy sequence (Roberts 2018): 1 / g and 1 / g^2, g the
#: plastic number (the real root of x^3 = x + 1).
_PLASTIC = 1.324717957244746
_R2_STEP = np.array([1.0 / _PLASTIC, 1.0 / _PLASTIC ** 2])


def _even_samples(triangles, areas, samples, rng):
    """(points (samples, 3), face index (samples,)): points spread evenly over the
    triangles ((F, 3, 3), areas (F,)).  Each face gets its share of the samples by area,
    rounded systematically (the floors of the running total from a random offset), so it
    has the floor or the ceiling of its expected count; inside a face the points follow the
    R2 sequence from a random start of its own, folded into the triangle (a point of the unit square
    past the diagonal is reflected), which covers every part of the face in proportion to
    its area."""
    running = np.concatenate([[0.0], np.cumsum(areas)]) * (samples / areas.sum())
    marks = np.floor(running + rng.random())
    counts = np.diff(marks).astype(np.int64)
    face_index = np.repeat(np.arange(len(areas)), counts)
    k = np.arange(len(face_index)) - np.repeat(np.cumsum(counts) - counts, counts)
    uv = (rng.random((len(areas), 2))[face_index] + np.outer(k, _R2_STEP)) % 1.0
    fold = uv.sum(axis=1) > 1.0
    uv[fold] = 1.0 - uv[fold]
    tri = triangles[face_index]
    points = tri[:, 0] + uv[:, :1] * (tri[:, 1] - tri[:, 0]) + uv[:, 1:] * (tri[:, 2] - tri[:, 0])
    return points, face_index


@dataclass(frozen=True)
class BaseResult:
    """The base a part stands on: the faces at its lowest z that face straight down.

    `area` (mm^2) of all of them, in `components` pieces connected by shared edges or
    vertices; the largest piece has `largest_area` (mm^2), boundary loops `outline` (a list
    of closed (k, 2) xy polygons, the outer one first and counterclockwise seen from above,
    holes clockwise) and convex hull `hull` ((h, 2), counterclockwise).  `com_inside_mm`: how
    far the centre of mass (uniform density), projected on the bed, lies inside `hull`
    (negative: outside); `tip_angle_deg`: the smallest tilt that tips the part over,
    atan(com_inside_mm / height of the centre of mass above the base).  Without a base
    (no face at the lowest z faces down) the areas are 0, `outline` and `hull` empty and
    com_inside_mm = -inf, tip_angle_deg = -90."""
    area: float
    components: int
    largest_area: float
    outline: list = field(repr=False)
    hull: np.ndarray = field(repr=False)
    com_inside_mm: float
    tip_angle_deg: float


def bed_base(mesh, tolerance=0.05):
    """The base of a closed mesh: faces with all vertices within `tolerance` mm of its lowest z
    and normal z < DOWN_NORMAL_Z (see BaseResult)."""
    z_min = mesh.vertices[:, 2].min()
    low = (mesh.vertices[mesh.faces, 2] <= z_min + tolerance).all(axis=1)
    base = low & (mesh.face_normals[:, 2] < DOWN_NORMAL_Z)
    faces, areas = mesh.faces[base], mesh.area_faces[base]
    if len(faces) == 0:
        return BaseResult(0.0, 0, 0.0, [], np.zeros((0, 2)), -math.inf, -90.0)
    label = _vertex_components(faces, len(mesh.vertices))
    piece_areas = np.bincount(label, weights=areas)
    largest = faces[label == piece_areas.argmax()]
    xy = mesh.vertices[:, :2]
    hull_points = xy[np.unique(largest)]
    hull = hull_points[ConvexHull(hull_points).vertices]
    com = mesh.center_mass
    inside = _inside_distance(hull, com[:2])
    return BaseResult(area=float(areas.sum()), components=len(piece_areas),
                      largest_area=float(piece_areas.max()),
                      outline=_boundary_loops(largest, xy), hull=hull,
                      com_inside_mm=inside,
                      tip_angle_deg=math.degrees(math.atan2(inside, com[2] - z_min)))


def _vertex_components(faces, vertex_count):
    """Label (0..n-1) of each face's piece: faces sharing a vertex are in the same piece."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])),
                       shape=(vertex_count, vertex_count))
    vertex_label = connected_components(graph, directed=False)[1]
    return np.unique(vertex_label[faces[:, 0]], return_inverse=True)[1]


def _boundary_loops(faces, xy):
    """Closed xy polygons along the edges that only one of `faces` uses, largest area first;
    down-facing faces are clockwise seen from above, so the loops are reversed: outer
    boundaries counterclockwise, holes clockwise."""
    directed = {(a, b) for f in faces.tolist() for a, b in ((f[0], f[1]), (f[1], f[2]),
                                                            (f[2], f[0]))}
    following = {}
    for a, b in directed:
        if (b, a) not in directed:
            following.setdefault(a, []).append(b)
    loops = []
    while following:
        start = next(iter(following))
        loop = [start]
        while True:
            ends = following[loop[-1]]
            b = ends.pop()
            if not ends:
                del following[loop[-1]]
            if b == start:
                break
            loop.append(b)
        loops.append(xy[loop[::-1]])
    return sorted(loops, key=lambda p: -abs(_signed_area(p)))


def _signed_area(polygon):
    """Signed area (mm^2) of a closed xy polygon, positive when counterclockwise."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _inside_distance(hull, point):
    """Distance (mm) of `point` inside the convex counterclockwise polygon `hull`: to the
    nearest edge line when inside, minus the distance to the polygon when outside."""
    start, edge = hull, np.roll(hull, -1, axis=0) - hull
    length = np.linalg.norm(edge, axis=1)
    rel = point - start
    side = (edge[:, 0] * rel[:, 1] - edge[:, 1] * rel[:, 0]) / length
    if (side >= 0).all():
        return float(side.min())
    along = np.clip((rel * edge).sum(axis=1) / length ** 2, 0.0, 1.0)
    return -float(np.linalg.norm(rel - along[:, None] * edge, axis=1).min())


def _first_hits(triangles, origins, directions):
    """Distance along each ray to the first triangle it hits (inf if none): `triangles`
    (T, 3, 3), `origins` (N, 3) inside the triangles' bounding box, unit `directions` (N, 3).

    All rays walk a uniform grid (_Grid) together, cell by cell (3D DDA), testing the
    triangles listed in each cell (Moller-Trumbore), and stop once their nearest hit lies
    within the cells walked or they leave the grid."""
    grid = _Grid(triangles)
    v0 = triangles[:, 0]
    # (9, T): each triangle's corner and two edges, gathered by column
    tri = np.vstack([v0.T, (triangles[:, 1] - v0).T, (triangles[:, 2] - v0).T])
    ray = np.arange(len(origins))
    o, d = origins, directions
    idx = np.clip(((o - grid.lo) / grid.cell).astype(np.int64), 0, grid.dims - 1)
    step = np.where(d > 0, 1, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # the ray parameter at the next cell wall along each axis, and between walls
        t_next = np.where(d != 0, (grid.lo + (idx + (step > 0)) * grid.cell - o) / d, np.inf)
        t_delta = np.where(d != 0, grid.cell / np.abs(d), np.inf)
    best = np.full(len(origins), np.inf)
    while len(ray):
        start, count = grid.cell_lists(idx)
        pair, k = _ragged(count)
        t = _moller_trumbore(tri[:, grid.listed[start[pair] + k]],
                             np.vstack([o.T, d.T])[:, pair])
        np.minimum.at(best, ray[pair], t)
        rows = np.arange(len(ray))
        axis = t_next.argmin(axis=1)
        finished = best[ray] <= t_next[rows, axis]
        idx[rows, axis] += step[rows, axis]
        t_next[rows, axis] += t_delta[rows, axis]
        keep = ~finished & ((idx >= 0) & (idx < grid.dims)).all(axis=1)
        ray, o, d, idx, step, t_next, t_delta = (
            a[keep] for a in (ray, o, d, idx, step, t_next, t_delta))
    return best


class _Grid:
    """A uniform grid over the bounding box of `triangles` (T, 3, 3), about 2 cells per
    triangle, that lists in each cell the triangles that may cross it: the cells overlapped by
    the bounding boxes of pieces of each triangle about a cell across (so a long sliver at a
    slant is listed along its length, not in the whole box around it)."""

    def __init__(self, triangles):
        lo, hi = triangles.min(axis=(0, 1)), triangles.max(axis=(0, 1))
        pad = 1e-6 * (np.linalg.norm(hi - lo) + 1.0)
        self.lo = lo - pad
        extent = hi - lo + 2 * pad
        flattened = np.maximum(extent, extent.max() / 100)
        size = (np.prod(flattened) / (2 * len(triangles))) ** (1 / 3)
        self.dims = np.clip(np.ceil(extent / size), 1, 512).astype(np.int64)
        self.cell = extent / self.dims

        # pieces: from the corner opposite the longest edge, the triangle's two other edges
        # are cut into na and nb parts; piece (i, j) is the parallelogram at
        # corner + i/na edge_a + j/nb edge_b, kept while it reaches into the triangle
        longest = np.stack([np.linalg.norm(triangles[:, (c + 2) % 3] - triangles[:, (c + 1) % 3],
                                           axis=1) for c in range(3)], axis=1).argmax(axis=1)
        rows = np.arange(len(triangles))
        corner = triangles[rows, longest]
        edge_a = triangles[rows, (longest + 1) % 3] - corner
        edge_b = triangles[rows, (longest + 2) % 3] - corner
        na = np.ceil(np.linalg.norm(edge_a, axis=1) / size).astype(np.int64).clip(1)
        nb = np.ceil(np.linalg.norm(edge_b, axis=1) / size).astype(np.int64).clip(1)
        owner, k = _ragged(na * nb)
        i, j = k // nb[owner], k % nb[owner]
        inside = i * nb[owner] + j * na[owner] < na[owner] * nb[owner]
        owner, i, j = owner[inside], i[inside], j[inside]
        step_a = edge_a[owner] / na[owner, None]
        step_b = edge_b[owner] / nb[owner, None]
        base = corner[owner] + i[:, None] * step_a + j[:, None] * step_b
        low = base + np.minimum(step_a, 0) + np.minimum(step_b, 0) - pad
        high = base + np.maximum(step_a, 0) + np.maximum(step_b, 0) + pad
        first = np.clip(((low - self.lo) / self.cell).astype(np.int64), 0, self.dims - 1)
        last = np.clip(((high - self.lo) / self.cell).astype(np.int64), 0, self.dims - 1)

        # every cell of every piece's box, as a sorted table cell -> triangles
        span = last - first + 1
        piece, k = _ragged(span.prod(axis=1))
        first, span = first[piece], span[piece]
        cells = first + np.stack([k % span[:, 0], k // span[:, 0] % span[:, 1],
                                  k // (span[:, 0] * span[:, 1])], axis=1)
        key = np.unique(self._cell_number(cells) * len(triangles) + owner[piece])
        self.listed = key % len(triangles)
        self.table = np.searchsorted(key // len(triangles), np.arange(self.dims.prod() + 1))

    def _cell_number(self, idx):
        return (idx[:, 0] * self.dims[1] + idx[:, 1]) * self.dims[2] + idx[:, 2]

    def cell_lists(self, idx):
        """Where the triangles of cells `idx` ((N, 3) grid indices) start in `listed`, and
        how many there are."""
        number = self._cell_number(idx)
        start = self.table[number]
        return start, self.table[number + 1] - start


def _ragged(counts):
    """For items with counts[i] members each: the item (owner) and rank (0..counts-1) of
    every member, members of item 0 first."""
    owner = np.repeat(np.arange(len(counts)), counts)
    return owner, np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)


def _moller_trumbore(tri, ray, tolerance=1e-9):
    """Ray parameter t > 0 where ray o + t d meets triangle (v0, v0 + e1, v0 + e2), inf where
    it does not, for the columns of `tri` (9, K) = (v0, e1, e2) and `ray` (6, K) = (o, d);
    barycentric coordinates may lie `tolerance` outside, so a ray through an edge hits both
    triangles."""
    v0, e1, e2 = tri[0:3], tri[3:6], tri[6:9]
    o, d = ray[0:3], ray[3:6]
    p = _cross(d, e2)
    det = (e1 * p).sum(axis=0)
    s = o - v0
    q = _cross(s, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        u = (s * p).sum(axis=0) * inv
        v = (d * q).sum(axis=0) * inv
        t = (e2 * q).sum(axis=0) * inv
        hit = (u >= -tolerance) & (v >= -tolerance) & (u + v <= 1 + tolerance) & (t > 0)
    return np.where(hit & (det != 0), t, np.inf)


def _cross(a, b):
    """Cross products of the columns of a and b (3, K)."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])
