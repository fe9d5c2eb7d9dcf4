# SPDX-License-Identifier: GPL-3.0-or-later
"""Certified body clearance (kinematics.clearance) and the collision-free search
(kinematics.collision_free) against an independent brute-force oracle.

The oracle, sharing no code with kinematics.clearance or kinematics.physical.segment_distance
(its segment distance is kin_support.segment_segment_distance), moves the capsules of a CapsuleModel (home positions
in the base frame, mm) with the link poses of mechanism.link_poses(t) (rotation matrix and
translation times the scale) at dense angles of joint 0, and measures the exact distance of
two segments: the squared distance is a convex quadratic on the parameter square, so its
minimum is the interior critical point of the 2x2 normal equations when that lies in the
square, and otherwise lies on an edge of the square, i.e. is an end point's distance from
the other segment.  Minima of the sampled clearance are polished by golden-section search.
"""

import math
import re
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))

import kinematics.clearance as clearance_module  # noqa: E402
from kinematics import FactorizationProvider, RationalMechanism  # noqa: E402
from kinematics.bodies import LinkLayout, PhysicalParameters, link_dimensions  # noqa: E402
from kinematics.clearance import (DEFAULT_TOL, REPORT_WINDOW, _speed_bounds,  # noqa: E402
                                  body_model, clearance, joint_rate_bounds, line_model)
from kinematics.collision_free import collision_free_design  # noqa: E402
from kin_support import generic_product, segment_segment_distance  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)

DENSE = 3000            # oracle samples of joint 0's angle on the paper's mechanisms
RANDOM_SAMPLES = 720    # and on the random ones
RANDOM_CASES = 50
SLOPE_SAMPLES = 1440    # samples for the observed slopes of random models (Lipschitz test)
EPS = 1e-6              # mm


# --- oracle -----------------------------------------------------------------------------------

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
        gap = segment_segment_distance(ends[0][a], ends[1][a], ends[0][b], ends[1][b])
        out[k:k + chunk] = gap - (model.radius[a] + model.radius[b])[:, None]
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
    gap = segment_segment_distance(ends[0][0], ends[0][1], ends[1][0], ends[1][1])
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


def polished_minima(mechanism, scale, model, thetas, values, window=0.5, every_minimum=True):
    """(P,) capsule pair minima: the sampled minimum, polished by golden-section search on
    the two grid steps round every sampled local minimum (every_minimum=False: round the
    sampled minimum only) of the capsule pairs whose sampled minimum is within `window` mm
    of that of their part pair (the grid is uniform and closed round the cycle)."""
    part_min = np.empty(len(values))
    for members in part_groups(model).values():
        part_min[members] = values[members].min()
    close = values.min(axis=1) <= part_min + window
    if every_minimum:
        local = (values <= np.roll(values, 1, axis=1)) & (values <= np.roll(values, -1, axis=1))
        pi, ti = np.nonzero(local & (values <= part_min[:, None] + window))
    else:
        pi = np.flatnonzero(close)
        ti = values[pi].argmin(axis=1)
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


def local_rate_bounds(mechanism, lo, hi):
    """(Q, N) the certificate's bounds of |d theta_k / d theta_0| on the angle intervals
    [lo, hi] (built as kinematics.clearance.clearance builds them)."""
    c = clearance_module
    data = c._joint_factor_data(mechanism)
    critical = [[(tc, mechanism.angle_from_t(tc), float(c._rate_ratio(data, k, tc)))
                 for tc in c._rate_critical_points(data, k)] for k in range(len(data))]
    return c._local_rate_bounds(mechanism, data, critical, np.asarray(lo, dtype=float),
                                np.asarray(hi, dtype=float))


def local_speed_bounds(mechanism, scale, model, pair_index, lo, hi):
    """(Q,) the certificate's Lipschitz constants of capsule pairs pair_index on [lo, hi]."""
    c = clearance_module
    coef = c._speed_coefficients(mechanism, scale, model)[pair_index]
    return c._bounds_from_rates(coef, local_rate_bounds(mechanism, lo, hi))


