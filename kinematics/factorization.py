# SPDX-License-Identifier: GPL-3.0-or-later
"""Factorization of motion polynomials into linear (revolute) factors.

Hegedues, Schicho, Schroecker, "Factorization of rational curves in the Study quadric",
MMT 69 (2013): for a monic motion polynomial C of degree n whose norm polynomial M = C C* has
no real roots and n distinct irreducible quadratic factors M_1..M_n, each ordering of the M_i
gives exactly one factorization C = (t - h_1)...(t - h_n) with N(t - h_i) = M_i.  The last
factor is the unique common right zero of C and M_n: if C = Q M_n + r1 t + r0, then
h_n = -r1^-1 r0; divide it off on the right and repeat.

Exact curves whose norm splits into rational quadratics are factorized exactly (the norm is
factored over Q by sympy, the division runs in Fractions).  Otherwise the quadratic factors come
from the complex roots of M (polished by Newton's method) and the division runs in floats.
Either way the product of the factors is checked against C before anything is returned.
"""

import itertools
import math
from fractions import Fraction

import numpy as np

from .curve import RationalCurve, multiply_polynomials
from .dual_quaternion import DualQuaternion, as_study_array, dual_quaternion_multiply
from .limits import MAX_DEGREE, MAX_FACTORIZATION_ORDERS, check_magnitudes

__all__ = ["MotionFactorization", "FactorizationProvider"]

#: Relative size below which the imaginary part of a root of the norm counts as zero.
REAL_ROOT_TOL = 1e-9
#: Relative size of the norm at a real critical point below which it counts as a real root.
CRITICAL_VALUE_TOL = 1e-12
#: Relative distance below which two roots of the norm count as one (a repeated factor).
#: A double root computed in floating point splits by about sqrt(machine epsilon) times a
#: condition number (up to ~4e-7 measured on random products), so this must be well above that.
REPEATED_ROOT_TOL = 1e-5
#: Relative size of the dual scalar part and of the Study residual of a float factor
#: below which it counts as revolute.
REVOLUTE_RTOL = 1e-8
#: Relative residual allowed between the product of float factors and the curve.
VERIFY_RTOL = 1e-8


class MotionFactorization:
    """A product (t - h_1)(t - h_2)...(t - h_n) of revolute factors.

    Each h_i is a rotation dual quaternion: non-zero primal vector part (norm omega_i),
    zero dual scalar part, on the Study quadric.  Its rotation axis, oriented so that the joint
    angle theta (t - h0 = omega cot(theta/2)) turns right-handedly about it, has unit direction
    -h_vec / omega and moment h_dual_vec / omega.
    """

    def __init__(self, factors):
        """From the h_i (DualQuaternions or 8-vectors).  ValueError unless every t - h_i is
        a revolute factor: non-zero primal vector part, zero dual scalar part and the
        primal and dual vector parts orthogonal (so that N(t - h_i) is real for every t),
        exactly for exact factors, to REVOLUTE_RTOL relative for float ones; and unless there are at
        most MAX_DEGREE factors within the size caps (limits)."""
        try:
            factors = list(factors)
        except TypeError:
            raise ValueError("a factorization needs a sequence of factors") from None
        if not factors:
            raise ValueError("a factorization needs at least one factor")
        if len(factors) > MAX_DEGREE:
            raise ValueError(f"a factorization of {len(factors)} factors is above the degree "
                             f"cap of {MAX_DEGREE}")
        hs = [as_study_array(h) for h in factors]
        for i, h in enumerate(hs):
            if h.shape != (8,):
                raise ValueError(f"factor {i} must be 8 Study parameters, got shape {h.shape}")
            check_magnitudes(h, f"factor {i}")
            _check_revolute(h, i)
        exact = all(h.dtype == object for h in hs)
        self._h = np.array([h if exact else np.asarray(h, float) for h in hs],
                           dtype=object if exact else float)

    @property
    def degree(self):
        return self._h.shape[0]

    @property
    def is_exact(self):
        return self._h.dtype == object

    @property
    def factors(self):
        """The h_i as DualQuaternions."""
        return [DualQuaternion(h) for h in self._h]

    def factor_array(self):
        """The h_i as an n x 8 array (a copy)."""
        return self._h.copy()

    def linear_factor_coeffs(self, i):
        """8 x 2 coefficients of t - h_i."""
        c = np.zeros((8, 2), dtype=self._h.dtype)
        if self.is_exact:
            c[:] = Fraction(0)
        c[0, 0] = 1
        c[:, 1] = -self._h[i]
        return c

    def curve(self):
        """The product as a RationalCurve."""
        coeffs = self.linear_factor_coeffs(0)
        for i in range(1, self.degree):
            coeffs = multiply_polynomials(coeffs, self.linear_factor_coeffs(i))
        return RationalCurve.from_coeffs(coeffs)

    def axes(self):
        """n x 6 Pluecker coordinates (unit direction, moment) of the factors' rotation axes,
        in the frame the factors are written in (the home configuration t = inf)."""
        h = np.asarray(self._h, dtype=float)
        omega = np.linalg.norm(h[:, 1:4], axis=1, keepdims=True)
        return np.concatenate([-h[:, 1:4], h[:, 5:8]], axis=1) / omega

    def rotation_data(self):
        """(h0, omega) per factor: t - h0 = omega cot(theta/2) relates t and the joint angle."""
        h = np.asarray(self._h, dtype=float)
        return h[:, 0].copy(), np.linalg.norm(h[:, 1:4], axis=1)

    def __repr__(self):
        return f"MotionFactorization({self._h.tolist()!r})"

    def __eq__(self, other):
        if not isinstance(other, MotionFactorization):
            return NotImplemented
        return self._h.shape == other._h.shape and bool(np.all(self._h == other._h))

    __hash__ = None


