# SPDX-License-Identifier: GPL-3.0-or-later
"""Self-collision check of the physical line model over the full motion cycle.

For two non-adjacent segments A (on link a) and B (on link b) the relative motion of link b
seen from link a is a motion polynomial R(t) (the product of the joint factors along the
shorter way round the loop), so the line of B seen from link a is R_eps l_B R_eps~, a line
with polynomial Pluecker coordinates.  Eq. 3 of the paper, g_A . gbar_B(t) + gbar_A . g_B(t)
= 0, is then a univariate polynomial in t whose real roots are the configurations where the
two lines meet (or are parallel).  A root is a collision when the two segments themselves
meet there (distance below a tolerance relative to the mechanism's size).  The home
configuration t = inf is checked directly, near-real complex roots (a double root split by
rounding) are candidates too, and pairs whose condition vanishes identically (lines that
always meet, or segments at rest relative to each other) are swept over the cycle in the
angle of joint 0, with the colliding stretches reported by their boundaries.

Options (collision_check): only_links=True restricts the pairs to two link segments,
terminate_on_first=True stops at the first contact; the default checks every pair and
reports every contact.
"""

import math
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .dual_quaternion import DualQuaternion, dual_quaternion_multiply
from .physical import segment_distance, segment_points

__all__ = ["collision_check", "PARALLEL_MIN_PAIRS"]

#: Below this many segment pairs the check runs in this process even with parallel=True:
#: starting worker processes costs more than a 4R or 6R check (a few milliseconds).
PARALLEL_MIN_PAIRS = 2000
#: Distance (relative to the mechanism's size) below which two segments count as touching.
CONTACT_RTOL = 1e-7
#: A condition whose coefficients are all below this fraction of the largest coefficient of
#: all pairs' conditions vanishes identically (its pair is swept).
VANISHING_RTOL = 1e-12
#: Imaginary part (relative) below which a root of the condition is a candidate.
NEAR_REAL_RTOL = 1e-5
#: Samples of joint 0's angle for pairs whose condition vanishes identically.
SWEEP_SAMPLES = 2048
#: terminate_on_first evaluates this many pairs first, and the rest only if none touch: a
#: contact among the first pairs costs a fraction of the full check, and no contact at most
#: one extra (small) evaluation.
FIRST_CONTACT_BATCH = 16

_CONJ = np.array([1, -1, -1, -1, 1, -1, -1, -1])
_EPS_CONJ = np.array([1, 1, 1, 1, -1, -1, -1, -1])


def _structure_constants():
    """T with (p q)_k = sum_ab T[k, a, b] p_a q_b for Study-parameter arrays."""
    e = np.eye(8)
    # products[a, b, k] = (e_a e_b)_k
    products = np.stack([dual_quaternion_multiply(e[a], e) for a in range(8)])
    return products.transpose(2, 0, 1)


_T = _structure_constants()


def _poly_mul(a, b):
    """Batched product of dual-quaternion polynomials a (P, 8, n) and b (P, 8, m), highest
    degree first (left times right)."""
    n, m = a.shape[-1], b.shape[-1]
    out = np.zeros(a.shape[:-2] + (8, n + m - 1))
    for i in range(n):
        out[..., :, i:i + m] += np.einsum("kab,pa,pbj->pkj", _T, a[..., :, i], b)
    return out


def _joint_factors(mechanism):
    """(N, 8, 2) coefficients J_j with pose_j = pose_{j-1} J_j (projectively), base = 1."""
    F, G = mechanism._F, mechanism._G
    n, N = len(F), 2 * len(F)
    out = np.zeros((N, 8, 2))
    for j in range(N):
        h = F[j] if j < n else G[N - 1 - j]
        out[j, 0, 0] = 1.0
        out[j, :, 1] = -h
        if j >= n:  # conj(t - h): the G factors are traversed backwards
            out[j] *= _CONJ[:, None]
    return out


