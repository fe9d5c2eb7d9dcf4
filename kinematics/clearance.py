# SPDX-License-Identifier: GPL-3.0-or-later
"""Certified clearance of the printed bodies over the full cycle of the driving joint.

Each printed part is described by capsules (a segment and a radius) that contain its solid
(kinematics.bodies.LinkLayout.capsules: hubs, arm with its knuckles, and the pin of a joint).
For two capsules A and B on different links the clearance is

    c(theta) = dist(segment A(theta), segment B(theta)) - r_A - r_B     (mm)

with theta the angle of joint 0; c <= 0 where the capsules overlap.  The clearance of the
bodies is never larger than that of the real solids, because the capsules contain them.

Certification (why no interval is missed between samples).  c is Lipschitz in theta: seen
from link a, a point x of link b moves with the joints on a path between them, so its speed
is at most sum_k |d theta_k / d theta_0| * dist(x, axis k).  Both factors are bounded in
closed form: the joint angle of the factor t - h_k satisfies t - h_k0 = omega_k cot(theta_k/2),
so d theta_k / d theta_0 is a ratio of two quadratics in t, smooth in theta on (0, 2 pi),
whose maximum over an interval of theta is at an end or at one of the (at most two)
critical points, the roots of a quadratic; and dist(x, axis k) is at most the length of the
chain of common normals and offsets from axis k to x, which the rotations of the joints do
not change.  A set distance changes at most as
fast as the fastest point of the moving set, and that speed bound is convex in x, so its
maximum over a segment is at an end point.  With L such a bound on an interval of length h
(the smallest of the four ways: either path round the loop, either capsule moving; with the
joint rates bounded on that interval) and end values c0 and c1,

    min c >= (c0 + c1 - L h) / 2.

The check samples a uniform grid of theta, then bisects every interval whose bound does not
yet settle the question: a pair's minimum (to `tol`), or whether c stays >= margin there.
It stops when every interval is settled, so the returned lower bound is a proof, not an
estimate: c(theta) >= lower_bound for every theta, and the interference intervals (where c
may be < margin) contain every angle where c < margin.

Pairs of capsules that meet at a shared joint by design -- the two stacked hubs, the pin in
the second link's bore, its head in the pocket cut through that link's knuckle -- are not
checked here: the design keeps them apart by its radial clearance and axial play
(bodies.check_dimensions requires both positive).  The pin (or screw) of joint j is a part
of its own, carried by link j-1 (it turns with that link); it is checked against every
other part.
"""

import math

import numpy as np

from .bodies import LinkLayout
from .dual_quaternion import DualQuaternion
from .limits import MAX_MAGNITUDE, float_array, real_number
from .physical import dh_frames, link_frames, segment_distance

__all__ = ["CapsuleModel", "ClearancePair", "ClearanceResult", "body_model", "line_model",
           "placed_capsules", "link_home_frames",
           "joint_rate_bounds", "clearance", "clearance_by_angle", "GRID_SAMPLES",
           "DEFAULT_TOL"]

#: Samples of joint 0's angle in the first grid (the bisection adds more where needed).
GRID_SAMPLES = 32
#: Samples of the clearance profile (the smallest clearance against the angle, for plots).
PROFILE_SAMPLES = 360
#: Accuracy (mm) of the reported minimum clearances.
DEFAULT_TOL = 0.05
#: Arms are split into capsules: one END_PIECE_RADII radii long at each end (where they pass
#: the hubs of the neighbouring links: a short capsule's speed bound is close to the speed
#: of each of its points, so its clearance is certified sooner), the rest at most
#: ARM_PIECE_RADII radii long.
END_PIECE_RADII = 2.0
ARM_PIECE_RADII = 6.0
#: Pairs whose clearance is certainly above margin + this (mm) get their minimum only to
#: within the grid's bound, not to `tol` (they do not decide anything).
REPORT_WINDOW = 10.0
#: Smallest interval (radians) the bisection makes; below it an interval is left as it is
#: (its bound stays valid; it only stops improving).
MIN_STEP = 1e-9
#: Resolution (radians) of the ends of the interference intervals.
BOUNDARY_STEP = 2e-3
#: Interference intervals closer than this (degrees) are reported as one.
MERGE_GAP_DEG = 0.5


