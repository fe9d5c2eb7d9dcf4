# SPDX-License-Identifier: GPL-3.0-or-later
"""Rational motions through given poses or points.

* 2 poses -> quadratic (Bennett) motion by a fixed rule, or the 3-pose quadratic through an
  explicit third pose.  The rule, in the frame of pose 0: q = p0^-1 p1 = a + eps b (its sign
  taken so that the first entry of a larger than 1e-9 max |a_i| is positive) is a screw of
  angle phi in (0, pi] and translation d != 0 along its axis s (direction u).  Two rotations
  about axes at distance a compose to a screw of translation at most 2 a, so every Bennett
  motion through both poses has a pair of opposite links (those whose two joints take pose 0
  to pose 1) of length a >= |d| / 2, with equality exactly when both of those joints are at a
  half-turn at pose 1: their axes then meet s at right angles, |d| / 2 apart, with twist
  alpha = phi / 2.  The rule takes a = |d| / 2 and the branch in which the other link pair is
  shorter (b < a), so its longest link, |d| / 2, is the least of all Bennett motions through
  the two poses.  One shape parameter is left: the ratio rho = omega_2 / omega_1 of the speeds
  of the two half-turn joints, with tan(beta / 2) = tan(alpha / 2) (rho - 1) / (rho + 1) for
  the twist beta of the other pair (b = a sin(beta) / sin(alpha)); rho = 1 repeats a factor of
  the norm (no Bennett linkage), rho -> inf folds it (beta -> alpha); the rule takes
  rho = TWO_POSE_SPEED_RATIO = 3, so tan(beta / 2) = tan(alpha / 2) / 2.  Last, the motions of
  the linkage along and about s keep both poses and the shape; they are fixed by the frame of
  pose 0: the common normal of the first pair is the segment of s of length |d| / 2 centred at
  the point c of s nearest the origin, and the first axis (the one through c + d u / 4) has
  the direction u x e_k / |u x e_k|, e_k the coordinate axis with the smallest |u_k| (the
  first of those within 1e-9 max |u_i| of it).  So C(t) = (t - h1)(t - h2), h1 the rotation
  quaternion of that unit axis (the factor of angle theta_1 = 2 arccot t) and
  h2 = 3 h1 q / |a|: pose 0 at t = inf, pose 1 at t = 0 (both joints turned by pi).  No input
  is degenerate except those that no Bennett motion fits: equal poses, a pure translation
  (phi = 0) and a pure rotation or half-turn (d = 0: both poses lie on a line of the Study
  quadric).  Exact input gives an exact curve when |a| and |a_vec x e_k| are rational (a_vec
  the vector part of a), else a float one.
* 3 poses -> quadratic (Bennett) motion: the conic in which the plane of the poses meets the
  Study quadric (Brunnthaler, Schroecker, Husty 2005).
* 4 poses -> cubic motion (Hegedues, Schicho, Schroecker, "Four-pose synthesis of
  angle-symmetric 6R linkages", JMR 2015): the poses span a 3-space that meets the Study
  quadric in a quadric surface L; cubic motions through the poses are twisted cubics on L that
  meet the lines of one ruling once and those of the other ruling twice.  The two lines of L
  through a reference pose, the identity 1 after the change of frame below, are 1 + s k with k
  a half-turn ("vectorial": zero scalar parts) in the span of the poses.  Each real k gives a
  one-parameter family: the cubics that meet the line through 1 and k a second time, in the
  point lam - k (lam real, the family parameter).  The curve parameter of a point X is the lam
  at which the line of the other ruling through X meets that line, so pose q_i is reached at
  t_i = B(k, q_i) / B(1, q_i) (B the polar form of the Study quadric) and lam - k at t = lam.
  The reference is pose 0 unless B(1, q_i) = 0 for some i (pose i differs from pose 0 by a
  half-turn: both lie on a line of L); then it is the first pose r that lies on no line of L
  with another pose, and the cubic C(tau) built from it (p_r at tau = inf, pose 0 at tau_0)
  is reparametrised by a Moebius map t = a / (tau - tau_0) + b, which gives a cubic again
  that reaches pose 0 at t = inf (built directly in that parameter, in the frame of pose 0,
  through the poses and the image of the point lam - k).
* 5 points -> quadratic, 7 points -> cubic motion whose origin trajectory passes through the
  points at chosen parameters: linear in the coefficients, and on the Study quadric
  automatically (Zube et al. 2018 give the construction in Bezier form).

Conventions: DESIGN.md.  Each pose is first scaled so that its largest |entry| is 1 (Study
parameters are projective; exactly for Fractions).  The first pose (point) is reached at
t = inf.  A first pose p0 other than the identity is handled by interpolating q_i = p0^-1 p_i
and returning p0 C(t) (C monic): the leading coefficient is the scaled p0.
Rational input is kept exact wherever the construction stays rational.  Every result is
verified (each pose reached within 1e-9 relative, curve on the Study quadric) before it is
returned; failures raise InterpolationError, a ValueError.
"""

import math
import operator
from fractions import Fraction

import numpy as np

from .curve import RationalCurve
from .dual_quaternion import (MAX_CORRECTION, DualQuaternion, as_study_array,
                              dual_quaternion_multiply, quaternion_multiply, to_exact)
from .limits import MAX_DIGITS, MAX_MAGNITUDE, check_exact_size

__all__ = ["InterpolationError", "MotionInterpolation", "CubicFamily"]

