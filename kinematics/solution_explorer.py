# SPDX-License-Identifier: GPL-3.0-or-later
"""Explorer of the one-parameter families of cubic motions through four poses.

Four poses admit one or two real families of cubic motions (kinematics.interpolation,
CubicFamily); each member C = family.curve(lam) that factorizes gives an overconstrained
6R.  explore_solutions samples every family in its parameter lam, builds the 6R of each
member and rates it, so that a user can pick the linkage to build.

Sampling: `samples` members in all, shared evenly among the families: n = ceil(samples /
families) values of lam per family, lam = c tan(phi) with phi the midpoints of n equal
cells of (-pi/2, pi/2) -- spread over the whole real line, dense where the
poses are -- and the one nearest phi = 0 replaced by lam = Fraction(0) exactly (the default
member: exact input then gives the exact curve, e.g. Eq. 5 from the paper's Eq. 4 poses).
c is the spread max t_i - min t_i of the family's parameters (the curve parameters at which
poses 1..3 are reached; pose 0 at t = inf).  Values the family refuses (too close to the
parameter of a pose or to its excluded value: InterpolationError) are left out and listed
in SolutionTable.skipped.

Criteria of a member whose curve factorizes into a closed 6R (DESIGN.md's conventions:
joint 0 drives, its angle theta is 0 at t = inf, the home pose 0):

* size (mm): sum over the joints of |a_i| + |d_i| of the DH table (physical.dh_parameters),
  times `scale` (mm per unit);
* total_rotation (radians in [0, 2 pi)): the driving angle at the parameter t_3 of the last
  pose, i.e. how far joint 0 turns from pose 0 to the last pose in the direction of motion;
* fairness (mm^2 per radian^3): the integral over one cycle of |d^2 p / d theta^2|^2
  d theta, p the path (mm) of the origin of the frame the poses describe, C(t) applied to
  the origin: how much the tool's path bends and how unevenly it is run through as joint 0
  turns evenly (smaller is smoother);
* clearance (mm, only with clearance=True): the certified lower bound of the clearance of
  the printed bodies over the cycle (kinematics.clearance) for the mechanism's default
  physical model (get_design(scale), default joint length) and the physical cells given.
"""

import collections.abc
import csv
import math
import operator
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Optional

import numpy as np

from .atomic_file import write_atomically
from .bodies import PhysicalParameters, link_dimensions
from .clearance import body_model, clearance as certified_clearance
from .curve import RationalCurve
from .factorization import FactorizationProvider
from .interpolation import InterpolationError, MotionInterpolation
from .limits import MAX_MAGNITUDE, real_number
from .mechanism import RationalMechanism
from .physical import dh_parameters

__all__ = ["SolutionMember", "SolutionTable", "explore_solutions", "member_clearance",
           "family_parameters",
           "fairness", "CRITERIA", "MAX_SAMPLES"]

#: The criteria a table can rank by; "clearance" only when it was computed.
CRITERIA = ("size", "total_rotation", "fairness", "clearance")
#: Criteria for which the largest value is the best (the others: the smallest).
_LARGEST_IS_BEST = frozenset({"clearance"})
#: Most members of one exploration (a member takes about 5 ms: MAX_SAMPLES about 10 s).
MAX_SAMPLES = 2000
#: First line of a table's CSV file (the format's version).
CSV_HEADER = "# rational-linkages solution table v1"
#: Fewest and most samples of the driving angle for the fairness integral.
FAIRNESS_MIN_SAMPLES = 64
FAIRNESS_MAX_SAMPLES = 2 ** 18
#: Relative accuracy aimed at by the fairness integral, and the agreement required of the
#: half grid (see fairness).
FAIRNESS_RTOL = 1e-6
FAIRNESS_HALF_GRID_RTOL = 0.1


