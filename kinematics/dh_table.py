# SPDX-License-Identifier: GPL-3.0-or-later
"""Linkages from Denavit-Hartenberg tables: the inverse of RationalMechanism.get_design.

The table has one row (d_i, a_i, alpha_i) per joint in loop order, exactly as
physical.Design.dh: a_i >= 0 the distance of axes i and i+1 (mod N) along their common normal
x_i, alpha_i (radians) the right-handed angle about x_i from axis i to axis i+1, d_i the
offset along axis i from the foot of normal i-1 to the foot of normal i (d_0 included).
Lengths are in the table's units; with `scale` (mm per unit) they are divided by it, so a
Design sheet in mm with its scale gives back the mechanism in its own units.

Joint angles are the DH angles theta_i: the right-handed angle about axis i from x_{i-1} to
x_i.  The loop closes iff, with Rz(theta, d) a turn theta about z and a shift d along it and
Rx(alpha, a) the same about and along x,

    Rz(theta_0, 0) Rx(alpha_0, a_0) Rz(theta_1, d_1) ... Rx(alpha_{N-1}, a_{N-1}) Rz(0, d_0) = I.

The mechanism's (base) frame: z along axis 0, x along the base link's normal x_{N-1}, origin
at the foot of link 0's normal on axis 0.  Its home configuration (t = inf) is the
configuration with the given angles, or else the one with theta_0 = HOME_DRIVING_ANGLE
(theta_0 = 0 would fold a Bennett linkage flat), so that the driving angle of the mechanism
is theta_0 - HOME_DRIVING_ANGLE.

Mobility.  A 4R must satisfy the Bennett conditions (check_bennett: a 4R whose motion is a
quadratic motion polynomial is a Bennett linkage); a 6R is accepted iff a cubic motion
polynomial C = F1 F2 F3 = G1 G2 G3 has its joint axes (loop order F1, F2, F3, G3, G2, G1).
Both are found the same way: close the loop at the home configuration (damped Gauss-Newton
from deterministic starts), write every joint as a factor t - h_j, h_j = (h0_j, -omega_j
g_j, 0, omega_j m_j) on its home axis (g_j, m_j), and use that factors with the same norm
polynomial share (h0, omega): joint j >= n with one of joints 0..n-1 (joint j - n in the
project's own linkages; a 6R is also tried with the two other pairings that give a proper
loop), each of joints n..N-1 with its axis as given and reversed.  The t^(n-1)
coefficients of F1...Fn = G1...Gn are then linear in the omegas, the t^(n-2) ones linear in
the h0s (with omega_0 = 1, h0_0 = 0: joint 0 turns by theta with t = cot(theta / 2)), and
the remaining ones are checks.  6R linkages whose motion is no cubic motion polynomial
(Bricard's, for example) are refused.

Tolerances are relative (rtol, default DH_RTOL): lengths to the table's largest length,
angles in radians, closure and coefficients in units of that length.  A table that is
mobile within rtol (rounded figures) is projected onto an exactly closing loop: C = F1...Fn
from the table's first n joints and G1...Gn its factorization nearest the other joints.

Axis orientation: a joint turns right-handedly about its axis as in MotionFactorization.  A
table whose axes are oriented otherwise (a fitted omega negative, or a joint fitted with its
axis reversed) gives the same linkage with those axes reversed, and its own table then has
alpha shifted by 180 degrees next to, and d negated at, each reversed joint.  Tables from
get_design are oriented the mechanism's way and give back the same table.
"""

import itertools
import math

import numpy as np

from . import physical
from .curve import multiply_polynomials
from .factorization import FactorizationProvider, MotionFactorization
from .limits import MAX_MAGNITUDE, float_array, real_number
from .mechanism import CLOSURE_RTOL, RationalMechanism

__all__ = ["mechanism_from_dh", "check_bennett", "dh_angles", "closure_residual",
           "DH_RTOL", "HOME_DRIVING_ANGLE"]

#: Default relative tolerance of the mobility checks (tables typed with 7 or more digits).
DH_RTOL = 1e-6
#: theta_0 (radians) of the home configuration when no angles are given.
HOME_DRIVING_ANGLE = math.pi / 2
#: Deterministic random starts of the loop closure per stage.
_CLOSURE_STARTS = 16
_CLOSURE_ITERATIONS = 200
#: The closure search gives up on a start when _STALL_ITERATIONS steps have cut the squared
#: residual by less than the fraction _STALLED.
_STALL_ITERATIONS = 10
_STALLED = 1e-3
_START_SEED = 20240615
#: Relative closure of the fitted factorizations below which no projection is needed.
_DIRECT_CLOSURE = 1e-11


