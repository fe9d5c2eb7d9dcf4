# SPDX-License-Identifier: GPL-3.0-or-later
"""Certified body clearance (kinematics.clearance) and the collision-free search
(kinematics.collision_free) against an independent brute-force oracle.

The oracle, written here and sharing no code with kinematics.clearance or
kinematics.physical.segment_distance, moves the capsules of a CapsuleModel (home positions
in the base frame, mm) with the link poses of mechanism.link_poses(t) (rotation matrix and
translation times the scale) at dense angles of joint 0, and measures the exact distance of
two segments: the squared distance is a convex quadratic on the parameter square, so its
minimum is the interior critical point of the 2x2 normal equations when that lies in the
square, and otherwise lies on an edge of the square, i.e. is an end point's distance from
the other segment.  Minima of the sampled clearance are polished by golden-section search.
"""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))

from kinematics import FactorizationProvider, RationalMechanism  # noqa: E402
from kinematics.bodies import LinkLayout, PhysicalParameters, link_dimensions  # noqa: E402
from kinematics.clearance import (DEFAULT_TOL, REPORT_WINDOW, _speed_bounds,  # noqa: E402
                                  body_model, clearance, joint_rate_bounds, line_model)
from kinematics.collision_free import collision_free_design  # noqa: E402
from kin_support import generic_product  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)

DENSE = 3000            # oracle samples of joint 0's angle on the paper's mechanisms
RANDOM_SAMPLES = 720    # and on the random ones
RANDOM_CASES = 50
SLOPE_SAMPLES = 8192    # samples for the observed slopes (Lipschitz test)
EPS = 1e-6              # mm


# --- oracle -----------------------------------------------------------------------------------

