# SPDX-License-Identifier: GPL-3.0-or-later
"""Motion study of a linkage over one cycle of its driving joint: every joint's angle in
closed form, the tool point's pose and speed, the sampled clearance, and the table of them
as a CSV file.

Joint angles (DESIGN.md's loop order and conventions).  Joint j is the factor t - h of
F1..Fn (j < n) or of Gn..G1 (j >= n).  The factor turns by theta_h, t - h0 = omega
cot(theta_h / 2) (omega = |h_vec|), right-handedly about its axis -h_vec / omega, which is
the direction of RationalMechanism.joint_axes.  The angle of joint j is the rotation of link
j relative to link j-1 about that direction: +theta_h for an F joint (link j = link j-1
times F), -theta_h for a G joint (link j-1 = link j times G).  Hence

    cot(angle_j / 2) = s_j (t - h0_j) / omega_j,   s_j = +1 (F joints), -1 (G joints),

linear in t; t = inf (home) gives angle 0.  While the driving angle runs from 0 to 360
degrees (t from +inf down to -inf) every joint turns exactly once, monotonically: the F
joints forwards, the G joints backwards.
"""

import csv
import math
import numbers
import os
from dataclasses import dataclass

import numpy as np

from .atomic_file import read_text_file, write_atomically
from .curve import multiply_polynomials
from .dual_quaternion import DualQuaternion, contains_exact, to_exact
from .limits import MAX_MAGNITUDE, check_parameters, float_array, real_number
from .mechanism import RationalMechanism

__all__ = ["joint_angles", "joint_half_angle_cotangents", "MotionTable", "motion_table",
           "write_motion_csv", "read_motion_csv", "CSV_VERSION", "CSV_FIRST_LINE",
           "MAX_SAMPLES", "MAX_CSV_BYTES"]

#: Version of the CSV file; its first line is CSV_FIRST_LINE.
CSV_VERSION = 1
CSV_FIRST_LINE = f"# rational-linkages motion table v{CSV_VERSION}"
_FIRST_LINE_PREFIX = "# rational-linkages motion table v"
#: Most samples of a table (0.01 degree steps).
MAX_SAMPLES = 36001
#: Largest CSV file read (bytes): a 24R table of MAX_SAMPLES rows is about 30 MB.
MAX_CSV_BYTES = 64 * 1024 * 1024
_FULL_TURN = 2 * math.pi


def _loop_factors(mechanism):
    """(h (N, 8), s (N,)): the factor of every joint in loop order (exact if both
    factorizations are) and the sign s_j of its angle (module docstring)."""
    f, g = (fac.factor_array() for fac in mechanism.factorizations)
    n = len(f)
    return np.concatenate([f, g[::-1]]), np.array([1] * n + [-1] * n)


def _factor_angles(mechanism, t):
    """theta_h in [0, 2 pi) of every joint's factor: (N,) + shape(t) radians (0 at t = inf),
    the arithmetic of RationalMechanism.angle_from_t."""
    h, _ = _loop_factors(mechanism)
    h = np.asarray(h, dtype=float)
    h0 = h[:, 0].reshape((-1,) + (1,) * np.ndim(t))
    omega = np.linalg.norm(h[:, 1:4], axis=1).reshape(h0.shape)
    tt = check_parameters(t)
    finite = np.isfinite(tt)
    theta = np.where(finite, 2 * np.arctan2(omega, np.where(finite, tt, 0.0) - h0), 0.0)
    return np.mod(theta, _FULL_TURN)


def _check_mechanism(mechanism):
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("a motion study needs a kinematics.RationalMechanism, got "
                         f"{type(mechanism).__name__}")


def joint_angles(mechanism, t):
    """Angle of every joint (loop order, about the directions of joint_axes) in radians in
    [0, 2 pi), shape (N,) + shape(t), from the factorization in closed form (module
    docstring); joint 0's is angle_from_t(t); t = +-inf (home) gives 0.  ValueError for NaN."""
    _check_mechanism(mechanism)
    _, s = _loop_factors(mechanism)
    theta = _factor_angles(mechanism, t)
    angles = np.mod(s.reshape((-1,) + (1,) * np.ndim(t)) * theta, _FULL_TURN)
    return np.where(angles >= _FULL_TURN, 0.0, angles)  # -tiny mod 2 pi rounds to 2 pi