#: Relative tolerance of the final check that every pose is reached.
POSE_RTOL = 1e-9
#: Relative size below which a quantity of the construction counts as zero (degenerate case).
DEGENERATE_TOL = 1e-9
#: The two-pose rule's ratio rho = omega_2 / omega_1 of the speeds of its two half-turn joints
#: (module docstring): tan(beta / 2) = tan(alpha / 2) (rho - 1) / (rho + 1).
TWO_POSE_SPEED_RATIO = 3
#: Smallest largest |primal entry| of a pose scaled to largest |entry| 1: translations up to
#: about 1e12 times the rotation part.
PRIMAL_MIN = 1e-12


class InterpolationError(ValueError):
    """The poses or points admit no motion of the requested kind (the message says why)."""


# --- input -----------------------------------------------------------------------------------

def _as_pose(pose, index):
    """Study parameters of a DualQuaternion, 8-vector or 4x4 matrix, scaled so that the largest
    |entry| is 1 (Study parameters are projective; exact Fractions stay exact)."""
    try:
        arr = _raw_pose(pose, index)
    except InterpolationError:
        raise
    except (TypeError, ValueError, OverflowError) as exc:
        raise InterpolationError(f"pose {index}: {exc}") from None
    if arr.shape != (8,):
        raise InterpolationError(f"pose {index} must be 8 Study parameters or a 4x4 matrix, "
                                 f"got shape {arr.shape}")
    if arr.dtype != object and not np.all(np.isfinite(arr)):
        raise InterpolationError(f"pose {index} has NaN or infinite entries")
    if all(x == 0 for x in arr[:4]):
        raise InterpolationError(f"pose {index} has zero primal part: not a rigid motion")
    if arr.dtype == object:
        arr = np.array([to_exact(x) for x in arr], dtype=object)
    arr = arr / max(abs(x) for x in arr)
    if arr.dtype == object and not all(_small_exact(x) for x in arr):
        raise InterpolationError(f"pose {index}: an exact entry has more than {MAX_DIGITS} "
                                 "digits (with the largest entry scaled to 1): give the pose "
                                 "as floats or round it")
    primal = float(max(abs(x) for x in arr[:4]))
    if primal < PRIMAL_MIN:
        raise InterpolationError(f"pose {index}: its translation is about {1 / primal:.1g} "
                                 f"times its rotation part (more than {1 / PRIMAL_MIN:g}): too "
                                 "far for the computation; use larger length units")
    # relative to |a| |p| (not |a| |b|: rounding leaves a . b ~ 1e-16 |a| for a tiny b)
    condition = np.dot(arr[:4], arr[4:])
    if arr.dtype == object:
        off = condition != 0
    else:
        off = abs(condition) > 1e-10 * np.linalg.norm(arr[:4]) * np.linalg.norm(arr)
    if off:
        residual = DualQuaternion(arr).study_residual()
        hint = (": if it was rounded, DualQuaternion.project_to_study_quadric() corrects it"
                if residual <= MAX_CORRECTION else "")
        raise InterpolationError(f"pose {index} is off the Study quadric (p0p4 + p1p5 + p2p6 + "
                                 f"p3p7 = {float(condition):.3g} with the largest entry scaled "
                                 f"to 1, relative residual {residual:.2g}){hint}")
    return arr


def _raw_pose(pose, index):
    """The Study parameters of one pose as given (before scaling)."""
    if isinstance(pose, DualQuaternion):
        return pose.array()
    items = _items(pose)
    if items is None:
        raise InterpolationError(f"pose {index} must be 8 Study parameters, a 4x4 matrix or a "
                                 f"DualQuaternion, not {type(pose).__name__}")
    rows = [_items(x) for x in items]
    if all(r is not None for r in rows):
        if len(rows) != 4 or any(len(r) != 4 for r in rows):
            raise InterpolationError(f"pose {index} must be 8 Study parameters or a 4x4 matrix, "
                                     f"got {len(rows)} rows of {[len(r) for r in rows]} entries")
        _check_numbers([x for r in rows for x in r], index)
        return DualQuaternion.from_matrix(np.array(rows, dtype=float)).array()
    _check_numbers(items, index)
    return as_study_array(items)


def _items(value):
    """The entries of a list, tuple or (at least 1-D) array; None for anything else."""
    if isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim > 0):
        return list(value)
    return None


def _check_numbers(entries, index):
    for x in entries:
        if x is None or isinstance(x, (bool, np.bool_, str, bytes)) or _items(x) is not None:
            raise InterpolationError(f"pose {index}: Study parameters must be numbers, not "
                                     f"{type(x).__name__} ({str(x)[:20]})")


def _small_exact(x):
    """True if x has at most MAX_DIGITS digits (limits.check_exact_size)."""
    try:
        check_exact_size(x, "")
    except ValueError:
        return False
    return True


def _real(value, what):
    """A real number as a Fraction if exact (at most MAX_DIGITS digits), else a finite float
    of size at most limits.MAX_MAGNITUDE (larger ones overflow the interpolation
    conditions); InterpolationError if not."""
    if not isinstance(value, (bool, np.bool_, str, bytes)):
        try:
            x = to_exact(value)
        except ValueError:
            pass
        else:
            if not _small_exact(x):
                raise InterpolationError(f"{what} has more than {MAX_DIGITS} digits")
            return x
        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError):
            x = None
        if x is not None and math.isfinite(x):
            if abs(x) > MAX_MAGNITUDE:
                raise InterpolationError(f"{what} is larger than {MAX_MAGNITUDE:g}")
            return x
    raise InterpolationError(f"{what} must be a finite real number, got {str(value)[:20]}")


