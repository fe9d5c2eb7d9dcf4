# SPDX-License-Identifier: GPL-3.0-or-later
"""Print preparation on triangle meshes (mm), FreeCAD-free: how a part stands on the bed,
how much of it needs support, whether it fits the bed, and where parts go on the plates.

Conventions: a mesh is vertices (V, 3) and triangles (T, 3) (indices, outward normals by
the right-hand rule).  An orientation is given by `down`, the unit vector of the part's frame
that points down onto the bed; rotation_down(down) turns the part so.  A part stands on a flat
`flat_depth` mm above its lowest point (0: a face of the part itself; more: that slice is cut
off to make one).  Overhangs need support where a surface faces down at less than
OVERHANG_ANGLE from the horizontal (its normal within that angle of straight down), except
on the bed.
"""

import math

import numpy as np
from scipy.spatial import ConvexHull, QhullError

__all__ = ["Orientation", "choose_orientations", "rotation_down", "support_area",
           "support_volume", "hole_walls",
           "bed_fit", "smallest_footprint", "pack_plates", "OVERHANG_ANGLE", "MIN_BASE_AREA", "FLAT_DEPTHS",
           "STABILITY_MARGIN", "MIN_TIP_ANGLE", "PLATE_GAP"]

#: Overhang (degrees from the horizontal) above which a surface needs support.
OVERHANG_ANGLE = 45.0
#: Smallest flat base (mm^2) a part may stand on.
MIN_BASE_AREA = 20.0
#: Depths (mm) of the flat tried under the lowest point: 0 (a face of the part) first.
FLAT_DEPTHS = (0.0, 0.3, 0.6, 1.0, 1.5)
#: How far (mm) inside the base's convex hull the centre of mass must be; and the angle
#: (degrees) a part should tilt before it tips over: orientations that tip sooner (a tall
#: part on a narrow base) come after those that do not.
STABILITY_MARGIN = 1.0
MIN_TIP_ANGLE = 10.0
#: Gap (mm) between parts on a plate and to the plate's edge.
PLATE_GAP = 5.0
#: Sample directions tried besides the bore axes (a Fibonacci sphere).
DIRECTION_SAMPLES = 300
#: A bore counts as vertical within this angle (degrees).
VERTICAL_TOLERANCE = 0.5
#: Thickness (mm) of the layer over the flat that counts as standing on the bed.
BED_CONTACT = 0.05


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def rotation_down(down):
    """Rotation matrix R (3, 3) with R @ down = (0, 0, -1) (the smallest such rotation)."""
    d = _unit(down)
    target = np.array([0.0, 0.0, -1.0])
    c = float(d @ target)
    if c > 1.0 - 1e-12:
        return np.eye(3)
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])    # half turn about x
    axis = np.cross(d, target)
    s = np.linalg.norm(axis)
    k = axis / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _triangle_geometry(vertices, triangles):
    p = vertices[triangles]                              # (T, 3, 3)
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    normal = cross / np.maximum(2 * area, 1e-300)[:, None]
    return p, area, normal


def _overhangs(vertices, triangles, down, flat_depth, exclude):
    """(area, cosine to straight down, height over the bed) of the triangles that need
    support standing on `down` (see support_area)."""
    vertices = np.asarray(vertices, dtype=float)
    p, area, normal = _triangle_geometry(vertices, np.asarray(triangles))
    d = _unit(down)
    height = float((vertices @ d).max()) - p @ d         # (T, 3) over the lowest point
    cosine = normal @ d
    facing = cosine >= math.cos(math.radians(90.0 - OVERHANG_ANGLE))
    on_bed = height.max(axis=1) <= flat_depth + BED_CONTACT
    keep = facing & ~on_bed
    if exclude is not None:
        keep &= ~np.asarray(exclude, dtype=bool)
    return area[keep], cosine[keep], height[keep].mean(axis=1) - flat_depth


def support_area(vertices, triangles, down, flat_depth=0.0, exclude=None):
    """Area (mm^2) that needs support with the part standing on `down` (see module
    docstring): downward surfaces steeper than OVERHANG_ANGLE, not on the bed; `exclude` a
    boolean mask of triangles left out (hole walls, see hole_walls)."""
    area, _, _ = _overhangs(vertices, triangles, down, flat_depth, exclude)
    return float(area.sum())


