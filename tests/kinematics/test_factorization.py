# SPDX-License-Identifier: GPL-3.0-or-later
"""Factorization into revolute factors: Eq. 2, random cubics (exact and float) built as
products of rotations, an independent oracle (biquaternion_py), and every bad input."""

import itertools
from fractions import Fraction

import numpy as np
import pytest
import sympy

from kinematics import FactorizationProvider, MotionFactorization, RationalCurve
from kin_support import (T, eq2_coeffs, generic_product, linear_curve, product_curve,
                         random_rotation_factor, to_bq, bq_coeffs)

factorize = FactorizationProvider.factorize_motion_curve


def norm_quadratic(h):
    """(b, c) of N(t - h) = t^2 + b t + c (exact for exact h)."""
    if not all(isinstance(x, Fraction) for x in h):
        h = [float(x) for x in h]
    return (-2 * h[0], h[0] ** 2 + h[1] ** 2 + h[2] ** 2 + h[3] ** 2)


def assert_revolute(h):
    h = np.asarray(h, dtype=float)
    assert h[4] == 0                                   # zero dual scalar part
    assert np.linalg.norm(h[1:4]) > 1e-6               # a rotation, not a translation
    assert abs(np.dot(h[1:4], h[5:8])) <= 1e-9 * max(1, np.linalg.norm(h[5:8]))  # Study


def assert_multiplies_to(fac, curve, rtol=1e-9):
    product = fac.curve().coeffs
    want = curve.coeffs
    assert product.shape == want.shape
    if fac.is_exact and curve.is_exact:
        assert np.all(product == want)
    else:
        np.testing.assert_allclose(np.asarray(product, float), np.asarray(want, float),
                                   rtol=rtol, atol=rtol * float(np.max(np.abs(
                                       np.asarray(want, float)))))


# --- Eq. 2 -------------------------------------------------------------------------------

def test_eq2_has_two_factorizations_multiplying_to_the_normalized_curve(eq2_curve,
                                                                        bennett_factorizations):
    facs = bennett_factorizations
    assert len(facs) == 2
    monic = eq2_curve.normalized()
    for f in facs:
        assert isinstance(f, MotionFactorization)
        assert f.degree == 2
        for h in f.factor_array():
            assert_revolute(h)
        assert_multiplies_to(f, monic, rtol=1e-10)
    f, g = (np.asarray(x.factor_array(), float) for x in facs)
    # the two factorizations are different ...
    assert not np.allclose(f, g)
    # ... and use the two norm factors in opposite orders (the Bennett's structure)
    np.testing.assert_allclose(norm_quadratic(f[0]), norm_quadratic(g[1]), rtol=1e-10)
    np.testing.assert_allclose(norm_quadratic(f[1]), norm_quadratic(g[0]), rtol=1e-10)
    assert not np.allclose(norm_quadratic(f[0]), norm_quadratic(f[1]))


def test_eq2_norm_factors_match_sympy(eq2_curve, bennett_factorizations):
    """The product of the factors' norms is the norm polynomial of the monic curve."""
    monic = eq2_curve.normalized()
    norm = sympy.Poly([sympy.Rational(c.numerator, c.denominator)
                       for c in monic.norm_polynomial()], T)
    for f in bennett_factorizations:
        prod = sympy.Integer(1)
        for h in f.factor_array():
            b, c = norm_quadratic(h)
            prod = prod * (T ** 2 + b * T + c)
        got = [float(x) for x in sympy.Poly(sympy.expand(prod), T).all_coeffs()]
        np.testing.assert_allclose(got, [float(x) for x in norm.all_coeffs()], rtol=1e-10)


def test_eq2_float_input_gives_the_same_factors(eq2_float_curve, bennett_factorizations):
    facs = factorize(eq2_float_curve)
    for a, b in zip(facs, bennett_factorizations):
        np.testing.assert_allclose(np.asarray(a.factor_array(), float),
                                   np.asarray(b.factor_array(), float), rtol=1e-9, atol=1e-12)


def test_eq2_all_factorizations(eq2_curve):
    facs = factorize(eq2_curve, all_factorizations=True)
    assert len(facs) == 2
    for f in facs:
        assert_multiplies_to(f, eq2_curve.normalized(), rtol=1e-10)


def test_accepts_a_coefficient_array():
    facs = factorize(np.array(eq2_coeffs()))
    assert len(facs) == 2 and facs[0].degree == 2


def test_right_multiplied_curve_has_the_same_factorizations(exact_cubic):
    """C(t) L for a constant pose L normalises to C(t): same factors."""
    hs, c = exact_cubic
    lead = [Fraction(2), Fraction(1), 0, Fraction(-1), Fraction(1), Fraction(3), Fraction(1),
            Fraction(5)]                                     # 2*1 + 1*3 + 0 - 5 = 0
    lc = RationalCurve.from_coeffs(np.array(lead, dtype=object)[:, None])
    scaled = c * lc
    assert not scaled.is_monic() and scaled.is_on_study_quadric()
    a = factorize(scaled)
    b = factorize(c)
    assert all(x == y for x, y in zip(a, b))