def mechanism_from_dh(dh, angles=None, scale=1.0, rtol=DH_RTOL):
    """The RationalMechanism of a 4R (Bennett) or 6R DH table (module docstring).

    dh: N x 3 rows (d_i, a_i, alpha_i), alpha in radians (or N x 4 with the home angles
    theta_i as a fourth column).  angles: the DH angles theta_i (radians) of the home
    configuration, which must close the loop; None: theta_0 = HOME_DRIVING_ANGLE.  scale:
    mm per unit of a table in mm (a Design sheet's scale): the mechanism's lengths are the
    table's divided by it.  The connection points are the default ones.  ValueError for a malformed table, naming the violated Bennett
    condition of a 4R, and "no closing motion" when no motion polynomial has the table's
    axes (naming the coefficient that cannot agree).
    """
    table, angles = _check_table(dh, angles)
    scale = real_number(scale, "scale (mm per unit)", 0, MAX_MAGNITUDE, low_open=True)
    rtol = real_number(rtol, "rtol", 0, 0.1, low_open=True)
    n_joints = len(table)
    if n_joints == 4:
        check_bennett(table, rtol)
        if angles is None and np.all(np.abs(np.sin(table[:, 2])) <= rtol):
            raise ValueError("all four axes are parallel (a planar 4R): the table alone does "
                             "not fix the linkage (parallelogram or anti-parallelogram); give "
                             "the home angles")
    size = float(np.abs(table[:, :2]).max())
    length = size / scale if size > 0 else 1.0
    unit_table = table.copy()
    unit_table[:, :2] /= size if size > 0 else 1.0
    failures = {}
    for theta, stage in _closed_configurations(unit_table, angles, rtol):
        axes = _home_axes(unit_table, theta)
        for pairing in _pairings(n_joints // 2):
            factors, failure = _fit_factors(axes, pairing, rtol)
            if failure is None:
                return _mechanism(factors, length, rtol)
            failures[stage] = min(failure, failures.get(stage, failure))
    raise ValueError(_no_motion_message(n_joints, failures, rtol))


def check_bennett(dh, rtol=DH_RTOL):
    """ValueError naming the first Bennett condition a 4 x 3 DH table (d, a, alpha) violates:
    a_0 = a_2, a_1 = a_3; alpha_0 = alpha_2 and alpha_1 = alpha_3 (or both pairs 180 degrees
    apart: the same linkage with axes reversed); |a_0 / sin alpha_0| = |a_1 / sin alpha_1|;
    d_i = 0.  Lengths relative to the largest one, angles in radians (absolute)."""
    table, _ = _check_table(dh, None, joints=(4,))
    size = float(np.abs(table[:, :2]).max())
    d, a, alpha = table[:, 0], table[:, 1], table[:, 2]
    for i in (0, 1):
        if abs(a[i] - a[i + 2]) > rtol * size:
            raise ValueError(f"a_{i} = {a[i]:.9g} but a_{i + 2} = {a[i + 2]:.9g}: a Bennett "
                             "linkage needs equal opposite normals (a_0 = a_2, a_1 = a_3)")
    gaps = [_wrap(alpha[i] - alpha[i + 2]) for i in (0, 1)]
    reversed_pair = [abs(abs(g) - math.pi) <= rtol for g in gaps]
    for i in (0, 1):
        if abs(gaps[i]) > rtol and not reversed_pair[i]:
            raise ValueError(f"alpha_{i} = {math.degrees(alpha[i]):.7g} deg but alpha_{i + 2} "
                             f"= {math.degrees(alpha[i + 2]):.7g} deg: a Bennett linkage needs "
                             "equal opposite twists (alpha_0 = alpha_2, alpha_1 = alpha_3)")
    if reversed_pair[0] != reversed_pair[1]:
        i = 0 if reversed_pair[0] else 1
        raise ValueError(f"alpha_{i} and alpha_{i + 2} are 180 deg apart but alpha_{1 - i} and "
                         f"alpha_{3 - i} are equal: a Bennett linkage needs both pairs of "
                         "opposite twists equal (or both 180 deg apart, axes reversed)")
    sines = np.abs(np.sin(alpha))
    if abs(a[0] * sines[1] - a[1] * sines[0]) > rtol * size:
        raise ValueError(f"a_0 / sin(alpha_0) = {_ratio(a[0], alpha[0])} but a_1 / "
                         f"sin(alpha_1) = {_ratio(a[1], alpha[1])}: a Bennett linkage needs "
                         "|a_0 / sin(alpha_0)| = |a_1 / sin(alpha_1)|")
    for i in range(4):
        if abs(d[i]) > rtol * size:
            raise ValueError(f"d_{i} = {d[i]:.9g}: a Bennett linkage needs every offset d_i "
                             "= 0 (its common normals meet each axis in one point)")


def dh_angles(mechanism, t=None):
    """The DH angles theta_i (radians, in (-pi, pi]) of a mechanism's configuration t (None:
    home): mechanism_from_dh(m.get_design(1).dh, dh_angles(m)) is m up to a rigid motion,
    with the same home and driving angle."""
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("dh_angles needs a kinematics.RationalMechanism, got "
                         f"{type(mechanism).__name__}")
    axes = mechanism.joint_axes(t)
    if axes.ndim != 2:
        raise ValueError("dh_angles needs one configuration t, not an array")
    _, xs = physical.dh_frames(axes)
    g = axes[:, :3]
    prev = np.roll(xs, 1, axis=0)
    return np.arctan2(np.einsum("ij,ij->i", np.cross(prev, xs), g),
                      np.einsum("ij,ij->i", prev, xs))


def closure_residual(dh, angles):
    """How far the loop of a DH table (N x 3) with DH angles theta_i is from closing: the
    largest entry of the closing transform minus I, its translation in units of the table's
    largest length (0: closed)."""
    table, theta = _check_table(dh, angles, joints=None)
    if theta is None:
        raise ValueError("closure_residual needs the joint angles")
    size = float(np.abs(table[:, :2]).max())
    table[:, :2] /= size if size > 0 else 1.0
    residual, _ = _closure(table, theta, ())
    return float(np.abs(residual).max())


# --- input --------------------------------------------------------------------------------

def _check_table(dh, angles, joints=(4, 6)):
    """(table (N, 3) floats with alpha wrapped to (-pi, pi], theta (N,) or None);
    ValueError naming what is malformed."""
    table = float_array(dh, "the DH table")
    if table.ndim != 2 or table.shape[1] not in (3, 4):
        raise ValueError("a DH table needs one row (d_i, a_i, alpha_i) per joint: an N x 3 "
                         f"array (N x 4 with the home angles), got shape {table.shape}")
    if table.shape[1] == 4:
        if angles is not None:
            raise ValueError("the home angles are given twice (a fourth column and angles=)")
        table, angles = table[:, :3], table[:, 3]
    n_joints = len(table)
    if joints is not None and n_joints not in joints:
        raise ValueError(f"a DH table of a {' or '.join(f'{j}R' for j in joints)} linkage needs "
                         f"{' or '.join(str(j) for j in joints)} rows, got {n_joints}")
    if n_joints < 3:
        raise ValueError(f"a closed loop needs at least 3 joints, got {n_joints}")
    bad = np.argwhere(~np.isfinite(table))
    if bad.size:
        i, k = bad[0]
        raise ValueError(f"{('d', 'a', 'alpha')[k]}_{i} is not a finite number")
    table = table.copy()
    for i, (d, a, alpha) in enumerate(table):
        if a < 0:
            raise ValueError(f"a_{i} = {a:.9g} is negative: a_i is the distance of axes {i} "
                             f"and {(i + 1) % n_joints} along their common normal (>= 0)")
        if abs(alpha) > 2 * math.pi:
            raise ValueError(f"alpha_{i} = {alpha:.9g} is not an angle in radians (|alpha| <= "
                             "2 pi); in degrees? convert with math.radians")
    size = float(np.abs(table[:, :2]).max())
    if size > MAX_MAGNITUDE or 0 < size < 1 / MAX_MAGNITUDE:
        raise ValueError(f"the DH table's largest length {size:.3g} is outside "
                         f"[{1 / MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}]")
    table[:, 2] = _wrap(table[:, 2])
    for i, (_, a, alpha) in enumerate(table):
        if a <= 1e-12 * size and abs(math.sin(alpha)) <= 1e-12:
            raise ValueError(f"axes {i} and {(i + 1) % n_joints} coincide (a_{i} = 0 and "
                             f"alpha_{i} = {math.degrees(alpha):.6g} deg): no proper loop")
    if angles is not None:
        theta = float_array(angles, "the home angles")
        if theta.shape != (n_joints,):
            raise ValueError(f"the home angles need {n_joints} numbers (one per joint, "
                             f"radians), got shape {theta.shape}")
        if not np.all(np.isfinite(theta)):
            raise ValueError("the home angles must be finite numbers (radians)")
        angles = _wrap(theta)
    return table, angles


def _wrap(angle):
    """Angle(s) to (-pi, pi]."""
    return -np.mod(-np.asarray(angle, dtype=float) + math.pi, 2 * math.pi) + math.pi


def _ratio(a, alpha):
    s = math.sin(alpha)
    return "inf" if s == 0 else f"{a / s:.9g}"


# --- the loop -----------------------------------------------------------------------------

def _turn_z(theta, d):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, d], [0, 0, 0, 1.0]])


