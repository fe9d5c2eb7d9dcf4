# SPDX-License-Identifier: GPL-3.0-or-later
"""Refinement of a CAD mesh until it lies within a tolerance of the exact surface, independent
of FreeCAD (numpy).

A CAD mesher (OpenCascade's BRepMesh) places every vertex on the exact surface, but on a
narrow strip of a curved face (a rib between two slots across a round arm, say) it can join
vertices far apart round the curve: such a triangle cuts a chord up to 0.7 mm into the part,
where the mesher was asked for 0.01 mm.  `refine_to_surface` splits every edge whose midpoint
lies more than `tolerance` off the surface at the midpoint's projection on it, and repeats on
the new edges.  Splitting an edge splits the triangles on both its sides (one, two or three
split edges per triangle: the red-green patterns), so the mesh stays closed and its winding
is kept.

Lengths in mm.
"""

import numpy as np

__all__ = ["refine_to_surface"]

#: Rounds of edge splitting at most (each round at least quarters a chord's deviation: the
#: sag of a chord grows as the square of its length).
MAX_ROUNDS = 12
#: Most triangles (times the given number) that refinement may make: a mesh that needs more
#: is not near its surface at all.
MAX_GROWTH = 64


def _edge_key(a, b):
    return (a, b) if a < b else (b, a)


def refine_to_surface(vertices, triangles, labels, project, tolerance):
    """(vertices, triangles, labels) refined so that no edge's midpoint lies more than
    `tolerance` from its projection (each edge split at its midpoint's projection).

    vertices (V, 3) on the surface; triangles (T, 3) vertex indices, consistently wound;
    labels (T,) the patch (CAD face) of each triangle.  project(point, patches) gives the
    point of the surface nearest to `point` (a (3,) array): on the patch where `patches` has
    one label (an edge inside a patch), on the curve where they meet where it has two (an
    edge along a CAD edge), or None where the surface there is flat (a plane: nothing to
    refine).  The result's triangles keep their patch labels; its first V vertices are the
    given ones.  ValueError if MAX_ROUNDS, or MAX_GROWTH times the triangles, do not reach
    the tolerance."""
    points = [np.asarray(p, dtype=float) for p in vertices]
    tris = [tuple(int(i) for i in t) for t in triangles]
    labs = [int(x) for x in labels]
    checked = set()        # edges found within tolerance
    limit = MAX_GROWTH * max(1, len(tris))
    for _ in range(MAX_ROUNDS):
        sides = {}
        for t, (a, b, c) in enumerate(tris):
            for u, v in ((a, b), (b, c), (c, a)):
                sides.setdefault(_edge_key(u, v), []).append(t)
        splits = {}
        for edge, owners in sides.items():
            if edge in checked:
                continue
            patches = tuple(sorted({labs[t] for t in owners}))
            middle = (points[edge[0]] + points[edge[1]]) / 2
            target = project(middle, patches)
            if target is None or np.linalg.norm(target - middle) <= tolerance:
                checked.add(edge)
                continue
            splits[edge] = len(points)
            points.append(np.asarray(target, dtype=float))
        if not splits:
            return np.array(points), np.array(tris, dtype=np.int64), np.array(labs)
        new_tris, new_labs = [], []
        for t, corners in enumerate(tris):
            for piece in _split_triangle(corners, splits):
                new_tris.append(piece)
                new_labs.append(labs[t])
        tris, labs = new_tris, new_labs
        if len(tris) > limit:
            break
    raise ValueError(f"the mesh does not come within {tolerance} mm of the surface in "
                     f"{MAX_ROUNDS} rounds or {MAX_GROWTH} times the triangles")


def _split_triangle(corners, splits):
    """The pieces of triangle `corners` (a, b, c) whose edges in `splits` (edge -> index of
    its new middle vertex) are split: itself, two, three or four triangles, wound as it is."""
    a, b, c = corners
    mids = [splits.get(_edge_key(u, v)) for u, v in ((a, b), (b, c), (c, a))]
    count = sum(m is not None for m in mids)
    if count == 0:
        return [corners]
    if count == 3:
        ab, bc, ca = mids
        return [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    # rotate so that the first edge (p, q) is split and, with two, the second (q, r) too
    order = [(a, b, c), (b, c, a), (c, a, b)]
    k = next(i for i in range(3) if mids[i] is not None and
             (count == 1 or mids[(i + 1) % 3] is not None))
    p, q, r = order[k]
    m1 = mids[k]
    if count == 1:
        return [(p, m1, r), (m1, q, r)]
    m2 = mids[(k + 1) % 3]
    return [(p, m1, r), (m1, q, m2), (m1, m2, r)]