def _poses(poses, counts):
    try:
        items = list(poses)
    except TypeError:
        raise InterpolationError("poses must be a sequence") from None
    if len(items) not in counts:
        raise InterpolationError(f"need {' or '.join(map(str, counts))} poses, got {len(items)}")
    arrs = [_as_pose(p, i) for i, p in enumerate(items)]
    exact = all(a.dtype == object for a in arrs)
    if not exact:
        arrs = [np.asarray(a, dtype=float) for a in arrs]
    for i in range(len(arrs)):
        for j in range(i):
            if _same_pose(arrs[i], arrs[j]):
                raise InterpolationError(f"poses {j} and {i} are the same pose")
    return arrs


def _same_pose(p, q):
    pf, qf = np.asarray(p, float), np.asarray(q, float)
    pf = pf / np.linalg.norm(pf[:4])
    qf = qf / np.linalg.norm(qf[:4])
    return min(np.abs(pf - qf).max(), np.abs(pf + qf).max()) <= 1e-12


def _to_identity_frame(arrs):
    """q_i = p0^-1 p_i (so q_0 = 1) and p0 itself (None if p0 is the identity)."""
    identity = _identity(arrs[0].dtype)
    if all(x == y for x, y in zip(arrs[0], identity)):
        return list(arrs), None
    inv = DualQuaternion(arrs[0]).inverse().array()
    qs = [dual_quaternion_multiply(inv, a) for a in arrs]
    qs[0] = identity
    return qs, arrs[0]


def _identity(dtype):
    one = np.zeros(8, dtype=dtype)
    if dtype == object:
        one[:] = Fraction(0)
    one[0] = 1
    return one


def _polar(p, q):
    """B(p, q) = (a_p . b_q + a_q . b_p) / 2, the polar form of the Study quadric."""
    return (np.dot(p[:4], q[4:]) + np.dot(q[:4], p[4:])) / 2


def _is_zero(x, scale):
    return x == 0 if isinstance(x, Fraction) else abs(x) <= DEGENERATE_TOL * scale


def _check_degenerate_poses(qs):
    """Reject pose sets that the methods exclude: translations, planar and spherical cases."""
    qf = [np.asarray(q, float) / np.linalg.norm(np.asarray(q, float)[:4]) for q in qs]
    for i, q in enumerate(qf[1:], start=1):
        if np.linalg.norm(q[1:4]) <= 1e-9:
            raise InterpolationError(f"pose {i} differs from pose 0 by a pure translation: "
                                     "the method excludes prismatic joints")
    axes = np.array([q[1:4] / np.linalg.norm(q[1:4]) for q in qf[1:]])
    if np.linalg.matrix_rank(axes, tol=1e-9) == 1:
        raise InterpolationError("all poses rotate about parallel axes relative to pose 0: "
                                 "a planar case, which the method excludes")
    # spherical: a point fixed by every pose, R_i x + v_i = x
    dqs = [DualQuaternion(q) for q in qf[1:]]
    a = np.concatenate([d.rotation_matrix() - np.eye(3) for d in dqs])
    b = np.concatenate([-d.translation() for d in dqs])
    x, *_ = np.linalg.lstsq(a, b, rcond=None)
    size = max(1.0, float(np.abs(b).max()), float(np.abs(x).max()))
    if np.abs(a @ x - b).max() <= 1e-9 * size:
        raise InterpolationError(f"all poses fix the point {np.round(x, 9).tolist()}: a "
                                 "spherical case, which the method excludes")


# --- exact-or-float linear algebra ----------------------------------------------------------

def _solve(a, b):
    """Solution of the consistent (possibly overdetermined) system a x = b.

    Exact (Fraction) systems are solved exactly by elimination on the normal equations; float
    systems by least squares.  InterpolationError if the solution is not unique or the
    residual is not small.
    """
    if a.dtype == object and b.dtype == object:
        x = _gauss(*_independent_rows(a, b))
        if any(v != 0 for v in a.dot(x) - b):
            raise InterpolationError("the interpolation conditions are inconsistent")
        return x
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise InterpolationError("the interpolation conditions overflow floats: use parameters "
                                 "of moderate size (or exact numbers)")
    x, _, rank, sv = np.linalg.lstsq(a, b, rcond=None)
    if rank < a.shape[1] or sv[-1] <= 1e-12 * sv[0]:
        raise InterpolationError("the interpolation conditions are degenerate (no unique "
                                 "solution)")
    residual = float(np.abs(a @ x - b).max())
    if residual > 1e-8 * max(1.0, float(np.abs(b).max())):
        raise InterpolationError("the interpolation conditions are inconsistent "
                                 f"(residual {residual:.3g})")
    return x


def _independent_rows(a, b):
    """A square subsystem of a x = b with linearly independent rows (chosen in floats, each
    column of a scaled exactly to largest |entry| 1 first, so that no entry overflows)."""
    scales = [max(abs(x) for x in column) or 1 for column in a.T]
    af = np.array([[float(x / s) for x, s in zip(row, scales)] for row in a])
    chosen = []
    for r in range(len(af)):
        if np.linalg.matrix_rank(af[chosen + [r]], tol=1e-12 * max(1.0, np.abs(af).max())) \
                == len(chosen) + 1:
            chosen.append(r)
        if len(chosen) == a.shape[1]:
            return a[chosen], b[chosen]
    raise InterpolationError("the interpolation conditions are degenerate (no unique "
                             "solution)")