class CapsuleModel:
    """Capsules on the links of a mechanism, home positions in the base frame (mm).

    link (K,) carrying link, start/end (K, 3), radius (K,), names (K,) like
    ("Link2", "hub_own"); pairs (P, 2) the capsule pairs to check.
    """

    def __init__(self, link, start, end, radius, names, pairs):
        self.link = np.asarray(link, dtype=int)
        self.start = np.asarray(start, dtype=float).reshape(-1, 3)
        self.end = np.asarray(end, dtype=float).reshape(-1, 3)
        self.radius = np.asarray(radius, dtype=float)
        self.names = list(names)
        self.pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)


def link_home_frames(mechanism, scale):
    """Home DH frames of the links in mm: origins (N, 3) and rotations (N, 3, 3) whose
    columns are x_i, y_i, z_i (see physical.dh_frames)."""
    axes = mechanism.joint_axes()
    origins, xs = dh_frames(axes)
    zs = axes[:, :3]
    ys = np.cross(zs, xs)
    return origins * scale, np.stack([xs, ys, zs], axis=-1)


#: Capsule pairs at joint j that meet by design: (capsule of link j, the second link of the
#: joint; capsule carried by link j-1, the first link, which also carries joint j's pin).
_JOINT_CONTACTS = (("hub_own", "hub_next"), ("hub_own", "pin"), ("arm", "pin"))


def body_model(mechanism, scale, dimensions, labels=None, split_arms=True, pin_labels=None):
    """CapsuleModel of the printed parts, links and pins: dimensions a list of N
    bodies.LinkDimensions (mm, the cells the solids are built from), scale in mm per unit
    of the kinematics.  labels: link names (default Link0..Link{N-1}); pin_labels: the
    names of the joints' pins (default Pin0..Pin{N-1}, pin j carried by link j-1).
    split_arms=False keeps each arm one capsule (the same set of points; fewer pairs,
    looser speed bounds)."""
    N = mechanism.num_joints
    if len(dimensions) != N:
        raise ValueError(f"need the dimensions of {N} links, got {len(dimensions)}")
    labels = labels or [f"Link{i}" for i in range(N)]
    pin_labels = pin_labels or [f"Pin{j}" for j in range(N)]
    link, start, end, radius, names = placed_capsules(
        link_home_frames(mechanism, scale), [LinkLayout(d) for d in dimensions], split_arms)
    names = [(pin_labels[(i + 1) % N] if name == "pin" else labels[i], name)
             for i, name in zip(link, names)]
    index = {}
    for k, (lk, nm) in enumerate(zip(link, names)):
        index.setdefault((lk, nm[1]), []).append(k)
    skip = set()
    for j in range(N):
        for mine, theirs in _JOINT_CONTACTS:
            for a in index[(j, mine)]:
                for b in index[((j - 1) % N, theirs)]:
                    skip.update({(a, b), (b, a)})
    pairs = [(a, b) for a in range(len(link)) for b in range(a + 1, len(link))
             if link[a] != link[b] and (a, b) not in skip]
    return CapsuleModel(link, start, end, radius, names, pairs)


def placed_capsules(frames, layouts, split_arms=True):
    """The capsules of the links' layouts at home in the base frame (mm): lists link,
    start, end, radius, name (the capsule's name in its layout); frames = link_home_frames.
    split_arms: arms cut into pieces (see END_PIECE_RADII)."""
    origins, rotations = frames
    link, start, end, radius, names = [], [], [], [], []
    for i, layout in enumerate(layouts):
        for name, (p, q, r) in layout.capsules().items():
            cuts = ([0.0, 1.0] if name != "arm" or not split_arms
                    else _arm_cuts(float(np.linalg.norm(q - p)), r))
            for f0, f1 in zip(cuts[:-1], cuts[1:]):
                link.append(i)
                start.append(origins[i] + rotations[i] @ (p + (q - p) * f0))
                end.append(origins[i] + rotations[i] @ (p + (q - p) * f1))
                radius.append(r)
                names.append(name)
    return link, start, end, radius, names


def _arm_cuts(length, radius):
    """Fractions in [0, 1] where an arm of `length` is cut into capsules (see
    END_PIECE_RADII)."""
    end = END_PIECE_RADII * radius
    if length <= 3 * end:
        return [0.0, 1.0]
    middle = max(1, math.ceil((length - 2 * end) / (ARM_PIECE_RADII * radius)))
    inner = np.linspace(end, length - end, middle + 1) / length
    return [0.0] + inner.tolist() + [1.0]