def _turn_z_rate(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[-s, -c, 0, 0], [c, -s, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0.0]])


def _turn_x(alpha, a):
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1, 0, 0, a], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _loop_factors(table, theta):
    """The 2N + 1 transforms of the closing product (module docstring)."""
    factors = []
    for i, (d, a, alpha) in enumerate(table):
        factors.append(_turn_z(theta[i], d if i else 0.0))
        factors.append(_turn_x(alpha, a))
    factors.append(_turn_z(0.0, table[0, 0]))
    return factors


def _closure(table, theta, free):
    """(residual (12,), Jacobian (12, len(free))): the closing product minus I (rotation
    rows and translation) and its derivatives by the angles theta_k, k in free."""
    factors = _loop_factors(table, theta)
    prefix = [np.eye(4)]
    for m in factors:
        prefix.append(prefix[-1] @ m)
    suffix = [np.eye(4)]
    for m in reversed(factors):
        suffix.append(m @ suffix[-1])
    suffix.reverse()
    residual = (prefix[-1] - np.eye(4))[:3].ravel()
    jacobian = np.array([(prefix[2 * k] @ _turn_z_rate(theta[k]) @ suffix[2 * k + 1])[:3].ravel()
                         for k in free]).reshape(len(free), 12).T
    return residual, jacobian