class FactorizationProvider:
    """Factorization of motion polynomials (methods callable on the class, as in the paper)."""

    @staticmethod
    def factorize_motion_curve(curve, all_factorizations=False):
        """Factorizations of C(t) into revolute factors.

        `curve` is a RationalCurve (or an 8 x (n+1) coefficient array).  A non-monic curve is
        first normalised to C(t) L^-1 (see RationalCurve.normalized).  Returns two
        factorizations, from the quadratic factors of the norm in one order and in the reverse
        order (what a 2n-R loop needs), or all n! of them with `all_factorizations=True`.
        The quadratic factors are ordered by the real, then imaginary part of their roots.

        Raises ValueError naming the cause for: degree 0, a curve off the Study quadric, a
        leading coefficient that is no rigid motion, pure translations, a norm polynomial with
        real roots or repeated factors, and non-generic curves without a unique factorization.
        """
        if not isinstance(curve, RationalCurve):
            curve = RationalCurve.from_coeffs(curve)
        if curve.degree == 0:
            raise ValueError("C(t) has degree 0: a constant pose is not a motion")
        if not curve.is_on_study_quadric():
            raise ValueError("C(t) is not on the Study quadric: p0*p4 + p1*p5 + p2*p6 + p3*p7 "
                             f"has coefficients {_fmt(curve.study_polynomial())}, not all zero")
        monic = curve.normalized()
        c = monic.coeffs
        if all(np.all(c[k, :] == 0) for k in (1, 2, 3)) or _float_vector_part_zero(c):
            raise ValueError("C(t) is a pure translation (its rotation part is constant): it "
                             "has no revolute factorization")
        n = monic.degree
        if all_factorizations and math.factorial(n) > MAX_FACTORIZATION_ORDERS:
            raise ValueError(f"C(t) of degree {n} has {math.factorial(n)} factorizations, "
                             f"more than the cap of {MAX_FACTORIZATION_ORDERS}: ask for one "
                             "(all_factorizations=False)")
        quadratics = _norm_quadratics(monic)
        forward = tuple(range(n))
        if all_factorizations:
            return [_factorize_in_order(c, [quadratics[k] for k in order])
                    for order in itertools.permutations(forward)]
        if n == 1:
            return [_factorize_in_order(c, quadratics)]
        return _order_and_reverse(c, quadratics)


def _order_and_reverse(c, quadratics):
    """Two factorizations of c, from the quadratics in one order and in the reverse order
    (a 2n-R loop).  The sorted order first; when floats fail a check there (norm roots of
    very different sizes make some orders ill-conditioned), its cyclic shifts, so at most n
    pairs are tried.  The first pair that passes; else the first pair's error."""
    n = len(quadratics)
    exact = c.dtype == object and all(q.dtype == object for q in quadratics)
    first_error = None
    for shift in range(n):
        order = [(k + shift) % n for k in range(n)]
        try:
            return [_factorize_in_order(c, [quadratics[k] for k in ordering])
                    for ordering in (order, order[::-1])]
        except ValueError as exc:
            if exact:
                raise
            first_error = first_error or exc
    raise first_error


def _check_revolute(h, index):
    """ValueError unless t - h is a revolute factor (see MotionFactorization)."""
    if all(h[k] == 0 for k in (1, 2, 3)):
        raise ValueError(f"factor {index} has zero rotation part: a translation, not a "
                         "revolute joint")
    dual_scalar = h[4]
    orthogonality = h[1] * h[5] + h[2] * h[6] + h[3] * h[7]
    if h.dtype == object:
        bad_scalar, bad_orthogonality = dual_scalar != 0, orthogonality != 0
    else:
        size = float(np.max(np.abs(h)))
        bad_scalar = abs(dual_scalar) > REVOLUTE_RTOL * size
        bad_orthogonality = abs(orthogonality) > REVOLUTE_RTOL * size * size
    if bad_scalar:
        raise ValueError(f"factor {index} has a non-zero dual scalar part "
                         f"({float(dual_scalar):.3g}): t - h is not a revolute joint")
    if bad_orthogonality:
        raise ValueError(f"factor {index} is off the Study quadric: its primal and dual "
                         f"vector parts are not orthogonal (product {float(orthogonality):.3g}"
                         "), so t - h is not a revolute joint")