def joint_half_angle_cotangents(mechanism, t):
    """cot(angle_j / 2) = s_j (t - h0_j) / omega_j of every joint (module docstring), shape
    (N,) + shape(t).  Exact when the mechanism's factorizations and t are exact (int,
    Fraction, sympy Rational; a number or nested lists): an object array of sympy numbers,
    a sympy Rational where omega_j is rational, else a rational times a square root.
    Otherwise floats, +-inf at t = +-inf."""
    _check_mechanism(mechanism)
    h, s = _loop_factors(mechanism)
    if h.dtype == object and contains_exact(t):
        import sympy
        tt = np.vectorize(to_exact, otypes=[object])(np.asarray(t, dtype=object))
        out = np.empty((len(h),) + tt.shape, dtype=object)
        for j, (hj, sj) in enumerate(zip(h, s)):
            omega = sympy.sqrt(sympy.Rational(sum(x * x for x in hj[1:4])))
            for index, tk in np.ndenumerate(tt):
                d = tk - hj[0]
                out[(j,) + index] = int(sj) * sympy.Rational(d.numerator, d.denominator) / omega
        return out
    h = np.asarray(h, dtype=float)
    shape = (-1,) + (1,) * np.ndim(t)
    omega = np.linalg.norm(h[:, 1:4], axis=1).reshape(shape)
    return s.reshape(shape) * (check_parameters(t) - h[:, 0].reshape(shape)) / omega


# --- the tool point -----------------------------------------------------------------------

def _homogeneous(coeffs, t0, t1):
    """sum_k coeffs[:, k] t0^(m-k) t1^k (m = columns - 1) at arrays t0, t1: (rows,) + shape."""
    m = coeffs.shape[1] - 1
    out = np.zeros((coeffs.shape[0],) + np.shape(t0))
    for k in range(m + 1):
        out += coeffs[:, k].reshape((-1,) + (1,) * np.ndim(t0)) * (t0 ** (m - k) * t1 ** k)
    return out


def _tool_point_rate(mechanism, theta, point):
    """d/d(theta) (per radian of joint 0) of the tool point at driving angles theta (T,),
    (T, 3) in the mechanism's units; point (3,) its home position (mechanism units).

    The image of the point is x(t) = P(t)[5:8] / P(t)[0] with P = C_eps X C* (X the point's
    embedding), a polynomial of degree 2n in t.  With t = t0 / t1, t0 = h0 sin(theta/2) +
    omega cos(theta/2), t1 = sin(theta/2) (joint 0's factor), P is homogeneous of degree 2n
    in (t0, t1), finite at every angle (theta = 0 is t = inf), and the chain rule through
    dt0/dtheta, dt1/dtheta gives the exact derivative."""
    c = DualQuaternion(np.asarray(mechanism.curve().coeffs, dtype=float).T)
    x = DualQuaternion.from_point(point).array().reshape(8, 1)
    image = multiply_polynomials(multiply_polynomials(c.eps_conjugate().array().T, x),
                                 c.conjugate().array().T)
    m = image.shape[1] - 1
    k = np.arange(m + 1)
    h0, omega = mechanism.factorizations[0].rotation_data()
    h0, omega = float(h0[0]), float(omega[0])
    s, co = np.sin(theta / 2), np.cos(theta / 2)
    t0, t1 = h0 * s + omega * co, s
    value = _homogeneous(image, t0, t1)
    rate = (_homogeneous(image[:, :-1] * (m - k[:-1]), t0, t1) * ((h0 * co - omega * s) / 2)
            + _homogeneous(image[:, 1:] * k[1:], t0, t1) * (co / 2))
    return ((rate[5:8] * value[0] - value[5:8] * rate[0]) / value[0] ** 2).T


