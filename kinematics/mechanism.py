# SPDX-License-Identifier: GPL-3.0-or-later
"""Single-loop 2n-R linkages from two factorizations C = F1...Fn = G1...Gn.

Loop order (DESIGN.md): joints F1, ..., Fn, Gn, ..., G1, numbered 0..N-1 (N = 2n).  Link i
carries joints i and i+1 (mod N).  Link N-1 (joints G1 and F1) is the fixed base; link n-1
(joints Fn and Gn) is the tool, whose pose is C(t).  Link i < n-1 moves with F1...F(i+1),
link i > n-1 with G1...G(N-1-i).  t = inf is the home configuration; the driving joint is
joint 0 (F1), with t - h0 = omega cot(theta/2).

Tool frame: tool_pose(t) = L(t) T, L(t) the tool link's pose (the unit-primal C(t) = F1...Fn)
and T the tool offset, the tool frame's pose relative to the tool link (its pose at home, in
the base frame's coordinates and the mechanism's units).  The choices (TOOL_FRAMES): "curve"
(the default, T = 1: the frame C(t) moves), "common_normal_middle" (origin at the middle of
the tool link's common normal, from joint n-1 to joint n; x along that normal, z along joint
n-1, y = z x x: the tool link's DH frame moved half-way along its x axis; for parallel axes
the normal of physical.link_frames at home, carried along), or any pose given by the user
("offset").  curve() is then the tool frame's motion polynomial C(t) T.

Inverse kinematics on the motion (t_from_pose): the distance of two poses P, Q is

    d(P, Q)^2 = 4 sin^2(phi / 2) + (|x_P - x_Q| / length)^2 = |R_P - R_Q|_F^2 / 2 + ...,

phi in [0, pi] the rotation angle of P^-1 Q, x the frames' origins, length a length in the
mechanism's units (default: physical.mechanism_size, the longest common normal, so that
d does not change when the mechanism and the pose are scaled together).  It is a metric on
the rigid motions (Euclidean in the embedding (R / sqrt 2, x / length)), left-invariant (the
base frame does not matter) and, near the motion, d^2 = phi^2 + (|dx| / length)^2 + O(phi^4).
Along the motion d^2 is a rational function of t, so its stationary points are the real
roots of one polynomial, all of which are found (_Chart; see t_from_pose).
"""

import json
import math
import numbers
import os
import re
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from . import collision, physical
from .dual_quaternion import DualQuaternion, dual_quaternion_multiply
from .atomic_file import read_text_file, write_atomically
from .factorization import MotionFactorization
from .bodies import JOINT_STYLES, MAX_LENGTH, PHYSICAL_DEFAULTS
from .curve import RationalCurve, multiply_polynomials
from .limits import (MAX_FILE_BYTES, MAX_MAGNITUDE, MAX_NESTING, check_parameters, float_array,
                     real_number)

__all__ = ["RationalMechanism", "FILE_FORMAT", "FILE_VERSION", "DOCUMENT_FIELDS",
           "check_document", "TOOL_FRAMES", "NearestMotionPose"]

