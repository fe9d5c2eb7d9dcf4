# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared helpers for tests/kinematics: hypothesis settings and strategies, random revolute
factors, independent oracles (biquaternion_py, sympy) and comparisons up to scale.

Uniquely named (not `helpers`) because pytest puts each test folder itself on sys.path.
"""

import contextlib
import signal
from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from kinematics import DualQuaternion, RationalCurve

#: Property tests: deterministic and small enough to keep the suite fast.
PROPERTY = settings(max_examples=40, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
#: Property tests that call sympy-based oracles (slower per example).
PROPERTY_SLOW = settings(max_examples=15, derandomize=True, deadline=None, database=None,
                         suppress_health_check=[HealthCheck.too_slow])

T = sympy.Symbol("t")

# --- the paper's examples -----------------------------------------------------------------

#: Eq. 2 (Bennett), Study parameters p0..p7 as (const, t, t^2) coefficients.
EQ2_TERMS = [
    (0, 0, 0),
    (22134, 39870, 4440),
    (-42966, 9927, 16428),
    (-115878, -73843, -37296),
    (0, 0, 0),
    (-7812, -14586, -1332),
    (6510, -1473, -2664),
    (-3906, -1881, -1332),
]


def eq2_expressions(t=T):
    return [c0 + c1 * t + c2 * t ** 2 for c0, c1, c2 in EQ2_TERMS]


def eq2_strings():
    return [f"{c0} + {c1}*t + {c2}*t^2" for c0, c1, c2 in EQ2_TERMS]


def eq2_coeffs():
    """8 x 3 integer coefficients, highest degree first."""
    return [[c2, c1, c0] for c0, c1, c2 in EQ2_TERMS]


# --- strategies -------------------------------------------------------------------------------

finite = st.floats(min_value=-10, max_value=10, allow_nan=False, allow_infinity=False)
small_int = st.integers(min_value=-20, max_value=20)
study8_float = st.lists(finite, min_size=8, max_size=8).map(np.array)
study8_int = st.lists(small_int, min_size=8, max_size=8)
vec3 = st.lists(finite, min_size=3, max_size=3).map(np.array)
rational = st.builds(Fraction, st.integers(-30, 30), st.integers(1, 12))
study8_fraction = st.lists(rational, min_size=8, max_size=8)


@st.composite
def poses(draw, scaled=True):
    """A random rigid motion (primal part well away from zero), optionally scaled by a
    random non-zero factor (Study parameters are homogeneous)."""
    q = np.array(draw(st.lists(st.floats(-1, 1), min_size=4, max_size=4)))
    q = q + np.array([1.5, 0, 0, 0]) * (np.linalg.norm(q) < 0.3)
    v = draw(vec3)
    p = DualQuaternion.from_rotation_translation(q, v)
    if scaled:
        lam = draw(st.floats(0.2, 5.0)) * draw(st.sampled_from([1, -1]))
        p = p * lam
    return p


@st.composite
def exact_poses(draw):
    """A rigid motion with exact rational Study parameters: primal a, dual b = v a / 2."""
    a = draw(st.lists(st.integers(-5, 5), min_size=4, max_size=4))
    if all(x == 0 for x in a):
        a = [1, 0, 0, 0]
    v = draw(st.lists(rational, min_size=3, max_size=3))
    a_dq = DualQuaternion([Fraction(x) for x in a] + [0] * 4)
    v_dq = DualQuaternion([0, *v, 0, 0, 0, 0])
    b = (v_dq * a_dq).array()[:4] * Fraction(-1, 2)
    return DualQuaternion([Fraction(x) for x in a] + list(b))


# --- oracles ----------------------------------------------------------------------------------

def to_bq(p):
    """biquaternion_py.BiQuaternion of 8 Study parameters (order scal, i, j, k, eps, ei, ej,
    ek, the same as ours; see test_biquaternion_component_order)."""
    from biquaternion_py import BiQuaternion
    arr = p.array() if isinstance(p, DualQuaternion) else p
    return BiQuaternion([_to_sympy(x) for x in arr])


def bq_coeffs(b):
    """The eight components of a BiQuaternion, expanded (sympy numbers)."""
    return [sympy.expand(c) for c in b.coeffs]


def _to_sympy(x):
    if isinstance(x, Fraction):
        return sympy.Rational(x.numerator, x.denominator)
    if isinstance(x, (int, np.integer)):
        return sympy.Integer(int(x))
    return sympy.Float(float(x), 30)


# --- revolute factors and products ------------------------------------------------------

def random_rotation_factor(rng, exact):
    """h = h0 + h_vec + eps h_dual with h_dual perpendicular to h_vec (so t - h is a
    rotation) and |h_vec| not small.  Exact: small-denominator Fractions."""
    if exact:
        def r():
            return Fraction(int(rng.integers(-9, 10)), int(rng.integers(1, 4)))
        while True:
            hv = [r() for _ in range(3)]
            if sum(x * x for x in hv) >= 1:
                break
        w = [r() for _ in range(3)]
        hd = [hv[1] * w[2] - hv[2] * w[1], hv[2] * w[0] - hv[0] * w[2],
              hv[0] * w[1] - hv[1] * w[0]]
        return np.array([r(), *hv, Fraction(0), *hd], dtype=object)
    while True:
        hv = rng.normal(size=3)
        if np.linalg.norm(hv) >= 0.5:
            break
    hd = np.cross(hv, rng.normal(size=3))
    return np.concatenate([[rng.normal()], hv, [0.0], hd])


def linear_curve(h):
    """The RationalCurve t - h."""
    exact = isinstance(h[0], Fraction)
    c = np.zeros((8, 2), dtype=object if exact else float)
    if exact:
        c[:] = Fraction(0)
    c[0, 0] = 1
    c[:, 1] = [-x for x in h]
    return RationalCurve.from_coeffs(c)


def product_curve(hs):
    c = linear_curve(hs[0])
    for h in hs[1:]:
        c = c * linear_curve(h)
    return c


def generic_product(rng, n, exact, tries=50):
    """Factors h_1..h_n and C = (t - h_1)...(t - h_n), with the norms N(t - h_i) clearly
    distinct (generic case)."""
    for _ in range(tries):
        hs = [random_rotation_factor(rng, exact) for _ in range(n)]
        roots = [complex(float(h[0]), float(np.linalg.norm(np.asarray(h[1:4], float))))
                 for h in hs]
        if all(abs(a - b) > 0.3 for i, a in enumerate(roots) for b in roots[i + 1:]):
            return hs, product_curve(hs)
    raise AssertionError("could not draw generic factors")


def factor_values(h, t):
    """t - h as a DualQuaternion (float)."""
    p = -np.asarray(h, dtype=float)
    p[0] += t
    return DualQuaternion(p)


def product_at(hs, t):
    """(t - h_1)...(t - h_k) evaluated at a finite t (identity for an empty list)."""
    out = DualQuaternion()
    for h in hs:
        out = out * factor_values(h, t)
    return out


def assert_projectively_equal(p, q, rtol=1e-9):
    """Assert that two 8-vectors (or DualQuaternions) are equal up to a non-zero factor."""
    a = np.asarray(p.array() if isinstance(p, DualQuaternion) else p, dtype=float)
    b = np.asarray(q.array() if isinstance(q, DualQuaternion) else q, dtype=float)
    ia = np.argmax(np.abs(a))
    assert abs(b[ia]) > 0, (a, b)
    scale = a[ia] / b[ia]
    np.testing.assert_allclose(a, scale * b, rtol=rtol, atol=rtol * np.abs(a).max())


def unit(p):
    """Scale to unit primal part, sign fixed by the largest primal entry."""
    a = np.asarray(p.array() if isinstance(p, DualQuaternion) else p, dtype=float)
    a = a / np.linalg.norm(a[:4])
    return a * np.sign(a[np.argmax(np.abs(a[:4]))])


def rodrigues(axis, angle):
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


# --- the paper's Eq. 4 and Eq. 5; mechanisms for the physical-model and collision tests ----

#: The paper's four poses of Eq. 4 (Study parameters; the first is the identity).
EQ4_POSES = [[1, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 1, 1, 0, 1, 0], [1, 2, 0, 0, -2, 1, 0, 0],
             [3, 0, 1, 0, 1, 0, -3, 0]]
#: The paper's Eq. 5, the cubic through the Eq. 4 poses: 8 x 4 exact coefficients (row i =
#: Study parameter p_i, highest degree first), with the misprinted dual coefficient 60.28125 t
#: of p4 replaced by 0.28125 t = 9/32 t, the only value that satisfies the Study condition
#: (checked in test_interpolation.py's test_eq5_misprint).
EQ5_COEFFS = [[1, Fraction(-7, 16), Fraction(-11, 64), 0],
              [0, Fraction(1, 4), Fraction(-1, 4), Fraction(-5, 64)],
              [0, Fraction(5, 16), Fraction(-5, 64), Fraction(-5, 128)],
              [0, Fraction(-1, 16), Fraction(7, 64), Fraction(-5, 128)],
              [0, 0, Fraction(9, 32), 0],
              [0, Fraction(1, 8), Fraction(-1, 8), Fraction(-5, 128)],
              [0, -1, Fraction(11, 32), Fraction(5, 64)],
              [0, 0, 0, 0]]


def fresh_mechanism(m):
    """A new RationalMechanism on the same factorizations, with the default physical model
    (so a test may change connection points without touching a shared fixture)."""
    from kinematics import RationalMechanism
    return RationalMechanism(m.factorizations)


def eq4_mechanism():
    """The 6R of the paper: Eq. 4 poses -> interpolated cubic -> factorizations."""
    from kinematics import FactorizationProvider, MotionInterpolation, RationalMechanism
    curve = MotionInterpolation.interpolate(EQ4_POSES)
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))


def random_pose_6r(seed, tries=50):
    """A 6R from four random poses (the first the identity), seeded: the first seed from
    `seed` on whose poses admit a real cubic motion.  Returns (mechanism, seed used)."""
    from kinematics import (FactorizationProvider, InterpolationError, MotionInterpolation,
                            RationalMechanism)
    for s in range(seed, seed + tries):
        rng = np.random.default_rng(s)
        poses = [DualQuaternion()] + [
            DualQuaternion.from_rotation_translation(rng.normal(size=4), 2 * rng.normal(size=3))
            for _ in range(3)]
        try:
            curve = MotionInterpolation.interpolate(poses)
        except InterpolationError:
            continue
        return RationalMechanism(FactorizationProvider.factorize_motion_curve(curve)), s
    raise AssertionError(f"no interpolable random poses from seed {seed}")


# --- independent geometry (plain vector algebra, vectorised over leading axes) ---------------

def _dot(a, b):
    return np.sum(a * b, axis=-1)


def feet_of_common_normal(l0, l1):
    """Feet (f0 on line l0, f1 on l1) of the common normal of two Pluecker lines (unit or not);
    for parallel lines the normal through the point of l0 nearest the origin."""
    l0, l1 = np.asarray(l0, float), np.asarray(l1, float)
    g0, g1 = l0[..., :3], l1[..., :3]
    p0 = np.cross(g0, l0[..., 3:]) / _dot(g0, g0)[..., None]
    p1 = np.cross(g1, l1[..., 3:]) / _dot(g1, g1)[..., None]
    # minimise |p0 + s g0 - p1 - u g1|: 2x2 normal equations
    a, b, c = _dot(g0, g0), _dot(g0, g1), _dot(g1, g1)
    r = p1 - p0
    det = a * c - b * b
    parallel = det <= 1e-12 * a * c
    safe = np.where(parallel, 1.0, det)
    s = np.where(parallel, 0.0, (c * _dot(g0, r) - b * _dot(g1, r)) / safe)
    u = np.where(parallel, _dot(g1, p0 - p1) / c, (b * _dot(g0, r) - a * _dot(g1, r)) / safe)
    return p0 + s[..., None] * g0, p1 + u[..., None] * g1


def point_line_distance(x, line):
    """Distance of points x from a Pluecker line (g, m): |x x g - m| / |g|."""
    line = np.asarray(line, float)
    g = line[..., :3]
    return np.linalg.norm(np.cross(x, g) - line[..., 3:], axis=-1) / np.linalg.norm(g, axis=-1)


def point_segment_distance(x, a, b):
    """Distance of points x from segments [a, b] (a == b allowed)."""
    d = b - a
    dd = _dot(d, d)
    u = np.where(dd > 0, _dot(x - a, d) / np.where(dd > 0, dd, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    return np.linalg.norm(a + u[..., None] * d - x, axis=-1)


def line_line_parameters(p0, p1, q0, q1):
    """Parameters (u, v) of the closest points p0 + u (p1 - p0), q0 + v (q1 - q0) of the two
    carrier lines, and a mask `skew` (False where the lines are parallel or a segment is a
    point, where u and v are meaningless)."""
    d1, d2, r = p1 - p0, q1 - q0, q0 - p0
    a, b, e = _dot(d1, d1), _dot(d1, d2), _dot(d2, d2)
    c, f = _dot(d1, r), _dot(d2, r)
    det = a * e - b * b
    skew = det > 1e-12 * a * e
    safe = np.where(skew, det, 1.0)
    return (c * e - b * f) / safe, (b * c - a * f) / safe, skew


def segment_segment_distance(p0, p1, q0, q1):
    """Distance of segments [p0, p1] and [q0, q1]: the squared distance is convex on the
    parameter square, so its minimum is the interior critical point (if inside) or lies on
    an edge of the square, i.e. is an end point's distance from the other segment."""
    u, v, skew = line_line_parameters(p0, p1, q0, q1)
    inside = skew & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)
    x = p0 + u[..., None] * (p1 - p0)
    y = q0 + v[..., None] * (q1 - q0)
    interior = np.where(inside, np.linalg.norm(x - y, axis=-1), np.inf)
    return np.minimum.reduce([interior, point_segment_distance(p0, q0, q1),
                              point_segment_distance(p1, q0, q1),
                              point_segment_distance(q0, p0, p1),
                              point_segment_distance(q1, p0, p1)])


