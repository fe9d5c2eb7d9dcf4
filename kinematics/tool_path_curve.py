# SPDX-License-Identifier: GPL-3.0-or-later
"""The exact trajectory of a tool point over the full cycle as a closed NURBS curve.

A point x fixed in the tool frame moves along X(t) = C_eps x C* / (C C*) (the pose action of
DESIGN.md, as DualQuaternion.act_on_point), C(t) the motion polynomial of degree n: a
rational curve of degree 2n whose weight C C* = |primal|^2 is positive for every real t.

The driving angle theta (joint 0, t - h0 = omega cot(theta/2)) runs once around 0..2 pi
while t runs over the whole projective line.  In homogeneous coordinates (T0, T1), t =
T1 / T0, the half angle psi = theta / 2 gives (T0, T1) = (sin psi, h0 sin psi + omega cos
psi).  The cycle is cut into arcs [theta_a, theta_b] of the driving angle, each one
rational Bezier segment of degree 2n: on it (cos psi, sin psi) runs along the chord from
psi_a to psi_b, a Moebius map of the local parameter lam in [0, 1], so the degree stays 2n:

    theta(lam) = theta_m + 2 atan((2 lam - 1) tan((theta_b - theta_a) / 4)),

theta_m the middle of the arc.  The Bernstein coefficients of C on a segment are its
blossom at the segment's ends; those of X follow by Bernstein products.

The Bernstein weights of an arc tend to the (positive) values of C C* as the arc shrinks,
but on a long arc some may be small or negative: the cycle starts as four arcs of 90
degrees, and an arc whose weights are not all above MIN_WEIGHT_RATIO times its largest is
split in two (more Bezier segments), up to MAX_SEGMENTS.  The margin keeps the poles near
the curve (a tiny weight puts its pole far out, and OCC bounds a curve by its poles); the
paper's Bennett needs the four arcs, its 6R twelve.  The knot spacing of
an arc is its chord 2 sin((theta_b - theta_a) / 2), all scaled so that the parameter runs
over [0, 2 pi] like the angle: then dtheta/du is the same on both sides of every knot and
the curve is C1 (as a point function of u; not C2), also across the seam at theta = 0,
although its interior knots have multiplicity 2n (the homogeneous curve is only C0 there).
The curve is closed, not periodic: the first and the last pole are the same point.
"""

import math

import numpy as np

from .dual_quaternion import DualQuaternion, dual_quaternion_multiply
from .limits import check_parameters, float_array, real_number

__all__ = ["ToolPathNurbs", "tool_path_nurbs", "point_path_nurbs", "OCC_MAX_DEGREE",
           "MIN_WEIGHT_RATIO", "MAX_SEGMENTS"]

#: The highest degree of an OCC B-spline curve (Geom_BSplineCurve::MaxDegree).
OCC_MAX_DEGREE = 25
#: Smallest Bernstein weight of a segment relative to its largest: smaller ones split it
#: (at 1e-3 a pole of the paper's 6R path lies 2.3 path sizes out, at 0.1 within 0.09).
MIN_WEIGHT_RATIO = 0.1
#: Most Bezier segments of one curve.
MAX_SEGMENTS = 1024
_START_SEGMENTS = 4