FILE_FORMAT = "rational-linkages-freecad/mechanism"
#: 2: adds the physical model (version 1 files get the default one); 3: adds the optional
#: "document" section (older files have none: a document built from them takes defaults);
#: 4: adds the optional "tool" section, the tool frame (older files: the default "curve").
FILE_VERSION = 4
#: Named tool frames (module docstring); any other tool is a pose given by the user.
TOOL_FRAMES = ("curve", "common_normal_middle")
#: Leading coefficients of the stationary polynomials (scaled to a largest of 1) below this
#: are dropped (_Chart.stationary_roots).
_ROOT_TRIM = 1e-8
#: Newton steps of t_from_pose on each candidate (from roots accurate to about 1e-8).
_REFINEMENTS = 4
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

    def __init__(self, factorizations, tool=None):
        """From two factorizations (MotionFactorization or lists of factors) of one motion
        polynomial; `tool` chooses the tool frame (set_tool)."""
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
        self.set_tool(tool)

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
        """The motion polynomial of the tool frame: C(t) T (T the tool offset).  With the
        default tool frame ("curve") it is the monic C(t) = F1...Fn of the tool link itself
        (exact if the factorizations are), which factorizations[0].curve() always is."""
        if self._tool is None:
            return self._facs[0].curve()
        return self._tool_curve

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
        """Pose of the tool frame, (tool link's pose) times the tool offset (unit primal part):
        C(t) itself with the default tool frame.  A batch for an array t."""
        link = self._link_pose_arrays(t)[self._n - 1]
        if self._tool is None:
            return DualQuaternion._wrap(link)
        return DualQuaternion._wrap(dual_quaternion_multiply(link, self._tool))

    def joint_angles(self, t):
        """Angle of every joint in radians in [0, 2 pi), shape (N,) + shape(t), in closed
        form from the factorization (see kinematics.motion_study.joint_angles)."""
        from .motion_study import joint_angles  # motion_study imports this module
        return joint_angles(self, t)

    # --- tool frame ----------------------------------------------------------------------
    @property
    def tool(self):
        """The tool offset T (a DualQuaternion with unit primal part): the tool frame's pose
        relative to the tool link, so tool_pose(t) = (tool link's pose) T; 1 by default."""
        return DualQuaternion() if self._tool is None else DualQuaternion._wrap(
            self._tool.copy())

    @property
    def tool_frame(self):
        """How the tool frame was chosen: "curve", "common_normal_middle" or "offset"."""
        return self._tool_frame

    def set_tool(self, tool=None):
        """Choose the tool frame: None or "curve" (C(t) itself), "common_normal_middle", or a
        pose relative to the tool link (DualQuaternion, 8 Study parameters, scale free, or
        a 4x4 homogeneous matrix; the mechanism's units).  ValueError for anything else."""
        if tool is None:
            offset, frame = None, "curve"
        elif isinstance(tool, str):
            if tool not in TOOL_FRAMES:
                raise ValueError(f"unknown tool frame {tool!r:.40} (the named frames are "
                                 f"{', '.join(TOOL_FRAMES)}; or give a pose)")
            offset = None if tool == "curve" else self._common_normal_middle()
            frame = tool
        else:
            offset = _unit_poses(tool, "the tool offset")
            if offset.shape != (8,):
                raise ValueError(f"the tool offset must be one pose, got a batch of shape "
                                 f"{offset.shape[:-1]}")
            frame = "offset"
        self._tool, self._tool_frame = offset, frame
        self._tool_curve = None if offset is None else RationalCurve.from_coeffs(
            multiply_polynomials(np.asarray(self._facs[0].curve().coeffs, dtype=float),
                                 offset[:, None]))
        self._charts = None

    def _common_normal_middle(self):
        """Offset of the "common_normal_middle" frame (module docstring), unit primal."""
        k = self._n - 1
        feet0, feet1 = physical.link_frames(self._home_axes)
        _, normals = physical.dh_frames(self._home_axes)
        z = self._home_axes[k, :3]
        x = normals[k]
        rotation = np.column_stack([x, np.cross(z, x), z])
        return DualQuaternion.from_rotation_translation(
            rotation, (feet0[k] + feet1[k]) / 2).array()

    # --- inverse kinematics on the motion ------------------------------------------------
    def t_from_pose(self, pose, length=None):
        """Where the tool frame reaches `pose`, or comes nearest to it: a NearestMotionPose.

        pose: a DualQuaternion, 8 Study parameters (scale free) or a 4x4 homogeneous matrix,
        or a batch of them (..., 8), (..., 4, 4) (results then have the batch shape); it must
        be a rigid motion (on the Study quadric to 1e-10 relative, primal part non-zero).
        The distance is the metric d of the module docstring with `length` (mechanism
        units; None: physical.mechanism_size).  The minimum is global over the whole cycle,
        t = inf (home) included: d^2 along the motion is U / N^2 in tau = cot(theta / 2),
        theta the driving angle (N = |primal of C(t) T|^2 of degree 2n, U of degree 4n), so
        every stationary point is a real root of S = U' N - 2 U N' (degree 6n - 2) or of
        its reversal (the chart sigma = 1 / tau, which holds theta = 0).  The candidates are
        home and all roots of both (eigenvalues of their companion matrices), each refined
        by Newton steps on the distance of the pose itself; the nearest is returned (home
        if it is as near).  ValueError for bad input."""
        targets = _unit_poses(pose, "the pose")
        charts, size = self._ik_charts()
        length = size if length is None else real_number(
            length, "length (mechanism units)", 0.0, MAX_MAGNITUDE, low_open=True)
        batch = targets.shape[:-1]
        psi = _nearest_half_angles(charts, targets.reshape(-1, 8), length)
        t = np.asarray(self.t_from_angle(2.0 * psi), dtype=float).reshape(batch)
        reached = self.tool_pose(t).array()
        # home once more with its exact pose, so that the home pose gives t = inf exactly
        home = self.tool.array()            # = tool_pose(inf)
        at_home = (_pose_distance(home, targets, length)[0]
                   <= _pose_distance(reached, targets, length)[0])
        t = np.where(at_home, np.inf, t)
        reached = np.where(at_home[..., None], home, reached)
        distance, rotation, translation = _pose_distance(reached, targets, length)
        if not batch:
            t, distance, rotation, translation = (float(x) for x in (t, distance, rotation,
                                                                     translation))
        return NearestMotionPose(t, self.angle_from_t(t), distance,
                                 DualQuaternion._wrap(reached), rotation, translation, length)

    def _ik_charts(self):
        """(charts, mechanism size) for t_from_pose (cached): the two charts of the tool
        frame's motion (_motion_charts) and the default length."""
        if self._charts is None:
            h0, omega = self._driver
            self._charts = (_motion_charts(np.asarray(self.curve().coeffs, dtype=float), h0,
                                           omega), physical.mechanism_size(self._home_axes))
        return self._charts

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

    def collision_check(self, parallel=False, records=False, only_links=False,
                        terminate_on_first=False):
        """Sorted curve parameters t (inf = home) where the physical model self-intersects;
        an empty list means collision-free.  records=True gives dicts with the two segments,
        the angle of joint 0 and the contact point; only_links=True checks link segments
        against each other only, terminate_on_first=True stops at the first collision.  See
        kinematics.collision."""
        return collision.collision_check(self, self._connection_points, parallel=parallel,
                                         records=records, only_links=only_links,
                                         terminate_on_first=terminate_on_first)

    @staticmethod
    def from_dh(dh, angles=None, **options):
        """The 4R (Bennett) or 6R linkage of a Denavit-Hartenberg table: see
        kinematics.dh_table.mechanism_from_dh."""
        from .dh_table import mechanism_from_dh  # dh_table imports this module
        return mechanism_from_dh(dh, angles, **options)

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
        with the "tool" section unless the tool frame is the default ({"frame":
        "common_normal_middle"} or {"frame": "offset", "offset": 8 Study parameters}), and
        the "document" section if there is one and `document` is true."""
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
        if self._tool_frame != "curve":
            out["tool"] = {"frame": self._tool_frame}
            if self._tool_frame == "offset":
                out["tool"]["offset"] = [float(x) for x in self._tool]
        if document and self._document is not None:
            out["document"] = self.document
        return out

    @classmethod
    def from_dict(cls, data):
        """Inverse of to_dict; ValueError with a reason for anything malformed.  Files of
        versions 1..3 load with the default tool frame (a "tool" entry in them is ignored)."""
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
        if version >= 4 and "tool" in data:
            mechanism.set_tool(_tool_from_section(data["tool"]))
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


# --- tool frame and inverse kinematics: helpers ------------------------------------------

@dataclass(frozen=True, eq=False)
class NearestMotionPose:
    """Result of RationalMechanism.t_from_pose: the tool frame's nearest pose on the motion.

    t: curve parameter (inf: home); angle: driving angle (joint 0, radians in [0, 2 pi), as
    angle_from_t(t)); distance: the metric d (module docstring) from the pose asked for,
    0 up to rounding where that pose is on the motion; pose: tool_pose(t) (DualQuaternion);
    rotation_angle: phi (radians, [0, pi]) and translation_distance: |x_P - x_Q|
    (mechanism units), the two parts of d; length: the length d used (mechanism units).
    For a batch of poses every field but length is an array of the batch's shape (pose a
    batch DualQuaternion)."""

    t: object
    angle: object
    distance: object
    pose: DualQuaternion
    rotation_angle: object
    translation_distance: object
    length: float


def _unit_poses(pose, what):
    """Float Study parameters (..., 8) with unit primal part of a DualQuaternion, 8-vector(s)
    or 4x4 homogeneous matrix (matrices); ValueError naming `what` unless every one is a
    rigid motion (finite, primal part non-zero, on the Study quadric to 1e-10 relative)."""
    if isinstance(pose, DualQuaternion):
        arr = np.asarray(pose.array(), dtype=float)
    else:
        array = isinstance(pose, np.ndarray)
        entries = pose.tolist() if array and pose.dtype == object else pose
        if (pose is None or isinstance(pose, (str, bytes)) or _has_bool(entries)
                or (array and pose.dtype.kind not in "iufO")):
            raise ValueError(f"{what} must be 8 Study parameters, a 4x4 matrix or a "
                             f"DualQuaternion, got {pose!r:.40}")
        arr = float_array(pose, what)
        if arr.ndim >= 2 and arr.shape[-2:] == (4, 4) and arr.size:
            try:
                study = [DualQuaternion.from_matrix(m).array() for m in arr.reshape(-1, 4, 4)]
            except ValueError as exc:
                raise ValueError(f"{what}: {exc}") from None
            arr = np.array(study).reshape(arr.shape[:-2] + (8,))
    if arr.ndim == 0 or arr.shape[-1] != 8 or arr.size == 0:
        raise ValueError(f"{what} must be 8 Study parameters or a 4x4 matrix (or a batch of "
                         f"them), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} has NaN or infinite entries")
    arr = arr / np.maximum(np.abs(arr).max(axis=-1, keepdims=True), 1e-300)  # no overflow
    primal = np.linalg.norm(arr[..., :4], axis=-1, keepdims=True)
    if np.any(primal == 0):
        raise ValueError(f"{what} has a zero primal part: not a rigid motion")
    arr = arr / primal
    dual = np.linalg.norm(arr[..., 4:], axis=-1)
    if np.any(dual > MAX_MAGNITUDE):
        raise ValueError(f"{what}: a translation is above the cap of {MAX_MAGNITUDE:g}")
    residual = np.abs((arr[..., :4] * arr[..., 4:]).sum(axis=-1)) / np.hypot(1.0, dual)
    if np.any(residual > 1e-10):
        raise ValueError(f"{what} is off the Study quadric (p0p4 + p1p5 + p2p6 + p3p7 = "
                         f"{float(residual.max()):.3g} relative): not a rigid motion")
    return arr


def _has_bool(value):
    """True if a (nested) list or tuple holds a bool: True is no Study parameter."""
    if isinstance(value, (bool, np.bool_)):
        return True
    return isinstance(value, (list, tuple)) and any(_has_bool(v) for v in value)


def _tool_from_section(section):
    """The set_tool argument of a file's "tool" section; ValueError naming what is wrong."""
    if not isinstance(section, dict):
        raise ValueError("'tool' must be a JSON object")
    frame = section.get("frame")
    allowed = {"frame", "offset"} if frame == "offset" else {"frame"}
    unknown = sorted(str(k) for k in section if k not in allowed)
    if unknown:
        raise ValueError(f"'tool': unknown field {unknown[0]!r:.60}")
    if frame in TOOL_FRAMES:
        return frame
    if frame != "offset":
        raise ValueError(f"'tool': unknown frame {frame!r:.40} (one of "
                         f"{', '.join(TOOL_FRAMES)}, offset)")
    offset = section.get("offset")
    if not (isinstance(offset, list) and len(offset) == 8 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in offset)):
        raise ValueError("'tool': 'offset' must be 8 numbers (Study parameters)")
    return offset


