# SPDX-License-Identifier: GPL-3.0-or-later
"""Single-loop 2n-R linkages from two factorizations C = F1...Fn = G1...Gn.

Loop order (DESIGN.md): joints F1, ..., Fn, Gn, ..., G1, numbered 0..N-1 (N = 2n).  Link i
carries joints i and i+1 (mod N).  Link N-1 (joints G1 and F1) is the fixed base; link n-1
(joints Fn and Gn) is the tool, whose pose is C(t).  Link i < n-1 moves with F1...F(i+1),
link i > n-1 with G1...G(N-1-i).  t = inf is the home configuration; the driving joint is
joint 0 (F1), with t - h0 = omega cot(theta/2).
"""

import json
import math
import numbers
import os
import re
from fractions import Fraction

import numpy as np

from . import collision, physical
from .dual_quaternion import DualQuaternion, dual_quaternion_multiply
from .atomic_file import read_text_file, write_atomically
from .factorization import MotionFactorization
from .bodies import JOINT_STYLES, MAX_LENGTH, PHYSICAL_DEFAULTS
from .limits import MAX_FILE_BYTES, MAX_MAGNITUDE, MAX_NESTING, check_parameters, real_number

__all__ = ["RationalMechanism", "FILE_FORMAT", "FILE_VERSION", "DOCUMENT_FIELDS",
           "check_document"]

FILE_FORMAT = "rational-linkages-freecad/mechanism"
#: 2: adds the physical model (version 1 files get the default one); 3: adds the optional
#: "document" section (older files have none: a document built from them takes defaults).
FILE_VERSION = 3
#: Fields of the "document" section, each optional, all in the Design sheet's terms: the
#: scale (mm per unit), joint_length (mm, > 0), joint_style (text, one of
#: bodies.JOINT_STYLES), the physical cells of bodies.PHYSICAL_DEFAULTS (mm, >= 0), the
#: printer's bed bed_x, bed_y, bed_z (mm, > 0) and connection_points (N pairs cp0_i, cp1_i,
#: mm).  Lengths are at most bodies.MAX_LENGTH mm either way.  The kinematics checks them
#: but does not use them: they are what a CAD document needs to be rebuilt as it was.
DOCUMENT_FIELDS = (("scale", "joint_length", "joint_style")
                   + tuple(name for name, _, _ in PHYSICAL_DEFAULTS)
                   + ("bed_x", "bed_y", "bed_z", "connection_points"))
CLOSURE_RTOL = 1e-8

_FRACTION_TEXT = re.compile(r"^-?\d+(/\d+)?$")
_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_NOT_BRACKET = re.compile(r"[^][{}]+")


def _factor_values(h, t):
    """Unit-primal values of the linear factors t - h_k: array (..., n, 8) for t of shape (...).

    t = +-inf gives the identity.  h has shape (n, 8) (float).
    """
    tt = check_parameters(t)[..., None]
    finite = np.isfinite(tt)
    vals = np.broadcast_to(-h, tt.shape[:-1] + h.shape).copy()
    vals[..., 0] = np.where(finite, tt, 0.0) - h[:, 0]
    vals = vals / np.abs(vals[..., :4]).max(axis=-1, keepdims=True)  # no overflow at huge t
    vals = vals / np.linalg.norm(vals[..., :4], axis=-1, keepdims=True)
    identity = np.zeros(8)
    identity[0] = 1.0
    return np.where(finite[..., None], vals, identity)