class ToolPathNurbs:
    """A closed rational B-spline of degree 2n, as OCC's
    Part.BSplineCurve().buildFromPolesMultsKnots(poles, multiplicities, knots, False,
    degree, weights) takes it.

    poles (P, 3) (the mechanism's units times the scale), weights (P,) positive, knots
    (K+1,) from 0 to 2 pi, multiplicities (K+1,) (degree+1 at the ends, degree inside), and
    breaks (K+1,): the driving angle (radians) at each knot, 0 to 2 pi.  Segment k (poles
    k*degree .. (k+1)*degree) covers the angles breaks[k] .. breaks[k+1].
    """

    def __init__(self, degree, poles, weights, knots, breaks):
        self.degree = degree
        self.poles = poles
        self.weights = weights
        self.knots = knots
        self.breaks = breaks
        mults = np.full(len(knots), degree, dtype=int)
        mults[[0, -1]] = degree + 1
        self.multiplicities = mults

    @property
    def segments(self):
        return len(self.knots) - 1

    @property
    def periodic(self):
        """False: a closed curve whose first and last pole coincide."""
        return False

    def _segment_of(self, values, edges):
        return np.clip(np.searchsorted(edges, values, side="right") - 1, 0, self.segments - 1)

    def parameter_from_angle(self, theta):
        """NURBS parameter u of the driving angle theta (radians, any real: taken mod
        2 pi); an array for an array."""
        th = np.mod(check_parameters(theta, "the driving angle"), 2 * math.pi)
        k = self._segment_of(th, self.breaks)
        a, b = self.breaks[k], self.breaks[k + 1]
        lam = (np.tan((th - (a + b) / 2) / 2) / np.tan((b - a) / 4) + 1) / 2
        u = self.knots[k] + lam * (self.knots[k + 1] - self.knots[k])
        return float(u) if np.ndim(u) == 0 else u

    def angle_from_parameter(self, u):
        """Driving angle (radians, 0..2 pi) at the NURBS parameter u in [0, 2 pi]."""
        uu = self._parameter(u)
        k = self._segment_of(uu, self.knots)
        lam = (uu - self.knots[k]) / (self.knots[k + 1] - self.knots[k])
        a, b = self.breaks[k], self.breaks[k + 1]
        theta = (a + b) / 2 + 2 * np.arctan((2 * lam - 1) * np.tan((b - a) / 4))
        return float(theta) if np.ndim(theta) == 0 else theta

    def _parameter(self, u):
        uu = check_parameters(u, "the NURBS parameter")
        if np.any(uu < self.knots[0]) or np.any(uu > self.knots[-1]):
            raise ValueError(f"the NURBS parameter must lie in [{self.knots[0]:g}, "
                             f"{self.knots[-1]:g}]")
        return uu

    def evaluate(self, u):
        """Points (..., 3) of the curve at parameters u (de Casteljau on the homogeneous
        poles of the segment that holds u)."""
        uu = self._parameter(u)
        k = self._segment_of(uu, self.knots)
        lam = ((uu - self.knots[k]) / (self.knots[k + 1] - self.knots[k]))[..., None]
        index = k[..., None] * self.degree + np.arange(self.degree + 1)
        homogeneous = np.concatenate([self.poles * self.weights[:, None],
                                      self.weights[:, None]], axis=1)[index]
        for level in range(self.degree, 0, -1):
            homogeneous = ((1 - lam[..., None]) * homogeneous[..., :level, :]
                           + lam[..., None] * homogeneous[..., 1:level + 1, :])
        point = homogeneous[..., 0, :]
        return point[..., :3] / point[..., 3:]


def tool_path_nurbs(mechanism, scale=1.0, tool_point=(0.0, 0.0, 0.0)):
    """The path of `tool_point` (tool frame, the mechanism's units) of a RationalMechanism
    over the full cycle of its driving joint, as a ToolPathNurbs of degree 2n with poles
    times `scale` (mm per unit for FreeCAD)."""
    h0, omega = mechanism.factorizations[0].rotation_data()
    return point_path_nurbs(mechanism.curve().coeffs, float(h0[0]), float(omega[0]), scale,
                            tool_point)