# --- tests ------------------------------------------------------------------------------------

def test_paper_minima_match_the_oracle(paper_case):
    """Per part pair: the certified lower bound is below the oracle's (polished) minimum,
    the reported minimum is a real clearance (not below the oracle's minimum, attained by
    the named capsules at the reported angle) and within the documented accuracy of it."""
    m, scale, model, result, thetas, values = paper_case
    margin = result.margin
    polished = polished_minima(m, scale, model, thetas, values)
    groups = part_groups(model)
    assert {frozenset(p.parts) for p in result.pairs} == set(groups)
    assert result.lower_bound == min(p.lower_bound for p in result.pairs)
    assert result.min_clearance == min(p.min_clearance for p in result.pairs)
    for pair in result.pairs:
        members = groups[frozenset(pair.parts)]
        brute = polished[members].min()
        assert pair.lower_bound <= brute + EPS, (pair, pair.lower_bound, brute)
        assert pair.min_clearance >= brute - EPS, (pair, brute)
        if brute < margin + REPORT_WINDOW:
            accuracy = DEFAULT_TOL + 0.25 * abs(margin - pair.min_clearance)
            assert pair.min_clearance - brute <= accuracy + EPS, (pair, brute, accuracy)
        # the named capsules have exactly min_clearance at the reported angle
        named = [p for p in members
                 if (model.names[model.pairs[p, 0]][1], model.names[model.pairs[p, 1]][1])
                 in (pair.capsules, pair.capsules[::-1])]
        at_angle = oracle_at(m, scale, model, np.array(named),
                             np.full(len(named), math.radians(pair.angle)))
        assert np.abs(at_angle - pair.min_clearance).min() <= EPS, (pair, at_angle)
    # the paper's default designs interfere (that is what collision_free_design is for)
    assert not result.collision_free and result.lower_bound < result.margin
    # the plotted profile is the smallest clearance of any pair at its angles
    degrees, profile = result.profile()
    expected = oracle_grid(m, scale, model, np.radians(degrees)).min(axis=0)
    np.testing.assert_allclose(profile, expected, atol=1e-9)


def test_paper_interference_intervals_cover_the_oracle(paper_case):
    """No angle where the oracle sees a part pair closer than the margin lies outside that
    pair's reported intervals; the intervals are in [0, 360] and some wrap through 0 on the
    Bennett."""
    m, scale, model, result, thetas, values = paper_case
    assert_intervals_cover(result, model, thetas, values, result.margin)
    spans = [s for p in result.pairs for s in p.intervals]
    assert spans and all(0.0 <= a <= 360.0 and 0.0 <= b <= 360.0 for a, b in spans)
    if m.num_joints == 4:
        assert any(b < a for a, b in spans)   # the wrap-around case is exercised
    # a margin above every clearance: the whole cycle for every pair; below all: nothing
    everywhere = clearance(m, scale, model, margin=values.max() + 1.0)
    assert all(p.intervals == [(0.0, 360.0)] for p in everywhere.pairs)
    nowhere = clearance(m, scale, model, margin=float(-model.radius.max() * 2 - 1.0))
    assert nowhere.collision_free and not nowhere.interfering()