def _gauss(m, v):
    """Exact Gaussian elimination for a square Fraction system m x = v."""
    n = len(v)
    aug = [list(m[i]) + [v[i]] for i in range(n)]
    for col in range(n):
        pivot = next((r for r in range(col, n) if aug[r][col] != 0), None)
        if pivot is None:
            raise InterpolationError("the interpolation conditions are degenerate (no unique "
                                     "solution)")
        aug[col], aug[pivot] = aug[pivot], aug[col]
        for r in range(n):
            if r != col and aug[r][col] != 0:
                f = aug[r][col] / aug[col][col]
                aug[r] = [x - f * y for x, y in zip(aug[r], aug[col])]
    return np.array([aug[i][n] / aug[i][i] for i in range(n)], dtype=object)


def _sqrt(x):
    """Exact square root of a Fraction if it is a rational square, else None."""
    if x < 0:
        return None
    num, den = math.isqrt(x.numerator), math.isqrt(x.denominator)
    if num * num == x.numerator and den * den == x.denominator:
        return Fraction(num, den)
    return None


def _to_float(arrs):
    return [np.asarray(a, dtype=float) for a in arrs]


# --- polynomials in Lagrange form ----------------------------------------------------------

def _poly_from_roots(roots, dtype):
    """Coefficients (highest first) of prod (t - r)."""
    c = np.array([Fraction(1)] if dtype == object else [1.0], dtype=dtype)
    for r in roots:
        nxt = np.zeros(len(c) + 1, dtype=dtype)
        if dtype == object:
            nxt[:] = Fraction(0)
        nxt[:-1] += c
        nxt[1:] -= r * c
        c = nxt
    return c


def _lagrange_curve(qs, params, mus):
    """C(t) = q0 prod_j (t - t_j) + sum_i mu_i q_i prod_{j != i} (t - t_j), i, j >= 1."""
    dtype = object if qs[0].dtype == object and all(isinstance(t, Fraction) for t in params) \
        else float
    n = len(params)
    coeffs = np.zeros((8, n + 1), dtype=dtype)
    if dtype == object:
        coeffs[:] = Fraction(0)
    coeffs += np.outer(qs[0], _poly_from_roots(params, dtype))
    for i in range(n):
        others = [params[j] for j in range(n) if j != i]
        coeffs[:, 1:] += np.outer(mus[i] * qs[i + 1], _poly_from_roots(others, dtype))
    return coeffs


def _value_factor(params, i, t):
    """prod_{j != i} (t - t_j)."""
    out = 1
    for j, tj in enumerate(params):
        if j != i:
            out = out * (t - tj)
    return out


# --- results ------------------------------------------------------------------------------

def _verify(curve, poses, params):
    """Raise InterpolationError unless C is on the Study quadric, C(inf) ~ p_0 and C(t_i) ~ p_i."""
    if not curve.is_on_study_quadric(rtol=1e-9):
        raise InterpolationError("verification failed: the computed curve is off the Study "
                                 "quadric (numerically degenerate poses)")
    coeffs = curve.coeffs
    values = [coeffs[:, 0]] + [_projective_value(coeffs, t) for t in params]
    for i, (v, pose) in enumerate(zip(values, poses)):
        v = _unit(v)
        if v is None:
            raise InterpolationError(f"verification failed: C vanishes at the parameter of "
                                     f"pose {i}")
        p = _unit(pose)
        err = min(np.abs(v - p).max(), np.abs(v + p).max())
        if not err <= POSE_RTOL:
            raise InterpolationError(f"verification failed: pose {i} is missed by {err:.3g}")


def _projective_value(coeffs, t):
    """C(t), divided by t^n where |t| > 1 (the same pose, without overflow); exact for an
    exact curve at a Fraction."""
    if not (coeffs.dtype == object and isinstance(t, Fraction)):
        coeffs, t = np.asarray(coeffs, float), float(t)
    if abs(t) > 1:
        coeffs, t = coeffs[:, ::-1], 1 / t
    value = coeffs[:, 0]
    for column in coeffs[:, 1:].T:
        value = value * t + column
    return value


def _unit(v):
    """v as a float unit vector (exact v scaled exactly first); None if v is zero."""
    big = max(abs(x) for x in v)
    if not big > 0:
        return None
    v = np.array([float(x / big) for x in v])
    return v / np.linalg.norm(v)


def _back_to_original_frame(coeffs, first_pose):
    """p0 C(t): coefficients multiplied on the left by the first pose (None: identity)."""
    if first_pose is None:
        return coeffs
    return dual_quaternion_multiply(first_pose[None, :], coeffs.T).T


def _curve(coeffs):
    """The RationalCurve of computed coefficients; InterpolationError if they overflow."""
    if coeffs.dtype != object and not np.all(np.isfinite(coeffs)):
        raise InterpolationError("the computed curve overflows floats: use parameters of "
                                 "moderate size (or exact numbers)")
    try:
        return RationalCurve.from_coeffs(coeffs)
    except ValueError as exc:
        raise InterpolationError(f"the computed curve is refused: {exc}; use parameters of "
                                 "moderate size") from None