@dataclass(frozen=True, eq=False)
class SolutionMember:
    """One member of a family: lam (float) and its curve; mechanism the closed 6R (None if
    the curve does not factorize into one: factorizable False and error says why); size
    (mm), total_rotation (rad), fairness (mm^2/rad^3) and clearance (mm) as in the module
    docstring, None where not computed (for a factorizable member, notes says why)."""

    family: int
    lam: float
    curve: RationalCurve = field(repr=False)
    mechanism: Optional[RationalMechanism] = field(repr=False)
    factorizable: bool
    error: Optional[str]
    size: Optional[float]
    total_rotation: Optional[float]
    fairness: Optional[float]
    clearance: Optional[float] = None
    notes: Optional[str] = None

    def row(self):
        """The member as a JSON-safe dict (no curve, no mechanism)."""
        return {"family": self.family, "lam": self.lam, "factorizable": self.factorizable,
                "error": self.error, "size": self.size, "total_rotation": self.total_rotation,
                "fairness": self.fairness, "clearance": self.clearance, "notes": self.notes}


class SolutionTable(collections.abc.Sequence):
    """The members of every family, family 0 first, each family in increasing lam.

    A sequence (len, iteration, indexing).  families: the CubicFamily objects; skipped:
    (family, lam, reason) of the lambda values the family refused; scale (mm per unit);
    criteria: the criteria best_by accepts.
    """

    def __init__(self, members, families, skipped, scale, with_clearance):
        self._members = tuple(members)
        self.families = tuple(families)
        self.skipped = tuple(skipped)
        self.scale = scale
        self.criteria = CRITERIA if with_clearance else CRITERIA[:-1]

    def __len__(self):
        return len(self._members)

    def __getitem__(self, index):
        return self._members[index]

    def __repr__(self):
        good = sum(m.factorizable for m in self._members)
        return (f"SolutionTable({len(self)} members in {len(self.families)} families, "
                f"{good} factorizable, {len(self.skipped)} lambda values skipped)")

    def best_by(self, criterion):
        """The factorizable member with the smallest size, total_rotation or fairness, or
        the largest clearance; ValueError for an unknown criterion, for clearance when it
        was not computed, and when no member has a value."""
        if criterion not in CRITERIA:
            raise ValueError(f"unknown criterion {criterion!r:.40}; the criteria are "
                             f"{', '.join(CRITERIA)}")
        if criterion not in self.criteria:
            raise ValueError("the clearance was not computed: explore with clearance=True")
        rated = [m for m in self._members
                 if m.factorizable and getattr(m, criterion) is not None]
        if not rated:
            raise ValueError(f"no member has a {criterion} (none factorizes into a 6R"
                             + (" with a valid physical model" if criterion == "clearance"
                                else "") + ")")
        sign = -1.0 if criterion in _LARGEST_IS_BEST else 1.0
        return min(rated, key=lambda m: sign * getattr(m, criterion))

    def rows(self):
        """One JSON-safe dict per member (SolutionMember.row), in table order."""
        return [m.row() for m in self._members]

    def write_csv(self, path):
        """Write rows() as CSV (first line CSV_HEADER, then the column names; empty cells
        for missing values), atomically: a failed write leaves the old file.  Returns the
        path."""
        rows = self.rows()
        names = list(rows[0]) if rows else []

        def write(tmp):
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                fh.write(CSV_HEADER + "\n")
                out = csv.writer(fh)
                out.writerow(names)
                out.writerows(["" if row[n] is None else row[n] for n in names]
                              for row in rows)
        return write_atomically(path, write)

    def member(self, family, lam):
        """The member of `family` (index) whose lam is nearest to `lam`."""
        if isinstance(family, (bool, np.bool_)):
            raise ValueError("family must be an index, not a bool")
        try:
            family = operator.index(family)
        except TypeError:
            raise ValueError(f"family must be an index, got {family!r:.20}") from None
        lam = real_number(lam, "lam")
        candidates = [m for m in self._members if m.family == family]
        if not candidates:
            raise ValueError(f"no member of family {family} (the table has families "
                             f"0..{len(self.families) - 1})")
        return min(candidates, key=lambda m: abs(m.lam - lam))