# --- the table ----------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class MotionTable:
    """One cycle of the driving joint, one row per sample: columns (names), units ("" for
    none) and values (samples, columns) floats.  The columns: driving_angle (deg, 0 to 360),
    t (inf at 0 and 360 degrees), joint0..joint{N-1} (deg, see motion_table), x, y, z (mm,
    the tool point), qw, qx, qy, qz (the tool pose's unit quaternion, scalar first, qw >= 0),
    tool_speed (mm per degree of the driving joint) and, if computed, min_clearance (mm)."""

    columns: tuple
    units: tuple
    values: np.ndarray

    @property
    def num_joints(self):
        return sum(1 for name in self.columns if name.startswith("joint"))

    @property
    def has_clearance(self):
        return "min_clearance" in self.columns

    def column(self, name):
        """The values of one column (a view); ValueError for an unknown name."""
        if name not in self.columns:
            raise ValueError(f"the motion table has no column {name!r} (it has "
                             f"{', '.join(self.columns)})")
        return self.values[:, self.columns.index(name)]

    def joint_angles_deg(self):
        """(samples, N) joint angles in degrees."""
        first = self.columns.index("joint0")
        return self.values[:, first:first + self.num_joints]

    def __eq__(self, other):
        if not isinstance(other, MotionTable):
            return NotImplemented
        return (self.columns == other.columns and self.units == other.units
                and np.array_equal(self.values, other.values))

    __hash__ = None


def _layout(num_joints, clearance):
    """(names, units) of a table's columns."""
    columns = (["driving_angle", "t"] + [f"joint{j}" for j in range(num_joints)]
               + ["x", "y", "z", "qw", "qx", "qy", "qz", "tool_speed"]
               + (["min_clearance"] if clearance else []))
    units = (["deg", ""] + ["deg"] * num_joints + ["mm"] * 3 + [""] * 4 + ["mm/deg"]
             + (["mm"] if clearance else []))
    return tuple(columns), tuple(units)


def _check_samples(samples):
    if (not isinstance(samples, numbers.Integral) or isinstance(samples, bool)
            or not 2 <= samples <= MAX_SAMPLES):
        raise ValueError(f"samples must be an integer from 2 to {MAX_SAMPLES}, got "
                         f"{samples!r:.40}")
    return int(samples)


def motion_table(mechanism, samples=361, scale=1.0, tool_point=(0.0, 0.0, 0.0),
                 clearance=None):
    """The MotionTable of one cycle: `samples` driving angles equally spaced from 0 to 360
    degrees (both ends), t = mechanism.t_from_angle.

    Joint angles (degrees) follow the cycle continuously from 0 at 0 degrees: joint_angles
    modulo 360, the F joints from 0 up to 360, the G joints from 0 down to -360; joint 0
    equals the driving angle.  scale: mm per unit of the kinematics.  tool_point (mm): the
    point of the tool link whose position (x, y, z) and speed are listed, given by its home
    position (t = inf), which is its position in the tool frame; (0, 0, 0): the tool frame's
    origin, scale * translation of mechanism.tool_pose.  The speed is |d position / d
    driving angle|, analytic.  clearance: None, or a function of the driving angles in
    degrees (array (samples,)) giving the minimum clearance in mm (e.g.
    clearance.clearance_by_angle with the mechanism, scale and a capsule model bound).
    ValueError for bad input."""
    _check_mechanism(mechanism)
    samples = _check_samples(samples)
    scale = real_number(scale, "scale (mm per unit)", 0.0, MAX_MAGNITUDE, low_open=True)
    point = float_array(tool_point, "tool_point (mm)")
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise ValueError(f"tool_point must be 3 finite numbers (mm), got {tool_point!r:.60}")
    if clearance is not None and not callable(clearance):
        raise ValueError("clearance must be a function of the driving angles (degrees), got "
                         f"{type(clearance).__name__}")
    driving = np.linspace(0.0, 360.0, samples)
    theta = np.radians(driving)
    t = np.asarray(mechanism.t_from_angle(theta), dtype=float)
    factor = _factor_angles(mechanism, t)
    factor[:, -1] = _FULL_TURN          # the end of the cycle: one full turn
    _, s = _loop_factors(mechanism)
    joints = np.degrees(s[:, None] * factor).T + 0.0    # + 0.0: no -0.0 at home
    pose = mechanism.tool_pose(t)
    position = pose.act_on_point(np.broadcast_to(point / scale, (samples, 3))) * scale
    quaternion = np.asarray(pose.primal, dtype=float)
    quaternion = quaternion / np.linalg.norm(quaternion, axis=1, keepdims=True)
    quaternion = np.where(quaternion[:, :1] < 0, -quaternion, quaternion)
    rate = _tool_point_rate(mechanism, theta, point / scale)
    speed = np.linalg.norm(rate, axis=1) * scale * (math.pi / 180.0)
    parts = [driving[:, None], t[:, None], joints, position, quaternion, speed[:, None]]
    if clearance is not None:
        values = float_array(clearance(driving), "the clearance function's result")
        if values.shape != (samples,) or np.any(np.isnan(values)):
            raise ValueError(f"the clearance function must give {samples} numbers (mm), one "
                             f"per driving angle, got shape {values.shape}"
                             + (" with NaN" if values.shape == (samples,) else ""))
        parts.append(values[:, None])
    columns, units = _layout(mechanism.num_joints, clearance is not None)
    return MotionTable(columns, units, np.concatenate(parts, axis=1))


