# SPDX-License-Identifier: GPL-3.0-or-later
"""Dual quaternions in Study parameters.

Conventions (see DESIGN.md):

* p = (p0..p7) = a + eps*b, primal a = (p0, p1, p2, p3) with p0 the real part,
  dual b = (p4..p7).  Study quadric: p0*p4 + p1*p5 + p2*p6 + p3*p7 = 0.
* A point x embeds as (1, 0, 0, 0, 0, x, y, z); a pose p maps it by
  x -> p_eps x p* / (p p*), p_eps = a - eps*b, * = quaternion conjugate on both parts.
  A pure translation by v is therefore (1, 0, 0, 0, 0, -v/2).
* A line with Pluecker coordinates (g, gbar), gbar = q x g, embeds as (0, g, 0, gbar)
  and maps by l -> p_eps l p_eps* / (p p*).

A DualQuaternion holds an array of shape (..., 8): one pose, or a batch of poses (for
example one per curve parameter) that every operation treats elementwise.  The array may be
float or an object array of exact numbers (int, fractions.Fraction); the arithmetic uses
only +, - and * (and / for the inverse), so exact input stays exact.

Near-valid input (poses typed with a few digits, matrices from other programs) is refused
unless it is corrected explicitly: DualQuaternion.project_to_study_quadric() and
DualQuaternion.from_matrix(m, orthonormalize=True) return the corrected pose together with
the size of the correction, and refuse corrections above MAX_CORRECTION (a limit the caller
may raise or lift), since those are no rounding errors.
"""

from fractions import Fraction
from numbers import Number
from typing import NamedTuple

import numpy as np

from .limits import float_array

__all__ = ["DualQuaternion", "quaternion_multiply", "dual_quaternion_multiply", "to_exact", "contains_exact",
           "rotation_matrix_to_quaternion", "nearest_rotation", "as_study_array",
           "StudyCorrection", "MAX_CORRECTION"]

#: Default limit of the corrections of near-valid input: the relative correction of
#: DualQuaternion.project_to_study_quadric and the Frobenius-norm correction of
#: DualQuaternion.from_matrix(orthonormalize=True).  Rounding the Study parameters to 6 or
#: more significant digits, or a rotation matrix to 6 or more decimals, stays below it (see
#: DualQuaternion.study_residual and nearest_rotation); a larger correction is no rounding.
MAX_CORRECTION = 1e-5


class StudyCorrection(NamedTuple):
    """Size of the correction made by DualQuaternion.project_to_study_quadric.

    absolute: Euclidean norm of the change of the eight Study parameters, with the primal part
    scaled to unit norm (units of the dual part, i.e. half the length unit);
    relative: the change divided by the norm of the Study parameters, |dp| / |p| (scale free,
    equal to DualQuaternion.study_residual() of the input).  Floats, or arrays of the batch
    shape.
    """
    absolute: float
    relative: float


def quaternion_multiply(p, q):
    """Hamilton product of quaternion arrays of shape (..., 4), scalar first."""
    p0, p1, p2, p3 = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    q0, q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    ], axis=-1)


def dual_quaternion_multiply(p, q):
    """Product of Study-parameter arrays of shape (..., 8)."""
    a, b = p[..., :4], p[..., 4:]
    c, d = q[..., :4], q[..., 4:]
    return np.concatenate([quaternion_multiply(a, c),
                           quaternion_multiply(a, d) + quaternion_multiply(b, c)], axis=-1)


_CONJUGATE_SIGNS = np.array([1, -1, -1, -1, 1, -1, -1, -1])
_EPS_CONJUGATE_SIGNS = np.array([1, 1, 1, 1, -1, -1, -1, -1])


def _is_exact_number(x):
    return isinstance(x, (int, Fraction, np.integer)) and not isinstance(x, bool)