def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _point_to_segment(x, a, b):
    """Distance of points x from segments [a, b] (a == b allowed)."""
    d = b - a
    dd = _dot(d, d)
    w = x - a
    u = np.where(dd > 0, _dot(w, d) / np.where(dd > 0, dd, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    return np.linalg.norm(w - u[..., None] * d, axis=-1)


def segment_gap(p0, p1, q0, q1):
    """Exact distance of the segments [p0, p1] and [q0, q1] (vectorised over leading axes).

    |r + s d1 - u d2|^2 (r = p0 - q0) is convex on [0, 1]^2: its minimum is the solution of
    a s - b u = -e, b s - c u = -f if that is inside the square (and the lines are not
    parallel), else on the boundary, where one parameter is 0 or 1.
    """
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, b, c = _dot(d1, d1), _dot(d1, d2), _dot(d2, d2)
    e, f = _dot(d1, r), _dot(d2, r)
    det = a * c - b * b
    skew = det > 1e-12 * a * c
    safe = np.where(skew, det, 1.0)
    s = (b * f - e * c) / safe
    u = (a * f - b * e) / safe
    inside = skew & (s >= 0) & (s <= 1) & (u >= 0) & (u <= 1)
    gap = np.linalg.norm(r + s[..., None] * d1 - u[..., None] * d2, axis=-1)
    return np.minimum.reduce([np.where(inside, gap, np.inf),
                              _point_to_segment(p0, q0, q1), _point_to_segment(p1, q0, q1),
                              _point_to_segment(q0, p0, p1), _point_to_segment(q1, p0, p1)])


def link_motion(mechanism, thetas, scale):
    """Rotations (N, T, 3, 3) and translations (N, T, 3) mm of the links at angles thetas
    (radians) of joint 0, from mechanism.link_poses."""
    thetas = np.atleast_1d(np.asarray(thetas, dtype=float))
    t = np.atleast_1d(mechanism.t_from_angle(thetas))
    poses = mechanism.link_poses(t)
    rot = np.stack([p.rotation_matrix() for p in poses])
    shift = np.stack([p.translation() for p in poses]) * scale
    return rot, shift


def oracle_grid(mechanism, scale, model, thetas, chunk=150):
    """(P, T) clearance of every capsule pair of the model at every angle."""
    rot, shift = link_motion(mechanism, thetas, scale)
    r = rot[model.link]
    ends = [np.einsum("ktij,kj->kti", r, x) + shift[model.link] for x in (model.start, model.end)]
    ia, ib = model.pairs[:, 0], model.pairs[:, 1]
    out = np.empty((len(ia), len(thetas)))
    for k in range(0, len(ia), chunk):
        a, b = ia[k:k + chunk], ib[k:k + chunk]
        out[k:k + chunk] = (segment_gap(ends[0][a], ends[1][a], ends[0][b], ends[1][b])
                            - (model.radius[a] + model.radius[b])[:, None])
    return out


def oracle_at(mechanism, scale, model, pair_index, thetas):
    """Clearance of capsule pairs pair_index (Q,) each at its own angle thetas (Q,)."""
    rot, shift = link_motion(mechanism, thetas, scale)
    cols = np.arange(len(thetas))
    ends = []
    for caps in (model.pairs[pair_index, 0], model.pairs[pair_index, 1]):
        r, v = rot[model.link[caps], cols], shift[model.link[caps], cols]
        ends.append((np.einsum("qij,qj->qi", r, model.start[caps]) + v,
                     np.einsum("qij,qj->qi", r, model.end[caps]) + v))
    gap = segment_gap(ends[0][0], ends[0][1], ends[1][0], ends[1][1])
    return gap - model.radius[model.pairs[pair_index, 0]] - model.radius[model.pairs[pair_index, 1]]


def golden_minimum(mechanism, scale, model, pair_index, lo, hi, iterations=70):
    """Golden-section search of each capsule pair's clearance on its bracket [lo, hi]
    (vectorised); returns the smallest value seen."""
    ratio = (math.sqrt(5) - 1) / 2
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    x1, x2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    f1 = oracle_at(mechanism, scale, model, pair_index, x1)
    f2 = oracle_at(mechanism, scale, model, pair_index, x2)
    best = np.minimum(f1, f2)
    for _ in range(iterations):
        left = f1 < f2
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        new_x1, new_x2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        x = np.where(left, new_x1, new_x2)
        fx = oracle_at(mechanism, scale, model, pair_index, x)
        # left: [lo, x2] keeps x1 as its upper point; right: [x1, hi] keeps x2 as its lower
        x1, x2, f1, f2 = (np.where(left, new_x1, x2), np.where(left, x1, new_x2),
                          np.where(left, fx, f2), np.where(left, f1, fx))
        best = np.minimum(best, fx)
    return best


def part_groups(model):
    """{frozenset of the two part labels: capsule pair indices}."""
    groups = {}
    for p, (i, j) in enumerate(model.pairs):
        groups.setdefault(frozenset((model.names[i][0], model.names[j][0])), []).append(p)
    return {key: np.array(v) for key, v in groups.items()}


def polished_minima(mechanism, scale, model, thetas, values, window=0.5):
    """(P,) capsule pair minima: the sampled minimum, polished by golden-section search at
    every sampled local minimum within `window` mm of the sampled minimum of its part pair
    (the grid is uniform and closed round the cycle)."""
    part_min = np.empty(len(values))
    for members in part_groups(model).values():
        part_min[members] = values[members].min()
    local = (values <= np.roll(values, 1, axis=1)) & (values <= np.roll(values, -1, axis=1))
    pi, ti = np.nonzero(local & (values <= part_min[:, None] + window))
    step = thetas[1] - thetas[0]
    best = values.min(axis=1)
    if len(pi):
        found = golden_minimum(mechanism, scale, model, pi, thetas[ti] - step,
                               thetas[ti] + step)
        np.minimum.at(best, pi, found)
    return best


def in_intervals(angles_deg, intervals):
    """Mask of the angles (degrees in [0, 360)) inside any reported interval (end < start
    wraps through 0)."""
    inside = np.zeros(len(angles_deg), dtype=bool)
    slack = 1e-9
    for start, end in intervals:
        if end >= start:
            inside |= (angles_deg >= start - slack) & (angles_deg <= end + slack)
        else:
            inside |= (angles_deg >= start - slack) | (angles_deg <= end + slack)
    return inside


def assert_intervals_cover(result, model, thetas, values, margin):
    """Every sampled angle where a part pair's clearance is below margin - EPS lies in one
    of that pair's interference intervals."""
    by_parts = {frozenset(p.parts): p for p in result.pairs}
    degrees = np.degrees(thetas)
    for key, members in part_groups(model).items():
        below = values[members].min(axis=0) < margin - EPS
        missed = below & ~in_intervals(degrees, by_parts[key].intervals)
        assert not missed.any(), (sorted(key), degrees[missed][:10], by_parts[key].intervals)


# --- mechanisms and models ------------------------------------------------------------------

@pytest.fixture(scope="module")
def paper_bennett():
    return bennett_mechanism()


@pytest.fixture(scope="module")
def paper_6r():
    return six_r_mechanism()


def default_body_model(mechanism, scale, physical=None, split_arms=True):
    design = mechanism.get_design(scale)
    dims = link_dimensions(design.dh, design.connection_points, physical or PhysicalParameters())
    return body_model(mechanism, scale, dims, split_arms=split_arms)


@pytest.fixture(scope="module", params=["bennett", "6r"])
def paper_case(request, paper_bennett, paper_6r):
    """(mechanism, scale, model, result, thetas, oracle values) of a paper mechanism with its
    default design and physical parameters, margin 1 mm."""
    m, scale = ((paper_bennett, BENNETT_DEMO_SCALE) if request.param == "bennett"
                else (paper_6r, SIX_R_DEMO_SCALE))
    model = default_body_model(m, scale)
    result = clearance(m, scale, model, margin=1.0)
    thetas = np.linspace(0.0, 2 * math.pi, DENSE, endpoint=False)
    return m, scale, model, result, thetas, oracle_grid(m, scale, model, thetas)


def random_mechanism(rng):
    """A random 4R (n = 2) or 6R (n = 3) linkage from a generic product of rotations."""
    n = 2 if rng.random() < 0.6 else 3
    _, curve = generic_product(rng, n, exact=False)
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))