def segment_array(m, t):
    """m.segments(t) as one array (2N, 2, ..., 3): start and end point of each segment."""
    return np.array([[p, q] for _, _, p, q in m.segments(t)])


def _revolute(h0, direction, point):
    """A rotation quaternion h = h0 + v + eps (p x v): axis direction v through point p."""
    v = np.asarray(direction, float)
    return np.concatenate([[h0], v, [0.0], np.cross(np.asarray(point, float), v)])


def special_6r(kind):
    """A 6R whose joints 0 and 1 (factors F1, F2) have parallel ("parallel") or intersecting
    ("intersecting") axes: the product of three chosen revolute factors, factorized."""
    from kinematics import FactorizationProvider, RationalMechanism
    third = _revolute(1.1, [1, 2, 0.5], [0.2, -1, 0.7])
    if kind == "parallel":
        hs = [_revolute(0.3, [0, 0, 1], [0, 0, 0]), _revolute(-0.5, [0, 0, 2], [1, 0.5, 0]),
              third]
    elif kind == "intersecting":
        hs = [_revolute(0.3, [0, 0, 1], [0, 0, 0]), _revolute(-0.5, [1, 0, 1.5], [0, 0, 0.4]),
              third]
    else:
        raise ValueError(kind)
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(product_curve(hs)))


# --- hostile input ---------------------------------------------------------------------------

class Hang(Exception):
    """A call ran past its deadline."""


@contextlib.contextmanager
def deadline(seconds):
    """Raise Hang if the block runs longer than `seconds` (SIGALRM; generous: it catches
    run-for-ever, not slowness, which benchmarks/ measures)."""
    def alarm(signum, frame):
        raise Hang(f"still running after {seconds} s")
    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def refused(call, match=None, seconds=20):
    """call() raises ValueError (matching `match`) within `seconds`; returns the message."""
    with deadline(seconds):
        with pytest.raises(ValueError, match=match) as info:
            call()
    assert str(info.value)
    return str(info.value)