# --- CSV ----------------------------------------------------------------------------------

def _header_cell(name, unit):
    return f"{name} [{unit}]" if unit else name


def write_motion_csv(table, path):
    """Write a MotionTable as CSV, atomically (kinematics.atomic_file): CSV_FIRST_LINE, a
    header row "name [unit]", then one row per sample, numbers as repr floats ("inf" for an
    infinite t), so read_motion_csv gives the same table bit for bit.  Returns the path;
    OSError naming it when it cannot be written."""
    if not isinstance(table, MotionTable):
        raise ValueError(f"write_motion_csv needs a MotionTable, got {type(table).__name__}")
    header = [_header_cell(n, u) for n, u in zip(table.columns, table.units)]

    def write(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            fh.write(CSV_FIRST_LINE + "\n")
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(header)
            writer.writerows([repr(float(x)) for x in row] for row in table.values)
    return write_atomically(path, write)


def read_motion_csv(path):
    """The MotionTable of a file written by write_motion_csv.  ValueError naming the path
    and the line for anything else: another version, a header that is not a motion
    table's, a row with another number of cells, a cell that is not a number (NaN
    included; infinite only in t and min_clearance), no rows, more than MAX_SAMPLES rows,
    more than MAX_CSV_BYTES."""
    path = os.fspath(path)
    lines = read_text_file(path, MAX_CSV_BYTES, "motion table").splitlines()
    first = lines[0] if lines else ""
    if first != CSV_FIRST_LINE:
        if first.startswith(_FIRST_LINE_PREFIX):
            raise ValueError(f"{path}, line 1: motion table version "
                             f"{first[len(_FIRST_LINE_PREFIX):]!r:.20} is not supported "
                             f"(this program reads version {CSV_VERSION})")
        raise ValueError(f"{path}, line 1: not a motion table (it must start with "
                         f"{CSV_FIRST_LINE!r})")
    rows = csv.reader(lines[1:])
    try:
        header = next(rows, [])
        joints = sum(1 for cell in header if cell.startswith("joint"))
        clearance = bool(header) and header[-1] == _header_cell("min_clearance", "mm")
        columns, units = _layout(joints, clearance)
        expected = [_header_cell(n, u) for n, u in zip(columns, units)]
        if header != expected or joints < 4 or joints % 2:
            raise ValueError(f"{path}, line 2: not a motion table's header (expected "
                             f"driving_angle [deg], t, joint0 [deg], ..., got "
                             f"{','.join(header)!r:.80})")
        finite_only = [name not in ("t", "min_clearance") for name in columns]
        values = []
        for row in rows:
            number = rows.line_num + 1
            if len(values) == MAX_SAMPLES:
                raise ValueError(f"{path}, line {number}: more than {MAX_SAMPLES} rows")
            if len(row) != len(expected):
                raise ValueError(f"{path}, line {number}: {len(row)} cells, the header has "
                                 f"{len(expected)}")
            values.append([_number(cell, path, number, label, finite)
                           for cell, label, finite in zip(row, expected, finite_only)])
    except csv.Error as exc:
        raise ValueError(f"{path}, line {rows.line_num + 1}: not valid CSV ({exc})") from None
    if not values:
        raise ValueError(f"{path}: a motion table without rows")
    return MotionTable(columns, units, np.array(values, dtype=float))


def _number(cell, path, line, label, finite):
    """A cell's float; ValueError naming the path, line and column otherwise."""
    try:
        value = float(cell)
    except ValueError:
        value = None
    if value is None or math.isnan(value) or (finite and math.isinf(value)):
        raise ValueError(f"{path}, line {line}, column {label!r}: {cell!r:.40} is not a "
                         + ("finite number" if finite else "number"))
    return value