def support_volume(vertices, triangles, down, flat_depth=0.0, exclude=None):
    """Estimate (mm^3) of the support under the overhangs of support_area: each one's area
    projected on the bed times its height over the bed (the column a slicer fills)."""
    area, cosine, height = _overhangs(vertices, triangles, down, flat_depth, exclude)
    return float((area * cosine * np.maximum(height, 0.0)).sum())


def hole_walls(vertices, triangles, holes, tolerance=0.05):
    """Boolean mask of the triangles on the round walls of `holes` ((start, end, radius)
    cylinders, mm): centre within radius + tolerance of the axis, between the ends, normal
    across the axis.  Print preparation gives a hole whose roof would overhang a teardrop
    roof, so its walls need no support in any orientation; its floors (across the axis)
    are not walls."""
    p, _, normal = _triangle_geometry(np.asarray(vertices, dtype=float),
                                      np.asarray(triangles))
    centre = p.mean(axis=1)
    mask = np.zeros(len(centre), dtype=bool)
    for start, end, radius in holes:
        start = np.asarray(start, dtype=float)
        axis = np.asarray(end, dtype=float) - start
        length = float(np.linalg.norm(axis))
        axis /= length
        along = (centre - start) @ axis
        off = np.linalg.norm(centre - start - np.outer(along, axis), axis=1)
        mask |= ((off <= radius + tolerance) & (along >= -tolerance)
                 & (along <= length + tolerance) & (np.abs(normal @ axis) < 0.3))
    return mask


class Orientation:
    """How a part is printed: down (3,), flat_depth (mm), base_area (mm^2, the convex hull
    of the base: an upper bound of the flat's own area), stability (mm: how far the centre
    of mass is inside that hull), support_area (mm^2), vertical_bores (count), tip_angle
    (degrees it tilts before it tips over), support_volume (mm^3, support_volume)."""

    def __init__(self, down, flat_depth, base_area, stability, support, vertical_bores,
                 tip_angle=90.0, support_volume=0.0):
        self.support_volume = float(support_volume)
        self.down = _unit(down)
        self.flat_depth = float(flat_depth)
        self.base_area = float(base_area)
        self.stability = float(stability)
        self.support_area = float(support)
        self.vertical_bores = int(vertical_bores)
        self.tip_angle = float(tip_angle)

    def rotation(self):
        return rotation_down(self.down)

    def __repr__(self):
        return (f"Orientation(down={np.round(self.down, 4).tolist()}, flat "
                f"{self.flat_depth:g} mm, base {self.base_area:.0f} mm^2, {self.vertical_bores}"
                f" vertical bores, support {self.support_area:.0f} mm^2)")


def _fibonacci_sphere(n):
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    r = np.sqrt(1.0 - z * z)
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _flat_normals(vertices, triangles, min_base):
    """Outward normals of the mesh's flat regions of at least min_base mm^2 (triangles whose
    normals agree to 1e-6, summed): the faces a part can stand on as they are."""
    _, area, normal = _triangle_geometry(vertices, triangles)
    keys = np.round(normal, 6)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    totals = np.bincount(inverse.ravel(), weights=area, minlength=len(unique))
    return [_unit(n) for n, total in zip(unique, totals) if total >= min_base]


def _base(vertices, edges, d, depth):
    """(hull, R, level): the convex hull (ConvexHull in the plane of the flat, 2D points; or
    None) of the section `depth` above the lowest point along down `d`, where mesh edges
    cross that plane (and the vertices in it); R = rotation_down(d); level the plane's
    height in the turned frame."""
    R = rotation_down(d)
    q = vertices @ R.T
    level = q[:, 2].min() + max(depth, BED_CONTACT)
    z0, z1 = q[edges[:, 0], 2], q[edges[:, 1], 2]
    crossing = (z0 - level) * (z1 - level) < 0
    a, b = q[edges[crossing, 0]], q[edges[crossing, 1]]
    f = ((level - a[:, 2]) / (b[:, 2] - a[:, 2]))[:, None]
    points = np.concatenate([a[:, :2] + f * (b[:, :2] - a[:, :2]),
                             q[np.abs(q[:, 2] - level) < 1e-9, :2]])
    if len(points) < 3:
        return None, R, level
    try:
        return ConvexHull(points), R, level
    except QhullError:
        return None, R, level