# --- products of random rotations ---------------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_exact_cubic_factorizes_back_exactly(seed):
    hs, c = generic_product(np.random.default_rng(seed), 3, exact=True)
    assert c.is_exact and c.is_monic()
    facs = factorize(c)
    assert len(facs) == 2
    for f in facs:
        assert f.is_exact
        assert all(isinstance(x, Fraction) for x in f.factor_array().ravel())
        assert_multiplies_to(f, c)
        for h in f.factor_array():
            assert_revolute(h)
    every = factorize(c, all_factorizations=True)
    assert len(every) == 6
    arrays = [tuple(map(tuple, f.factor_array())) for f in every]
    assert len(set(arrays)) == 6
    for f in every:
        assert_multiplies_to(f, c)
    # each ordering of the norm factors appears once; the original factors among them
    orders = {tuple(norm_quadratic(h) for h in f.factor_array()) for f in every}
    assert len(orders) == 6
    original = tuple(map(tuple, np.array(hs, dtype=object)))
    assert original in arrays
    # the two default factorizations are the first ordering and its reverse
    assert [norm_quadratic(h) for h in facs[0].factor_array()] == \
        [norm_quadratic(h) for h in facs[1].factor_array()][::-1]


@pytest.mark.parametrize("seed", [10, 11, 12, 13])
def test_float_cubic_factorizes_back_numerically(seed):
    hs, c = generic_product(np.random.default_rng(seed), 3, exact=False)
    assert not c.is_exact
    facs = factorize(c)
    assert len(facs) == 2
    for f in facs:
        assert not f.is_exact
        assert_multiplies_to(f, c, rtol=1e-9)
        for h in f.factor_array():
            assert_revolute(h)
    every = factorize(c, all_factorizations=True)
    assert len(every) == 6
    for f in every:
        assert_multiplies_to(f, c, rtol=1e-9)
    for a, b in itertools.combinations(every, 2):
        assert not np.allclose(a.factor_array(), b.factor_array(), atol=1e-6)
    assert any(np.allclose(f.factor_array(), np.array(hs), rtol=1e-7, atol=1e-9)
               for f in every)


@pytest.mark.parametrize("n", [1, 2, 4])
def test_other_degrees(n):
    hs, c = generic_product(np.random.default_rng(40 + n), n, exact=True)
    facs = factorize(c, all_factorizations=True)
    assert len(facs) == [1, 1, 2, 6, 24][n]
    for f in facs:
        assert f.degree == n
        assert_multiplies_to(f, c)
    assert tuple(map(tuple, np.array(hs, dtype=object))) in \
        [tuple(map(tuple, f.factor_array())) for f in facs]


def test_exact_cubic_agrees_with_biquaternion_py(exact_cubic):
    """Independent oracle: biquaternion_py.factorize_from_list with the same order of the
    norm factors gives the same linear factors."""
    from biquaternion_py import Poly, factorize_from_list
    hs, c = exact_cubic
    ours = factorize(c)[0]
    n = c.degree
    poly = Poly(sum((to_bq(c.coeffs[:, k]) * T ** (n - k) for k in range(n + 1)),
                    sympy.Integer(0)), T)
    norms = []
    for h in ours.factor_array():
        h0 = sympy.Rational(h[0].numerator, h[0].denominator)
        w2 = sum(sympy.Rational(x.numerator, x.denominator) ** 2 for x in h[1:4])
        norms.append(Poly((T - h0) ** 2 + w2, T))
    theirs = factorize_from_list(poly, norms)
    assert len(theirs) == n
    for lin, h in zip(theirs, ours.factor_array()):
        coeffs = bq_coeffs(lin.poly.subs(T, 0))           # -h
        assert [-Fraction(int(x.p), int(x.q)) for x in coeffs] == list(h)


@pytest.mark.parametrize("seed", [77, 78, 79, 80])
@pytest.mark.parametrize("exact", [True, False])
def test_norm_factors_are_ordered_by_their_roots(exact, seed):
    """The first factorization takes the norm factors in the order of the real parts (h0) of
    their roots, then imaginary parts (omega); the second one in the reverse order."""
    rng = np.random.default_rng(seed)
    hs, c = generic_product(rng, 3, exact)
    every = factorize(c, all_factorizations=True)
    first, second = factorize(c)
    keys = [(float(h[0]), float(np.linalg.norm(np.asarray(h[1:4], float))))
            for h in first.factor_array()]
    assert keys == sorted(keys)
    rev = [(float(h[0]), float(np.linalg.norm(np.asarray(h[1:4], float))))
           for h in second.factor_array()]
    np.testing.assert_allclose(rev, keys[::-1], rtol=1e-9)
    np.testing.assert_array_equal(np.asarray(every[0].factor_array(), float),
                                  np.asarray(first.factor_array(), float))