def _relative_motions(joint_factors, link_pairs, degree):
    """(P, 8, degree + 1): R(t) with pose_b = pose_a R(t) projectively, the shorter way round
    the loop, padded with leading zero coefficients."""
    N = len(joint_factors)
    out = np.zeros((len(link_pairs), 8, degree + 1))
    for p, (a, b) in enumerate(link_pairs):
        forward = [(a + k) % N for k in range(1, (b - a) % N + 1)]
        backward = [(b + k) % N for k in range(1, (a - b) % N + 1)]
        path = forward if len(forward) <= len(backward) else backward
        r = np.zeros((1, 8, 1))
        r[0, 0, 0] = 1.0
        for j in path:
            r = _poly_mul(r, joint_factors[j][None])
        r = r[0]
        if path is backward:  # pose_a = pose_b J_{b+1} ... J_a, so R = conj(...)
            r = r * _CONJ[:, None]
        out[p, :, degree + 1 - r.shape[1]:] = r
    return out


def _conditions(lines_a, motions, lines_b):
    """(P, 2 d + 1) coefficients of Eq. 3 between line A and line B moved by R(t)."""
    r_eps = motions * _EPS_CONJ[:, None]
    l_dq = np.zeros((len(lines_b), 8, 1))
    l_dq[:, 1:4, 0] = lines_b[:, :3]
    l_dq[:, 5:8, 0] = lines_b[:, 3:]
    moved = _poly_mul(_poly_mul(r_eps, l_dq), r_eps * _CONJ[:, None])
    g_moved, m_moved = moved[:, 1:4], moved[:, 5:8]
    return (np.einsum("pi,pik->pk", lines_a[:, 3:], g_moved)
            + np.einsum("pi,pik->pk", lines_a[:, :3], m_moved))


def _segments_by_carrier(mechanism, connection_points):
    """Home segments with the link that carries each: list of (kind, index, link, P, Q)."""
    axes = mechanism.joint_axes()
    P, Q = segment_points(axes, connection_points)
    N = len(axes)
    segs = []
    for j in range(N):
        segs.append(("joint", j, j, Q[j - 1], P[j]))  # on axis j: carried by link j (and j-1)
        segs.append(("link", j, j, P[j], Q[j]))
    return segs


def _condition_reference(conditions):
    """The largest coefficient of all rows: the scale against which a row vanishes."""
    return max(float(np.abs(conditions).max()), 1e-300)


def _real_candidates(conditions, reference=None):
    """Per row: real (and near-real) roots of the polynomial (highest degree first), as a list
    of lists, or None where the polynomial vanishes identically (its coefficients are at most
    VANISHING_RTOL x `reference`, by default _condition_reference of these rows).  Rows of
    equal degree share one batched eigenvalue computation of their companion matrices."""
    scale = np.abs(conditions).max(axis=1)
    overall = _condition_reference(conditions) if reference is None else reference
    out = [None] * len(conditions)
    by_degree = {}
    for p, row in enumerate(conditions):
        if scale[p] <= VANISHING_RTOL * overall:
            continue
        nz = np.flatnonzero(np.abs(row) > 1e-13 * scale[p])
        trimmed = row[nz[0]:]
        by_degree.setdefault(len(trimmed) - 1, []).append((p, trimmed))
    for degree, items in by_degree.items():
        if degree == 0:
            for p, _ in items:
                out[p] = []
            continue
        rows = np.array([r for _, r in items])
        monic = rows[:, 1:] / rows[:, :1]
        companion = np.zeros((len(rows), degree, degree))
        companion[:, 0, :] = -monic
        companion[:, np.arange(1, degree), np.arange(degree - 1)] = 1.0
        roots = np.linalg.eigvals(companion)
        near_real = np.abs(roots.imag) <= NEAR_REAL_RTOL * np.maximum(1.0, np.abs(roots))
        x = roots.real
        deriv = rows[:, :-1] * np.arange(degree, 0, -1)
        for _ in range(3):  # Newton polish on the real axis, all rows at once
            value = _polyval_rows(rows, x)
            slope = _polyval_rows(deriv, x)
            step = np.where(slope != 0, value / np.where(slope != 0, slope, 1.0), 0.0)
            x = np.where(np.isfinite(x - step), x - step, x)
        for (p, _), mask, xs in zip(items, near_real, x):
            out[p] = xs[mask].tolist()
    return out


def _polyval_rows(rows, x):
    """Evaluate each row's polynomial at each of its own points x (rows (P, k), x (P, m))."""
    value = np.zeros_like(x)
    for k in range(rows.shape[1]):
        value = value * x + rows[:, k:k + 1]
    return value