def _close_loop(table, theta, free):
    """Damped Gauss-Newton (Levenberg-Marquardt) on the angles in `free`: (theta, the
    largest residual entry).  Stops at a closure, or when _STALL_ITERATIONS steps have cut
    the squared residual by less than the fraction _STALLED (a minimum that is no closure)."""
    theta = np.array(theta, dtype=float)
    residual, jacobian = _closure(table, theta, free)
    cost = float(residual @ residual)
    damping = 1e-3
    checkpoint = cost
    for iteration in range(1, _CLOSURE_ITERATIONS + 1):
        if cost < 1e-30:
            break
        normal = jacobian.T @ jacobian
        step = np.linalg.solve(normal + damping * np.diag(np.diag(normal) + 1e-12),
                               -jacobian.T @ residual)
        trial = theta.copy()
        trial[list(free)] += step
        trial_residual, trial_jacobian = _closure(table, trial, free)
        trial_cost = float(trial_residual @ trial_residual)
        if trial_cost < cost:
            theta, residual, jacobian, cost = trial, trial_residual, trial_jacobian, trial_cost
            damping = max(damping / 10, 1e-15)
            if np.abs(step).max() < 1e-15:
                break
        else:
            damping *= 10
            if damping > 1e10:
                break
        if iteration % _STALL_ITERATIONS == 0:
            if cost > (1 - _STALLED) * checkpoint:
                break
            checkpoint = cost
    return _wrap(theta), float(np.abs(residual).max())