def test_random_models_certified_bound_and_intervals():
    """Random 4R/6R linkages, scales, physical parameters, perturbed connection points,
    margins and tolerances: the certified lower bound of every part pair is below the
    oracle's minimum (sampled, and polished round the sampled minimum), and the sampled
    angles below the margin are in the intervals."""
    rng = np.random.default_rng(20250214)
    thetas = np.linspace(0.0, 2 * math.pi, RANDOM_SAMPLES, endpoint=False)
    kinds, below_samples, clear_pairs = set(), 0, 0
    for case in range(RANDOM_CASES):
        m, scale, model, margin, tol = random_case(rng)
        kinds.add(m.num_joints)
        result = clearance(m, scale, model, margin=margin, tol=tol)
        values = oracle_grid(m, scale, model, thetas)
        polished = polished_minima(m, scale, model, thetas, values, every_minimum=False)
        groups = part_groups(model)
        assert {frozenset(p.parts) for p in result.pairs} == set(groups)
        for pair in result.pairs:
            members = groups[frozenset(pair.parts)]
            brute = min(values[members].min(), polished[members].min())
            # strict up to rounding (pairs at constant distance agree to ~1e-13 mm)
            assert pair.lower_bound <= brute + 1e-9, (case, pair, pair.lower_bound, brute)
            assert pair.min_clearance >= pair.lower_bound - 1e-9
        assert result.collision_free == (result.lower_bound >= margin)
        assert_intervals_cover(result, model, thetas, values, margin)
        below_samples += int((values < margin).sum())
        clear_pairs += sum(1 for p in result.pairs if not p.intervals)
    assert kinds == {4, 6} and below_samples and clear_pairs   # not vacuous


def line_model_case(m):
    """(line model at scale 1, its size, contact records of collision_check)."""
    model = line_model(m, 1.0)
    size = float(np.ptp(np.concatenate([model.start, model.end]), axis=0).max())
    return model, size, m.collision_check(records=True)


@pytest.mark.parametrize("which", ["paper_bennett", "paper_6r", "float_6r", "exact_6r"])
def test_line_model_agrees_with_eq3(which, request):
    """Radius-0 capsules of the line model: every Eq. 3 contact of collision_check is a zero
    of the oracle's distance at its angle and of the certified clearance (min within 2 tol,
    at that angle); every other pair is certified strictly apart; with a small positive
    margin the interfering pairs are exactly the contact pairs, their intervals holding the
    contact angles."""
    m = request.getfixturevalue(which)
    model, size, records = line_model_case(m)
    assert records                                     # these line models touch
    tol = 1e-7 * size
    result = clearance(m, 1.0, model, margin=0.0, tol=tol)
    by_parts = {frozenset(p.parts): p for p in result.pairs}
    n_seg = 2 * m.num_joints
    assert len(by_parts) == n_seg * (n_seg - 3) // 2   # every non-adjacent pair of segments
    index = {name[0]: k for k, name in enumerate(model.names)}
    contacts = {}
    for rec in records:
        key = frozenset(f"{kind} {i}" for kind, i in rec["segments"])
        contacts.setdefault(key, []).append(math.degrees(rec["angle"]))
        a, b = (index[f"{kind} {i}"] for kind, i in rec["segments"])
        p = np.flatnonzero(((model.pairs[:, 0] == a) & (model.pairs[:, 1] == b))
                           | ((model.pairs[:, 0] == b) & (model.pairs[:, 1] == a)))
        assert len(p) == 1
        assert oracle_at(m, 1.0, model, p, np.array([rec["angle"]]))[0] <= 1e-6 * size, rec
    for key, pair in by_parts.items():
        if key in contacts:
            assert pair.lower_bound <= pair.min_clearance <= 2 * tol, pair
            gaps = [abs((pair.angle - a + 180.0) % 360.0 - 180.0) for a in contacts[key]]
            assert min(gaps) <= 1e-3, (pair, contacts[key])
        else:
            # the closest such pair, joint 1 - link 3 of the paper's 6R, passes 9e-4 x size
            # away near 29.9 deg: link 3 touches link 1 (29.83 deg) 0.01 units from link 1's
            # start, the end of joint segment 1 -- near, but certified apart
            assert pair.lower_bound > 0.0, pair
    small = clearance(m, 1.0, model, margin=1e-4 * size, tol=tol)
    assert {frozenset(p.parts) for p in small.interfering()} == set(contacts)
    for pair in small.interfering():
        inside = in_intervals(np.array(contacts[frozenset(pair.parts)]) % 360.0, pair.intervals)
        assert inside.all(), (pair, contacts[frozenset(pair.parts)])