def line_model(mechanism, scale=1.0):
    """The physical line model (Eq. 3's segments) as radius-0 capsules, checked pairwise
    like kinematics.collision: joint segment j and link segment j are carried by link j,
    and segments next to each other in the closed polyline are not compared."""
    segs = mechanism.segments()
    start = np.array([s[2] for s in segs]) * scale
    end = np.array([s[3] for s in segs]) * scale
    link = [s[1] for s in segs]
    names = [(f"{s[0]} {s[1]}", s[0]) for s in segs]
    n = len(segs)
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n) if (b - a) % n not in (1, n - 1)]
    return CapsuleModel(link, start, end, np.zeros(n), names, pairs)


def _joint_factor_data(mechanism):
    """(h0, omega) of the revolute factor of every joint in loop order."""
    F, G = mechanism._F, mechanism._G
    n = len(F)
    hs = [F[k] if k < n else G[2 * n - 1 - k] for k in range(2 * n)]
    return [(float(h[0]), float(np.linalg.norm(h[1:4]))) for h in hs]


def _rate_ratio(data, k, t):
    """|d theta_k / d theta_0| at curve parameters t (array; inf allowed)."""
    a0, w0 = data[0]
    a, w = data[k]
    t = np.asarray(t, dtype=float)
    finite = np.isfinite(t)
    tt = np.where(finite, t, 0.0)
    value = (w / w0) * ((tt - a0) ** 2 + w0 ** 2) / ((tt - a) ** 2 + w ** 2)
    return np.where(finite, value, w / w0)


def _rate_critical_points(data, k):
    """Curve parameters where d/dt of the ratio of joint k vanishes (0 to 2 of them)."""
    a0, w0 = data[0]
    a, w = data[k]
    A, B = w0 * w0, w * w
    # d/dt [((t-a0)^2 + A) / ((t-a)^2 + B)] = 0  <=>  c2 t^2 + c1 t + c0 = 0
    c2 = a0 - a
    c1 = -(a0 - a) * (a0 + a) + (B - A)
    c0 = (a0 - a) * a0 * a - B * a0 + A * a
    if abs(c2) > 1e-300:
        disc = c1 * c1 - 4 * c2 * c0
        if disc < 0:
            return []
        root = math.sqrt(disc)
        return [(-c1 + root) / (2 * c2), (-c1 - root) / (2 * c2)]
    return [-c0 / c1] if abs(c1) > 1e-300 else []


#: Relative safety added to the closed-form rate bounds (rounding).
_RATE_SAFETY = 1 + 1e-9


def joint_rate_bounds(mechanism):
    """(N,) upper bounds of |d theta_k / d theta_0| over the whole cycle (closed form; see
    the module docstring), joint 0 included (1)."""
    data = _joint_factor_data(mechanism)
    return np.array([float(_rate_ratio(data, k, [math.inf] + _rate_critical_points(data, k))
                           .max()) * _RATE_SAFETY for k in range(len(data))])


def _local_rate_bounds(mechanism, data, critical, lo, hi):
    """(Q, N) upper bounds of |d theta_k / d theta_0| on the angle intervals [lo, hi] of
    joint 0 (radians, 0 <= lo < hi <= 2 pi): the ratio is a smooth function of the angle on
    (0, 2 pi), so its maximum is at an end or at a critical point inside."""
    t_lo, t_hi = mechanism.t_from_angle(lo), mechanism.t_from_angle(hi)  # 0, 2 pi: inf
    out = np.empty((len(lo), len(data)))
    for k in range(len(data)):
        value = np.maximum(_rate_ratio(data, k, t_lo), _rate_ratio(data, k, t_hi))
        for tc, theta_c, rc in critical[k]:
            inside = (lo <= theta_c) & (theta_c <= hi)
            value = np.where(inside, np.maximum(value, rc), value)
        out[:, k] = value * _RATE_SAFETY
    return out