class CubicFamily:
    """A one-parameter family of cubic motions through four poses (see module docstring).

    The family is built from a reference pose p_r, r = `reference`: pose 0 unless pose 0 lies
    on a line of the Study quadric with another pose (differs from it by a half-turn) or every
    other pose differs from it by a rotation of angle pi; then the first pose free of both.
    `half_turn` is k, relative to p_r: the line p_r (tau - k), tau real, lies on the quadric of
    the poses, and every cubic of the family meets it twice, at p_r (tau = inf) and at
    p_r (lam - k), lam the family parameter.  k is normalised so that its coefficient at the
    reference pose is 1 when k is written in the basis of the poses p_r^-1 p_i (else, for a
    root at infinity, it is 0, and lam = 0 is excluded instead of lam = 1).  The poses lie at
    tau_i = B(k, q_i) / B(1, q_i), q_i = p_r^-1 p_i.  `parameters` are t_1, t_2, t_3, the
    curve parameters at which poses 1..3 are reached (pose 0 at t = inf): t_i = tau_i for
    r = 0, else the Moebius image t_i = a / (tau_i - tau_0) + b (pose r at t = b), a and b
    real (rational for exact input) so that the t_i spread over [-1, 1]; they do not depend
    on lam.  `curve(lam)` is the member through p_r (lam - k), reached at t = lam (r = 0) or
    t = a / (lam - tau_0) + b; lam must differ from the tau_i and from 1.
    """

    def __init__(self, poses, frame, reference, half_turn, excluded, taus):
        self._poses = poses
        self._qs, self._first = frame  # q_i = p_0^-1 p_i and p_0 (None: identity)
        self._excluded = excluded
        self._taus = tuple(taus)
        self.reference = reference
        self.half_turn = DualQuaternion(half_turn)
        if reference == 0:
            self._tau0 = None
            self.parameters = self._taus
        else:
            tau = dict(zip((i for i in range(4) if i != reference), taus))
            self._tau0 = tau[0]
            raw = [self._tau0 - self._tau0 if i == reference else 1 / (tau[i] - self._tau0)
                   for i in (1, 2, 3)]
            # t = a / (tau - tau_0) + b, the parameters spread over [-1, 1]
            self._scale = 2 / (max(raw) - min(raw))
            self._shift = -(max(raw) + min(raw)) / (max(raw) - min(raw))
            self.parameters = tuple(self._scale * t + self._shift for t in raw)

    def curve(self, lam=0):
        """The cubic of the family through p_r (lam - k) (see the class docstring); verified
        before it is returned."""
        lam = _real(lam, "the family parameter")
        k = self.half_turn.array()
        taus, params, tau0 = list(self._taus), list(self.parameters), self._tau0
        exact = k.dtype == object and isinstance(lam, Fraction) and all(
            isinstance(t, Fraction) for t in taus) and self._qs[0].dtype == object
        qs = self._qs if exact else _to_float(self._qs)
        if not exact:
            k = np.asarray(k, float)
            taus, params = [float(t) for t in taus], [float(t) for t in params]
            lam = float(lam)
            tau0 = None if tau0 is None else float(tau0)
        if any(lam == t for t in taus):
            where = "" if self.reference == 0 else f" on the line through pose {self.reference}"
            raise InterpolationError("the family parameter must differ from the parameters "
                                     f"{[float(t) for t in taus]} of the poses{where}")
        if lam == self._excluded:
            raise InterpolationError(f"the family parameter must differ from {self._excluded}: "
                                     f"the point {self._excluded} - k lies in the plane of the "
                                     "other three poses")
        # the point p_r (lam - k) in the frame of pose 0, and its curve parameter
        point = lam * _identity(k.dtype) - k
        at = lam
        if tau0 is not None:
            point = dual_quaternion_multiply(qs[self.reference], point)
            scale, shift = (self._scale, self._shift) if exact else (float(self._scale),
                                                                     float(self._shift))
            at = scale / (lam - tau0) + shift
        # sum_i mu_i q_i L_i(at) - rho point = - q0 prod_j (at - t_j)
        cols = [qs[i + 1] * _value_factor(params, i, at) for i in range(3)] + [-point]
        x = _solve(np.stack(cols, axis=1), -qs[0] * _value_factor(params, -1, at))
        if any(_is_zero(m, 1.0) for m in x[:3]):
            raise InterpolationError("degenerate family member (a pose would be reached at a "
                                     "zero of C)")
        curve = _curve(_back_to_original_frame(_lagrange_curve(qs, params, x[:3]), self._first))
        _verify(curve, self._poses, params)
        return curve

    def __repr__(self):
        return (f"CubicFamily(reference={self.reference}, "
                f"half_turn={np.asarray(self.half_turn.array(), float).tolist()}, "
                f"parameters={[float(t) for t in self.parameters]})")


def _usable_reference(qs):
    """True if q0 = 1 can be the reference: B(1, q_i) != 0 (no pose on a line of the Study
    quadric through 1) and the scalar parts of q1..q3 are independent (so that the half-turns
    of the span are q0 + x . (q1, q2, q3), not combinations of q1..q3 alone)."""
    sizes = [float(np.linalg.norm(np.asarray(q, float))) for q in qs[1:]]
    if any(_is_zero(_polar(qs[0], q), s) for q, s in zip(qs[1:], sizes)):
        return False
    scalars = np.array([[float(q[0]), float(q[4])] for q in qs[1:]])
    return np.linalg.matrix_rank(scalars, tol=1e-9 * max(1.0, max(sizes))) == 2