@pytest.mark.parametrize("which", ["bennett", "6r", "random4r", "random6r"])
def test_joint_rate_bounds_are_tight(which, paper_bennett, paper_6r):
    """joint_rate_bounds is at least the largest |d theta_k / d theta_0| measured by finite
    differences of joint angles read off the link poses, and within 0.5 % of it."""
    if which == "bennett":
        m = paper_bennett
    elif which == "6r":
        m = paper_6r
    else:
        rng = np.random.default_rng(7 if which == "random4r" else 11)
        n = 2 if which == "random4r" else 3
        m = RationalMechanism(FactorizationProvider.factorize_motion_curve(
            generic_product(rng, n, exact=False)[1]))
    bounds = joint_rate_bounds(m)
    thetas = np.linspace(0.0, 2 * math.pi, 40001)
    angles = joint_angles(m, thetas)
    np.testing.assert_allclose(angles[0] - angles[0][0], thetas, atol=1e-9)
    rates = np.abs(np.diff(angles, axis=1)) / np.diff(thetas)
    measured = rates.max(axis=1)
    assert bounds[0] == pytest.approx(1.0, abs=1e-8)
    assert np.all(measured <= bounds + 1e-9), (measured, bounds)
    assert np.all(measured >= 0.995 * bounds), (measured, bounds)
    # the per-interval bounds of the certificate: intervals of 400 grid steps (the first
    # starts at 0, the last ends at 2 pi), each at least the measured rates inside it and
    # within 0.5 % of their maximum
    edges = np.arange(0, len(thetas), 400)
    edges[-1] = len(thetas) - 1
    local = local_rate_bounds(m, thetas[edges[:-1]], thetas[edges[1:]])
    for q, (i, j) in enumerate(zip(edges[:-1], edges[1:])):
        inside = rates[:, i:j].max(axis=1)
        assert np.all(inside <= local[q] + 1e-9), (q, inside, local[q])
        assert np.all(inside >= 0.995 * local[q]), (q, inside, local[q])
        assert np.all(local[q] <= bounds * (1 + 1e-9))


def random_models(count, seed):
    """(mechanism, scale, model) of `count` random cases."""
    rng = np.random.default_rng(seed)
    return [random_case(rng)[:3] for _ in range(count)]


def test_lipschitz_bounds_hold(paper_case):
    """The observed slope of every capsule pair's clearance between consecutive dense
    samples never exceeds the whole-cycle speed bound, nor, on blocks of 25 samples, the
    per-interval bound the certificate uses (paper designs, split arms)."""
    m, scale, model, _, thetas, values = paper_case
    assert_slopes_within_bounds(m, scale, model, thetas, values)
    closed = np.concatenate([values, values[:, :1]], axis=1)
    slopes = np.abs(np.diff(closed, axis=1)) / (2 * math.pi / len(thetas))   # (P, T)
    block = 25
    starts = np.arange(0, len(thetas), block)
    lo = thetas[starts]
    hi = np.append(thetas[starts[1:]], 2 * math.pi)
    P = len(model.pairs)
    pair_index = np.repeat(np.arange(P), len(starts))
    bounds = local_speed_bounds(m, scale, model, pair_index, np.tile(lo, P),
                                np.tile(hi, P)).reshape(P, len(starts))
    observed = np.maximum.reduceat(slopes, starts, axis=1)
    excess = observed - bounds
    worst = np.unravel_index(np.argmax(excess), excess.shape)
    assert excess.max() <= EPS, (worst, observed[worst], bounds[worst])
    assert np.all(bounds <= _speed_bounds(m, scale, model)[:, None] * (1 + 1e-9) + 1e-12)