def _speed_coefficients(mechanism, scale, model):
    """(P, 4, 2, N) lever arms (mm): for each capsule pair, each way of bounding (either
    capsule moving, either path round the loop), each end point of the moving capsule and
    each joint k, the bound of dist(x, axis k) if joint k is on that path (else 0).  The
    speed bound for joint rates rho (N,) is min over ways of max over ends of coef . rho."""
    N = mechanism.num_joints
    axes = mechanism.joint_axes()
    f0, f1 = link_frames(axes)
    f0, f1 = f0 * scale, f1 * scale
    a_len = np.linalg.norm(f1 - f0, axis=1)                       # a_l
    d_len = np.linalg.norm(f0 - f1[[(i - 1) % N for i in range(N)]], axis=1)  # |d_l|
    ends = np.stack([model.start, model.end], axis=1)               # (K, 2, 3)

    def levers(a, b, caps):
        """(len(caps), 2 paths, 2 ends, N) levers of capsules of link b seen from link a."""
        points = ends[caps].reshape(-1, 3)
        out = np.zeros((len(caps), 2, 2, N))
        forward = [(a + k) % N for k in range(1, (b - a) % N + 1)]
        backward = [(a - k) % N for k in range((a - b) % N)]
        for w, (path, foot, step) in enumerate(((forward, f0[b], 1), (backward, f1[b], -1))):
            lever = np.linalg.norm(points - foot, axis=1)          # |x - foot on link b|
            # the path's last axis is one of link b's own: the distance to it is constant
            g = axes[b if step == 1 else (b + 1) % N, :3]
            rel = points - foot
            out[:, w, :, path[-1]] = np.linalg.norm(rel - np.outer(rel @ g, g),
                                                    axis=1).reshape(-1, 2)
            for k in path[:-1]:
                # chain from axis k to link b: forward links k..b-1 (a_l + |d_{l+1}|),
                # backward links k-1..b+1 (a_l + |d_l|)
                if step == 1:
                    links = [(k + m) % N for m in range((b - k) % N)]
                    chain = sum(a_len[l] + d_len[(l + 1) % N] for l in links)
                else:
                    links = [(k - 1 - m) % N for m in range((k - 1 - b) % N)]
                    chain = sum(a_len[l] + d_len[l] for l in links)
                out[:, w, :, k] = (chain + lever).reshape(-1, 2)
        return out

    on_link = [np.flatnonzero(model.link == i) for i in range(N)]
    table = {}                     # (a, capsule c of another link) -> its levers
    for a in range(N):
        for b in range(N):
            if a != b and len(on_link[b]):
                for c, v in zip(on_link[b], levers(a, b, on_link[b])):
                    table[(a, c)] = v
    return np.array([np.concatenate([table[(model.link[i], j)], table[(model.link[j], i)]])
                     for i, j in model.pairs])


def _bounds_from_rates(coef, rho):
    """Speed bounds (Q,) from levers coef (Q, 4, 2, N) and joint rates rho (Q, N) or (N,)."""
    rho = np.asarray(rho)
    speed = np.einsum("qwek,qk->qwe", coef,
                      np.broadcast_to(rho, (len(coef), coef.shape[-1])))
    return speed.max(axis=2).min(axis=1)


def _speed_bounds(mechanism, scale, model):
    """(P,) Lipschitz constants (mm per radian of joint 0) of the clearance of each pair,
    for the whole cycle."""
    return _bounds_from_rates(_speed_coefficients(mechanism, scale, model),
                              joint_rate_bounds(mechanism))


def _pose_arrays(mechanism, thetas, scale):
    """Rotations (N, T, 3, 3) and translations (N, T, 3) in mm of the links at angles of
    joint 0 (radians; 0 = home)."""
    t = np.atleast_1d(mechanism.t_from_angle(np.asarray(thetas, dtype=float)))
    poses = DualQuaternion._wrap(np.stack(mechanism._link_pose_arrays(t)))  # (N, T)
    return poses.rotation_matrix(), poses.translation() * scale


def _pair_clearances(rot, v, link, start, end, ia, ib, radii):
    """(P, T) clearances of capsule pairs (ia, ib) at T poses: rot (N, T, 3, 3), v (N, T, 3)
    the links' poses, link/start/end the capsules' links and home end points (mm), radii
    (P,) the pairs' radius sums."""
    r = rot[link]                                              # (K, T, 3, 3)
    s = np.einsum("ktij,kj->kti", r, start) + v[link]
    e = np.einsum("ktij,kj->kti", r, end) + v[link]
    return segment_distance(s[ia], e[ia], s[ib], e[ib])[0] - radii[:, None]