class RationalMechanism:
    """A closed 2n-R linkage built from two factorizations of one motion polynomial."""

    def __init__(self, factorizations):
        try:
            facs = list(factorizations)
        except TypeError:
            raise ValueError("a linkage needs a sequence of two factorizations, got "
                             f"{type(factorizations).__name__}") from None
        if len(facs) != 2:
            raise ValueError(f"a single-loop linkage needs exactly two factorizations, got "
                             f"{len(facs)}")
        facs = [f if isinstance(f, MotionFactorization) else MotionFactorization(f)
                for f in facs]
        if facs[0].degree != facs[1].degree:
            raise ValueError("the two factorizations have different degrees")
        self._check_closure(facs)
        self._facs = facs
        self._F = np.asarray(facs[0].factor_array(), dtype=float)
        self._G = np.asarray(facs[1].factor_array(), dtype=float)
        n = facs[0].degree
        self._home_axes = np.concatenate([facs[0].axes(), facs[1].axes()[::-1]], axis=0)
        h0, omega = facs[0].rotation_data()
        self._driver = (float(h0[0]), float(omega[0]))
        self._n = n
        self._connection_points = physical.default_connection_points(self._home_axes)
        self._document = None

    @staticmethod
    def _check_closure(facs):
        c0, c1 = facs[0].curve().coeffs, facs[1].curve().coeffs
        if facs[0].is_exact and facs[1].is_exact:
            closed = bool(np.all(c0 == c1))
        else:
            c0, c1 = np.asarray(c0, float), np.asarray(c1, float)
            closed = float(np.max(np.abs(c0 - c1))) <= CLOSURE_RTOL * max(
                1.0, float(np.max(np.abs(c0))))
        if not closed:
            raise ValueError("the two factorizations describe different motions: the loop "
                             "does not close")
        a0, a1 = facs[0].axes(), facs[1].axes()
        for k, name in ((0, "first"), (-1, "last")):
            same = np.allclose(a0[k], a1[k], atol=1e-9) or np.allclose(a0[k], -a1[k], atol=1e-9)
            h_same = np.allclose(np.asarray(facs[0].factor_array()[k], float),
                                 np.asarray(facs[1].factor_array()[k], float), atol=1e-12)
            if same and h_same:
                raise ValueError(f"the two factorizations share their {name} factor: the "
                                 "linkage would not be a proper loop")

    # --- structure -----------------------------------------------------------------------
    @property
    def num_joints(self):
        return 2 * self._n

    @property
    def factorizations(self):
        return list(self._facs)

    def curve(self):
        """The (monic) motion polynomial C(t) of the tool link."""
        return self._facs[0].curve()

    # --- configuration -------------------------------------------------------------------
    def t_from_angle(self, theta):
        """Curve parameter t for the angle theta (radians) of joint 0; theta = 0 gives inf."""
        h0, omega = self._driver
        th = check_parameters(theta, "the joint angle")
        if np.any(np.isinf(th)):
            raise ValueError("the joint angle must be finite")
        th = np.mod(th, 2 * math.pi)
        with np.errstate(divide="ignore", over="ignore"):
            half = np.tan(th / 2)
            t = np.where(th == 0, np.inf, h0 + omega / np.where(th == 0, 1.0, half))
        return float(t) if np.ndim(t) == 0 else t

    def angle_from_t(self, t):
        """Angle of joint 0 in [0, 2 pi) for the curve parameter t (inf gives 0)."""
        h0, omega = self._driver
        tt = check_parameters(t)
        finite = np.isfinite(tt)
        theta = np.where(finite, 2 * np.arctan2(omega, np.where(finite, tt, 0.0) - h0), 0.0)
        theta = np.mod(theta, 2 * math.pi)
        return float(theta) if np.ndim(theta) == 0 else theta

    def _link_pose_arrays(self, t):
        """(N, ..., 8) unit-primal poses of the links relative to the base."""
        n, N = self._n, 2 * self._n
        fv = _factor_values(self._F, t)  # (..., n, 8)
        gv = _factor_values(self._G, t)
        poses = [None] * N
        prod = fv[..., 0, :]
        poses[0] = prod
        for i in range(1, n):
            prod = dual_quaternion_multiply(prod, fv[..., i, :])
            poses[i] = prod
        identity = np.zeros_like(prod)
        identity[..., 0] = 1.0
        poses[N - 1] = identity
        prod = identity
        for k in range(1, n):  # link N-1-k moves with G1...Gk
            prod = gv[..., 0, :] if k == 1 else dual_quaternion_multiply(prod, gv[..., k - 1, :])
            poses[N - 1 - k] = prod
        return poses

    def link_poses(self, t=np.inf):
        """Poses of links 0..N-1 relative to the base link (list of N DualQuaternion).

        t may be an array: each DualQuaternion then holds a batch of shape t.shape.
        Poses are scaled to unit primal part.
        """
        return [DualQuaternion._wrap(p) for p in self._link_pose_arrays(t)]

    def joint_axes(self, t=None):
        """Pluecker coordinates (unit direction, moment) of the joint axes in loop order.

        Shape (N, 6) for a scalar t (None: home configuration t = inf), (..., N, 6) for an
        array t.
        """
        if t is None:
            return self._home_axes.copy()
        poses = self._link_pose_arrays(t)
        n, N = self._n, 2 * self._n
        carriers = [poses[N - 1]] + poses[:n - 1] + poses[n:N]
        # joint j < n moves with link j-1 (base for j = 0); joint j >= n with link j.
        stacked = np.stack(carriers, axis=-2)  # (..., N, 8)
        return DualQuaternion._wrap(stacked).act_on_line(self._home_axes)

    def tool_pose(self, t):
        """C(t) of the tool link (unit primal part)."""
        return self.link_poses(t)[self._n - 1]

    def joint_angles(self, t):
        """Angle of every joint in radians in [0, 2 pi), shape (N,) + shape(t), in closed
        form from the factorization (see kinematics.motion_study.joint_angles)."""
        from .motion_study import joint_angles  # motion_study imports this module
        return joint_angles(self, t)

    # --- physical model ------------------------------------------------------------------
    @property
    def connection_points(self):
        """(N, 2) array: cp0_i along axis i, cp1_i along axis i+1, from the feet of link i's
        common normal, in the mechanism's units (a copy; see kinematics.physical)."""
        return self._connection_points.copy()

    def set_connection_point(self, link, which, value):
        """Set cp0 (which=0) or cp1 (which=1) of a link (mechanism units)."""
        if (not isinstance(link, numbers.Integral) or isinstance(link, bool)
                or not 0 <= link < self.num_joints or which not in (0, 1)):
            raise ValueError(f"no connection point ({link}, {which}) on a "
                             f"{self.num_joints}R linkage")
        cp = self._connection_points.copy()
        try:
            cp[link, which] = value
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"a connection point must be a number, got {value!r:.40}") from None
        self._connection_points = physical.check_connection_points(self._home_axes, cp)

    def set_connection_points(self, values):
        """Replace all connection points: an (N, 2) array (mechanism units)."""
        self._connection_points = physical.check_connection_points(self._home_axes,
                                                                   values).copy()

    def reset_physical_model(self):
        """Back to the default connection points."""
        self._connection_points = physical.default_connection_points(self._home_axes)

    def segments(self, t=None):
        """Physical line model at t (None: home): list of (kind, index, P, Q) in loop order,
        joint j (from link j-1's end to link j's end on axis j) then link j.  P and Q are
        3-vectors, or arrays (..., 3) for an array t."""
        tt = np.inf if t is None else t
        P, Q = physical.segment_points(self._home_axes, self._connection_points)
        poses = self._link_pose_arrays(tt)
        N = self.num_joints
        out = []
        for j in range(N):
            here = DualQuaternion._wrap(poses[j])
            before = DualQuaternion._wrap(poses[j - 1])
            out.append(("joint", j, before.act_on_point(Q[j - 1]), here.act_on_point(P[j])))
            out.append(("link", j, here.act_on_point(P[j]), here.act_on_point(Q[j])))
        return out

    def collision_check(self, parallel=False, records=False):
        """Sorted curve parameters t (inf = home) where the physical model self-intersects;
        an empty list means collision-free.  records=True gives dicts with the two segments,
        the angle of joint 0 and the contact point.  See kinematics.collision."""
        return collision.collision_check(self, self._connection_points, parallel=parallel,
                                         records=records)

    def get_design(self, scale=1.0, joint_length=41.0):
        """Denavit-Hartenberg parameters and connection points in mm (see physical.Design):
        lengths times `scale`, connection points fitted to joint segments of `joint_length`
        mm (None: the physical model's joint segments as they are)."""
        return physical.design(self._home_axes, self._connection_points, scale, joint_length)

    # --- persistence ---------------------------------------------------------------------
    @property
    def document(self):
        """The file's "document" section (a dict of DOCUMENT_FIELDS, checked, as floats,
        text and lists) or None: carried along, never used by the kinematics."""
        return None if self._document is None else json.loads(json.dumps(self._document))

    def set_document(self, section):
        """Set the "document" section (None: none); ValueError naming a bad field."""
        self._document = None if section is None else check_document(section,
                                                                      self.num_joints)

    def to_dict(self, document=True):
        """JSON-safe description (floats exact via repr; exact factors as 'p/q' strings);
        with the "document" section if there is one and `document` is true."""
        def number(x):
            if isinstance(x, Fraction):
                return str(x) if x.denominator != 1 else str(x.numerator)
            return float(x)
        out = {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "factorizations": [[[number(x) for x in h] for h in f.factor_array()]
                               for f in self._facs],
            "physical_model": {"connection_points": self._connection_points.tolist()},
        }
        if document and self._document is not None:
            out["document"] = self.document
        return out

    @classmethod
    def from_dict(cls, data):
        """Inverse of to_dict; ValueError with a reason for anything malformed."""
        if not isinstance(data, dict):
            raise ValueError("a mechanism description must be a JSON object")
        if data.get("format") != FILE_FORMAT:
            raise ValueError(f"not a mechanism description (format {data.get('format')!r}, "
                             f"expected {FILE_FORMAT!r})")
        version = data.get("version")
        if not isinstance(version, int) or isinstance(version, bool):
            raise ValueError("mechanism description has no integer 'version'")
        if version > FILE_VERSION or version < 1:
            raise ValueError(f"mechanism description version {version} is not supported "
                             f"(this program reads versions 1..{FILE_VERSION})")
        facs = data.get("factorizations")
        if not isinstance(facs, list) or len(facs) != 2:
            raise ValueError("'factorizations' must be a list of two factorizations")
        parsed = []
        for fi, f in enumerate(facs):
            if not isinstance(f, list) or not f:
                raise ValueError(f"factorization {fi} must be a non-empty list of factors")
            factors = []
            for hi, h in enumerate(f):
                if not isinstance(h, list) or len(h) != 8:
                    raise ValueError(f"factor {hi} of factorization {fi} must be a list of 8 "
                                     "numbers")
                factors.append([_parse_number(x, f"factor {hi} of factorization {fi}")
                                for x in h])
            parsed.append(MotionFactorization(factors))
        mechanism = cls(parsed)
        if version >= 2:
            model = data.get("physical_model")
            if not isinstance(model, dict) or "connection_points" not in model:
                raise ValueError("'physical_model' must be an object with 'connection_points'")
            cps = model["connection_points"]
            if not (isinstance(cps, list) and len(cps) == mechanism.num_joints and all(
                    isinstance(row, list) and len(row) == 2 and all(
                        isinstance(x, (int, float)) and not isinstance(x, bool) for x in row)
                    for row in cps)):
                raise ValueError(f"'connection_points' must be {mechanism.num_joints} pairs "
                                 "of numbers")
            mechanism.set_connection_points(cps)
        if version >= 3 and "document" in data:
            mechanism.set_document(data["document"])
        return mechanism

    def save(self, path):
        """Write the mechanism as versioned JSON, atomically: the file at `path` is the old
        one or the complete new one, never a partial file, also when writing fails (then
        OSError names the path) or two saves run at once."""
        text = json.dumps(self.to_dict(), indent=1) + "\n"

        def write(tmp):
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(text)
        write_atomically(path, write)

    @classmethod
    def from_saved_file(cls, path):
        """Read a file written by save(); ValueError for malformed or unsupported files
        (also: not a regular file, above limits.MAX_FILE_BYTES, JSON nested deeper than
        limits.MAX_NESTING); OSError naming the path when it cannot be read."""
        path = os.fspath(path)
        text = read_text_file(path, MAX_FILE_BYTES, "mechanism file")
        try:
            data = _load_json(text)
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def _load_json(text):
    """json.loads with the nesting capped at MAX_NESTING (checked before parsing, so deep
    nesting cannot exhaust the stack); ValueError for bad JSON."""
    brackets = _NOT_BRACKET.sub("", _JSON_STRING.sub("", text)).encode("ascii")
    steps = np.frombuffer(brackets, dtype=np.uint8)
    opening = (steps == ord("[")) | (steps == ord("{"))
    deepest = int(np.cumsum(np.where(opening, 1, -1)).max()) if steps.size else 0
    if deepest > MAX_NESTING:
        raise ValueError(f"not a valid mechanism file (JSON nested {deepest} deep, the cap is "
                         f"{MAX_NESTING})")
    try:
        return json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"not a valid mechanism file (JSON error: {exc})") from None


