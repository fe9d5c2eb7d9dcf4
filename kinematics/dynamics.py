# SPDX-License-Identifier: GPL-3.0-or-later
"""Inverse dynamics of a single-loop rational linkage, exact and in closed form (no FreeCAD).

Parameter.  Every link's pose is a product of the linear factors t - h of the motion
polynomial's factorizations (RationalMechanism.link_poses).  With the driving angle theta of
joint 0, t = h0 + omega cot(theta / 2) (t_from_angle); multiplied by sin(theta / 2), which
leaves the pose unchanged (a pose is homogeneous), a factor becomes

    L(theta) = omega cos(theta / 2) + sin(theta / 2) (h0 - h),       (h0, omega: joint 0's)

finite over the whole turn (theta = 0 is t = inf), with L' = d/dtheta L exact and
L'' = -L / 4.  A link's pose Q = L_1 ... L_k, its first and second derivatives follow by
Leibniz's rule, and the rotation R = Rq(a) / |a|^2 and translation d = -2 vec(b a*) / |a|^2
of Q = a + eps b (DualQuaternion's conventions) with theirs by the quotient rule: exact
values, no finite differences.

Bodies.  A RigidBody (a link with the parts it carries) has its mass m (g), centre of mass
c0 (mm) and inertia I (g mm^2, about the centre) in the document's axes at the home pose
(driving angle 0, where every link pose is the identity).  At theta it is moved by the
link's pose: x -> R x + d.  With J = tr(I)/2 1 - I (the second moment about the centre):

    kinetic energy   T = M(theta) theta_dot^2 / 2,
    M(theta)         = sum m |c'|^2 + tr(R' J R'^T)          (c = R c0 + d, ' = d/dtheta)
    M'(theta) / 2    = sum m c' . c'' + tr(R'' J R'^T)
    potential V      = -sum m g . c,   V' = -sum m g . c'    (g: gravity, mm/s^2)

and the torque at the driving joint (Lagrange, one degree of freedom):

    tau = M theta_ddot + M' theta_dot^2 / 2 + V'.

Units: g mm^2 / s^2 internally; torques in N mm (1 g mm^2 / s^2 = 1e-6 N mm), power in W,
energies in J.

Dead points.  Joint j's rate per unit of the driving rate is, in closed form,

    phi_j'(theta) = s_j omega_j omega_0 / D_j,
    D_j = omega_j^2 sin^2(theta/2) + ((h0_0 - h0_j) sin(theta/2) + omega_0 cos(theta/2))^2,

(s_j = +-1, motion_study's convention).  D_j > 0 for every theta (at sin = 0 the second
square is omega_0^2 > 0), so no rate ratio between two joints is ever zero or infinite: for
every choice of driving joint, none of these loops has a dead point over the whole turn.
This is a proof for all angles, not a sample.

Transmission.  With joint j driving, transmission_j(theta) = |phi_j'| / max_k |phi_k'| in
(0, 1] is the driver's rate relative to the fastest joint of the loop: 1 where the driver
is the fastest, small where some joint turns many times faster than the driver (there the
torque needed to hold a load on that joint is amplified by 1 / transmission), 0 at a dead
point, which by the above never occurs.

Singular configurations.  The joints' screws (Pluecker lines) S_j(theta) span the loop's
twists; the loop's one motion is the null vector phi' of [S_0 ... S_N-1], so their rank
is at most N - 1, and the loop is singular (it can bifurcate, or it loses a direction of
rigidity) where the rank drops below N - 1.  Joint j's line moves with a link whose pose
is a product of k_j factors L (k_j: 0 for the base's joint 0 up to n), so w_j S_j, with
w_j = prod |primal(L)|^2 over those factors (> 0), is a trigonometric polynomial in theta
of degree k_j.  P(theta), the sum of the squares of all (N-1) x (N-1) minors of the
weighted screw matrix (by Cauchy-Binet the elementary symmetric polynomial e_(N-1) of its
squared singular values), is then a trigonometric polynomial of degree
D <= 2 (sum of the N - 1 largest k_j), and P = 0 exactly where the rank drops.  Bernstein's
inequality |P'| <= D max|P| bounds P between K equally spaced samples (spacing h):
max|P| <= max P_i / (1 - D h / 2) and P(theta) >= min P_i - (D h / 2) max|P|.  When that
bound is positive the loop has no singular configuration anywhere on the turn: a proof,
not a sample (loop_singularities).  When it is not (P's range can exceed what double
precision resolves: the weights differ by orders of magnitude near a configuration that is
close to singular), loop_singularities reports, over its samples, the smallest ratio
sigma_(N-1) / sigma_1 of the unit screws' singular values and where it occurs, and the
angles where that ratio is at rounding level (a numerical rank drop).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from .dual_quaternion import dual_quaternion_multiply
from .limits import real_number
from .mechanism import RationalMechanism
from .motion_study import _loop_factors

__all__ = ["RigidBody", "combined_body", "InverseDynamics", "inverse_dynamics", "link_motion",
           "joint_rate_ratios", "joint_turn_signs", "transmission", "LoopSingularities",
           "loop_singularities", "JointReactions", "joint_reactions", "GRAVITY_MM_S2",
           "MAX_SPEED_RPM", "PLA_SHEAR_STRENGTH_MPA"]

#: Standard gravity (mm/s^2).
GRAVITY_MM_S2 = 9806.65
#: Shear strength of printed PLA (MPa), for the pins' safety factors: about 0.6 of its
#: tensile strength across layers (50 MPa), a conservative figure for FDM parts.
PLA_SHEAR_STRENGTH_MPA = 30.0
#: Fastest driving speed accepted (rpm): far above any printed linkage's.
MAX_SPEED_RPM = 1.0e4
_G_MM2_S2_TO_N_MM = 1.0e-6
_G_MM2_S2_TO_J = 1.0e-9


@dataclass(frozen=True)
class RigidBody:
    """Mass properties of one moving body at the home pose, document axes: mass_g (g),
    centre_mm (3,) (mm), inertia_gmm2 (3, 3) (g mm^2, about the centre).  link: the link
    (0..N-1, loop order) that carries it."""
    link: int
    mass_g: float
    centre_mm: tuple
    inertia_gmm2: tuple

    def second_moment(self):
        """J = tr(I)/2 1 - I, the integral of rho x x^T about the centre (g mm^2)."""
        inertia = np.asarray(self.inertia_gmm2, dtype=float)
        return 0.5 * np.trace(inertia) * np.eye(3) - inertia


def combined_body(parts, link):
    """The parts (anything with mass_g, centre_mm, inertia_gmm2 about its centre, in the
    same axes) as one RigidBody on `link`: total mass, centre of mass, and inertia about
    that centre by the parallel-axis theorem.  Massless parts give a massless body at the
    origin."""
    parts = list(parts)
    mass = float(sum(p.mass_g for p in parts))
    centre = (sum(np.array(p.centre_mm, dtype=float) * p.mass_g for p in parts) / mass
              if mass > 0 else np.zeros(3))
    inertia = np.zeros((3, 3))
    for p in parts:
        offset = np.array(p.centre_mm, dtype=float) - centre
        inertia += np.array(p.inertia_gmm2, dtype=float) + p.mass_g * (
            offset @ offset * np.eye(3) - np.outer(offset, offset))
    return RigidBody(link, mass, tuple(centre), tuple(map(tuple, inertia)))


def _check_body(body, links):
    if not isinstance(body, RigidBody):
        raise ValueError(f"a body must be a kinematics.dynamics.RigidBody, got "
                         f"{type(body).__name__}")
    if not (isinstance(body.link, (int, np.integer)) and 0 <= body.link < links):
        raise ValueError(f"a body's link must be 0..{links - 1}, got {body.link!r}")
    real_number(body.mass_g, "a body's mass (g)", 0.0, 1e9)
    centre = np.asarray(body.centre_mm, dtype=float)
    inertia = np.asarray(body.inertia_gmm2, dtype=float)
    if centre.shape != (3,) or not np.all(np.isfinite(centre)):
        raise ValueError(f"a body's centre must be three finite numbers (mm), got "
                         f"{body.centre_mm!r:.60}")
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)) or \
            not np.allclose(inertia, inertia.T, rtol=1e-9, atol=1e-9 * (1 + np.abs(inertia).max())):
        raise ValueError("a body's inertia must be a finite symmetric 3 x 3 matrix (g mm^2)")
    eigen = np.linalg.eigvalsh(inertia)
    tol = 1e-9 * max(1.0, eigen.max())
    if eigen.min() < -tol or any(eigen[i] + eigen[j] < eigen[k] - tol
                                 for i, j, k in ((0, 1, 2), (0, 2, 1), (1, 2, 0))):
        raise ValueError("a body's inertia is not that of a body: its principal moments "
                         f"{eigen} break the triangle inequality")


def _angles(theta):
    theta = np.asarray(theta, dtype=float)
    if theta.ndim != 1 or theta.size == 0 or not np.all(np.isfinite(theta)):
        raise ValueError("the driving angles must be a non-empty 1-D array of finite radians")
    return theta


def _factor_jets(h, h0, omega, theta):
    """(L, L', L'') of the factors t - h (rows of h, (n, 8)) as functions of theta
    (module docstring): three arrays (K, n, 8)."""
    c, s = np.cos(theta / 2)[:, None, None], np.sin(theta / 2)[:, None, None]
    shifted = -np.asarray(h, dtype=float)[None]          # h0 e - h
    shifted = np.broadcast_to(shifted, (len(theta),) + shifted.shape[1:]).copy()
    shifted[..., 0] += h0
    unit = np.zeros(8)
    unit[0] = omega
    value = c * unit + s * shifted
    first = -0.5 * s * unit + 0.5 * c * shifted
    return value, first, -0.25 * value


def _product_jets(jets):
    """Q, Q', Q'' of the products of the factor jets' first k factors, k = 1..n."""
    value, first, second = jets
    q, q1, q2 = value[:, 0], first[:, 0], second[:, 0]
    out = [(q, q1, q2)]
    for i in range(1, value.shape[1]):
        l, l1, l2 = value[:, i], first[:, i], second[:, i]
        q, q1, q2 = (dual_quaternion_multiply(q, l),
                     dual_quaternion_multiply(q1, l) + dual_quaternion_multiply(q, l1),
                     dual_quaternion_multiply(q2, l) + 2 * dual_quaternion_multiply(q1, l1)
                     + dual_quaternion_multiply(q, l2))
        out.append((q, q1, q2))
    return out


def _rotation_form(a, b):
    """The symmetric bilinear form whose value at (a, a) is |a|^2 R(a): (..., 3, 3)."""
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    rows = [
        [w1 * w2 + x1 * x2 - y1 * y2 - z1 * z2, (x1 * y2 + y1 * x2) - (w1 * z2 + z1 * w2),
         (x1 * z2 + z1 * x2) + (w1 * y2 + y1 * w2)],
        [(x1 * y2 + y1 * x2) + (w1 * z2 + z1 * w2), w1 * w2 - x1 * x2 + y1 * y2 - z1 * z2,
         (y1 * z2 + z1 * y2) - (w1 * x2 + x1 * w2)],
        [(x1 * z2 + z1 * x2) - (w1 * y2 + y1 * w2), (y1 * z2 + z1 * y2) + (w1 * x2 + x1 * w2),
         w1 * w2 - x1 * x2 - y1 * y2 + z1 * z2]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def _translation_form(b, a):
    """-2 vec(b a*): the translation's numerator, bilinear in (b, a)."""
    conj = a * np.array([1.0, -1.0, -1.0, -1.0])
    w1, x1, y1, z1 = np.moveaxis(b, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(conj, -1, 0)
    vec = np.stack([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                    w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                    w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], -1)
    return -2.0 * vec


def _pose_jets(q, q1, q2):
    """(R, R', R'', d, d', d'') of the pose Q = a + eps b with derivatives Q', Q''."""
    a, a1, a2 = q[..., :4], q1[..., :4], q2[..., :4]
    b, b1, b2 = q[..., 4:], q1[..., 4:], q2[..., 4:]
    n = (a * a).sum(-1)
    n1 = 2 * (a * a1).sum(-1)
    n2 = 2 * ((a1 * a1).sum(-1) + (a * a2).sum(-1))

    def quotient(f, f1, f2, extra):
        """F = f / n and its derivatives (extra: the number of trailing axes of f)."""
        shape = n.shape + (1,) * extra
        nn, nn1, nn2 = n.reshape(shape), n1.reshape(shape), n2.reshape(shape)
        g = f / nn
        g1 = (f1 - g * nn1) / nn
        g2 = (f2 - 2 * g1 * nn1 - g * nn2) / nn
        return g, g1, g2

    rot = quotient(_rotation_form(a, a), 2 * _rotation_form(a, a1),
                   2 * (_rotation_form(a1, a1) + _rotation_form(a, a2)), 2)
    move = quotient(_translation_form(b, a),
                    _translation_form(b1, a) + _translation_form(b, a1),
                    _translation_form(b2, a) + 2 * _translation_form(b1, a1)
                    + _translation_form(b, a2), 1)
    return rot + move


def link_motion(mechanism, theta, scale=1.0):
    """Every link's pose and its first two derivatives with respect to the driving angle
    theta (radians, 1-D array), exact (module docstring): R, R', R'' of shape (N, K, 3, 3)
    and d, d', d'' of shape (N, K, 3) (mm: mechanism units times `scale`).  Link N-1 is the
    base (the identity)."""
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("inverse dynamics needs a kinematics.RationalMechanism")
    theta = _angles(theta)
    n, links = mechanism._n, mechanism.num_joints
    h0, omega = mechanism._driver
    chains = [_product_jets(_factor_jets(mechanism._F, h0, omega, theta)),
              _product_jets(_factor_jets(mechanism._G, h0, omega, theta))]
    k = len(theta)
    out = [np.zeros((links, k, 3, 3)) for _ in range(3)] + \
        [np.zeros((links, k, 3)) for _ in range(3)]
    out[0][links - 1] = np.eye(3)
    for i in range(n):                       # link i = F1 ... F(i+1)
        for slot, value in zip(out, _pose_jets(*chains[0][i])):
            slot[i] = value
    for j in range(1, n):                    # link N-1-j = G1 ... Gj
        for slot, value in zip(out, _pose_jets(*chains[1][j - 1])):
            slot[links - 1 - j] = value
    for slot in out[3:]:
        slot *= scale
    return tuple(out)


def joint_rate_ratios(mechanism, theta):
    """phi_j'(theta): every joint's rate per unit of joint 0's, (N, K), and its derivative
    phi_j'' (N, K), in closed form (module docstring: never zero, never infinite)."""
    theta = _angles(theta)
    h, signs = _loop_factors(mechanism)
    h = np.asarray(h, dtype=float)
    h0, omega = mechanism._driver
    c, s = np.cos(theta / 2), np.sin(theta / 2)
    om = np.linalg.norm(h[:, 1:4], axis=1)[:, None]
    delta = (h0 - h[:, 0])[:, None]
    inner = delta * s + omega * c
    d = om ** 2 * s ** 2 + inner ** 2
    d1 = om ** 2 * s * c + inner * (delta * c - omega * s)
    numerator = signs[:, None] * om * omega
    return numerator / d, -numerator * d1 / d ** 2


def transmission(mechanism, theta, driving_joint=0):
    """transmission_j(theta) = |phi_j'| / max_k |phi_k'| (module docstring) for driving
    joint j at the angles theta of joint 0 (radians): an array in (0, 1]."""
    links = mechanism.num_joints
    if not (isinstance(driving_joint, (int, np.integer)) and 0 <= driving_joint < links):
        raise ValueError(f"the driving joint must be 0..{links - 1}, got {driving_joint!r}")
    rates = np.abs(joint_rate_ratios(mechanism, theta)[0])
    return rates[driving_joint] / rates.max(axis=0)


@dataclass(frozen=True)
class LoopSingularities:
    """The loop's singular configurations (loop_singularities): rank, the joint screws'
    rank at a regular configuration (N - 1 for a loop with one motion); degree, the bound D
    of the certificate's polynomial; samples; certified, True when the certificate proves
    that the rank never drops (lower_bound, the proved lower bound of P / max P, is then
    positive); closest_deg and closest_ratio, the sampled angle of joint 0 (degrees) where
    the unit screws' sigma_(N-1) / sigma_1 is smallest, and that ratio (1e-3: near a
    singularity, rounding level: singular); singular_deg, the sampled angles where that
    ratio is at rounding level (below 1e-10)."""
    rank: int
    degree: int
    samples: int
    lower_bound: float
    certified: bool
    closest_deg: float
    closest_ratio: float
    singular_deg: tuple


def _carrier_factors(mechanism):
    """For each joint, the factors (rows of F or G) of the link pose that carries its line
    (mechanism.joint_axes' carriers: joint 0 the base, joint j < n link j-1, joint j >= n
    link j)."""
    n, links = mechanism._n, mechanism.num_joints
    out = [mechanism._F[:0]]
    out += [mechanism._F[:j] for j in range(1, n)]
    out += [mechanism._G[:links - 1 - j] for j in range(n, links)]
    return out


def _weighted_screws(mechanism, theta):
    """w_j S_j (module docstring), shape (K, 6, N): trigonometric polynomials in theta."""
    h0, omega = mechanism._driver
    c, s = np.cos(theta / 2), np.sin(theta / 2)
    lines = np.asarray(mechanism.joint_axes(mechanism.t_from_angle(theta)), dtype=float)
    weights = []
    for factors in _carrier_factors(mechanism):
        w = np.ones_like(theta)
        for h in np.asarray(factors, dtype=float):
            w = w * ((omega * c + s * (h0 - h[0])) ** 2 + s ** 2 * (h[1:4] @ h[1:4]))
        weights.append(w)
    return np.transpose(lines * np.stack(weights, -1)[..., None], (0, 2, 1))


def _elementary_symmetric(values, r):
    """e_r of the last axis' values (K, N) by the recurrence over the values."""
    e = [np.ones(values.shape[0])] + [np.zeros(values.shape[0]) for _ in range(r)]
    for i in range(values.shape[1]):
        for k in range(r, 0, -1):
            e[k] = e[k] + values[:, i] * e[k - 1]
    return e[r]


def loop_singularities(mechanism, samples=None):
    """The loop's singular configurations over the whole turn (module docstring): a
    LoopSingularities.  samples (None: enough for the certificate, doubled up to 2**15
    until it holds)."""
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("the singularity analysis needs a kinematics.RationalMechanism")
    links = mechanism.num_joints
    rank = links - 1
    sizes = sorted((len(f) for f in _carrier_factors(mechanism)), reverse=True)
    degree = 2 * sum(sizes[:rank])
    count = samples if samples is not None else max(256, 64 * degree)
    if not (isinstance(count, (int, np.integer)) and 16 <= count <= 2 ** 20):
        raise ValueError(f"samples must be a whole number 16..2**20, got {samples!r}")
    while True:
        theta = np.linspace(0.0, 2 * math.pi, count, endpoint=False)
        weighted = _weighted_screws(mechanism, theta)
        sigma = np.linalg.svd(weighted, compute_uv=False)
        p = _elementary_symmetric(sigma ** 2, rank)
        top = float(p.max())
        slack = degree * math.pi / count                  # D h / 2
        bound = (float(p.min()) - slack * top / (1.0 - slack)) / top - 1e-9 \
            if slack < 1 else -math.inf
        if bound > 0 or samples is not None or count >= 2 ** 15:
            break
        count *= 2
    unit = weighted / np.linalg.norm(weighted, axis=1, keepdims=True)
    ratio = np.linalg.svd(unit, compute_uv=False)
    ratio = ratio[:, rank - 1] / ratio[:, 0]
    closest = int(np.argmin(ratio))
    low = (ratio < 1e-10) & (ratio <= np.roll(ratio, 1)) & (ratio <= np.roll(ratio, -1))
    return LoopSingularities(rank, degree, int(count), float(bound), bool(bound > 0),
                             float(np.degrees(theta[closest])), float(ratio[closest]),
                             tuple(float(x) for x in np.degrees(theta[low])))


@dataclass
class InverseDynamics:
    """The torque a driving joint needs over one turn (inverse_dynamics).  Arrays over the
    samples: angles_deg (driving joint 0's angle), driver_deg (the chosen driving joint's),
    speed_rad_s (the driver's rate), inertia_gmm2 (M, about joint 0), torque_Nmm (at the
    driving joint), power_W, kinetic_J, potential_J (0 at the home pose); peak and RMS of
    the torque (N mm) and the peak power (W).  driving_joint: which joint drives."""
    angles_deg: np.ndarray
    driver_deg: np.ndarray
    speed_rad_s: np.ndarray
    inertia_gmm2: np.ndarray
    torque_Nmm: np.ndarray
    power_W: np.ndarray
    kinetic_J: np.ndarray
    potential_J: np.ndarray
    driving_joint: int = 0
    theta_dot: np.ndarray = None      # joint 0's rate (rad/s) and acceleration (rad/s^2)
    theta_ddot: np.ndarray = None
    gravity_mm_s2: tuple = (0.0, 0.0, 0.0)
    peak_torque_Nmm: float = field(init=False)
    rms_torque_Nmm: float = field(init=False)
    peak_power_W: float = field(init=False)

    def __post_init__(self):
        self.peak_torque_Nmm = float(np.max(np.abs(self.torque_Nmm)))
        self.rms_torque_Nmm = float(np.sqrt(np.mean(self.torque_Nmm ** 2)))
        self.peak_power_W = float(np.max(np.abs(self.power_W)))


def _energy_terms(motion, bodies, gravity):
    """M, M'/2, V (relative to the home pose) and V' over the samples (g mm^2 units)."""
    r, r1, r2, d, d1, d2 = motion
    k = r.shape[1]
    m_total, half_dm = np.zeros(k), np.zeros(k)
    potential, dpotential = np.zeros(k), np.zeros(k)
    for body in bodies:
        i = body.link
        c0 = np.asarray(body.centre_mm, dtype=float)
        j = body.second_moment()
        c = r[i] @ c0 + d[i]
        c1 = r1[i] @ c0 + d1[i]
        c2 = r2[i] @ c0 + d2[i]
        m = float(body.mass_g)
        m_total += m * (c1 * c1).sum(-1) + np.einsum("kab,bc,kac->k", r1[i], j, r1[i])
        half_dm += m * (c1 * c2).sum(-1) + np.einsum("kab,bc,kac->k", r2[i], j, r1[i])
        potential += -m * (c - c0) @ gravity
        dpotential += -m * c1 @ gravity
    return m_total, half_dm, potential, dpotential


def _profile_speeds(profile, driver_deg):
    """q' (rad/s) and q'' = q' dq'/dq (rad/s^2) of a speed profile (rpm as a function of
    the driver's angle in degrees) at the driver's angles; ValueError for a profile that
    is not finite, exceeds MAX_SPEED_RPM, stops or turns back."""
    step = 1e-3                                              # degrees

    def rpm(angles):
        try:
            values = np.array([float(profile(float(a))) for a in angles])
        except (TypeError, ValueError) as exc:
            raise ValueError(f"the speed profile must give a number of rpm for every angle "
                             f"(degrees): {exc}") from None
        if not np.all(np.isfinite(values)) or np.abs(values).max() > MAX_SPEED_RPM:
            raise ValueError(f"the speed profile must stay finite and within "
                             f"{MAX_SPEED_RPM:g} rpm")
        return values
    speed = rpm(driver_deg)
    if not (np.all(speed > 0) or np.all(speed < 0)):
        raise ValueError("the speed profile must keep one direction and never stop")
    slope = (rpm(driver_deg + step) - rpm(driver_deg - step)) / math.radians(2 * step)
    to_rad_s = 2 * math.pi / 60.0
    return speed * to_rad_s, speed * slope * to_rad_s ** 2


def inverse_dynamics(mechanism, bodies, scale=1.0, speed_rpm=30.0, samples=360,
                     driving_joint=0, gravity=(0.0, 0.0, -GRAVITY_MM_S2)):
    """The torque that drives the loop at a constant speed_rpm of `driving_joint` (0..N-1)
    (or at a speed profile: speed_rpm a function of the driver's angle in degrees giving
    rpm, its derivative by central differences of 0.001 deg),
    at `samples` equally spaced angles of joint 0 over one turn: bodies (RigidBody, in mm
    and g at the home pose; their links' poses scaled by `scale` mm per unit), gravity (3,)
    mm/s^2 in document axes.  For a driver other than joint 0 the coordinate changes by
    its rate ratio phi_j' (joint_rate_ratios): M_q = M / phi_j'^2, and the torque is that
    of the driver's own angle.  Returns an InverseDynamics; ValueError for bad input."""
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("inverse dynamics needs a kinematics.RationalMechanism")
    links = mechanism.num_joints
    bodies = list(bodies)
    if not bodies:
        raise ValueError("inverse dynamics needs at least one body")
    for body in bodies:
        _check_body(body, links)
    real_number(scale, "the scale (mm per unit)", 0.0, 1e9, low_open=True)
    profile = speed_rpm if callable(speed_rpm) else None
    if profile is None:
        speed = real_number(speed_rpm, "the speed (rpm)", -MAX_SPEED_RPM, MAX_SPEED_RPM)
    if not (isinstance(samples, (int, np.integer)) and 8 <= samples <= 100000):
        raise ValueError(f"samples must be a whole number 8..100000, got {samples!r}")
    if not (isinstance(driving_joint, (int, np.integer)) and 0 <= driving_joint < links):
        raise ValueError(f"the driving joint must be 0..{links - 1}, got {driving_joint!r}")
    gravity = np.asarray(gravity, dtype=float)
    if gravity.shape != (3,) or not np.all(np.isfinite(gravity)) or \
            np.linalg.norm(gravity) > 100 * GRAVITY_MM_S2:
        raise ValueError("gravity must be three finite numbers (mm/s^2), at most 100 g")
    theta = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    motion = link_motion(mechanism, theta, scale)
    m, half_dm, potential, dpotential = _energy_terms(motion, bodies, gravity)
    rate, rate1 = (x[driving_joint] for x in joint_rate_ratios(mechanism, theta))
    driver = np.degrees(np.mod(np.asarray(mechanism.joint_angles(
        mechanism.t_from_angle(theta)))[driving_joint], 2 * math.pi))
    # the driver's angle q: its speed q' (constant, or the profile at q) and acceleration
    # q'' = q' dq'/dq; then theta' = q' / rate, theta'' = q'' / rate - rate1 q'^2 / rate^3
    if profile is None:
        q_dot, q_ddot = np.full_like(theta, speed * 2 * math.pi / 60.0), np.zeros_like(theta)
    else:
        q_dot, q_ddot = _profile_speeds(profile, driver)
    theta_dot = q_dot / rate
    theta_ddot = q_ddot / rate - rate1 / rate ** 3 * q_dot ** 2
    # tau_theta from Lagrange, then the driver's torque by the virtual work tau_q = tau / rate
    tau_theta = m * theta_ddot + half_dm * theta_dot ** 2 + dpotential
    torque = tau_theta / rate * _G_MM2_S2_TO_N_MM
    return InverseDynamics(
        angles_deg=np.degrees(theta), driver_deg=driver, speed_rad_s=q_dot,
        inertia_gmm2=m, torque_Nmm=torque, power_W=torque * 1e-3 * q_dot,
        kinetic_J=0.5 * m * theta_dot ** 2 * _G_MM2_S2_TO_J, potential_J=potential * _G_MM2_S2_TO_J,
        driving_joint=int(driving_joint), theta_dot=theta_dot, theta_ddot=theta_ddot,
        gravity_mm_s2=tuple(float(x) for x in gravity))


@dataclass
class JointReactions:
    """The loads the joints carry over the cycle (joint_reactions): force_N (K, N, 3), the
    force link j-1 exerts on link j at joint j, and moment_Nmm (K, N, 3), the moment across
    the axis (the joint carries none about it, but the drive), both in document axes;
    shear_N (K, N) the force across each pin (the part of the force normal to its axis);
    residual: the largest unbalanced force (N) of the Newton-Euler equations, which
    vanishes (to rounding) only because inverse_dynamics' torque is the right one."""
    force_N: np.ndarray
    moment_Nmm: np.ndarray
    shear_N: np.ndarray
    residual: float

    def pin_safety_factors(self, pin_radius_mm, strength_MPa=PLA_SHEAR_STRENGTH_MPA):
        """Per joint: the shear strength over the largest shear stress in the pin's cross
        section over the cycle (a solid round pin of pin_radius_mm: 4/3 the mean stress
        F / (pi r^2) at its centre); inf for a joint that carries no load."""
        radius = real_number(pin_radius_mm, "the pin radius (mm)", 0.0, 1e4, low_open=True)
        stress = 4.0 / 3.0 * self.shear_N.max(axis=0) / (math.pi * radius ** 2)
        with np.errstate(divide="ignore"):
            return np.where(stress > 0, strength_MPa / stress, np.inf)


def _rotation_angle(rotations, axis):
    """The angle (radians, in (-pi, pi]) of each rotation (..., 3, 3) about `axis`."""
    vee = np.stack([rotations[..., 2, 1] - rotations[..., 1, 2],
                    rotations[..., 0, 2] - rotations[..., 2, 0],
                    rotations[..., 1, 0] - rotations[..., 0, 1]], axis=-1) / 2
    cos = (np.trace(rotations, axis1=-2, axis2=-1) - 1) / 2
    return np.arctan2(vee @ axis, cos)


def joint_turn_signs(mechanism):
    """For each joint j, +1 or -1: how its angle (RationalMechanism.joint_angles, the
    driving angle of inverse_dynamics) turns link j relative to link j-1 (link N-1 for
    joint 0) about the home axis direction u_j: the torque about u_j is sign_j times the
    torque of that angle.  ValueError if the two rates are not equal up to that sign."""
    links = mechanism.num_joints
    theta = np.array([0.7, 2.9, 4.4])
    h = 1e-6
    rotations = [link_motion(mechanism, theta + e)[0] for e in (-h, h)]
    rates = joint_rate_ratios(mechanism, theta)[0]
    axes = mechanism.joint_axes()[:, :3]
    signs = []
    for j in range(links):
        prev = links - 1 if j == 0 else j - 1
        turns = [_rotation_angle(np.swapaxes(r[prev], -1, -2) @ r[j], axes[j])
                 for r in rotations]
        ratio = np.angle(np.exp(1j * (turns[1] - turns[0]))) / (2 * h) / rates[j]
        if not np.allclose(np.abs(ratio), 1.0, atol=1e-5) or np.ptp(np.sign(ratio)):
            raise ValueError(f"joint {j}'s angle does not turn its link about its axis")
        signs.append(float(np.sign(ratio[0])))
    return signs


def _across(u):
    """Two unit vectors that complete the unit vector u to a right-handed frame."""
    e1 = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def joint_reactions(mechanism, bodies, scale, dynamics):
    """The joint loads along an inverse_dynamics result (same bodies and scale): the
    Newton-Euler equations of every moving link (forces and moments about its centre of
    mass, gravity included, the drive torque about the driving joint's axis: on link j
    and, opposite, on link j-1) solved for the joints' forces and their moments across
    the axes.

    The loop is overconstrained: its N joints carry 5 N unknowns and the 6 (N - 1)
    equations have rank 6 (N - 1) - 1 (the loop's one motion), so for rigid links the
    loads are statically indeterminate with 7 - N free parameters (3 for a Bennett, 1 for
    a 6R).  This returns the minimum-norm solution, forces in N and moments in N mm
    divided by the linkage's scale (mm per unit, a length of the size of the links): the
    loads of a loop without prestress, shared evenly in that norm; a printed loop's real
    share depends on its compliance and its fits."""
    if not isinstance(dynamics, InverseDynamics) or dynamics.theta_dot is None:
        raise ValueError("joint_reactions needs an inverse_dynamics result")
    links = mechanism.num_joints
    theta = np.radians(dynamics.angles_deg)
    r, r1, r2, d, d1, d2 = link_motion(mechanism, theta, scale)
    axes_home = mechanism.joint_axes()
    k = len(theta)
    td, tdd = dynamics.theta_dot, dynamics.theta_ddot
    gravity = np.asarray(dynamics.gravity_mm_s2, dtype=float)
    length = float(scale)
    force = np.zeros((k, links, 3))
    moment = np.zeros((k, links, 3))
    axis_dirs = np.zeros((k, links, 3))
    residual = 0.0
    # each moving link's bodies as one: kg, mm, kg m^2 about its centre
    per_link = []
    for link in range(links - 1):
        body = combined_body((b for b in bodies if b.link == link), link)
        per_link.append((body.mass_g * 1e-3, np.array(body.centre_mm),
                         np.array(body.inertia_gmm2) * 1e-9))
    driver = int(dynamics.driving_joint)
    tau = joint_turn_signs(mechanism)[driver] * dynamics.torque_Nmm * 1e-3   # N m about u
    for s in range(k):
        # the joint axes now: joint j moves with link j-1 (base for j = 0)
        carriers = [links - 1] + list(range(links - 1))
        points, dirs, across = [], [], []
        for j in range(links):
            c = carriers[j]
            u0, m0 = axes_home[j, :3], axes_home[j, 3:]
            p0 = np.cross(u0, m0) * scale
            rot = r[c, s]
            points.append((rot @ p0 + d[c, s]) * 1e-3)          # m
            dirs.append(rot @ u0)
            across.append(_across(dirs[-1]))
        rows, rhs = [], []
        # unknowns per joint: f (3), mu (2, across the axis)
        size = 5 * links
        for link in range(links - 1):
            mass, centre0, inertia0 = per_link[link]
            rot, rot1, rot2 = r[link, s], r1[link, s], r2[link, s]
            c = rot @ centre0 + d[link, s]
            c1 = rot1 @ centre0 + d1[link, s]
            c2 = rot2 @ centre0 + d2[link, s]
            accel = (c2 * td[s] ** 2 + c1 * tdd[s]) * 1e-3
            spin = rot1 @ rot.T
            spin1 = rot2 @ rot.T + rot1 @ rot1.T
            w = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
            w1 = np.array([spin1[2, 1], spin1[0, 2], spin1[1, 0]])
            omega, alpha = w * td[s], w1 * td[s] ** 2 + w * tdd[s]
            inertia = rot @ inertia0 @ rot.T
            centre = c * 1e-3
            block_f = np.zeros((3, size))
            block_m = np.zeros((3, size))
            drive = np.zeros(3)
            for j, sign in ((link, 1.0), (link + 1, -1.0)):   # joint link: on it; link+1: from it
                u, (e1, e2) = dirs[j], across[j]
                arm = points[j] - centre
                cross = np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]],
                                  [-arm[1], arm[0], 0]])
                block_f[:, 5 * j:5 * j + 3] += sign * np.eye(3)
                block_m[:, 5 * j:5 * j + 3] += sign * cross
                block_m[:, 5 * j + 3] += sign * e1 * length * 1e-3
                block_m[:, 5 * j + 4] += sign * e2 * length * 1e-3
                if j == driver:
                    drive = drive + sign * tau[s] * u
            rows += [block_f, block_m]
            rhs += [mass * accel - mass * gravity * 1e-3,
                    inertia @ alpha + np.cross(omega, inertia @ omega) - drive]
        matrix, vector = np.vstack(rows), np.concatenate(rhs)
        solution, *_ = np.linalg.lstsq(matrix, vector, rcond=1e-10)
        residual = max(residual, float(np.abs(matrix @ solution - vector).max()))
        for j in range(links):
            e1, e2 = across[j]
            axis_dirs[s, j] = dirs[j]
            force[s, j] = solution[5 * j:5 * j + 3]
            moment[s, j] = (solution[5 * j + 3] * e1 + solution[5 * j + 4] * e2) * length
    along = (force * axis_dirs).sum(-1, keepdims=True)
    shear = np.linalg.norm(force - along * axis_dirs, axis=-1)
    return JointReactions(force, moment, shear, residual)