def _poly_mul(p, q):
    """Products of real polynomials (coefficients highest first on the last axis; the
    leading axes broadcast)."""
    shape = np.broadcast_shapes(p.shape[:-1], q.shape[:-1])
    out = np.zeros(shape + (p.shape[-1] + q.shape[-1] - 1,))
    for i in range(p.shape[-1]):
        out[..., i:i + q.shape[-1]] += p[..., i:i + 1] * q
    return out


def _poly_der(p):
    """Derivatives of polynomials (highest first on the last axis)."""
    degree = p.shape[-1] - 1
    return p[..., :-1] * np.arange(degree, 0, -1)


def _motion_charts(coeffs, h0, omega):
    """The tool frame's motion in the charts tau = cot(theta / 2) = (t - h0) / omega and
    sigma = 1 / tau (theta the driving angle), as two _Chart."""
    in_tau = coeffs[:, :1]
    for k in range(1, coeffs.shape[1]):
        in_tau = _poly_mul(in_tau, np.array([omega, h0]))
        in_tau[:, -1] += coeffs[:, k]
    in_tau = in_tau / np.abs(in_tau).max()
    return [_Chart(p) for p in (in_tau, in_tau[:, ::-1])]


class _Chart:
    """The motion in one chart variable z: Study parameters p (8, n+1) (highest power
    first, scaled: poses are projective), N = |primal|^2 (2n+1,), the origin's numerator V
    (3, 2n+1) (origin V / N, as DualQuaternion.translation), and the parts of d^2 = U / N^2
    that do not depend on the target: N^2, the products primal_i primal_j N (4, 4, 4n+1),
    and the matrix (4n+1, 6n-1) of the linear map U -> S = U' N - 2 U N' without the
    leading coefficient, which cancels (U and N^2 have one degree, 4n)."""

    def __init__(self, p):
        a, b = p[:4], p[4:]
        self.p = p
        self.norm = sum(_poly_mul(a[i], a[i]) for i in range(4))
        self.origin = _ORIGIN_FORM @ _poly_mul(a[:, None, :], b[None, :, :]).reshape(16, -1)
        self.norm_squared = _poly_mul(self.norm, self.norm)
        self.rotation_terms = _poly_mul(_poly_mul(a[:, None, :], a[None, :, :]), self.norm)
        basis = np.eye(len(self.norm_squared))
        self.stationary = (_poly_mul(_poly_der(basis), self.norm)
                           - 2.0 * _poly_mul(basis, _poly_der(self.norm)))[:, 1:]

    def stationary_roots(self, rotations, origins, length):
        """Real parts of all roots of S for K targets (rotations (K, 4) unit, origins
        (K, 3)): (K, 6n - 2)."""
        offset = origins[:, :, None] * self.norm - self.origin
        u = (4.0 * (self.norm_squared - np.einsum("ki,kj,ijm->km", rotations, rotations,
                                                  self.rotation_terms))
             + _poly_mul(offset, offset).sum(axis=1) / length ** 2)
        s = u @ self.stationary
        size = np.abs(s).max(axis=1, keepdims=True)
        s = np.where(size > 0, s / np.where(size > 0, size, 1.0), np.eye(s.shape[1])[0])
        # Leading coefficients below _ROOT_TRIM belong to roots beyond ~1 / _ROOT_TRIM,
        # which the other chart holds near 0; they are dropped (and zeros appended: roots at
        # 0, harmless candidates), as such huge roots would spoil the accuracy of the others.
        m = s.shape[1] - 1
        index = np.arange(m + 1) + np.cumprod(np.abs(s) < _ROOT_TRIM, axis=1).sum(
            axis=1, keepdims=True)
        s = np.where(index <= m, np.take_along_axis(s, np.minimum(index, m), axis=1), 0.0)
        companion = np.zeros((len(s), m, m))
        companion[:, 0, :] = -s[:, 1:] / s[:, :1]
        companion[:, 1:, :-1] = np.eye(m - 1)
        return np.linalg.eigvals(companion).real

    def poses(self, psi):
        """Unit-primal poses (..., 8) at half angles psi (tau = cot psi), evaluated
        homogeneously in (cos psi, sin psi): finite at psi = 0 (home)."""
        n = self.p.shape[1] - 1
        cos, sin = np.cos(psi)[..., None], np.sin(psi)[..., None]
        powers = np.arange(n + 1)
        poses = (cos ** (n - powers) * sin ** powers) @ self.p.T
        return poses / np.linalg.norm(poses[..., :4], axis=-1, keepdims=True)