def as_study_array(values):
    """Study parameters as a numpy array of shape (..., 8).

    Exact numbers (int, Fraction, sympy Rational) give an object array of Fractions, anything
    else a float array.  Raises ValueError for a wrong shape or non-finite entries.
    """
    if isinstance(values, DualQuaternion):
        return values.array()
    exact = contains_exact(values)
    arr = np.asarray(values, dtype=object if exact else None)
    if exact:
        arr = np.vectorize(to_exact, otypes=[object])(arr) if arr.size else arr
    else:
        if np.iscomplexobj(arr) or (arr.dtype == object and any(isinstance(x, complex)
                                                                 for x in arr.ravel())):
            raise ValueError("Study parameters must be real numbers (got a complex number)")
        try:
            arr = arr.astype(float)
        except OverflowError:
            raise ValueError("Study parameters are too large for floats") from None
        except (TypeError, ValueError) as exc:
            raise ValueError(f"Study parameters must be numbers: {exc}") from None
        if not np.all(np.isfinite(arr)):
            raise ValueError("Study parameters must be finite (got NaN or infinity)")
    if arr.ndim == 0 or arr.shape[-1] != 8:
        raise ValueError(f"Study parameters need 8 entries per pose, got shape {arr.shape}")
    return arr


def contains_exact(values):
    """True if `values` (nested sequences or an array) holds only exact rational numbers."""
    if isinstance(values, np.ndarray):
        if values.dtype == object:
            return all(_is_exact_like(v) for v in values.ravel())
        return np.issubdtype(values.dtype, np.integer)
    if isinstance(values, (list, tuple)):
        return len(values) > 0 and all(contains_exact(v) for v in values)
    return _is_exact_like(values)


def _is_exact_like(x):
    if _is_exact_number(x):
        return True
    return getattr(x, "is_Rational", False) is True


def to_exact(x):
    """An exact number (int, Fraction, sympy Rational) as a Fraction."""
    if isinstance(x, Fraction):
        return x
    if _is_exact_number(x):
        return Fraction(int(x))
    if getattr(x, "is_Rational", False) is True:
        return Fraction(int(x.p), int(x.q))
    raise ValueError(f"{x!r} is not an exact rational number")


def _float_array(values, what):
    """limits.float_array of `values`, finite; ValueError (naming `what`) otherwise."""
    arr = float_array(values, what)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite numbers")
    return arr