def _closed_configurations(table, angles, rtol):
    """(theta (N,), stage) of configurations that close the loop within rtol: the given
    angles (polished with theta_0 kept; stage "given"), else those with theta_0 =
    HOME_DRIVING_ANGLE ("home"), else, to tell a rigid loop from one that does not close,
    any ("free").  A generator: the mobility fit decides."""
    n_joints = len(table)
    if angles is not None:
        gap = float(np.abs(_closure(table, angles, ())[0]).max())
        if gap > rtol:
            raise ValueError(f"the home angles do not close the loop: the closing transform "
                             f"differs from the identity by {gap:.3g} (in units of the "
                             f"table's largest length; the tolerance is {rtol:g})")
        yield _close_loop(table, angles, range(1, n_joints))[0], "given"
        return
    rng = np.random.default_rng(_START_SEED)
    for stage, free in (("home", range(1, n_joints)), ("free", range(n_joints))):
        for _ in range(_CLOSURE_STARTS):
            start = np.concatenate([[HOME_DRIVING_ANGLE],
                                    rng.uniform(-math.pi, math.pi, n_joints - 1)])
            theta, gap = _close_loop(table, start, free)
            if gap <= rtol:
                yield theta, stage


def _home_axes(table, theta):
    """(N, 6) Pluecker coordinates of the axes in the base frame (module docstring): axis i
    is the z axis of the product of the first 2 i + 1 transforms of the loop."""
    factors = _loop_factors(table, theta)
    frame = np.eye(4)
    axes = []
    for i in range(len(table)):
        frame = frame @ factors[2 * i]
        direction, point = frame[:3, 2], frame[:3, 3]
        axes.append(np.concatenate([direction, np.cross(point, direction)]))
        frame = frame @ factors[2 * i + 1]
    return np.array(axes)


# --- the motion polynomial ----------------------------------------------------------------

def _pairings(n):
    """Which of joints 0..n-1 (F1..Fn) shares its norm with joint n + k (G_{n-k}), as a tuple
    over k: the project's own (joint n + k with joint k) first, then every other one whose
    loop is proper (G1 not paired with F1, Gn not with Fn)."""
    own = tuple(range(n))
    others = [p for p in itertools.permutations(range(n))
              if p != own and p[-1] != 0 and p[0] != n - 1]
    return [own] + others


def _factor_array(axes, pairing, h0, omega):
    """h_j = (h0, -omega g_j, 0, omega m_j) of every joint j, (h0, omega) of its pair."""
    n = len(axes) // 2
    pair = list(range(n)) + list(pairing)
    h = np.zeros((len(axes), 8))
    h[:, 0] = h0[pair]
    h[:, 1:4] = -omega[pair, None] * axes[:, :3]
    h[:, 5:8] = omega[pair, None] * axes[:, 3:]
    return h


def _product(factors):
    """8 x (k + 1) coefficients of (t - h_1)...(t - h_k)."""
    coeffs = None
    for h in factors:
        linear = np.zeros((8, 2))
        linear[0, 0] = 1.0
        linear[:, 1] = -h
        coeffs = linear if coeffs is None else multiply_polynomials(coeffs, linear)
    return coeffs


def _loop_difference(axes, pairing, h0, omega):
    """(F1...Fn - G1...Gn coefficients (8, n + 1), F1...Fn coefficients)."""
    n = len(axes) // 2
    h = _factor_array(axes, pairing, h0, omega)
    forward = _product(h[:n])
    return forward - _product(h[:n - 1:-1]), forward


def _fit_factors(axes, pairing, rtol):
    """(h (N, 8), None) of a closing factorization pair on these home axes, or (None,
    (degree, residual)): the coefficients of t^degree cannot agree (module docstring).
    Each of joints n..N-1 is tried with its axis as given and reversed (omega of the
    opposite sign to its pair's)."""
    n = len(axes) // 2
    best = None
    for signs in itertools.product((1.0, -1.0), repeat=n):
        oriented = axes.copy()
        oriented[n:] *= np.asarray(signs)[list(pairing), None]
        factors, failure = _fit_oriented(oriented, pairing, rtol)
        if failure is None:
            return factors, None
        best = failure if best is None else min(best, failure)
    return None, best