def family_parameters(family, samples):
    """The lambda values explored in a family (module docstring): Fraction(0) and floats,
    in increasing order."""
    params = [float(t) for t in family.parameters]
    spread = max(params) - min(params)
    phi = -math.pi / 2 + math.pi * (np.arange(samples) + 0.5) / samples
    lams = list(spread * np.tan(phi))
    lams[int(np.argmin(np.abs(phi)))] = Fraction(0)
    return lams


def fairness(curve, mechanism, scale=1.0):
    """Integral over one cycle of the driving angle theta of |d^2 p / d theta^2|^2 d theta
    (mm^2 per radian^3), p(theta) = C(t(theta)) applied to the origin, in mm (mechanism
    units times `scale`): the path of the tool point that the poses' frame origin marks
    (curve C, as interpolated; the mechanism's own tool link, C L^-1, marks another one),
    t(theta) the driving joint's parameter of `mechanism` (whose motion C must be).  None
    when more than FAIRNESS_MAX_SAMPLES samples would be needed (below).

    Why uniform samples and FFT differentiation are accurate: with w = cot(theta / 2) and
    z = e^(i theta), the curve parameter is t = h0 + omega w (the driving joint's factor),
    and p(theta) is a rational function of z without poles on |z| = 1 (C(t) is a rigid motion
    for every real t, or it would not factorize).  So p is analytic and 2 pi periodic, and
    its Fourier coefficients decay geometrically, |c_k| ~ rho^|k|, rho < 1 the largest
    min(|z|, 1/|z|) over the poles z: the (simple) roots h0_k +- i omega_k of the norm
    polynomial, one pair per joint factor, mapped by z = (w + i) / (w - i) (the driving
    factor's own map to z = 0 and inf: no pole).  Spectral differentiation multiplies c_k by
    -k^2 and, by Parseval, the integral is 2 pi sum k^4 |c_k|^2 -- exact for the sampled
    Fourier series, so the only error is the aliased and dropped tail: with M samples and
    x = M ln(1 / rho) >= 4 (past the peak of k^4 rho^2k) its relative size is about
    x^4 e^-x / 24, falling geometrically in M.  M is the smallest power of two that brings
    this estimate to FAIRNESS_RTOL.  A posteriori check: the M / 2 samples among them
    (estimate (x/2)^4 e^(-x/2) / 24, below 1 %) must agree to FAIRNESS_HALF_GRID_RTOL, or M
    doubles.  Beyond FAIRNESS_MAX_SAMPLES (rho within about 25 / FAIRNESS_MAX_SAMPLES of 1:
    while joint 0 turns by about 1 - rho radians another joint turns through most of its
    turn, a near-degenerate drive whose fairness is huge) the result is None.  Vectorised:
    one pass per M, no loop over the samples.
    """
    scale = real_number(scale, "scale (mm per unit)", 0.0, MAX_MAGNITUDE, low_open=True)
    coeffs = np.asarray(curve.coeffs, dtype=float)
    h0, omega = mechanism.factorizations[0].rotation_data()
    samples = _fairness_samples(h0, omega)
    while samples is not None and samples <= FAIRNESS_MAX_SAMPLES:
        p = _origin_path(coeffs, h0[0], omega[0], samples) * scale
        value = _bending_integral(p)
        if abs(value - _bending_integral(p[:, ::2])) <= FAIRNESS_HALF_GRID_RTOL * value:
            return value
        samples *= 2
    return None