class _Evaluator:
    """Clearance of capsule pairs at given angles."""

    def __init__(self, mechanism, scale, model):
        self.mechanism, self.scale, self.model = mechanism, scale, model
        self.ia, self.ib = model.pairs[:, 0], model.pairs[:, 1]
        self.radii = model.radius[self.ia] + model.radius[self.ib]

    def grid(self, thetas):
        """(P, T) clearances of every pair at every angle."""
        rot, v = _pose_arrays(self.mechanism, thetas, self.scale)
        m = self.model
        return _pair_clearances(rot, v, m.link, m.start, m.end, self.ia, self.ib, self.radii)

    def at(self, pair_index, thetas):
        """Clearances of pairs pair_index (Q,) at their own angles thetas (Q,)."""
        # bisection points of a common grid: many pairs share an angle
        unique, cols = np.unique(thetas, return_inverse=True)
        rot, v = _pose_arrays(self.mechanism, unique, self.scale)
        m = self.model
        ends = []
        for caps in (self.ia[pair_index], self.ib[pair_index]):
            r = rot[m.link[caps], cols]
            tr = v[m.link[caps], cols]
            ends.append((np.einsum("qij,qj->qi", r, m.start[caps]) + tr,
                         np.einsum("qij,qj->qi", r, m.end[caps]) + tr))
        d = segment_distance(ends[0][0], ends[0][1], ends[1][0], ends[1][1])[0]
        return d - self.radii[pair_index]


class ClearancePair:
    """Clearance of one pair of parts (aggregated over their capsules), mm and degrees:
    parts (label_a, label_b), min_clearance, angle (where it occurs), lower_bound (certified:
    the clearance is >= it at every angle), intervals (list of (start, end) degrees, in
    [0, 360), where the clearance may be below the margin; end < start wraps through 0),
    capsules ((name_a, name_b) of the closest capsules)."""

    def __init__(self, parts, min_clearance, angle, lower_bound, intervals, capsules):
        self.parts = parts
        self.min_clearance = min_clearance
        self.angle = angle
        self.lower_bound = lower_bound
        self.intervals = intervals
        self.capsules = capsules

    def __repr__(self):
        return (f"ClearancePair({self.parts[0]}-{self.parts[1]}: {self.min_clearance:.3f} mm "
                f"at {self.angle:.2f} deg, below margin {self.intervals})")


class ClearanceResult:
    """Certified clearance over the full cycle.

    min_clearance (mm) and angle (deg) of the closest pair; lower_bound (mm): certified,
    the clearance of every pair is >= it at every angle (within `tol` of min_clearance for
    the pairs that decide it); margin; pairs: a ClearancePair per pair of parts, closest
    first; evaluations: clearance evaluations spent.
    """

    def __init__(self, margin, pairs, evaluator, evaluations):
        self.margin = margin
        self.pairs = pairs
        self._evaluator = evaluator
        self.evaluations = evaluations
        if pairs:
            self.min_clearance = pairs[0].min_clearance
            self.angle = pairs[0].angle
            self.lower_bound = min(p.lower_bound for p in pairs)
        else:
            self.min_clearance = self.lower_bound = math.inf
            self.angle = 0.0

    def profile(self, samples=PROFILE_SAMPLES):
        """(angles in degrees, smallest clearance of any pair in mm) on a uniform grid of
        the driving angle, for plots (sampled, not certified: the certificate is
        lower_bound)."""
        thetas = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
        if self._evaluator is None:
            return np.degrees(thetas), np.full(samples, np.inf)
        return np.degrees(thetas), self._evaluator.grid(thetas).min(axis=0)

    @property
    def collision_free(self):
        """Certified: every pair keeps at least the margin at every angle."""
        return self.lower_bound >= self.margin

    def interfering(self):
        """The pairs that may come closer than the margin."""
        return [p for p in self.pairs if p.intervals]

    def text(self):
        """A short report, one line per pair below the margin."""
        lines = [f"minimum clearance {self.min_clearance:.3f} mm "
                 f"({self.pairs[0].parts[0]}-{self.pairs[0].parts[1]} at "
                 f"{self.angle:.1f}\N{DEGREE SIGN}; certified >= {self.lower_bound:.3f} mm); "
                 f"margin {self.margin:g} mm: "
                 + ("collision-free" if self.collision_free else
                    f"{len(self.interfering())} pair(s) closer")] if self.pairs else \
            ["no pairs to check"]
        for p in self.interfering():
            spans = ", ".join(f"{a:.1f}\N{DEGREE SIGN}-{b:.1f}\N{DEGREE SIGN}"
                              for a, b in p.intervals)
            lines.append(f"  {p.parts[0]}-{p.parts[1]}: {p.min_clearance:.3f} mm at "
                         f"{p.angle:.1f}\N{DEGREE SIGN}; below {self.margin:g} mm over {spans}")
        return "\n".join(lines)