def assert_slopes_within_bounds(m, scale, model, thetas, values):
    """The largest slope of each capsule pair's sampled clearance (closed round the cycle)
    is within EPS of _speed_bounds, and some pair moves (the check is not vacuous)."""
    closed = np.concatenate([values, values[:, :1]], axis=1)
    step = 2 * math.pi / len(thetas)
    slopes = np.abs(np.diff(closed, axis=1)).max(axis=1) / step
    bounds = _speed_bounds(m, scale, model)
    assert bounds.shape == slopes.shape and np.all(np.isfinite(bounds))
    excess = slopes - bounds
    assert excess.max() <= EPS, (model.names[model.pairs[np.argmax(excess), 0]],
                                 model.names[model.pairs[np.argmax(excess), 1]],
                                 slopes[np.argmax(excess)], bounds[np.argmax(excess)])
    moving = slopes > 1.0
    assert moving.any()                            # the check is not vacuous


def test_lipschitz_bounds_hold_unsplit_and_random(paper_bennett, paper_6r):
    """The same for whole (unsplit) arms on the paper's mechanisms (DENSE angles) and for
    random models (SLOPE_SAMPLES angles)."""
    dense = np.linspace(0.0, 2 * math.pi, DENSE, endpoint=False)
    for m, scale in ((paper_bennett, BENNETT_DEMO_SCALE), (paper_6r, SIX_R_DEMO_SCALE)):
        model = default_body_model(m, scale, split_arms=False)
        assert_slopes_within_bounds(m, scale, model, dense, oracle_grid(m, scale, model, dense))
    thetas = np.linspace(0.0, 2 * math.pi, SLOPE_SAMPLES, endpoint=False)
    for m, scale, model in random_models(8, 99):
        assert_slopes_within_bounds(m, scale, model, thetas,
                                    oracle_grid(m, scale, model, thetas))


def test_collision_free_design_bennett(paper_bennett):
    """At the demo scale the search returns a certified collision-free design, and the
    oracle confirms every part pair keeps the margin over 3600 angles with those connection
    points; at scale 40 it fails with a message naming a scale that works."""
    scale, margin = BENNETT_DEMO_SCALE, 1.0
    found = collision_free_design(paper_bennett, scale, margin=margin)
    assert found.clearance.collision_free and found.clearance.lower_bound >= margin
    cp = np.asarray(found.connection_points)
    assert cp.shape == (4, 2) and np.all(np.isfinite(cp))
    design = paper_bennett.get_design(scale)
    dims = link_dimensions(design.dh, cp, PhysicalParameters())
    model = body_model(paper_bennett, scale, dims)
    thetas = np.linspace(0.0, 2 * math.pi, 3600, endpoint=False)
    values = oracle_grid(paper_bennett, scale, model, thetas)
    for key, members in part_groups(model).items():
        assert values[members].min() >= margin - EPS, (sorted(key), values[members].min())
    assert values.min() <= found.clearance.min_clearance + EPS
    assert found.clearance.lower_bound <= values.min() + EPS
    with pytest.raises(ValueError, match="scale") as failure:
        collision_free_design(paper_bennett, 40.0, margin=margin)
    assert "best certified clearance" in str(failure.value)
    match = re.search(r"succeeds at scale ([0-9.]+)", str(failure.value))
    assert match, str(failure.value)
    named = float(match.group(1))
    assert 40.0 < named <= 40.0 * 3.0
    assert collision_free_design(paper_bennett, named, margin=margin).clearance.collision_free


def test_scale_range_gives_a_working_scale_in_range(paper_bennett):
    """scale_range returns a certified design at a scale inside the range, the lower end
    itself when it works; a bad range is a ValueError."""
    found = collision_free_design(paper_bennett, 30.0, scale_range=(30.0, 90.0))
    assert 30.0 < found.scale <= 90.0 and found.clearance.collision_free
    assert found.clearance.lower_bound >= 1.0
    at_low = collision_free_design(paper_bennett, 200.0, scale_range=(200.0, 300.0))
    assert at_low.scale == 200.0 and at_low.clearance.collision_free
    for bad in ((0.0, 10.0), (50.0, 20.0), (10.0, math.inf)):
        with pytest.raises(ValueError, match="scale_range"):
            collision_free_design(paper_bennett, 30.0, scale_range=bad)