def _fmt(coeffs):
    """Coefficient list for messages, leading zeros dropped."""
    coeffs = list(coeffs)
    while len(coeffs) > 1 and coeffs[0] == 0:
        coeffs = coeffs[1:]
    return "[" + ", ".join(str(x) if isinstance(x, Fraction) else f"{float(x):.6g}"
                           for x in coeffs) + "]"


def _float_vector_part_zero(c):
    if c.dtype == object:
        return False
    cf = np.asarray(c, dtype=float)
    return float(np.max(np.abs(cf[1:4]))) <= 1e-12 * float(np.max(np.abs(cf)))


def _norm_quadratics(monic):
    """The n monic real quadratic factors [1, b, c] of the norm polynomial of a monic curve.

    Exact (Fraction) when the norm splits into rational quadratics, float otherwise.
    """
    norm = monic.norm_polynomial()
    n = monic.degree
    if monic.is_exact:
        exact = _rational_quadratic_factors(norm)
        if exact is not None:
            return exact
    return _float_quadratic_factors(np.asarray(norm, dtype=float), n)


def _rational_quadratic_factors(norm):
    """Irreducible factors over Q of an exact real polynomial: a list of [1, b, c] Fractions if
    all are distinct quadratics, None if some irreducible factor has higher degree (irrational
    quadratic factors).  ValueError for a linear factor (real root) or a repeated factor."""
    import sympy

    t = sympy.Symbol("t")
    poly = sympy.Poly([sympy.Rational(c.numerator, c.denominator) for c in norm], t,
                      domain="QQ")
    _, factors = sympy.factor_list(poly)
    seen = []
    # Real roots first: the norm is a sum of squares, so a real root is always a repeated one,
    # and the cause to name is that C(t) is no rigid motion there.
    for p, _ in factors:
        if p.count_roots() > 0:
            root = p.real_roots()[0]
            raise ValueError(f"the norm polynomial of C(t) has the real root t = {root}: "
                             "C is not a rigid motion there (no revolute factorization)")
    for p, multiplicity in factors:
        if multiplicity > 1:
            raise ValueError("the norm polynomial of C(t) has a repeated factor "
                             f"{p.monic().as_expr()}: C is not generic (it may have a real "
                             "polynomial factor or infinitely many factorizations)")
        monic_p = p.monic()
        if monic_p in seen:
            raise ValueError("the norm polynomial of C(t) has a repeated factor "
                             f"{monic_p.as_expr()}: C is not generic (it may have a real "
                             "polynomial factor or infinitely many factorizations)")
        seen.append(monic_p)
    if any(p.degree() != 2 for p in seen):
        return None
    out = []
    for p in seen:
        coeffs = [Fraction(int(x.p), int(x.q)) for x in p.all_coeffs()]
        out.append(np.array(coeffs, dtype=object))
    return sorted(out, key=_quadratic_sort_key)


def _quadratic_sort_key(q):
    """Sort quadratics t^2 + b t + c by the real and then imaginary part of their roots."""
    b, c = float(q[1]), float(q[2])
    re = -b / 2
    return (round(re, 12), round(math.sqrt(max(c - re * re, 0.0)), 12))


def _polish_root(coeffs, z, steps=3):
    """Newton's method on a real polynomial from a complex start value."""
    deriv = np.polyder(coeffs)
    for _ in range(steps):
        d = np.polyval(deriv, z)
        if d == 0:
            break
        step = np.polyval(coeffs, z) / d
        z = z - step
        if abs(step) <= 1e-17 * max(1.0, abs(z)):
            break
    return z