def _half_turns(qs):
    """The half-turns k = x0 q0 + x1 q1 + x2 q2 + x3 q3 in the span of the poses on the Study
    quadric, as pairs (k, x0), x0 = 1 (or 0 for a root at infinity); 0, 1 or 2 of them, exact
    when rational.  Needs _usable_reference(qs).  Raises for degenerate spans."""
    exact = all(q.dtype == object for q in qs)
    q = np.stack(qs[1:], axis=1)  # 8 x 3
    # vectorial: scalar parts k[0] = k[4] = 0, i.e. a x = -q0[[0,4]] with a of rank 2
    a = q[[0, 4]]
    rhs = -qs[0][[0, 4]]
    # particular solution and null direction of the 2 x 3 system
    null = np.array([a[0][1] * a[1][2] - a[0][2] * a[1][1],
                     a[0][2] * a[1][0] - a[0][0] * a[1][2],
                     a[0][0] * a[1][1] - a[0][1] * a[1][0]], dtype=a.dtype)
    pivot = int(np.argmax(np.abs(np.asarray(null, float))))
    cols = [c for c in range(3) if c != pivot]
    sub = a[:, cols]
    det = sub[0][0] * sub[1][1] - sub[0][1] * sub[1][0]
    xp = np.zeros(3, dtype=a.dtype)
    if exact:
        xp[:] = Fraction(0)
    xp[cols[0]] = (rhs[0] * sub[1][1] - rhs[1] * sub[0][1]) / det
    xp[cols[1]] = (sub[0][0] * rhs[1] - sub[1][0] * rhs[0]) / det
    kp = qs[0] + q.dot(xp)
    kn = q.dot(null)
    # Study condition on kp + s kn, kn scaled to largest |entry| 1:
    # Q(kn) s^2 + 2 B(kp, kn) s + Q(kp) = 0
    kn = kn / max(abs(x) for x in kn)
    size = 1.0 + float(np.abs(np.asarray(kp, float)).max())
    qa, qb, qc = _polar(kn, kn), 2 * _polar(kp, kn), _polar(kp, kp)
    if _is_zero(qa, 1.0):
        if _is_zero(qb, size):
            raise InterpolationError("every point of the poses' span lies on the Study quadric "
                                     "in a degenerate way: no cubic motion")
        return [(kp + (-qc / qb) * kn, 1), (kn, 0)]  # kn: the root at infinity
    disc = qb * qb - 4 * qa * qc
    if disc < 0 and not _is_zero(disc, size * size):
        return []
    root = _sqrt(disc) if exact else None
    if root is not None:
        return [(kp + ((-qb + sign * root) / (2 * qa)) * kn, 1) for sign in (1, -1)]
    qa, qb, qc = float(qa), float(qb), float(qc)
    kp, kn = np.asarray(kp, float), np.asarray(kn, float)
    # one root without cancellation, the other from the product qc / qa of both; in the
    # order of the exact branch ((-qb + root) / 2qa first)
    w = -(qb + math.copysign(math.sqrt(max(float(disc), 0.0)), qb)) / 2
    if not w:
        return [(kp, 1)]
    roots = [qc / w, w / qa] if qb >= 0 else [w / qa, qc / w]
    return [(kp + s * kn, 1) for s in roots]


def _cubic_families(poses):
    arrs = _poses(poses, (4,))
    frame = qs, first = _to_identity_frame(arrs)
    _check_degenerate_poses(qs)
    span = np.stack([np.asarray(q, float) for q in qs])
    if np.linalg.matrix_rank(span / np.abs(span).max(), tol=1e-10) < 4:
        raise InterpolationError("the four poses span less than a 3-space (they lie on a "
                                 "conic or line of the Study quadric): no cubic through them")
    for ref in range(4):
        if ref:
            qs = _to_identity_frame([arrs[ref]] + arrs[:ref] + arrs[ref + 1:])[0]
        if _usable_reference(qs):
            break
    else:
        raise InterpolationError("no pose can serve as the reference of the construction (two "
                                 "pairs of poses differ by half-turns, or every pose differs "
                                 "from every other by a rotation of angle pi): not supported")
    families = []
    for k, x0 in _half_turns(qs):
        qk = qs if k.dtype == object else _to_float(qs)
        taus = [_polar(k, q) / _polar(qk[0], q) for q in qk[1:]]  # B(1, q) != 0: see above
        size = max(abs(float(t)) for t in taus)
        if any(_is_zero(taus[i] - taus[j], size) for i in range(3) for j in range(i)):
            continue  # two poses on one line of the other ruling: no cubic in this family
        families.append(CubicFamily(arrs, frame, ref, k, x0, taus))
    if not families:
        raise InterpolationError("no real cubic motion through the four poses: the quadric "
                                 "they span on the Study quadric contains no real lines "
                                 "through the first pose")
    return sorted(families, key=_family_order)


def _family_order(family):
    """Default-first order: families that reach the poses in the given order (t_1 < t_2 <
    t_3) first, then by the smaller spread of the parameters."""
    t = [float(x) for x in family.parameters]
    in_order = t[0] < t[1] < t[2] or t[0] > t[1] > t[2]
    return (not in_order, round(max(t) - min(t), 9))  # ties (spread 2 for r != 0): stable


def _quadratic(poses, parameters):
    arrs = _poses(poses, (3,))
    qs, first = _to_identity_frame(arrs)
    _check_degenerate_poses(qs)
    t1, t2 = parameters
    exact = qs[0].dtype == object and all(isinstance(t, Fraction) for t in (t1, t2))
    if not exact:
        qs = _to_float(qs)
        t1, t2 = float(t1), float(t2)
    b01, b02, b12 = _polar(qs[0], qs[1]), _polar(qs[0], qs[2]), _polar(qs[1], qs[2])
    for (i, j), b in (((0, 1), b01), ((0, 2), b02), ((1, 2), b12)):
        scale = float(np.linalg.norm(np.asarray(qs[i], float)) *
                      np.linalg.norm(np.asarray(qs[j], float)))
        if _is_zero(b, scale):
            raise InterpolationError(f"poses {i} and {j} lie on a line of the Study quadric "
                                     "(their relative motion is a pure rotation, with no "
                                     "slide along its axis, or a pure translation): no "
                                     "Bennett motion through the poses")
    mus = [b02 * (t1 - t2) / b12, b01 * (t2 - t1) / b12]
    coeffs = _lagrange_curve(qs, [t1, t2], mus)
    curve = _curve(_back_to_original_frame(coeffs, first))
    _verify(curve, arrs, [t1, t2])
    return curve