def _nearest_half_angles(charts, targets, length):
    """psi = theta / 2 in [0, pi) of the nearest motion pose for each target (K, 8), unit
    primal: the best of home and of every root of both charts' S, each refined by Newton
    steps on |e|^2 / 2, e the residual (_residual) of the pose itself (the roots of S, from
    products of polynomials, are less accurate than the poses); derivatives of e by central
    differences, Gauss-Newton where |e|^2 is not convex, a step kept only if it lowers d."""
    rotations = targets[:, :4]
    origins = _origins(targets)
    psi = np.concatenate([np.zeros((len(targets), 1)),
                          np.arctan2(1.0, charts[0].stationary_roots(rotations, origins,
                                                                     length)),
                          np.mod(np.arctan(charts[1].stationary_roots(rotations, origins,
                                                                      length)), math.pi)],
                         axis=1)
    inverses = _inverse_rotation_matrices(rotations)[:, None]
    origins = origins[:, None, :]

    def residual(angles):
        return _residual(charts[0].poses(angles), inverses, origins, length)[0]

    step = 1e-5
    error = residual(psi)
    for _ in range(_REFINEMENTS):
        ahead, behind = residual(psi + step), residual(psi - step)
        slope = (ahead - behind) / (2 * step)
        gauss_newton = (slope * slope).sum(axis=-1)
        newton = gauss_newton + (error * (ahead - 2 * error + behind)).sum(axis=-1) / step ** 2
        curvature = np.where(newton > 0, newton, gauss_newton)
        moved = psi - (error * slope).sum(axis=-1) / np.where(curvature > 0, curvature, 1.0)
        moved = np.mod(np.where(curvature > 0, moved, psi), math.pi)
        moved_error = residual(moved)
        better = (moved_error ** 2).sum(axis=-1) < (error ** 2).sum(axis=-1)
        if not np.any(better):
            break           # the same step again would be no better
        psi = np.where(better, moved, psi)
        error = np.where(better[..., None], moved_error, error)
    best = np.argmin((error ** 2).sum(axis=-1), axis=1)
    return psi[np.arange(len(psi)), best]