def collision_check(mechanism, connection_points, parallel=False, records=False,
                    only_links=False, terminate_on_first=False):
    """Sorted curve parameters t at which the physical model self-intersects.

    By default every pair of non-adjacent segments (joint and link segments) is checked and
    every contact is reported: the result is complete, and [] certifies the model
    collision-free.  Two options trade that for speed (both as in rational-linkages):

    * only_links=True checks only pairs of two link segments and leaves out every pair with
      a joint segment: a quick check while designing, when the joints are short.  Its result
      is the part of the default result that link-link pairs give (whether a condition
      vanishes identically is judged relative to the link-link pairs' conditions only, which
      decides differently only for a condition within a factor VANISHING_RTOL of zero); []
      certifies only that no two links meet (a link may still hit a joint).  Unlike the
      reference, links that share a joint are still checked: here joints have a length.
    * terminate_on_first=True returns as soon as one contact is found: at most one t (one
      record), one of the default result's, for a search that only needs to reject a
      colliding design.  Pairs are visited in segment order (joint 0, link 0, joint 1, ...),
      except that those whose Eq. 3 condition (nearly) vanishes identically come last; of
      the first colliding pair the contact of smallest t is reported (t = inf, the home
      configuration, last).  [] is still a certificate: then every pair was checked.

    With records=True, a list of dicts instead: t, angle (joint 0, radians), the two
    segments (kind, index), the contact point (base frame) and, for stretches of permanent
    contact found by the sweep, "interval": (t_start, t_end).
    """
    segs = _segments_by_carrier(mechanism, connection_points)
    pairs = _segment_pairs(segs, only_links)
    geometry = _pair_geometry(mechanism, segs, pairs)
    tol = CONTACT_RTOL * _size(segs)
    if terminate_on_first:
        found = _first_contact(mechanism, segs, pairs, geometry, parallel, tol)
    else:
        candidates = _real_candidates(_pair_conditions(geometry, slice(None), parallel))
        found, swept = _contacts_at_candidates(mechanism, segs, pairs, candidates, tol)
        for i, j in swept:
            found.extend(_sweep(mechanism, segs, i, j, tol))
    # one record per contact (a root found twice, e.g. a polished double root, is one contact)
    found.sort(key=lambda r: (r["segments"], r["t"]))
    unique = []
    for rec in found:
        if unique and unique[-1]["segments"] == rec["segments"] and _same_t(unique[-1]["t"],
                                                                           rec["t"]):
            continue
        unique.append(rec)
    for rec in unique:
        rec["angle"] = mechanism.angle_from_t(rec["t"])
    unique.sort(key=lambda r: r["t"])
    if records:
        return unique
    ts = []
    for rec in unique:
        if not ts or not _same_t(ts[-1], rec["t"]):
            ts.append(rec["t"])
    return ts


def _segment_pairs(segs, only_links):
    """(i, j), i < j, of the segments to check: every non-adjacent pair, or only pairs of two
    link segments."""
    n_seg = len(segs)
    pairs = [(i, j) for i in range(n_seg) for j in range(i + 1, n_seg)
             if (j - i) % n_seg not in (1, n_seg - 1)]
    if only_links:
        pairs = [(i, j) for i, j in pairs if segs[i][0] == segs[j][0] == "link"]
    return pairs