def test_float_result_is_verified_against_the_curve(float_cubic, monkeypatch):
    """A wrong intermediate result never comes out as a factorization: the product of the
    factors is checked against C (the wrong factor is scaled, so still revolute)."""
    import kinematics.factorization as fz
    original = fz.MotionFactorization

    def slightly_wrong(factors):
        factors = [np.asarray(h, dtype=float) for h in factors]
        factors[0] = factors[0] * (1 + 1e-3)
        return original(factors)
    monkeypatch.setattr(fz, "MotionFactorization", slightly_wrong)
    with pytest.raises(ValueError, match="check failed"):
        factorize(float_cubic[1])


# --- bad input ---------------------------------------------------------------------------

def _lin(h):
    return linear_curve(np.array(h, dtype=object) if isinstance(h[0], Fraction) else
                        np.asarray(h, float))


def _float(curve):
    return RationalCurve.from_coeffs(np.asarray(curve.coeffs, dtype=float))


H = [Fraction(x) for x in (1, 2, -1, 3, 0, 1, 2, 0)]        # (2,-1,3).(1,2,0) = 0: a rotation


def test_degree_zero():
    for coeffs in ([1, 0, 0, 0, 0, 0, 0, 0], [1.0, 2.0, 0, 0, 0, 0, 0, 0]):
        with pytest.raises(ValueError, match="degree 0"):
            factorize(RationalCurve.from_coeffs(coeffs))


@pytest.mark.parametrize("exact", [True, False])
def test_off_the_study_quadric(exact):
    coeffs = np.array(eq2_coeffs(), dtype=object)
    coeffs[5, 1] += 1
    c = RationalCurve.from_coeffs(coeffs if exact else np.asarray(coeffs, float))
    with pytest.raises(ValueError, match="Study quadric"):
        factorize(c)


@pytest.mark.parametrize("coeffs", [
    [[1, 0]] + [[0, 0]] * 4 + [[0, 1], [0, 2], [0, 3]],                  # t + eps v
    [[1.0, 0.5]] + [[0, 0]] * 4 + [[0.0, 1], [0, 2], [0, 3]],            # (t + 1/2) + eps v
    [[1, 0, 1]] + [[0, 0, 0]] * 4 + [[0, 1, 0], [0, 0, 2], [0, 3, 0]],   # quadratic
])
def test_pure_translation(coeffs):
    c = RationalCurve.from_coeffs(coeffs)
    assert c.is_on_study_quadric()
    with pytest.raises(ValueError, match="translation"):
        factorize(c)


def _real_root_curve(t0, h, d0):
    """(t - t0)(t - h) + eps d0 with d0 perpendicular to the rotation axis: on the Study
    quadric, its primal part vanishes at t0 (the norm has the real root t0), but it has no
    real polynomial factor."""
    c = (RationalCurve.from_coeffs(np.array([[1, -t0]] + [[0, 0]] * 7, dtype=object
                                            if isinstance(t0, Fraction) else float))
         * _lin(h)).coeffs
    c[5:8, -1] = c[5:8, -1] + np.array(d0, dtype=c.dtype)
    return RationalCurve.from_coeffs(c)


@pytest.mark.parametrize("t0", [Fraction(0), Fraction(1, 3), Fraction(-7, 2)])
def test_norm_with_a_real_root_exact_and_float(t0):
    c = _real_root_curve(t0, H, [Fraction(1), Fraction(2), Fraction(0)])
    assert c.is_on_study_quadric() and c.is_exact
    for curve in (c, _float(c)):
        with pytest.raises(ValueError, match="real root"):
            factorize(curve)


@pytest.mark.parametrize("seed", range(12))
def test_norm_with_a_real_root_random_float(seed):
    """Real roots of the norm (a sum of squares) are double: they must not pass as a pair of
    complex roots with a tiny imaginary part (a 'rotation' with omega ~ 1e-8)."""
    rng = np.random.default_rng(seed)
    h = random_rotation_factor(rng, exact=False)
    t0 = float(rng.normal() * 2)
    if seed % 2:
        c = _real_root_curve(t0, h, np.cross(h[1:4], rng.normal(size=3)))
    else:  # a real linear factor times a motion
        c = RationalCurve.from_coeffs(np.array([[1, -t0]] + [[0, 0]] * 7, float)) * \
            product_curve([h, random_rotation_factor(rng, exact=False)])
    assert c.is_on_study_quadric()
    with pytest.raises(ValueError, match="real root"):
        factorize(c)