def choose_orientations(vertices, triangles, center_of_mass, bore_axes=(),
                        min_base=MIN_BASE_AREA, samples=DIRECTION_SAMPLES, holes=(),
                        directions=None):
    """The ways to print a part, best first: the orientations (`directions` if given,
    else the bore axes both ways, the normals of the part's flat regions and `samples`
    directions spread over the sphere; each with the shallowest flat of FLAT_DEPTHS that
    works) where the part stands on a base whose convex hull has at least `min_base` mm^2,
    with its centre of mass STABILITY_MARGIN inside; ordered by those that tilt
    MIN_TIP_ANGLE before they tip first, then the least support (support_volume, the walls
    of `holes` left out: see hole_walls), then the shallowest flat.  The hull is an upper
    bound of the flat's area: the caller checks the exact solid and takes the first that
    passes."""
    vertices = np.asarray(vertices, dtype=float)
    triangles = np.asarray(triangles, dtype=int)
    edges = np.unique(np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                              triangles[:, [2, 0]]]), axis=1), axis=0)
    axes = [_unit(a) for a in bore_axes]
    if directions is None:
        directions = ([s * a for a in axes for s in (1.0, -1.0)]
                      + _flat_normals(vertices, triangles, min_base)
                      + list(_fibonacci_sphere(samples)))
    unique = []
    for d in directions:
        d = _unit(d)
        if all(float(d @ e) < 1.0 - 1e-9 for e in unique):
            unique.append(d)
    walls = hole_walls(vertices, triangles, holes) if len(holes) else None
    com = np.asarray(center_of_mass, dtype=float)
    cos_vertical = math.cos(math.radians(VERTICAL_TOLERANCE))
    found = []
    for d in unique:
        vertical = sum(abs(float(a @ d)) >= cos_vertical for a in axes)
        for depth in FLAT_DEPTHS:
            hull, R, level = _base(vertices, edges, d, depth)
            if hull is None or hull.volume < min_base:     # a 2D hull's volume is its area
                continue
            c = R @ com
            # signed distance inside the hull: min over its edges' inward offsets
            inside = -float((hull.equations[:, :2] @ c[:2] + hull.equations[:, 2]).max())
            if inside < STABILITY_MARGIN:
                continue
            tip = math.degrees(math.atan2(inside, max(c[2] - level, 1e-9)))
            support = support_area(vertices, triangles, d, depth, walls)
            volume = support_volume(vertices, triangles, d, depth, walls)
            found.append(((tip < MIN_TIP_ANGLE, round(volume), depth),
                          Orientation(d, depth, hull.volume, inside, support, vertical, tip,
                                      volume)))
            break
    found.sort(key=lambda item: item[0])
    return [orientation for _, orientation in found]


def _extent(points, angle):
    c, s = math.cos(angle), math.sin(angle)
    u = points @ np.array([c, s])
    v = points @ np.array([-s, c])
    return float(np.ptp(u)), float(np.ptp(v))


def bed_fit(points_xy, bed_x, bed_y, step_deg=1.0):
    """Whether a footprint (points (P, 2), mm) fits a bed_x x bed_y bed at some turn about
    z: (True, angle in radians, (width, depth)) or (False, None, smallest (width, depth)).

    Certified both ways.  A fit returned is a real fit at that angle.  "Does not fit" is
    proved: the bounding box's width and depth are Lipschitz in the angle with constant D
    (the footprint's diameter), so the excess e(a) = max(width - bed_x, depth - bed_y) is
    too; an interval of length h whose end excesses satisfy e0 + e1 > D h has no fitting
    angle, and intervals that do not yet satisfy it are bisected down to 1e-7 rad (where a
    fit would be within D h / 2 < 1e-4 mm of the bed and is reported as a fit).
    """
    pts = np.asarray(points_xy, dtype=float)
    try:
        pts = pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        pass
    diameter = float(np.linalg.norm(pts[:, None] - pts[None], axis=2).max())

    def excess(a):
        w, h = _extent(pts, a)
        return max(w - bed_x, h - bed_y), (w, h)

    smallest = None
    n = int(math.ceil(math.pi / math.radians(step_deg)))    # a half turn covers all boxes
    grid = np.linspace(0.0, math.pi, n + 1)
    values = [excess(a) for a in grid]
    for a, (e, size) in zip(grid, values):
        if e <= 0:
            return True, float(a), size
        if smallest is None or size[0] * size[1] < smallest[0] * smallest[1]:
            smallest = size
    stack = [(grid[k], grid[k + 1], values[k][0], values[k + 1][0]) for k in range(n)]
    while stack:
        lo, hi, e0, e1 = stack.pop()
        if e0 + e1 > diameter * (hi - lo):
            continue
        if hi - lo < 1e-7:
            return True, float(lo), excess(lo)[1]
        mid = (lo + hi) / 2
        em, size = excess(mid)
        if em <= 0:
            return True, float(mid), size
        stack += [(lo, mid, e0, em), (mid, hi, em, e1)]
    return False, None, smallest