def random_case(rng):
    """(mechanism, scale, model, margin, tol): random linkage, scale (its longest link 60 to
    250 mm), physical parameters and perturbed connection points, all valid links."""
    m = random_mechanism(rng)
    longest = float(m.get_design(1.0).dh[:, 1].max())
    scale = rng.uniform(60.0, 250.0) / longest
    design = m.get_design(scale)
    for _ in range(100):
        hub = rng.uniform(4.0, 10.0)
        clear = rng.uniform(0.1, 0.5)
        physical = PhysicalParameters(
            hub_radius=hub, clearance=clear, pin_radius=rng.uniform(1.0, hub - clear - 1.0),
            axial_gap=rng.uniform(0.2, 2.0), arm_radius=rng.uniform(2.0, 6.0))
        cp = design.connection_points + rng.normal(0.0, 6.0, design.connection_points.shape)
        dims = link_dimensions(design.dh, cp, physical)
        try:
            for d in dims:
                LinkLayout(d)
        except ValueError:
            continue
        model = body_model(m, scale, dims, split_arms=bool(rng.random() < 0.7))
        return m, scale, model, float(rng.uniform(0.0, 3.0)), float(rng.uniform(0.05, 0.3))
    raise AssertionError("no valid random links")


def joint_angles(mechanism, thetas):
    """(N, T) unwrapped joint angles measured from the link poses: the rotation of link k
    relative to link k-1 about the home direction of axis k."""
    rot, _ = link_motion(mechanism, thetas, 1.0)
    N = mechanism.num_joints
    g = mechanism.joint_axes()[:, :3]
    out = []
    for k in range(N):
        rel = np.einsum("tji,tjk->tik", rot[k - 1], rot[k])      # R_{k-1}^T R_k
        sin = 0.5 * (np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0],
                               rel[:, 1, 0] - rel[:, 0, 1]], -1) @ g[k])
        cos = 0.5 * (np.trace(rel, axis1=1, axis2=2) - 1.0)
        out.append(np.unwrap(np.arctan2(sin, cos)))
    return np.array(out)


# --- tests ------------------------------------------------------------------------------------