def _fit_oriented(axes, pairing, rtol):
    """_fit_factors for one orientation of the axes (omega shared by the pairs)."""
    n = len(axes) // 2
    # t^(n-1): sum over F of omega_k l_k = sum over G of omega_pair(j) l_j, l = (-g, m)
    lines = np.concatenate([-axes[:, :3], axes[:, 3:]], axis=1)
    rates = lines[:n].T.copy()
    for j, k in enumerate(pairing, start=n):
        rates[:, k] -= lines[j]
    _, singular, right = np.linalg.svd(rates)
    omega = right[-1]
    residual = singular[-1] / singular[0]
    if (residual > rtol or singular[-2] <= rtol * singular[0]
            or np.min(np.abs(omega)) <= rtol * np.abs(omega).max()):
        return None, (n - 1, float(residual))
    omega = omega / omega[0]
    zeros, unit = np.zeros(n), np.eye(n)
    base = _loop_difference(axes, pairing, zeros, omega)[0][:, 2]
    columns = [(_loop_difference(axes, pairing, unit[k], omega)[0][:, 2] - base)
               for k in range(1, n)]
    h0 = np.concatenate([[0.0], np.linalg.lstsq(np.array(columns).T, -base, rcond=None)[0]])
    difference, forward = _loop_difference(axes, pairing, h0, omega)
    size = max(1.0, float(np.abs(forward).max()))
    for column in range(2, n + 1):
        residual = float(np.abs(difference[:, column]).max()) / size
        if residual > rtol:
            return None, (n - column, residual)
    return _factor_array(axes, pairing, h0, omega), None


def _mechanism(h, length, rtol):
    """The RationalMechanism of the fitted factors (unit lengths; dual parts times `length`),
    projected onto an exactly closing loop where the fit closes only within rtol."""
    n = len(h) // 2
    forward, backward = h[:n], h[:n - 1:-1]
    product = _product(forward)
    gap = float(np.abs(product - _product(backward)).max())
    if gap > _DIRECT_CLOSURE * float(np.abs(product).max()):
        backward = _nearest_factorization(forward, backward, rtol)
    scaling = np.array([1, 1, 1, 1, length, length, length, length], dtype=float)
    return RationalMechanism([MotionFactorization(forward * scaling),
                              MotionFactorization(backward * scaling)])


def _nearest_factorization(forward, backward, rtol):
    """The factorization of (t - f_1)...(t - f_n) nearest to the factors `backward`; a
    ValueError unless it lies within rtol of them."""
    curve = MotionFactorization(forward).curve()
    try:
        candidates = FactorizationProvider.factorize_motion_curve(curve,
                                                                  all_factorizations=True)
    except ValueError as exc:
        raise ValueError("no closing motion: the table closes only within the tolerance, and "
                         f"its motion polynomial C = F1...Fn has no unique factorization to "
                         f"close it exactly ({exc})") from None
    arrays = [np.asarray(c.factor_array(), dtype=float) for c in candidates]
    distances = [float(np.abs(a - backward).max()) for a in arrays]
    best = int(np.argmin(distances))
    if distances[best] > max(rtol, CLOSURE_RTOL) * max(1.0, float(np.abs(backward).max())):
        raise ValueError("no closing motion: the table's joints " +
                         f"{len(forward)}..{2 * len(forward) - 1} are {distances[best]:.3g} "
                         "away from the nearest factorization of C = F1...Fn "
                         f"(tolerance {rtol:g})")
    return arrays[best]


def _no_motion_message(n_joints, failures, rtol):
    """Why no closing motion was found, from the furthest the fit got per stage."""
    n = n_joints // 2
    products = ("C = " + " ".join(f"F{k}" for k in range(1, n + 1)) + " = "
                + " ".join(f"G{k}" for k in range(1, n + 1)))
    if not failures:
        return (f"no closing motion: the loop of the {n_joints}R table does not close for any "
                f"joint angles (searched from {2 * _CLOSURE_STARTS} starts; tolerance "
                f"{rtol:g})")
    if "home" in failures or "given" in failures:
        stage = "home" if "home" in failures else "given"
        where = ("with the given home angles" if stage == "given" else
                 f"with theta_0 = {math.degrees(HOME_DRIVING_ANGLE):g} deg")
    else:
        stage = "free"
        where = (f"only with theta_0 other than {math.degrees(HOME_DRIVING_ANGLE):g} deg "
                 "(every closing motion turns joint 0 through all angles)")
    degree, residual = failures[stage]
    return (f"no closing motion: the {n_joints}R table's loop closes {where}, but no motion "
            f"polynomial {products} has its joint axes there: the t^{degree} coefficients "
            f"cannot agree (relative residual {residual:.3g}, tolerance {rtol:g})")