def check_document(section, num_joints):
    """A "document" section of a mechanism with num_joints joints checked (see
    DOCUMENT_FIELDS): a new dict of floats, the joint_style text and connection_points as a
    list of [cp0, cp1]; ValueError naming the field that is unknown or bad."""
    if not isinstance(section, dict):
        raise ValueError("'document' must be a JSON object")
    unknown = sorted(str(k) for k in section if k not in DOCUMENT_FIELDS)
    if unknown:
        raise ValueError(f"document: unknown field {unknown[0]!r:.60} (the fields are "
                         f"{', '.join(DOCUMENT_FIELDS)})")
    out = {}
    for name, value in section.items():
        what = f"document field {name!r}"
        if name == "scale":
            out[name] = real_number(value, f"{what} (mm per unit)", 0.0, MAX_MAGNITUDE,
                                    low_open=True)
        elif name == "joint_style":
            if not isinstance(value, str) or value not in JOINT_STYLES:
                raise ValueError(f"{what} must be one of {', '.join(JOINT_STYLES)}, got "
                                 f"{value!r:.40}")
            out[name] = value
        elif name == "connection_points":
            if not (isinstance(value, list) and len(value) == num_joints
                    and all(isinstance(row, list) and len(row) == 2 for row in value)):
                raise ValueError(f"{what} must be {num_joints} pairs of numbers (mm)")
            out[name] = [[real_number(x, f"{what}: cp{w}_{i} (mm)", -MAX_LENGTH, MAX_LENGTH)
                          for w, x in enumerate(row)] for i, row in enumerate(value)]
        else:
            positive = name == "joint_length" or name.startswith("bed_")
            out[name] = real_number(value, f"{what} (mm)", 0.0, MAX_LENGTH, low_open=positive)
    return out


def _parse_number(x, where):
    if isinstance(x, bool):
        raise ValueError(f"{where}: {x!r} is not a number")
    if isinstance(x, int):
        return Fraction(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise ValueError(f"{where}: {x!r} is not finite")
        return x
    if isinstance(x, str) and _FRACTION_TEXT.match(x):
        try:
            return Fraction(x)
        except ZeroDivisionError:
            raise ValueError(f"{where}: {x!r} has a zero denominator") from None
    raise ValueError(f"{where}: {x!r} is not a number")