def _pair_geometry(mechanism, segs, pairs):
    """What Eq. 3 of each pair is made of: (lines A (P, 6), relative motions R(t) (P, 8,
    d + 1), lines B (P, 6)), d = num_joints / 2."""
    axes = mechanism.joint_axes()
    lines = np.array([axes[index] if kind == "joint" else _line(p, q, axes, link)
                      for kind, index, link, p, q in segs])
    link_pairs = [(segs[i][2], segs[j][2]) for i, j in pairs]
    distinct = sorted(set(link_pairs))
    motions = _relative_motions(_joint_factors(mechanism), distinct, mechanism.num_joints // 2)
    motion_of = {lp: k for k, lp in enumerate(distinct)}
    index = np.array([motion_of[lp] for lp in link_pairs])
    ia = np.array([i for i, _ in pairs])
    ib = np.array([j for _, j in pairs])
    return lines[ia], motions[index], lines[ib]


def _pair_conditions(geometry, rows, parallel):
    """(P, 2 d + 1) coefficients of Eq. 3 for the pairs `rows` (a slice) of `geometry`."""
    lines_a, motions, lines_b = (g[rows] for g in geometry)
    if parallel and len(lines_a) >= PARALLEL_MIN_PAIRS:
        chunks = np.array_split(np.arange(len(lines_a)), 2 * (os.cpu_count() or 1))
        with ProcessPoolExecutor() as pool:
            parts = pool.map(_conditions_chunk, [(lines_a[c], motions[c], lines_b[c])
                                                 for c in chunks])
            return np.concatenate(list(parts))
    return _conditions(lines_a, motions, lines_b)


def _condition_bound(geometry):
    """An upper bound of every coefficient of every pair's Eq. 3 condition:
    |g_A . gbar_B + gbar_A . g_B| <= |l_A| |l_B(t)_k| and |p q| <= sqrt(2) |p| |q| for dual
    quaternions (8-norms), so each coefficient is at most 2 |l_A| |l_B| (sum_i |R_i|)^2;
    1e-9 more for rounding."""
    lines_a, motions, lines_b = geometry
    size = (np.linalg.norm(lines_a, axis=1) * np.linalg.norm(lines_b, axis=1)
            * np.linalg.norm(motions, axis=1).sum(axis=1) ** 2)
    return 2 * (1 + 1e-9) * float(size.max())


def _contacts_at_candidates(mechanism, segs, pairs, candidates, tol):
    """Contacts of the pairs at their candidates (home first, then the roots in increasing
    t), all in one vectorised evaluation of just the two segments of each pair at each of
    its candidates: (records in pair order, pairs left to the sweep)."""
    flat_pair, flat_t, swept = [], [], []
    for k, ((i, j), cand) in enumerate(zip(pairs, candidates)):
        if cand is None:
            swept.append((i, j))
            continue
        for t in [math.inf] + sorted(cand):
            flat_pair.append(k)
            flat_t.append(t)
    found = []
    if not flat_t:
        return found, swept
    ts = np.array(flat_t)
    poses = np.stack(mechanism._link_pose_arrays(ts))  # (N, T, 8)
    ends_a = _ends_at(segs, poses, [pairs[k][0] for k in flat_pair])
    ends_b = _ends_at(segs, poses, [pairs[k][1] for k in flat_pair])
    d, _, _, cp, cq = segment_distance(ends_a[:, 0], ends_a[:, 1], ends_b[:, 0], ends_b[:, 1])
    for m in np.flatnonzero(d <= tol):
        i, j = pairs[flat_pair[m]]
        found.append({"t": float(ts[m]), "segments": (segs[i][:2], segs[j][:2]),
                      "point": (cp[m] + cq[m]) / 2})
    return found, swept


def _ends_at(segs, poses, which):
    """(T, 2, 3): the end points in the base frame of segment which[r] moved by its link's
    pose poses[link, r] (poses of shape (N, T, 8))."""
    links = np.array([segs[k][2] for k in which])
    pose = DualQuaternion._wrap(poses[links, np.arange(len(which))][:, None, :])
    return pose.act_on_point(np.array([[segs[k][3], segs[k][4]] for k in which]))


def _first_contact(mechanism, segs, pairs, geometry, parallel, tol):
    """[the first contact] in the order of collision_check(terminate_on_first=True), or [].

    Eq. 3, its roots and the contacts are computed for the first FIRST_CONTACT_BATCH pairs,
    then (if none touch) for the rest.  Whether a condition vanishes identically is decided
    as in the full check, relative to the largest coefficient of all pairs, which is only
    known at the end: a pair is surely not swept when its condition exceeds that test for
    _condition_bound, surely swept when it passes it for the largest coefficient seen so far,
    and left to the end otherwise."""
    bound = _condition_bound(geometry)
    largest = 0.0
    unsure, unsure_conditions, swept = [], [], []
    for batch in (slice(0, FIRST_CONTACT_BATCH), slice(FIRST_CONTACT_BATCH, len(pairs))):
        if batch.start >= len(pairs):
            break
        conditions = _pair_conditions(geometry, batch, parallel)
        largest = max(largest, _condition_reference(conditions))
        candidates = _real_candidates(conditions, bound)
        found, _ = _contacts_at_candidates(mechanism, segs, pairs[batch], candidates, tol)
        if found:
            return _earliest(found)
        for pair, row, cand in zip(pairs[batch], conditions, candidates):
            if cand is not None:
                continue
            if np.abs(row).max() <= VANISHING_RTOL * largest:
                swept.append(pair)
            else:
                unsure.append(pair)
                unsure_conditions.append(row)
    if unsure:  # every condition is known now: the full check's own test
        candidates = _real_candidates(np.array(unsure_conditions), largest)
        found, left = _contacts_at_candidates(mechanism, segs, unsure, candidates, tol)
        if found:
            return _earliest(found)
        swept.extend(left)
    for i, j in sorted(swept):
        found = _sweep(mechanism, segs, i, j, tol)
        if found:
            return _earliest(found)
    return []


def _earliest(found):
    """[the contact of smallest t (inf last) of the pair of found[0]]."""
    first = [r for r in found if r["segments"] == found[0]["segments"]]
    return [min(first, key=lambda r: r["t"])]


def _conditions_chunk(args):
    return _conditions(*args)


def _line(p, q, axes, link):
    d = q - p
    n = np.linalg.norm(d)
    if n == 0:
        return axes[link]  # a zero-length segment: any line through the point would do
    g = d / n
    return np.concatenate([g, np.cross(p, g)])


def _size(segs):
    pts = np.array([s[3] for s in segs] + [s[4] for s in segs])
    return max(float(np.ptp(pts, axis=0).max()), 1e-12)


def _same_t(t0, t1):
    """Two curve parameters denote one configuration (inf only equals inf)."""
    if math.isinf(t0) or math.isinf(t1):
        return t0 == t1
    return abs(t0 - t1) <= 1e-9 * max(1.0, abs(t0), abs(t1))


def _moved_segments(mechanism, segs, ts):
    """Segment end points at every t in the base frame: array (n_seg, 2, T, 3)."""
    poses = mechanism._link_pose_arrays(ts)
    out = np.empty((len(segs), 2, len(ts), 3))
    for link in sorted({s[2] for s in segs}):
        mine = [k for k, s in enumerate(segs) if s[2] == link]
        points = np.array([[segs[k][3], segs[k][4]] for k in mine])  # (m, 2, 3)
        pose = DualQuaternion._wrap(poses[link][:, None, None, :])
        out[mine] = pose.act_on_point(points[None]).transpose(1, 2, 0, 3)
    return out


def _sweep(mechanism, segs, i, j, tol):
    """Contacts of a pair whose Eq. 3 condition vanishes identically, by a dense sweep of
    SWEEP_SAMPLES angles of joint 0; each stretch of contact is reported by the parameters of
    its first and last touching sample (stretches shorter than one step can be missed)."""
    angles = np.linspace(0.0, 2 * math.pi, SWEEP_SAMPLES, endpoint=False)
    ts = mechanism.t_from_angle(angles)
    ts = np.where(angles == 0, math.inf, ts)

    def touching(t_values):
        moved = _moved_segments(mechanism, [segs[i], segs[j]], np.asarray(t_values, float))
        d, _, _, cp, cq = segment_distance(moved[0, 0], moved[0, 1], moved[1, 0], moved[1, 1])
        return d <= tol * 10, (cp + cq) / 2

    hit, points = touching(ts)
    if not hit.any():
        return []
    pair = (segs[i][:2], segs[j][:2])
    if hit.all():
        return [{"t": math.inf, "segments": pair, "point": points[0],
                 "interval": (-math.inf, math.inf)}]
    out = []
    m = len(angles)
    start = int(np.argmax(~hit))  # begin the scan at a free sample so stretches are whole
    k = 0
    while k < m:
        idx = (start + k) % m
        if hit[idx]:
            first = idx
            while k < m and hit[(start + k) % m]:
                k += 1
            last = (start + k - 1) % m
            t0 = mechanism.t_from_angle(angles[first])
            t1 = mechanism.t_from_angle(angles[last])
            out.append({"t": t0 if angles[first] else math.inf, "segments": pair,
                        "point": points[first], "interval": (t0, t1)})
        k += 1
    return out