def rotation_matrix_to_quaternion(rotation):
    """Unit quaternion (scalar first, non-negative scalar part) of a 3x3 rotation matrix."""
    m = _float_array(rotation, "a rotation matrix")
    if m.shape != (3, 3):
        raise ValueError(f"a rotation matrix is 3x3, got shape {m.shape}")
    if np.abs(m).max() > 1 + 1e-6:
        raise ValueError(f"matrix is not a rotation (an entry is {np.abs(m).max():.6g}, "
                         "larger than 1)")
    if not np.allclose(m @ m.T, np.eye(3), atol=1e-9) or np.linalg.det(m) < 0:
        raise ValueError("matrix is not a rotation (orthogonal with determinant +1): "
                         f"max |R R^T - I| = {np.abs(m @ m.T - np.eye(3)).max():.3g}, "
                         f"det R = {np.linalg.det(m):.6g}")
    trace = np.trace(m)
    # Shepperd's method: pivot on the largest of the four squared components.
    candidates = [trace, m[0, 0], m[1, 1], m[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [s / 4, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 - m[0, 0] + m[1, 1] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 - m[0, 0] - m[1, 1] + m[2, 2])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4]
    q = np.array(q)
    return -q if q[0] < 0 else q


def nearest_rotation(matrix):
    """(R, correction): the rotation R nearest to a 3x3 matrix M in the Frobenius norm, and
    correction = |R - M|_F.

    R = U diag(1, 1, det(U V^T)) V^T from the singular value decomposition M = U S V^T (the
    nearest orthogonal matrix U V^T, with the determinant forced to +1).  An M that is exactly
    orthonormal in floats with det M > 0 is returned as it is, with correction 0.0.  Rounding
    each entry of a rotation to k decimals moves it by at most 1.5 x 10^-k in the Frobenius
    norm, and the correction is at most that far.  R is unique unless M is far from every
    rotation (for example a reflection).
    """
    m = _float_array(matrix, "a rotation matrix")
    if m.shape != (3, 3):
        raise ValueError(f"a rotation matrix is 3x3, got shape {m.shape}")
    if np.array_equal(m @ m.T, np.eye(3)) and np.linalg.det(m) > 0:
        return m.copy(), 0.0
    u, _, vt = np.linalg.svd(m)
    rotation = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    return rotation, float(np.linalg.norm(rotation - m))


class DualQuaternion:
    """A dual quaternion a + eps*b given by its eight Study parameters (or a batch of them)."""

    __slots__ = ("_p",)

    def __init__(self, study8=None):
        if study8 is None:
            self._p = np.array([1.0, 0, 0, 0, 0, 0, 0, 0])
        else:
            self._p = as_study_array(study8)

    # --- construction -----------------------------------------------------------------
    @classmethod
    def _wrap(cls, arr):
        if arr.dtype == object and not all(_is_exact_number(x) for x in arr.flat):
            arr = arr.astype(float)  # exact combined with float: the result is float
        dq = cls.__new__(cls)
        dq._p = arr
        return dq

    @classmethod
    def from_point(cls, point):
        """Embedding (1, 0, 0, 0, 0, x, y, z) of a point (or an array of shape (..., 3))."""
        x = np.asarray(point, dtype=float)
        one = np.ones(x.shape[:-1] + (1,))
        zeros = np.zeros(x.shape[:-1] + (3,))
        return cls._wrap(np.concatenate([one, zeros, np.zeros_like(one), x], axis=-1))

    @classmethod
    def from_line(cls, line):
        """Embedding (0, g, 0, gbar) of Pluecker coordinates (g, gbar) of shape (..., 6)."""
        g = np.asarray(line, dtype=float)
        zero = np.zeros(g.shape[:-1] + (1,))
        return cls._wrap(np.concatenate([zero, g[..., :3], zero, g[..., 3:]], axis=-1))

    @classmethod
    def from_rotation_translation(cls, rotation=None, translation=(0.0, 0.0, 0.0)):
        """The pose x -> R x + v.

        `rotation` is a 3x3 rotation matrix or a (not necessarily unit) quaternion (w, x, y, z);
        None means no rotation.  `translation` is v.  The result has a unit primal part.
        """
        if rotation is None:
            r = np.array([1.0, 0.0, 0.0, 0.0])
        else:
            r = _float_array(rotation, "rotation")
            if r.shape == (3, 3):
                r = rotation_matrix_to_quaternion(r)
            elif r.shape == (4,):
                n = np.linalg.norm(r)
                if not np.isfinite(n) or n == 0.0:
                    raise ValueError("rotation quaternion must be finite and non-zero")
                r = r / n
            else:
                raise ValueError("rotation must be a 3x3 matrix or a quaternion of 4 numbers")
        v = _float_array(translation, "translation")
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError("translation must be 3 finite numbers")
        b = -0.5 * quaternion_multiply(np.concatenate([[0.0], v]), r)
        return cls._wrap(np.concatenate([r, b]))

    @classmethod
    def from_matrix(cls, matrix, orthonormalize=False, max_correction=MAX_CORRECTION):
        """The pose of a 4x4 homogeneous matrix [[R, v], [0, 0, 0, 1]].

        By default R must be a rotation (orthonormal to 1e-9, determinant +1), or ValueError.
        With orthonormalize=True, R is replaced by nearest_rotation(R) and the result is the
        tuple (pose, correction), correction = |R_nearest - R| in the Frobenius norm (0.0 for
        an R that is exactly orthonormal in floats, which is kept as it is); ValueError naming
        it when it exceeds max_correction (default MAX_CORRECTION; None: no limit).
        """
        m = _float_array(matrix, "a homogeneous matrix")
        if m.shape != (4, 4):
            raise ValueError(f"a homogeneous matrix is 4x4, got shape {m.shape}")
        if not np.allclose(m[3], [0, 0, 0, 1], atol=1e-12):
            raise ValueError("last row of a homogeneous matrix must be (0, 0, 0, 1)")
        if not orthonormalize:
            try:
                return cls.from_rotation_translation(m[:3, :3], m[:3, 3])
            except ValueError as exc:
                raise ValueError(f"{exc}; DualQuaternion.from_matrix(m, orthonormalize=True) "
                                 "replaces it by the nearest rotation and reports the "
                                 "correction") from None
        rotation, correction = nearest_rotation(m[:3, :3])
        if max_correction is not None and not correction <= max_correction:
            raise ValueError(f"the rotation part is {correction:.3g} (Frobenius norm) from the "
                             f"nearest rotation, more than max_correction = "
                             f"{max_correction:g}: more than rounding; check the matrix, or "
                             "pass a larger max_correction (None: no limit)")
        return cls.from_rotation_translation(rotation, m[:3, 3]), correction

    # --- data ----------------------------------------------------------------------------
    def array(self):
        """The Study parameters as a numpy array of shape (..., 8) (a copy)."""
        return self._p.copy()

    @property
    def primal(self):
        return self._p[..., :4]

    @property
    def dual(self):
        return self._p[..., 4:]

    @property
    def shape(self):
        """Batch shape: () for a single dual quaternion."""
        return self._p.shape[:-1]

    @property
    def is_exact(self):
        return self._p.dtype == object

    def __getitem__(self, index):
        """The batch element(s) at `index` (a DualQuaternion)."""
        if self._p.ndim == 1:
            raise IndexError("a single dual quaternion has no batch index")
        return self._wrap(self._p[index])

    def __len__(self):
        if self._p.ndim == 1:
            raise TypeError("a single dual quaternion has no length")
        return self._p.shape[0]

    def __repr__(self):
        return f"DualQuaternion({self._p.tolist()!r})"

    # --- algebra -------------------------------------------------------------------------
    @staticmethod
    def _operand(other):
        if isinstance(other, DualQuaternion):
            return other._p
        if isinstance(other, Number) or getattr(other, "is_Number", False):
            scalar = np.zeros(8, dtype=object if _is_exact_like(other) else float)
            scalar[0] = to_exact(other) if _is_exact_like(other) else float(other)
            return scalar
        return NotImplemented

    def __add__(self, other):
        o = self._operand(other)
        return NotImplemented if o is NotImplemented else self._wrap(self._p + o)

    __radd__ = __add__

    def __sub__(self, other):
        o = self._operand(other)
        return NotImplemented if o is NotImplemented else self._wrap(self._p - o)

    def __rsub__(self, other):
        o = self._operand(other)
        return NotImplemented if o is NotImplemented else self._wrap(o - self._p)

    def __neg__(self):
        return self._wrap(-self._p)

    def __mul__(self, other):
        if isinstance(other, DualQuaternion):
            return self._wrap(dual_quaternion_multiply(self._p, other._p))
        if isinstance(other, Number) or getattr(other, "is_Number", False):
            factor = to_exact(other) if _is_exact_like(other) else float(other)
            return self._wrap(self._p * factor)
        return NotImplemented

    def __rmul__(self, other):
        # Scalars commute with dual quaternions.
        if isinstance(other, Number) or getattr(other, "is_Number", False):
            return self.__mul__(other)
        return NotImplemented

    def __truediv__(self, other):
        if isinstance(other, DualQuaternion):
            return self * other.inverse()
        if isinstance(other, Number) or getattr(other, "is_Number", False):
            if other == 0:
                raise ZeroDivisionError("division of a dual quaternion by zero")
            if self.is_exact and _is_exact_like(other):
                return self._wrap(self._p * (1 / to_exact(other)))
            return self._wrap(self._p / float(other))
        return NotImplemented

    def __eq__(self, other):
        if not isinstance(other, DualQuaternion):
            return NotImplemented
        return self._p.shape == other._p.shape and bool(np.all(self._p == other._p))

    __hash__ = None

    def isclose(self, other, rtol=1e-9, atol=1e-12):
        """True if both hold the same Study parameters up to tolerance (not up to scale)."""
        return bool(np.allclose(np.asarray(self._p, float), np.asarray(other._p, float),
                                rtol=rtol, atol=atol))

    def conjugate(self):
        """Quaternion conjugate on both parts: (a + eps b)* = a* + eps b*."""
        return self._wrap(self._p * _CONJUGATE_SIGNS)

    def eps_conjugate(self):
        """The eps-conjugate a - eps b."""
        return self._wrap(self._p * _EPS_CONJUGATE_SIGNS)

    def norm(self):
        """p p* as a dual number (n0, n1) = (|a|^2, 2 a.b), returned as a DualQuaternion."""
        a, b = self.primal, self.dual
        n = np.zeros_like(self._p)
        n[..., 0] = (a * a).sum(axis=-1)
        n[..., 4] = 2 * (a * b).sum(axis=-1)
        return self._wrap(n)

    def study_condition(self):
        """The value a.b = p0 p4 + p1 p5 + p2 p6 + p3 p7 (zero on the Study quadric)."""
        return (self.primal * self.dual).sum(axis=-1)

    def _study_scale(self):
        """|a| |p| in floats (hypot: no underflow to a zero scale for tiny but valid parts)."""
        primal = np.hypot.reduce(np.asarray(self.primal, dtype=float), axis=-1)
        return primal * np.hypot(primal, np.hypot.reduce(np.asarray(self.dual, dtype=float),
                                                         axis=-1))

    def is_on_study_quadric(self, rtol=1e-10):
        """True if a.b vanishes (exactly for exact input, relative to |a| |p| otherwise:
        the rounding of a dual part that should be zero is no violation)."""
        value = self.study_condition()
        if self.is_exact:
            return bool(np.all(value == 0))
        return bool(np.all(np.abs(value) <= rtol * np.maximum(self._study_scale(), 1e-300)))

    def study_residual(self):
        """Relative distance from the Study quadric, |a.b| / (|a| |p|) (a float, or an array of
        the batch shape): what is_on_study_quadric compares with rtol, and the relative
        correction of project_to_study_quadric.  0.0 on the quadric (exactly, for exact input)
        and for a zero primal part.  Rounding the Study parameters of a rigid motion to k
        significant digits changes each by a relative 5 x 10^-k at most, hence a.b by at most
        about 10^(1-k) |a| |b|: a residual below 10^(1-k) |b| / |p| < 10^(1-k) (1e-9 for 10
        digits, 1e-5 for 6)."""
        value = np.abs(np.asarray(self.study_condition(), dtype=float))
        residual = np.where(value == 0, 0.0,
                            value / np.maximum(self._study_scale(), 1e-300))
        return float(residual) if residual.ndim == 0 else residual

    def project_to_study_quadric(self, max_correction=MAX_CORRECTION):
        """(projected, correction): the nearest point of the Study quadric with the same
        primal part, and a StudyCorrection.

        projected = a + eps (b - (a.b / a.a) a): the component of the dual part along the
        primal part is removed.  Metric: the Euclidean norm of the eight Study parameters
        with the primal part held fixed.  In the space of dual parts the quadric is the
        hyperplane a.b = 0, and this is the orthogonal projection onto it, so no point of the
        quadric with primal part a is nearer.  It keeps the rotation (a) and the translation
        (the vector part of -2 b a* / |a|^2, since (a.b) a a* is real): the rigid motion of
        rotation_matrix() and translation() is unchanged.  (The nearest point of the quadric
        in all of R^8 is nearer by the factor |a| / |p| only, and moves the primal part, by
        a length-unit dependent rotation.)

        Exact input gives an exact result; input on the quadric (a.b == 0) is returned
        unchanged, with correction 0.  Raises ValueError for a zero primal part, and, naming
        the residual, when the relative correction (study_residual) exceeds max_correction
        (default MAX_CORRECTION = 1e-5, which rounding to 6 significant digits stays below;
        None: no limit).  A batch is projected elementwise.
        """
        a, b = self.primal, self.dual
        zero = np.all(a == 0, axis=-1)
        if np.any(zero):
            where = "" if self._p.ndim == 1 else f" (batch element {_first_index(zero)})"
            raise ValueError(f"a dual quaternion with zero primal part{where} is no rigid "
                             "motion: there is no nearest pose on the Study quadric")
        relative = self.study_residual()
        if max_correction is not None and not np.all(relative <= max_correction):
            worst = np.max(relative)
            where = ("" if self._p.ndim == 1
                     else f" (batch element {_first_index(relative == worst)})")
            raise ValueError(f"the pose{where} is off the Study quadric by the relative "
                             f"residual {worst:.3g} (|p0p4 + p1p5 + p2p6 + p3p7| / "
                             f"(|primal| |p|)), more than max_correction = {max_correction:g}: "
                             "more than rounding; check the pose, or pass a larger "
                             "max_correction (None: no limit)")
        condition = np.asarray(self.study_condition())
        factor = np.asarray(condition / (a * a).sum(axis=-1))
        dual = np.where((condition == 0)[..., None], b, b - factor[..., None] * a)
        projected = self._wrap(np.concatenate([a, dual], axis=-1))
        primal_norm2 = np.asarray((a * a).sum(axis=-1), dtype=float)
        absolute = np.abs(np.asarray(condition, dtype=float)) / primal_norm2
        if absolute.ndim == 0:
            absolute = float(absolute)
        return projected, StudyCorrection(absolute, relative)

    def is_rigid_motion(self, rtol=1e-10):
        """On the Study quadric and with a non-zero primal part."""
        primal_zero = np.all(self.primal == 0, axis=-1)
        return self.is_on_study_quadric(rtol) and not bool(np.any(primal_zero))

    def inverse(self):
        """The multiplicative inverse p* / (p p*); ValueError if the primal part is zero."""
        n = self.norm()._p
        n0, n1 = n[..., 0], n[..., 4]
        if np.any(n0 == 0):
            raise ValueError("a dual quaternion with zero primal part has no inverse")
        if self.is_exact:
            inv0 = np.vectorize(lambda x: 1 / x, otypes=[object])(n0)
        else:
            inv0 = 1.0 / n0
        # (n0 + eps n1)^-1 = 1/n0 - eps n1/n0^2
        inv_norm = np.zeros_like(n)
        inv_norm[..., 0] = inv0
        inv_norm[..., 4] = -n1 * inv0 * inv0
        return self._wrap(dual_quaternion_multiply(self.conjugate()._p, inv_norm))

    def normalized(self):
        """The same pose scaled to a unit primal part (float)."""
        p = np.asarray(self._p, dtype=float)
        n = np.linalg.norm(p[..., :4], axis=-1, keepdims=True)
        if np.any(n == 0):
            raise ValueError("a dual quaternion with zero primal part cannot be normalized")
        return self._wrap(p / n)

    # --- actions -------------------------------------------------------------------------
    def act_on_point(self, point):
        """Image of a point (shape (..., 3)) under the pose: p_eps x p* / (p p*)."""
        p = np.asarray(self._p, dtype=float)
        x = DualQuaternion.from_point(point)._p
        image = dual_quaternion_multiply(dual_quaternion_multiply(p * _EPS_CONJUGATE_SIGNS, x),
                                         p * _CONJUGATE_SIGNS)
        return image[..., 5:] / image[..., :1]

    def act_on_line(self, line):
        """Image of Pluecker coordinates (g, gbar) (shape (..., 6)): p_eps l p_eps* / (p p*)."""
        p = np.asarray(self._p, dtype=float)
        p_eps = p * _EPS_CONJUGATE_SIGNS
        l_dq = DualQuaternion.from_line(line)._p
        image = dual_quaternion_multiply(dual_quaternion_multiply(p_eps, l_dq),
                                         p_eps * _CONJUGATE_SIGNS)
        n0 = (p[..., :4] ** 2).sum(axis=-1)[..., None]
        return np.concatenate([image[..., 1:4], image[..., 5:8]], axis=-1) / n0

    # --- matrices ------------------------------------------------------------------------
    def rotation_matrix(self):
        """3x3 rotation matrix (or (..., 3, 3)) of the primal part."""
        a = np.asarray(self.primal, dtype=float)
        a = a / np.linalg.norm(a, axis=-1, keepdims=True)
        w, x, y, z = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
        return np.stack([
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ], axis=-2)

    def translation(self):
        """Translation vector v = -2 b a* / |a|^2 (vector part)."""
        a = np.asarray(self.primal, dtype=float)
        b = np.asarray(self.dual, dtype=float)
        v = -2.0 * quaternion_multiply(b, a * _CONJUGATE_SIGNS[:4])
        return v[..., 1:] / (a * a).sum(axis=-1, keepdims=True)

    def matrix(self):
        """4x4 homogeneous matrix [[R, v], [0, 0, 0, 1]] (or a batch (..., 4, 4))."""
        if not self.is_rigid_motion(rtol=1e-8):
            residual = float(np.max(self.study_residual()))
            hint = (f" (off by the relative residual {residual:.3g}: project_to_study_quadric() "
                    "removes a small one)" if residual > 0 else "")
            raise ValueError("only a rigid motion (on the Study quadric, primal part non-zero) "
                             f"has a homogeneous matrix{hint}")
        m = np.zeros(self.shape + (4, 4))
        m[..., :3, :3] = self.rotation_matrix()
        m[..., :3, 3] = self.translation()
        m[..., 3, 3] = 1.0
        return m


def _first_index(mask):
    """The index (a tuple for more than one batch axis, else an int) of the first True."""
    index = tuple(int(i) for i in np.argwhere(mask)[0])
    return index[0] if len(index) == 1 else index