def _origin_form():
    """The (3, 16) matrix F of the translation -2 vec(b a*) = 2 (b0 a_vec - a0 b_vec + b_vec x
    a_vec) of a pose a + eps b with unit primal part, as a bilinear form: F (a outer b)."""
    form = np.zeros((3, 4, 4))
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        form[i, 1 + i, 0] = 2.0             # b0 a_i
        form[i, 0, 1 + i] = -2.0            # -a0 b_i
        form[i, 1 + k, 1 + j] = 2.0         # b_j a_k
        form[i, 1 + j, 1 + k] = -2.0        # -b_k a_j
    return form.reshape(3, 16)


_ORIGIN_FORM = _origin_form()


def _origins(poses):
    """Translations (..., 3) of poses (..., 8) with unit primal part (as
    DualQuaternion.translation)."""
    outer = poses[..., :4, None] * poses[..., None, 4:]
    return outer.reshape(outer.shape[:-2] + (16,)) @ _ORIGIN_FORM.T


def _inverse_rotation_matrices(rotations):
    """4x4 matrices (..., 4, 4) of p -> Q* p for unit quaternions Q (..., 4)."""
    w, x, y, z = (rotations[..., i] for i in range(4))
    return np.stack([np.stack([w, x, y, z], -1), np.stack([-x, w, z, -y], -1),
                     np.stack([-y, -z, w, x], -1), np.stack([-z, y, -x, w], -1)], -2)