def smallest_footprint(points_xy, bed_x, bed_y):
    """The angle a (radians, as bed_fit's: the box is measured along (cos a, sin a)) that
    gives a footprint (points (P, 2), mm) the bounding box of least area that still fits a
    bed_x x bed_y bed, and that box's (width, depth); None if no box with a side on the
    convex hull fits (the least-area box has a side on the hull).  For laying parts out on
    a plate."""
    pts = np.asarray(points_xy, dtype=float)
    try:
        pts = pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        pass
    edges = np.roll(pts, -1, axis=0) - pts
    best = None
    for angle in np.arctan2(edges[:, 1], edges[:, 0]):
        for turn in (angle, angle + math.pi / 2):
            w, h = _extent(pts, turn)
            if w <= bed_x and h <= bed_y and (best is None or w * h < best[1][0] * best[1][1]):
                best = (float(turn), (w, h))
    return best


def pack_plates(sizes, bed_x, bed_y, gap=PLATE_GAP):
    """Lay rectangles (width, depth) (mm) out on plates of bed_x x bed_y without overlap,
    `gap` between them and to the edges (shelves, tallest first, each part turned by 90
    degrees when that fits better); a rectangle that fits the bed but not with the gaps gets
    a plate of its own, centred.  Returns one list per plate of (index, x, y, turned), x, y
    the lower-left corner; ValueError naming the index of a rectangle larger than the bed."""
    order = sorted(range(len(sizes)), key=lambda k: -min(sizes[k]))
    plates = []          # each: {"shelves": [[y, height, x_used]], "items": [...]}
    for k in order:
        w, h = sizes[k]
        options = [(w, h, False), (h, w, True)]
        alone = [o for o in options if o[0] <= bed_x + 1e-9 and o[1] <= bed_y + 1e-9]
        options = [o for o in options if o[0] + 2 * gap <= bed_x + 1e-9
                   and o[1] + 2 * gap <= bed_y + 1e-9]
        if not alone:
            raise ValueError(f"part {k} ({w:.1f} x {h:.1f} mm) does not fit a "
                             f"{bed_x:g} x {bed_y:g} mm plate")
        if not options:
            ow, oh, turned = alone[0]
            plates.append({"shelves": [[bed_y, 0.0, bed_x]],        # full: nothing else
                           "items": [(k, (bed_x - ow) / 2, (bed_y - oh) / 2, turned)]})
            continue
        # prefer the wide way (short shelves)
        options.sort(key=lambda o: o[1])
        placed = False
        for plate in plates:
            for ow, oh, turned in options:
                for shelf in plate["shelves"]:
                    if oh <= shelf[1] + 1e-9 and shelf[2] + ow + gap <= bed_x + 1e-9:
                        plate["items"].append((k, shelf[2], shelf[0], turned))
                        shelf[2] += ow + gap
                        placed = True
                        break
                if placed:
                    break
                top = plate["shelves"][-1][0] + plate["shelves"][-1][1] + gap
                if top + oh + gap <= bed_y + 1e-9:
                    plate["shelves"].append([top, oh, gap + ow + gap])
                    plate["items"].append((k, gap, top, turned))
                    placed = True
                    break
            if placed:
                break
        if not placed:
            ow, oh, turned = options[0]
            plates.append({"shelves": [[gap, oh, gap + ow + gap]],
                           "items": [(k, gap, gap, turned)]})
    return [plate["items"] for plate in plates]