def _float_quadratic_factors(norm, n):
    coeffs = norm / norm[0]
    roots = np.array([_polish_root(coeffs, z) for z in np.roots(coeffs)])
    scale = max(1.0, float(np.max(np.abs(roots))))
    real = np.abs(roots.imag) <= REAL_ROOT_TOL * scale
    # The norm is a sum of squares: its real roots are double (or of higher even multiplicity)
    # and floating-point root finding splits them into complex pairs with imaginary parts of
    # order sqrt(machine epsilon).  They are found reliably as real critical points (roots of
    # the derivative) at which the norm vanishes.
    critical = [z.real for z in np.roots(np.polyder(coeffs))
                if abs(z.imag) <= REAL_ROOT_TOL * scale]
    vanishing = [x for x in critical if abs(np.polyval(coeffs, x))
                 <= CRITICAL_VALUE_TOL * np.polyval(np.abs(coeffs), abs(x))]
    if np.any(real) or vanishing:
        r = roots[real][0].real if np.any(real) else vanishing[0]
        raise ValueError(f"the norm polynomial of C(t) has the real root t = {r:.12g}: C is not a "
                         "rigid motion there (no revolute factorization)")
    upper = sorted((z for z in roots if z.imag > 0), key=lambda z: (z.real, z.imag))
    if len(upper) != n:
        raise ValueError("the norm polynomial of C(t) does not split into "
                         f"{n} complex-conjugate root pairs")
    for z0, z1 in zip(upper, upper[1:]):
        if abs(z0 - z1) <= REPEATED_ROOT_TOL * scale:
            raise ValueError(f"the norm polynomial of C(t) has the repeated root t = {z0:.9g}: "
                             "C is not generic (it may have a real polynomial factor or "
                             "infinitely many factorizations)")
    return [np.array([1.0, -2.0 * z.real, abs(z) ** 2]) for z in upper]


def _remainder_mod_quadratic(c, q):
    """Remainder r1 t + r0 of the 8 x (k) coefficient array c divided by monic real q."""
    rem = c.copy()
    for i in range(rem.shape[1] - 2):
        lead = rem[:, i]
        rem[:, i + 1] = rem[:, i + 1] - lead * q[1]
        rem[:, i + 2] = rem[:, i + 2] - lead * q[2]
        rem[:, i] = 0
    return rem[:, -2], rem[:, -1]


def _right_divide_linear(c, h):
    """Quotient and remainder of C(t) = Q(t) (t - h) + R: coefficient arrays, highest first."""
    n = c.shape[1] - 1
    q = np.empty((8, n), dtype=c.dtype)
    q[:, 0] = c[:, 0]
    for j in range(1, n):
        q[:, j] = c[:, j] + dual_quaternion_multiply(q[:, j - 1], h)
    remainder = c[:, n] + dual_quaternion_multiply(q[:, n - 1], h)
    return q, remainder


def _factorize_in_order(c, quadratics):
    """Factors h_1..h_n with N(t - h_i) = quadratics[i], computed from the last one."""
    exact = c.dtype == object and all(q.dtype == object for q in quadratics)
    if exact:
        work, t_scale = c, 1
    else:
        # Work in u = t / s, s the geometric mean of the norm's root sizes, so that the
        # coefficients are balanced whatever the parametrization: C(s u) / s^n.
        t_scale = math.exp(float(np.mean([math.log(float(q[2])) for q in quadratics])) / 2)
        work = np.asarray(c, dtype=float) / t_scale ** np.arange(c.shape[1])
        quadratics = [np.array([1.0, float(q[1]) / t_scale, float(q[2]) / t_scale ** 2])
                      for q in quadratics]
    scale = float(np.max(np.abs(np.asarray(work, dtype=float))))
    factors = []
    for q in reversed(quadratics):
        r1, r0 = _remainder_mod_quadratic(work, q)
        r1_dq = DualQuaternion(r1)
        primal_size = float(np.linalg.norm(np.asarray(r1[:4], dtype=float)))
        if primal_size == 0 or (not exact and primal_size <= 1e-10 * scale):
            raise ValueError("C(t) is not generic: the remainder modulo a norm factor has no "
                             "invertible leading coefficient (infinitely many or no "
                             "factorizations for this factor order)")
        h = -(r1_dq.inverse() * DualQuaternion(r0)).array()
        if exact:
            if h[4] != 0:
                raise ValueError("factor with non-zero dual scalar part: not a rotation")
        else:
            h[4] = 0.0  # zero in exact arithmetic: N(t - h) is real
        work, remainder = _right_divide_linear(work, h)
        if exact and any(x != 0 for x in remainder):
            raise AssertionError("exact division left a remainder")
        factors.insert(0, h)
    result = MotionFactorization([h * t_scale for h in factors])
    _verify(result, c)
    return result


def _verify(factorization, c):
    """Raise ValueError unless the factors multiply to the coefficients c."""
    product = factorization.curve().coeffs
    if product.shape != c.shape:
        raise ValueError("factorization check failed: product has the wrong degree")
    if factorization.is_exact and c.dtype == object:
        if not np.all(product == c):
            raise ValueError("factorization check failed: the exact product differs from C(t)")
        return
    pf = np.asarray(product, dtype=float)
    cf = np.asarray(c, dtype=float)
    residual = float(np.max(np.abs(pf - cf)))
    if residual > VERIFY_RTOL * max(1.0, float(np.max(np.abs(cf)))):
        raise ValueError(f"factorization check failed: the product of the factors differs from "
                         f"C(t) by {residual:.3g} (C is numerically close to a non-generic case)")