def clearance_by_angle(mechanism, scale, model, angles_deg):
    """Smallest clearance (mm) of the checked capsule pairs of a CapsuleModel at
    each driving angle (degrees), shape (T,): the function that kinematics.clearance
    samples, for plots and tables.  A sampled curve: the certified numbers (a proven lower
    bound over the whole cycle) are clearance()'s.  inf where no pair is checked."""
    scale = real_number(scale, "scale (mm per unit)", 0.0, MAX_MAGNITUDE, low_open=True)
    angles = float_array(angles_deg, "the driving angles (degrees)").reshape(-1)
    if not np.all(np.isfinite(angles)):
        raise ValueError("the driving angles (degrees) must be finite")
    if len(model.pairs) == 0:
        return np.full(len(angles), np.inf)
    return _Evaluator(mechanism, scale, model).grid(np.radians(angles)).min(axis=0)


def clearance(mechanism, scale, model, margin=1.0, tol=DEFAULT_TOL, samples=GRID_SAMPLES):
    """Certified clearance of a CapsuleModel over the full cycle (see module docstring).

    scale: mm per unit of the kinematics (the model's positions are in mm); margin (mm):
    intervals below it are reported; tol (mm): accuracy of the minima.  Returns a
    ClearanceResult.
    """
    scale = real_number(scale, "scale (mm per unit)", 0, low_open=True)
    margin = real_number(margin, "margin (mm)")
    tol = real_number(tol, "tol (mm)", 0, low_open=True)
    if not isinstance(samples, int) or isinstance(samples, bool) or not 8 <= samples <= 10 ** 6:
        raise ValueError(f"samples must be an integer from 8 to 10^6, got {samples!r:.20}")
    if len(model.pairs) == 0:
        return ClearanceResult(margin, [], None, 0)
    ev = _Evaluator(mechanism, scale, model)
    coef = _speed_coefficients(mechanism, scale, model)
    data = _joint_factor_data(mechanism)
    critical = [[(tc, mechanism.angle_from_t(tc), float(_rate_ratio(data, k, tc)))
                 for tc in _rate_critical_points(data, k)] for k in range(len(data))]
    thetas = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    values = ev.grid(thetas)                                           # (P, M)
    P, M = values.shape
    evaluations = P * M
    # intervals: pair, lo, hi (radians), value at lo, value at hi
    pair = np.repeat(np.arange(P), M)
    lo = np.tile(thetas, P)
    hi = lo + 2 * math.pi / M
    c_lo = values.ravel()
    c_hi = np.roll(values, -1, axis=1).ravel()
    best = values.min(axis=1)
    arg = thetas[values.argmin(axis=1)]
    floor = -ev.radii  # a distance is never negative
    lip = _bounds_from_rates(coef[pair], _local_rate_bounds(mechanism, data, critical, lo, hi))
    group, labels = _part_groups(model)   # capsule pair -> pair of parts
    groups = len(labels)
    while True:
        h = hi - lo
        bound = np.maximum((c_lo + c_hi - lip * h) / 2, floor[pair])
        top = np.maximum(c_lo, c_hi)
        overall = best.min()
        low = np.minimum(c_lo, c_hi)
        # the minimum of each pair of parts (not of each capsule pair) to within an accuracy
        # that is finer near the margin, where it decides something
        part_best = np.full(groups, np.inf)
        np.minimum.at(part_best, group, best)
        accuracy = tol + 0.25 * np.abs(margin - part_best)
        target = (part_best - accuracy)[group[pair]]
        need = (((bound < target) & (bound < margin + REPORT_WINDOW))
                | (bound < overall - (tol + 0.25 * abs(margin - overall)))
                | ((bound < margin - tol) & (low >= margin)))        # a dip between samples?
        need &= h > MIN_STEP
        need |= (low < margin) & (top >= margin) & (h > BOUNDARY_STEP)  # an interval's end
        if not need.any():
            break
        k = np.flatnonzero(need)
        mid = (lo[k] + hi[k]) / 2
        c_mid = ev.at(pair[k], mid)
        evaluations += len(k)
        better = c_mid < best[pair[k]]
        if better.any():
            # several midpoints of one pair may improve it: keep the smallest
            order = np.argsort(c_mid[better])[::-1]
            kp, km, cm = pair[k][better][order], mid[better][order], c_mid[better][order]
            best[kp] = cm
            arg[kp] = km
        pair = np.concatenate([pair, pair[k]])
        lo = np.concatenate([lo, mid])
        hi_new = hi[k].copy()
        hi[k] = mid
        hi = np.concatenate([hi, hi_new])
        c_hi_new = c_hi[k].copy()
        c_hi[k] = c_mid
        c_hi = np.concatenate([c_hi, c_hi_new])
        c_lo = np.concatenate([c_lo, c_mid])
        lip = np.concatenate([lip, np.zeros(len(k))])
        fresh = np.concatenate([k, np.arange(len(lip) - len(k), len(lip))])
        lip[fresh] = _bounds_from_rates(coef[pair[fresh]], _local_rate_bounds(
            mechanism, data, critical, lo[fresh], hi[fresh]))
    bound = np.maximum((c_lo + c_hi - lip * (hi - lo)) / 2, floor[pair])
    pair_bound = np.full(P, np.inf)
    np.minimum.at(pair_bound, pair, bound)
    below = bound < margin
    return ClearanceResult(margin, _by_parts(model, group, labels, best, arg, pair_bound,
                                             pair[below], lo[below], hi[below]),
                           ev, evaluations)