def _translation_polynomials(coeffs):
    """(4, 2n+1) coefficients (highest first) of -2 vec(b a*) (rows x, y, z) and |a|^2 for
    C = a + eps b of degree n: the translation of C(t) is their ratio."""
    a, b = coeffs[:4], coeffs[4:]

    def product(p, q):
        return np.convolve(a[p] if p < 4 else b[p - 4], a[q] if q < 4 else b[q - 4])

    # vec(b a*) = a0 b_vec - b0 a_vec - b_vec x a_vec, components 1..3 (b_k is row 4 + k)
    rows = [product(0, 4 + i) - product(4, i)
            - (product(4 + j, k) - product(4 + k, j))
            for i, j, k in ((1, 2, 3), (2, 3, 1), (3, 1, 2))]
    return np.array([-2 * r for r in rows] + [sum(product(i, i) for i in range(4))])


def _origin_path(coeffs, h0, omega, samples):
    """(3, samples) positions of the origin moved by C(t) at theta = 2 pi k / samples, with
    t = h0 + omega cot(theta / 2): the translation polynomials evaluated homogeneously,
    sum_j c_j u^(m-j) v^j with u = t sin(theta / 2), v = sin(theta / 2) (the same ratio,
    finite at theta = 0), by Horner's rule in place over all samples at once."""
    polys = _translation_polynomials(coeffs)
    half = np.linspace(0.0, math.pi, samples, endpoint=False)
    v = np.sin(half)
    u = h0 * v + omega * np.cos(half)
    value = np.repeat(polys[:, :1], samples, axis=1)                 # (4, samples)
    power = np.ones(samples)
    for column in polys[:, 1:].T:
        power *= v
        value *= u
        value += column[:, None] * power
    return value[:3] / value[3]


def _bending_integral(p):
    """2 pi / M^2 sum over 0 < |k| < M / 2 of k^4 |P_k|^2, P = FFT of the M samples p (3, M)
    of one period: the integral of |p''|^2 over the period (Parseval)."""
    m = p.shape[1]
    spectrum = np.fft.rfft(p, axis=1)
    k = np.arange(spectrum.shape[1], dtype=float)
    # both signs of k for 0 < k < M / 2; the Nyquist term has no defined derivative
    weight = np.where((k > 0) & (k < m / 2), 2.0, 0.0) * k ** 4
    return 2 * math.pi * float((np.abs(spectrum) ** 2).sum(axis=0) @ weight) / m ** 2


def _fairness_samples(h0, omega):
    """Smallest power of two M >= FAIRNESS_MIN_SAMPLES with x = M ln(1 / rho) >= 4 and
    x^4 e^-x / 24 <= FAIRNESS_RTOL (see fairness); None if above FAIRNESS_MAX_SAMPLES.
    h0, omega per factor of F (MotionFactorization.rotation_data)."""
    w = (h0[1:] - h0[0] + 1j * omega[1:]) / omega[0]
    radius = np.abs((w + 1j) / (w - 1j))
    rho = float(np.minimum(radius, 1 / radius).max()) if len(w) else 0.0
    if rho == 0:
        return FAIRNESS_MIN_SAMPLES
    decay = -math.log(rho) if rho < 1 else 0.0
    samples = FAIRNESS_MIN_SAMPLES
    while samples <= FAIRNESS_MAX_SAMPLES:
        x = samples * decay
        if x >= 4 and 4 * math.log(x) - x - math.log(24) <= math.log(FAIRNESS_RTOL):
            return samples
        samples *= 2
    return None


def _physical(physical):
    if physical is None:
        return PhysicalParameters()
    if isinstance(physical, PhysicalParameters):
        return physical
    if isinstance(physical, dict):
        try:
            return PhysicalParameters(**physical)
        except TypeError:
            raise ValueError("the physical cells must be named by text") from None
    raise ValueError("physical must be None, a bodies.PhysicalParameters or a dict of its "
                     f"cells, not {type(physical).__name__}")


def _checked_samples(samples):
    if isinstance(samples, (bool, np.bool_)):
        raise ValueError("samples must be a whole number, not a bool")
    try:
        samples = operator.index(samples)
    except TypeError:
        raise ValueError(f"samples must be a whole number, got {samples!r:.20}") from None
    if not 1 <= samples <= MAX_SAMPLES:
        raise ValueError(f"samples must be from 1 to {MAX_SAMPLES} (the cap: lambda values "
                         f"per family), got {samples}")
    return samples