def point_path_nurbs(coeffs, h0, omega, scale=1.0, tool_point=(0.0, 0.0, 0.0)):
    """The path of a point under the motion polynomial with coefficients `coeffs` (8 x
    (n+1), highest degree first, see RationalCurve) whose driving angle is given by
    t - h0 = omega cot(theta/2), omega > 0.  ValueError for a degree 2n above
    OCC_MAX_DEGREE, a primal part that vanishes on the real line, or bad numbers."""
    c = float_array(coeffs, "the coefficients of C(t)")
    if c.ndim != 2 or c.shape[0] != 8 or c.shape[1] < 2:
        raise ValueError(f"coefficients must be an 8 x (n+1) array with n >= 1, got shape "
                         f"{c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError("the coefficients of C(t) must be finite")
    n = c.shape[1] - 1
    if 2 * n > OCC_MAX_DEGREE:
        raise ValueError(f"a motion of degree {n} moves a point along a curve of degree "
                         f"{2 * n}: OCC's B-splines stop at degree {OCC_MAX_DEGREE}")
    x = float_array(tool_point, "the tool point")
    if x.shape != (3,) or not np.all(np.isfinite(x)):
        raise ValueError("the tool point must be 3 finite numbers")
    h0 = real_number(h0, "h0 of the driving joint")
    omega = real_number(omega, "omega of the driving joint", 0.0, low_open=True)
    scale = real_number(scale, "the scale", 0.0, low_open=True)
    low_first = c[:, ::-1]
    point = DualQuaternion.from_point(x).array()
    arcs = [(2 * math.pi * k / _START_SEGMENTS, 2 * math.pi * (k + 1) / _START_SEGMENTS)
            for k in range(_START_SEGMENTS)]
    done = []
    while arcs:
        if len(done) + len(arcs) > MAX_SEGMENTS:
            raise ValueError(f"the path needs more than {MAX_SEGMENTS} Bezier segments for "
                             "positive weights: its motion is (nearly) singular")
        a, b = arcs.pop(0)
        image = _segment_image(low_first, point, _homogeneous(a, h0, omega),
                               _homogeneous(b, h0, omega))
        weights = image[:, 0]
        if weights.min() > MIN_WEIGHT_RATIO * np.abs(weights).max():
            done.append((a, b, image))
        elif b - a < 1e-9:
            raise ValueError("the primal part of C(t) vanishes on the real line: C is not a "
                             "rigid motion there")
        else:
            arcs[:0] = [(a, (a + b) / 2), ((a + b) / 2, b)]
    done.sort(key=lambda arc: arc[0])
    degree = 2 * n
    images = np.concatenate([done[0][2][:1]] + [image[1:] for _, _, image in done])
    images[-1] = images[0]      # theta = 2 pi is theta = 0 (equal up to rounding)
    weights = images[:, 0]
    poles = images[:, 5:8] / weights[:, None] * scale
    breaks = np.array([done[0][0]] + [b for _, b, _ in done])
    chords = 2 * np.sin(np.diff(breaks) / 2)
    knots = np.concatenate([[0.0], np.cumsum(chords)]) * (2 * math.pi / chords.sum())
    knots[-1] = 2 * math.pi
    return ToolPathNurbs(degree, poles, weights / weights.max(), knots, breaks)


def _homogeneous(theta, h0, omega):
    """(T0, T1) of the driving angle theta: t = T1 / T0 = h0 + omega cot(theta/2)."""
    c, s = math.cos(theta / 2), math.sin(theta / 2)
    return np.array([s, h0 * s + omega * c])


def _segment_image(low_first, point, a, b):
    """Bernstein coefficients (2n+1, 8) of C_eps x C* on the segment whose ends are the
    homogeneous parameters a and b ((T0, T1) pairs; chord in between)."""
    bern = _blossom_coefficients(low_first, a, b)             # (n+1, 8) of C
    left = dual_quaternion_multiply(DualQuaternion(bern).eps_conjugate().array(), point)
    right = DualQuaternion(bern).conjugate().array()
    n = bern.shape[0] - 1
    binom = np.array([math.comb(n, i) for i in range(n + 1)], dtype=float)
    products = dual_quaternion_multiply((left * binom[:, None])[:, None, :],
                                        (right * binom[:, None])[None, :, :])
    out = np.zeros((2 * n + 1, 8))
    for i in range(n + 1):
        out[i:i + n + 1] += products[i]
    return out / np.array([math.comb(2 * n, k) for k in range(2 * n + 1)], dtype=float)[:, None]


def _blossom_coefficients(low_first, a, b):
    """Bernstein coefficients (n+1, 8) of C(T0, T1) = sum_j c_j T1^j T0^(n-j) along the
    chord from a to b: coefficient k is the blossom at (a, ..., a, b, ..., b), k times b."""
    n = low_first.shape[1] - 1
    (a0, a1), (b0, b1) = a, b
    blossom = np.zeros((n + 1, n + 1))
    for k in range(n + 1):
        for j in range(n + 1):
            total = 0.0
            for m in range(max(0, j - (n - k)), min(k, j) + 1):
                total += (math.comb(k, m) * math.comb(n - k, j - m) * b1 ** m
                          * b0 ** (k - m) * a1 ** (j - m) * a0 ** (n - k - j + m))
            blossom[k, j] = total / math.comb(n, j)
    return blossom @ low_first.T