def test_norm_with_an_irrational_real_root():
    """C = (t^2 - 2)(t - h) + eps (t d0 + d1), d0, d1 perpendicular to the axis of h: on the
    Study quadric, primal part zero at t = +-sqrt(2), but no real polynomial factor."""
    quad = RationalCurve.from_coeffs([[1, 0, -2]] + [[0, 0, 0]] * 7)
    c = (quad * _lin(H)).coeffs
    c[5:8, -2] = c[5:8, -2] + np.array([3, 0, -2], dtype=object)   # (3,0,-2).(2,-1,3) = 0
    c[5:8, -1] = c[5:8, -1] + np.array([1, 2, 0], dtype=object)    # (1,2,0).(2,-1,3) = 0
    curve = RationalCurve.from_coeffs(c)
    assert curve.is_on_study_quadric() and curve.is_exact
    for cv in (curve, _float(curve)):
        with pytest.raises(ValueError, match="real root"):
            factorize(cv)


@pytest.mark.parametrize("exact", [True, False])
def test_repeated_factor_square(exact):
    h = H if exact else [float(x) for x in H]
    c = _lin(h) * _lin(h)
    assert c.is_on_study_quadric()
    with pytest.raises(ValueError, match="repeated"):
        factorize(c)


@pytest.mark.parametrize("exact", [True, False])
def test_real_polynomial_factor_times_a_motion(exact):
    quad = RationalCurve.from_coeffs([[1, 0, 1]] + [[0, 0, 0]] * 7)       # t^2 + 1
    c = quad * _lin(H)
    if not exact:
        c = _float(c)
    with pytest.raises(ValueError, match="repeated"):
        factorize(c)


@pytest.mark.parametrize("seed", range(12))
def test_repeated_norm_factor_random_float(seed):
    rng = np.random.default_rng(100 + seed)
    hs = [random_rotation_factor(rng, exact=False) for _ in range(2)]
    if seed % 2:   # real quadratic factor times a motion
        b = rng.normal()
        quad = RationalCurve.from_coeffs(np.array([[1, -2 * b, b * b + rng.uniform(0.2, 4)]]
                                                  + [[0, 0, 0]] * 7))
        c = quad * product_curve(hs[:1] if seed % 4 == 1 else hs)
    else:          # (t - h1)(t - h2)(t - h2)
        c = product_curve([hs[0], hs[1], hs[1]])
    assert c.is_on_study_quadric()
    with pytest.raises(ValueError, match="repeated"):
        factorize(c)


def test_leading_coefficient_without_inverse():
    coeffs = [[0, 1]] + [[0, 0]] * 4 + [[1, 0], [0, 0], [0, 0]]          # eps i t + 1
    c = RationalCurve.from_coeffs(coeffs)
    assert c.is_on_study_quadric()
    with pytest.raises(ValueError, match="leading coefficient"):
        factorize(c)


def test_bad_factorization_objects():
    with pytest.raises(ValueError):
        MotionFactorization([])
    with pytest.raises(ValueError, match="rotation"):
        MotionFactorization([[1, 0, 0, 0, 0, 1, 2, 3]])
    with pytest.raises(ValueError):
        MotionFactorization([[1, 2, 3]])


@pytest.mark.parametrize("seed", range(20))
def test_norm_roots_of_very_different_sizes_still_factor(seed):
    """Roots of the norm of sizes about 50, 200 and 1.5e5 (as a random four-pose cubic
    gave): in floats, the sorted order of the factors fails its check for about half of
    these seeds; another order and its reverse are taken, and they multiply to C(t)."""
    rng = np.random.default_rng(seed)

    def factor(size):
        axis = rng.normal(size=3)
        axis *= size / np.linalg.norm(axis) * rng.uniform(0.5, 1.0)
        moment = np.cross(axis, rng.normal(size=3)) * size
        return np.array([size * rng.uniform(-1, 1), *axis, 0.0, *moment])
    hs = [factor(50.0), factor(200.0), factor(1.5e5)]
    c = product_curve(hs)
    found = FactorizationProvider.factorize_motion_curve(c)
    assert len(found) == 2
    target = np.asarray(c.coeffs, float)
    for f in found:
        product = np.asarray(f.curve().coeffs, float)
        assert np.max(np.abs(product - target)) <= 1e-8 * np.max(np.abs(target))

    def norm_roots(f):      # t - h has the roots h0 +- i |h_vec| of its norm
        return [complex(float(h[0]), float(np.linalg.norm(np.asarray(h[1:4], float))))
                for h in f.factor_array()]
    np.testing.assert_allclose(norm_roots(found[0]), norm_roots(found[1])[::-1], rtol=1e-8)