def _two_pose_bennett(poses):
    """The Bennett motion of the two-pose rule (module docstring), verified."""
    arrs = _poses(poses, (2,))
    qs, first = _to_identity_frame(arrs)
    q = qs[1]
    qf = np.asarray(q, float)
    if np.linalg.norm(qf[1:4]) <= DEGENERATE_TOL * np.linalg.norm(qf[:4]):
        raise InterpolationError("pose 1 differs from pose 0 by a pure translation: no Bennett "
                                 "motion passes through both (the method excludes prismatic "
                                 "joints)")
    if _is_zero(_polar(qs[0], q), float(np.linalg.norm(qf))):
        raise InterpolationError("pose 1 differs from pose 0 by a pure rotation (a half-turn "
                                 "included; no translation along its axis, to 1e-9 relative): "
                                 "the two poses lie on a line of the Study quadric, and no "
                                 "Bennett motion passes through both")
    coeffs = _two_pose_coeffs(q, _sqrt) if q.dtype == object else None
    if coeffs is None:
        coeffs = _two_pose_coeffs(qf, math.sqrt)
    curve = _curve(_back_to_original_frame(coeffs, first))
    _verify(curve, arrs, [Fraction(0) if curve.is_exact else 0.0])
    return curve


def _two_pose_coeffs(q, sqrt):
    """Coefficients of C(t) = (t - h1)(t - h2) (module docstring) for q = p0^-1 p1, or None
    if `sqrt` gives no root (exact: None for an irrational one)."""
    sizes = [abs(float(x)) for x in q[:4]]
    if next(x for x, size in zip(q, sizes) if size > DEGENERATE_TOL * max(sizes)) < 0:
        q = -q
    a, b = q[:4], q[4:]
    a0, a_vec = a[0], a[1:]
    norm_a, norm_vec = a.dot(a), a_vec.dot(a_vec)
    conj_a = np.concatenate([a[:1], -a_vec])
    translation = -2 * quaternion_multiply(b, conj_a)[1:] / norm_a
    along = translation.dot(a_vec) / norm_vec * a_vec  # d u
    across = translation - along
    # the point of the screw axis nearest the origin, and the middle of the first pair's normal
    foot = (across + a0 / norm_vec * _cross(a_vec, across)) / 2
    centre = foot + along / 4  # the second axis meets the screw axis at foot - along / 4
    k = next(i for i, size in enumerate(sizes[1:])
             if size <= min(sizes[1:]) + DEGENERATE_TOL * max(sizes[1:]))
    direction = _cross(a_vec, np.eye(3, dtype=int)[k].astype(q.dtype))
    root_a, root_dir = sqrt(norm_a), sqrt(direction.dot(direction))
    if root_a is None or root_dir is None:
        return None
    direction = direction / root_dir
    zero = q[:1] * 0
    # the rotation quaternion of a unit axis (g, c x g) is -(g, -(c x g)) (factorization.py)
    h1 = np.concatenate([zero, -direction, zero, _cross(centre, direction)])
    h2 = (TWO_POSE_SPEED_RATIO / root_a) * dual_quaternion_multiply(h1, q)
    identity = _identity(q.dtype)
    return np.stack([identity, -(h1 + h2), dual_quaternion_multiply(h1, h2)], axis=1)


def _cross(x, y):
    """Cross product of 3-vectors (exact for Fractions)."""
    return np.array([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                     x[0] * y[1] - x[1] * y[0]], dtype=x.dtype)