def _checked_poses(poses):
    if isinstance(poses, (str, bytes)) or poses is None:
        raise ValueError("poses must be a sequence of four poses")
    try:
        poses = list(poses)
    except TypeError:
        raise ValueError(f"poses must be a sequence of four poses, not "
                         f"{type(poses).__name__}") from None
    if len(poses) == 3:
        raise ValueError("3 poses give a unique Bennett motion (a quadratic): there is no "
                         "family of solutions to explore; use MotionInterpolation.interpolate")
    if len(poses) != 4:
        raise ValueError(f"exploring solutions needs 4 poses, got {len(poses)}")
    return poses


def _member_of(index, family, lam, curve, scale, physical):
    """SolutionMember of a curve (clearance computed if physical is not None)."""
    try:
        mechanism = RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))
    except ValueError as exc:
        return SolutionMember(index, float(lam), curve, None, False, str(exc), None, None,
                              None)
    dh = dh_parameters(mechanism.joint_axes())
    size = scale * float(np.abs(dh[:, :2]).sum())
    total_rotation = mechanism.angle_from_t(float(family.parameters[-1]))
    notes = []
    smoothness = fairness(curve, mechanism, scale)
    if smoothness is None:
        notes.append(f"fairness: needs more than {FAIRNESS_MAX_SAMPLES} samples (joint 0 "
                     "barely turns while another joint turns fast)")
    value = None
    if physical is not None:
        try:
            value = float(member_clearance(mechanism, scale, physical).lower_bound)
        except ValueError as exc:
            notes.append(f"clearance: {exc}")
    return SolutionMember(index, float(lam), curve, mechanism, True, None, size,
                          total_rotation, smoothness, value, "; ".join(notes) or None)


def member_clearance(mechanism, scale, physical=None, joint_length=41.0):
    """The certified clearance (kinematics.clearance.ClearanceResult, mm) of a member's 6R
    printed at `scale` (mm per unit) with its default connection points fitted to
    `joint_length` (mm) and the physical cells `physical` (as for explore_solutions)."""
    design = mechanism.get_design(scale, joint_length)
    dims = link_dimensions(design.dh, design.connection_points, _physical(physical))
    return certified_clearance(mechanism, scale, body_model(mechanism, scale, dims))


def explore_solutions(poses, samples=200, scale=1.0, clearance=False, physical=None):
    """SolutionTable of the cubic motions through four poses (module docstring).

    poses: four poses as for MotionInterpolation.interpolate (pose 0 reached at t = inf);
    samples: how many members (1..MAX_SAMPLES), shared evenly among the families (each
    gets ceil(samples / families) lambda values, lambda = 0 among them); scale: mm per
    unit of the poses;
    clearance: also compute the certified clearance of each 6R's printed bodies (about 50 ms
    a member); physical: the physical cells for it (bodies.PhysicalParameters or a dict;
    None: defaults).  ValueError (InterpolationError for the poses) for bad input.
    """
    poses = _checked_poses(poses)
    samples = _checked_samples(samples)
    scale = real_number(scale, "scale (mm per unit)", 0.0, MAX_MAGNITUDE, low_open=True)
    if not isinstance(clearance, (bool, np.bool_)):
        raise ValueError(f"clearance must be True or False, got {clearance!r:.20}")
    physical = _physical(physical)
    families = MotionInterpolation.interpolate(poses, all_solutions=True)
    per_family = -(-samples // len(families))
    members, skipped = [], []
    for index, family in enumerate(families):
        for lam in family_parameters(family, per_family):
            try:
                curve = family.curve(lam)
            except InterpolationError as exc:
                skipped.append((index, float(lam), str(exc)))
                continue
            members.append(_member_of(index, family, lam, curve, scale,
                                      physical if clearance else None))
    return SolutionTable(members, families, skipped, scale, bool(clearance))