def _residual(poses, inverses, origins, length):
    """(e, cos(phi / 2)) of poses (..., 8), unit primal, and targets Q given by
    _inverse_rotation_matrices of their unit rotations and their origins (..., 3):
    e (..., 6) = (2 r_vec, (x_P - x_Q) / length), r = +-Q* P_primal with r_0 >= 0, so
    |e| = d (module docstring) and |r_vec| = sin(phi / 2)."""
    relative = (inverses @ poses[..., :4, None])[..., 0]
    sign = np.where(relative[..., :1] < 0, -1.0, 1.0)
    return (np.concatenate([2.0 * sign * relative[..., 1:],
                            (_origins(poses) - origins) / length], axis=-1),
            np.abs(relative[..., 0]))


def _pose_distance(poses, targets, length):
    """(d, phi, |x_P - x_Q|) of poses and targets (..., 8), unit primal (module docstring)."""
    error, half_cosine = _residual(poses, _inverse_rotation_matrices(targets[..., :4]),
                                   _origins(targets), length)
    half_sine = np.linalg.norm(error[..., :3], axis=-1) / 2
    return (np.linalg.norm(error, axis=-1), 2.0 * np.arctan2(half_sine, half_cosine),
            np.linalg.norm(error[..., 3:], axis=-1) * length)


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