def _points_motion(points, parameters):
    """Motion of degree n (5 points: 2, 7 points: 3) whose origin passes through the points."""
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InterpolationError("points must be numbers") from None
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] not in (5, 7):
        raise InterpolationError(f"need 5 or 7 points of 3 coordinates, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise InterpolationError("points have NaN or infinite entries")
    n = (pts.shape[0] - 1) // 2
    for i in range(len(pts)):
        for j in range(i):
            if np.allclose(pts[i], pts[j], atol=1e-12 * max(1.0, np.abs(pts).max())):
                raise InterpolationError(f"points {j} and {i} are the same point")
    if parameters is None:
        parameters = list(range(2 * n))
    ts = [float(t) for t in parameters]
    if len(ts) != 2 * n or len(set(ts)) != len(ts) or not all(np.isfinite(ts)):
        raise InterpolationError(f"need {2 * n} distinct finite parameters for points 1..{2 * n}")
    origin = pts[0]
    rel = pts[1:] - origin
    # unknowns: a_{n-1}..a_0 (4n) and b_{n-1}..b_0 (4n); a monic of degree n, b of degree n-1.
    # condition at t_i: b(t_i) = -1/2 x_i a(t_i) (quaternion product, x_i pure).
    rows, rhs = [], []
    for t, x in zip(ts, rel):
        xq = np.concatenate([[0.0], x])
        left = np.array([quaternion_multiply(xq, e) for e in np.eye(4)]).T  # L(x) e
        powers_a = [t ** k for k in range(n - 1, -1, -1)]
        powers_b = [t ** k for k in range(n - 1, -1, -1)]
        block_a = np.hstack([0.5 * p * left for p in powers_a])
        block_b = np.hstack([p * np.eye(4) for p in powers_b])
        rows.append(np.hstack([block_a, block_b]))
        rhs.append(-0.5 * t ** n * left[:, 0])
    sol = _solve(np.vstack(rows), np.concatenate(rhs))
    a = sol[:4 * n].reshape(n, 4).T
    b = sol[4 * n:].reshape(n, 4).T
    coeffs = np.zeros((8, n + 1))
    coeffs[0, 0] = 1.0
    coeffs[:4, 1:] = a
    coeffs[4:, 1:] = b
    translation = DualQuaternion.from_rotation_translation(None, origin).array()
    curve = RationalCurve.from_coeffs(_back_to_original_frame(coeffs, translation))
    _verify_points(curve, pts, ts)
    return curve


def _verify_points(curve, pts, ts):
    if not curve.is_on_study_quadric(rtol=1e-9):
        raise InterpolationError("verification failed: the computed curve is off the Study "
                                 "quadric")
    scale = max(1.0, float(np.abs(pts).max()))
    origin = np.zeros(3)
    values = [curve.evaluate(np.inf)] + [curve.evaluate(t) for t in ts]
    for i, (value, p) in enumerate(zip(values, pts)):
        if np.linalg.norm(np.asarray(value.primal, float)) == 0:
            raise InterpolationError(f"verification failed: C has no rigid pose at point {i}")
        err = float(np.abs(value.act_on_point(origin) - p).max())
        if err > POSE_RTOL * scale:
            raise InterpolationError(f"verification failed: point {i} is missed by {err:.3g}")


def _is_default_parameters(parameters):
    """True if `parameters` is the default (-1, 1) of MotionInterpolation.interpolate."""
    return (isinstance(parameters, (tuple, list)) and len(parameters) == 2
            and all(type(x) in (int, float) and x == y for x, y in zip(parameters, (-1, 1))))


class MotionInterpolation:
    """Interpolation of poses and points by rational motions (callable on the class)."""

    @staticmethod
    def interpolate(poses, all_solutions=False, family=0, lam=0, parameters=(-1, 1),
                    third_pose=None):
        """Motion polynomial through 2 or 3 poses (quadratic) or 4 poses (cubic).

        Poses: DualQuaternion, Study 8-vectors or 4x4 homogeneous matrices; pose 0 is reached
        at t = inf (if it is the identity the result is monic).

        2 poses: the Bennett motion of the two-pose rule (module docstring): deterministic, its
        longest link the least possible (half the translation of p0^-1 p1 along its screw
        axis), pose 1 at t = 0 (parameters other than the default are refused).
        `third_pose=p2` instead gives the 3-pose quadratic through p0, p1, p2 (p2 is "pose 2"
        in messages), p1 and p2 at t = parameters.
        3 poses: the unique quadratic, with poses 1 and 2 at t = parameters (default -1, 1).
        4 poses: the cubics form one or two real one-parameter families (CubicFamily): one
        per ruling of the quadric the poses span on the Study quadric.  `family` picks one in
        default-first order: families that reach the poses in the given order (t_1 < t_2 <
        t_3 or t_1 > t_2 > t_3, pose 0 at t = inf) first, then the smaller parameter spread.
        `lam` picks the member: the one through p_r (lam - k), the point of the line of the
        family's ruling through its reference pose p_r (pose 0 unless pose 0 differs from
        another pose by a half-turn; see CubicFamily) at parameter lam on that line; default
        lam = 0.  `all_solutions=True` returns the list of CubicFamily objects instead (for
        2 or 3 poses: a list of the one curve).
        Each pose is scaled to largest |entry| 1 first; the leading coefficient is then pose 0.

        Raises InterpolationError (a ValueError) with the reason when no such motion exists
        or the input is bad.
        """
        if isinstance(poses, (str, bytes)):
            raise InterpolationError("poses must be a sequence of poses, not text")
        try:
            count = len(poses)
        except TypeError:
            raise InterpolationError("poses must be a sequence") from None
        if third_pose is not None and count != 2:
            raise InterpolationError(f"third_pose= goes with 2 poses, got {count}")
        if count == 2 and third_pose is None:
            if not _is_default_parameters(parameters):
                raise InterpolationError("parameters= needs 3 poses or third_pose=: the "
                                         "two-pose rule reaches pose 1 at t = 0")
            curve = _two_pose_bennett(poses)
            return [curve] if all_solutions else curve
        if count == 3 or third_pose is not None:
            try:
                params = [_real(t, "a parameter") for t in parameters]
            except TypeError:
                raise InterpolationError("parameters must be two numbers") from None
            if len(params) != 2 or params[0] == params[1]:
                raise InterpolationError("need two distinct parameters for poses 1 and 2")
            if third_pose is not None:
                poses = list(poses) + [third_pose]
            curve = _quadratic(poses, params)
            return [curve] if all_solutions else curve
        if count == 4:
            if isinstance(family, (bool, np.bool_)):
                raise InterpolationError("family must be an index (0 or 1), not a bool")
            try:
                family = operator.index(family)
            except TypeError:
                raise InterpolationError(f"family must be an index (0 or 1), got "
                                         f"{str(family)[:20]}") from None
            families = _cubic_families(poses)
            if all_solutions:
                return families
            if not 0 <= family < len(families):
                raise InterpolationError(f"family {family} does not exist; there are "
                                         f"{len(families)} real families")
            return families[family].curve(lam)
        raise InterpolationError(f"need 3 or 4 poses, or 2 (a Bennett motion through both), "
                                 f"got {count}")

    @staticmethod
    def interpolate_points(points, parameters=None):
        """Motion whose origin trajectory passes through 5 points (quadratic) or 7 (cubic).

        Point 0 is reached at t = inf; points 1..2n at `parameters` (default 0, 1, ..., 2n-1:
        the points in the given order).  Every choice of distinct parameters gives a motion
        (the family of solutions); the result is verified.
        """
        return _points_motion(points, parameters)