def _part_groups(model):
    """(P,) index of the pair of parts of each capsule pair, and the pairs of part labels
    (each in _label_key order) by index."""
    keys = {}
    group = [keys.setdefault(tuple(sorted((model.names[i][0], model.names[j][0]),
                                          key=_label_key)), len(keys))
             for i, j in model.pairs]
    return np.array(group), list(keys)


def _by_parts(model, group, labels, best, arg, pair_bound, pair_below, lo_below, hi_below):
    """ClearancePair per pair of parts (group, labels from _part_groups)."""
    out = []
    for g, key in enumerate(labels):
        members = np.flatnonzero(group == g)
        k = members[np.argmin(best[members])]
        mask = np.isin(pair_below, members)
        spans = _merge(lo_below[mask], hi_below[mask])
        i, j = model.pairs[k]
        names = (model.names[i][1], model.names[j][1])
        if model.names[i][0] != key[0]:
            names = names[::-1]
        out.append(ClearancePair(key, float(best[k]), math.degrees(arg[k]) % 360.0,
                                 float(pair_bound[members].min()), spans, names))
    out.sort(key=lambda p: p.min_clearance)
    return out


def _label_key(label):
    """Link2 < Link10: numbers compared as numbers."""
    digits = "".join(ch for ch in label if ch.isdigit())
    return (label.rstrip("0123456789"), int(digits) if digits else -1, label)


def _merge(lo, hi):
    """Union of intervals [lo, hi] (radians, within [0, 2 pi + step]) as degree pairs in
    [0, 360); a span through 0 is one pair with end < start."""
    if len(lo) == 0:
        return []
    order = np.argsort(lo)
    spans = []
    gap = math.radians(MERGE_GAP_DEG)
    for a, b in zip(lo[order], hi[order]):
        if spans and a <= spans[-1][1] + gap:
            spans[-1][1] = max(spans[-1][1], b)
        else:
            spans.append([a, b])
    full = 2 * math.pi
    if len(spans) > 1 and spans[-1][1] + gap >= full + spans[0][0]:
        spans[0][0] = spans[-1][0] - full
        spans.pop()
    if len(spans) == 1 and spans[0][1] - spans[0][0] >= full - gap:
        return [(0.0, 360.0)]
    return [(math.degrees(a) % 360.0, math.degrees(b) % 360.0 if b < full else 360.0)
            for a, b in spans]
