# SPDX-License-Identifier: GPL-3.0-or-later
"""Side-by-side benchmark of the self-collision check against the reference package.

Run (from the repository root):

    tools/run.sh /usr/bin/python3 benchmarks/bench_collision.py [--repeat N] [--ref-repeat M]
                                                               [--strict-targets]

Ours: `RationalMechanism.collision_check()` of kinematics/, in this process.  Reference:
`RationalMechanism.collision_check()` of rational-linkages 3.0.1 (PyPI, GPL-3.0), in a
subprocess with the interpreter of benchmarks/.venv-reference (built or reused by
bench_core.ensure_reference_venv(); exit status 2 if it cannot be built or run).  The
reference is only called through its public API (REFERENCE_SNIPPET); none of its code is copied.

Inputs: the 6R of the paper's Eq. 4 poses (each package interpolates and factorizes the poses
itself) and the Bennett of Eq. 2 (ours factorizes the non-monic curve, which it normalises
as C L^-1; the reference gets the monic C L^-1, since it would normalise L^-1 C and so use
another tool frame).

The same physical model in both packages.  Ours: per link i, the point P_i on axis i and Q_i on
axis i+1 (kinematics.physical.segment_points).  The reference keeps, per joint of each of its two
factorizations, a pair of points on the axis at home (MotionFactorization.linkage[k].points,
set with set_joint_connection_points, then RationalMechanism.update_segments()).  Point 0 of a
joint belongs to the link on the base side, point 1 to the link on the tool side.  With our loop
order F1..Fn, Gn..G1 (N = 2n joints):
    F joint k: (Q_{k-1}, P_k)            G joint k: (P_{N-1-k}, Q_{N-2-k})
This mapping is exact: both models are "any two points on each axis".  Two models are
compared per mechanism:
  * "ours"      our default model, put into the reference with the mapping above;
  * "ref"       the reference's default model (its points at the feet of the axes from the
                origin, joint segments 1e-4 long), read from the reference and put into ours
                via set_connection_points.
Before any timing the script checks that the joint axes agree as lines, in loop order, and that
the segment end points of both models agree at home and at four other angles of joint 0.

Collisions.  The reference returns only the parameters t.  For each of them the script
evaluates the reference's own segments at t (in the reference process) and names the
non-adjacent pairs that touch there (distance <= 1e-9 x the model's size; its roots are that
accurate).  Each contact is then matched with ours by segment pair and configuration.  The
configuration is compared by joint 0's angle (each package converts its own t) and by the
tool pose C(t) (each package evaluates its own curve), not by t.  A reference t at which none
of its own segments touch is a "reference false positive" when, in our model, the nearest
pair also stays apart (farther than our contact tolerance) within +-0.05 deg of joint 0.
These are reported with a diagnosis and do not count as disagreements.  Anything else left
over on either side does.

Exit status: 0 all agree, 1 a cross-check or a collision disagrees, 2 the reference cannot be
built or run, 3 (with --strict-targets) the speed target is missed.
"""

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

# bench_core also puts the repository root on sys.path
from bench_core import (REFERENCE_HEADER, REPO, VENV, ensure_reference_venv,  # noqa: E402
                        line_deviation, run_reference, unit_lines)

if str(REPO / "examples") not in sys.path:
    sys.path.insert(0, str(REPO / "examples"))

from kinematics import FactorizationProvider, MotionInterpolation, RationalMechanism  # noqa: E402
from kinematics.collision import CONTACT_RTOL  # noqa: E402
from kinematics.physical import link_frames, segment_distance, segment_points  # noqa: E402
from paper import bennett_curve, load_examples  # noqa: E402

#: Angles of joint 0 (radians) at which the two models' segments are compared (besides home).
CHECK_ANGLES = [0.7, 2.0, 3.6, 5.5]
#: Segment end points must agree to this, relative to the model's size.
POINT_RTOL = 1e-9
#: A reference t names the pairs whose distance at t (the reference's own segments) is below
#: this, relative to the model's size.  The reference's roots are accurate to ~1e-12 here; a
#: looser value would also name near misses next to its 1e-4 long default joint segments.
IDENT_RTOL = 1e-9
#: An unmatched reference t is a verified false positive of the reference when its own
#: segments are apart there (no pair within IDENT_RTOL) and, in our model, the nearest pair
#: stays farther apart than our own contact tolerance (kinematics.collision.CONTACT_RTOL x
#: size) over +-FP_WINDOW_DEG degrees of joint 0 around it.
FP_RTOL = CONTACT_RTOL
FP_WINDOW_DEG = 0.05  # the reference's roots are accurate to ~1e-10 here
#: Same configuration: joint-0 angles (radians) and unit tool poses agree to these.
ANGLE_TOL = 1e-7
POSE_TOL = 1e-7
#: Speed target for the Eq. 4 6R (issue 4): ours at least this many times faster.
TARGET_RATIO = 100.0


# --------------------------------------------------------------------------------------------
# The reference side: run by the venv's python.  Only public API calls of rational_linkages.
# --------------------------------------------------------------------------------------------

REFERENCE_SNIPPET = REFERENCE_HEADER + r'''
import contextlib, io
from rational_linkages import PointHomogeneous

warnings.simplefilter("ignore")
out = {"versions": VERSIONS, "cases": []}

def euclid(p):
    return np.asarray(p.normalized_euclidean(), dtype=float).tolist()

def at_home(p):
    """A segment end point at t = inf: the ratio of the leading coefficients in t."""
    exprs = [sympy.sympify(x) for x in np.asarray(p.coordinates).tolist()]
    symbols = set().union(*(e.free_symbols for e in exprs))
    if not symbols:
        w = float(exprs[0])
        return [float(e) / w for e in exprs[1:]]
    (t,) = symbols
    polys = [sympy.Poly(e, t) for e in exprs]
    deg = max(q.degree() for q in polys)
    lead = [float(q.coeff_monomial(t ** deg)) for q in polys]
    return [x / lead[0] for x in lead[1:]]

def at_t(p, t):
    return euclid(p.evaluate(float(t)))

for case in inp["cases"]:
    c, m = build(case)
    res = {"name": case["name"], "coeffs": np.asarray(c.coeffs, dtype=float).tolist(),
           "axes": [np.asarray(l.screw, dtype=float).tolist() for l in m.get_screw_axes()],
           "default_points": [[[euclid(p) for p in lk.points] for lk in f.linkage]
                              for f in m.factorizations],
           "models": []}
    for model in case["models"]:
        def prepared():
            _, mm = build(case)
            if model["points"] is not None:
                for f, pts in zip(mm.factorizations, model["points"]):
                    f.set_joint_connection_points(
                        [PointHomogeneous.from_3d_point(np.array(p, dtype=float))
                         for joint in pts for p in joint])
                mm.update_segments()
            return mm
        times = []
        for _ in range(inp["repeat"]):
            mm = prepared()  # a fresh mechanism each time: no cached relative motions
            with contextlib.redirect_stdout(io.StringIO()):
                t0 = time.perf_counter()
                ts = mm.collision_check(pretty_print=False)
                times.append(time.perf_counter() - t0)
        ts = [float(x) for x in ts]
        f0 = mm.factorizations[0]
        segs = [{"id": s.id, "type": s.type, "f": int(s.factorization_idx), "idx": int(s.idx),
                 "home": [at_home(s.point0), at_home(s.point1)]} for s in mm.segments]
        checks = []
        for a in inp["check_angles"]:
            t = float(f0.joint_angle_to_t_param(a))
            checks.append({"angle": a, "t": t,
                           "ends": [[at_t(s.point0, t), at_t(s.point1, t)]
                                    for s in mm.segments]})
        hits = []
        for t in ts:
            hits.append({"t": t, "angle": float(f0.t_param_to_joint_angle(t)),
                         "tool": np.asarray(f0.evaluate(t), dtype=float).tolist(),
                         "ends": [[at_t(s.point0, t), at_t(s.point1, t)]
                                  for s in mm.segments]})
        res["models"].append({"name": model["name"], "times": times, "t": ts,
                              "segments": segs, "checks": checks, "hits": hits,
                              "points_params": [[[float(x) for x in lk.points_params]
                                                 for lk in f.linkage]
                                                for f in mm.factorizations]})
    out["cases"].append(res)

json.dump(out, open(sys.argv[2], "w"))
'''


# --------------------------------------------------------------------------------------------
# The mapping between the two physical models
# --------------------------------------------------------------------------------------------

def ours_to_reference_points(mechanism):
    """Our connection points as the reference's per-joint point pairs:
    [F joints: [(p0, p1), ...], G joints: [(p0, p1), ...]] (home, base frame)."""
    N = mechanism.num_joints
    n = N // 2
    P, Q = segment_points(mechanism.joint_axes(), mechanism.connection_points)
    f = [[Q[(k - 1) % N].tolist(), P[k].tolist()] for k in range(n)]
    g = [[P[N - 1 - k].tolist(), Q[N - 2 - k].tolist()] for k in range(n)]
    return [f, g]


def reference_to_our_connection_points(mechanism, ref_points):
    """Inverse of ours_to_reference_points: (N, 2) connection points cp0_i, cp1_i (signed
    positions along axes i and i+1 from the feet of link i's common normal)."""
    N = mechanism.num_joints
    n = N // 2
    axes = mechanism.joint_axes()
    P, Q = np.zeros((N, 3)), np.zeros((N, 3))
    f, g = (np.asarray(x, float) for x in ref_points)
    for k in range(n):
        Q[(k - 1) % N], P[k] = f[k]
        P[N - 1 - k], Q[N - 2 - k] = g[k]
    f0, f1 = link_frames(axes)
    g_axis = axes[:, :3]
    g_next = g_axis[[(i + 1) % N for i in range(N)]]
    cp = np.stack([((P - f0) * g_axis).sum(1), ((Q - f1) * g_next).sum(1)], axis=1)
    # the points must lie on the axes, or the mapping is not exact
    off = max(float(np.abs(f0 + cp[:, :1] * g_axis - P).max()),
              float(np.abs(f1 + cp[:, 1:] * g_next - Q).max()))
    return cp, off


def our_segment_of(ref_seg, n):
    """(kind, index, reversed) of our segment that is the reference's segment
    (type 'j'/'l', factorization f, index idx); N = 2n."""
    N = 2 * n
    t, f, k = ref_seg["type"], ref_seg["f"], ref_seg["idx"]
    if t == "j":
        return ("joint", k, False) if f == 0 else ("joint", N - 1 - k, True)
    if f == 0:
        return ("link", N - 1, True) if k == 0 else ("link", k - 1, False)
    return ("link", n - 1, False) if k == n else ("link", N - 1 - k, True)


def our_ends(mechanism, t):
    """{(kind, index): (P, Q)} of our model at t (None: home)."""
    return {(kind, i): (np.asarray(p, float), np.asarray(q, float))
            for kind, i, p, q in mechanism.segments(t)}


def non_adjacent_pairs(n_seg):
    return [(i, j) for i in range(n_seg) for j in range(i + 1, n_seg)
            if (j - i) % n_seg not in (1, n_seg - 1)]


def our_order(mechanism):
    N = mechanism.num_joints
    return [(kind, j) for j in range(N) for kind in ("joint", "link")]


def unit_pose(q):
    q = np.asarray(q, float)
    q = q / np.linalg.norm(q[:4])
    k = int(np.argmax(np.abs(q[:4])))
    return q if q[k] >= 0 else -q


def angle_diff(a, b):
    d = (a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


# --------------------------------------------------------------------------------------------

class Checks:
    def __init__(self):
        self.items = []

    def add(self, name, ok, detail=""):
        self.items.append((name, bool(ok), detail))


def compare_model(m, ref_model, checks, label):
    """Check that the two physical models coincide (segment end points at home and at
    CHECK_ANGLES), then match the collisions.  Returns (our records, matched, only ours,
    only reference, reference duplicates, verified reference false positives, size)."""
    n = m.num_joints // 2
    segs = ref_model["segments"]
    mapping = [our_segment_of(s, n) for s in segs]
    names = our_order(m)
    keys = [(kind, i) for kind, i, _ in mapping]
    bijective = sorted(keys) == sorted(names)
    checks.add(f"{label}: the reference's {len(segs)} segments map one-to-one onto ours",
               bijective, ", ".join(f"{s['id']}->{k[0][0]}{k[1]}" for s, k in zip(segs, keys)))
    home = our_ends(m, None)
    pts = np.array([p for pq in home.values() for p in pq])
    size = float(np.ptp(pts, axis=0).max())
    tol = POINT_RTOL * max(1.0, size)

    def deviation(ends_ref, ours):
        worst = 0.0
        for (kind, i, rev), (a, b) in zip(mapping, ends_ref):
            p, q = ours[(kind, i)]
            if rev:
                p, q = q, p
            worst = max(worst, float(np.abs(np.asarray(a) - p).max()),
                        float(np.abs(np.asarray(b) - q).max()))
        return worst

    if bijective:
        dev = deviation([s["home"] for s in segs], home)
        checks.add(f"{label}: segment end points agree at home (t = inf)", dev <= tol,
                   f"max diff {dev:.1e}, size {size:.3g}")
        worst, worst_t = 0.0, 0.0
        for chk in ref_model["checks"]:
            t_ours = m.t_from_angle(chk["angle"])
            worst = max(worst, deviation(chk["ends"], our_ends(m, t_ours)))
            worst_t = max(worst_t, abs(t_ours - chk["t"]) / max(1.0, abs(t_ours)))
        checks.add(f"{label}: segment end points agree at joint-0 angles "
                   f"{', '.join(f'{a:g}' for a in CHECK_ANGLES)} rad", worst <= tol,
                   f"max diff {worst:.1e}; the two angle->t maps differ by {worst_t:.1e}")

    # --- collisions --------------------------------------------------------------------
    records = m.collision_check(records=True)
    ident_tol = IDENT_RTOL * max(1.0, size)
    ours_order = our_order(m)
    pairs = non_adjacent_pairs(len(ours_order))
    ref_contacts = []
    for hit in ref_model["hits"]:
        ends = {}
        for (kind, i, rev), (a, b) in zip(mapping, hit["ends"]):
            ends[(kind, i)] = (np.asarray(b), np.asarray(a)) if rev else (np.asarray(a),
                                                                         np.asarray(b))
        a0 = np.array([ends[ours_order[i]][0] for i, _ in pairs])
        a1 = np.array([ends[ours_order[i]][1] for i, _ in pairs])
        b0 = np.array([ends[ours_order[j]][0] for _, j in pairs])
        b1 = np.array([ends[ours_order[j]][1] for _, j in pairs])
        d = segment_distance(a0, a1, b0, b1)[0]
        touching = np.flatnonzero(d <= ident_tol)
        if len(touching) == 0:
            k = int(np.argmin(d))
            i, j = pairs[k]
            near = (ours_order[i], ours_order[j])
            ref_contacts.append({"hit": hit, "pair": None, "distance": float(d[k]),
                                 "nearest": near, "ends": (ends[near[0]], ends[near[1]])})
        for p in touching:
            i, j = pairs[p]
            ref_contacts.append({"hit": hit, "pair": (ours_order[i], ours_order[j]),
                                 "distance": float(d[p])})
    # match
    used = set()
    matched, only_ref = [], []
    for rc in ref_contacts:
        best = None
        for k, rec in enumerate(records):
            if k in used or rc["pair"] is None or tuple(rec["segments"]) != rc["pair"]:
                continue
            if angle_diff(rec["angle"], rc["hit"]["angle"]) > ANGLE_TOL:
                continue
            pose_err = float(np.abs(unit_pose(m.tool_pose(rec["t"]).array())
                                    - unit_pose(rc["hit"]["tool"])).max())
            if pose_err > POSE_TOL:
                continue
            best = (k, pose_err)
            break
        if best is None:
            only_ref.append(rc)
        else:
            used.add(best[0])
            matched.append((records[best[0]], rc, best[1]))
    only_ours = [rec for k, rec in enumerate(records) if k not in used]
    # duplicates: the reference may report one contact twice (e.g. a polished double root)
    dup = []
    for rc in list(only_ref):
        for rec, rc2, _ in matched:
            if rc["pair"] == rc2["pair"] and angle_diff(rc["hit"]["angle"],
                                                        rc2["hit"]["angle"]) <= ANGLE_TOL:
                dup.append(rc)
                only_ref.remove(rc)
                break
    # diagnose what is left on the reference's side
    false_pos = []
    for rc in list(only_ref):
        pair = rc["pair"] or rc["nearest"]
        rc["ours_min"], rc["ours_min_angle"] = local_min_distance(m, pair, rc["hit"]["angle"])
        if rc["pair"] is None:
            rc["lines"] = line_diagnosis(*rc["ends"])
            rc["cycle_max"] = cycle_max_line_distance(m, pair)
            if rc["ours_min"] > FP_RTOL * max(1.0, size):
                false_pos.append(rc)
                only_ref.remove(rc)
    return records, matched, only_ours, only_ref, dup, false_pos, size


def local_min_distance(m, pair, angle):
    """Smallest distance of a segment pair of our model over joint-0 angles within
    +-FP_WINDOW_DEG of angle (grid search, refined five times): (distance, angle)."""
    lo, hi = angle - math.radians(FP_WINDOW_DEG), angle + math.radians(FP_WINDOW_DEG)
    best = (math.inf, angle)
    for _ in range(6):
        angles = np.linspace(lo, hi, 801)
        segs = {(kind, i): (p, q) for kind, i, p, q in m.segments(m.t_from_angle(angles))}
        d = segment_distance(*segs[pair[0]], *segs[pair[1]])[0]
        k = int(np.argmin(d))
        best = min(best, (float(d[k]), float(angles[k])))
        step = (hi - lo) / 800
        lo, hi = angles[k] - step, angles[k] + step
    return best


def cycle_max_line_distance(m, pair, samples=3600):
    """Largest distance of the two carrier lines of a segment pair over the whole cycle."""
    segs = {(kind, i): (p, q) for kind, i, p, q in m.segments(
        m.t_from_angle(np.linspace(0, 2 * math.pi, samples, endpoint=False)))}
    (p0, p1), (q0, q1) = segs[pair[0]], segs[pair[1]]
    n = np.cross(p1 - p0, q1 - q0)
    return float(np.max(np.abs(((p0 - q0) * n).sum(-1)) / np.linalg.norm(n, axis=-1)))


def line_diagnosis(seg_a, seg_b):
    """Where the carrier lines of two segments come closest: (line distance, parameter of
    that point on segment a and on b (0..1 inside), lengths of a and b)."""
    (p0, p1), (q0, q1) = seg_a, seg_b
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, b, e = d1 @ d1, d1 @ d2, d2 @ d2
    c, f = d1 @ r, d2 @ r
    den = a * e - b * b
    s = (b * f - c * e) / den
    u = (a * f - b * c) / den
    gap = float(np.linalg.norm(p0 + s * d1 - q0 - u * d2))
    return gap, float(s), float(u), float(np.sqrt(a)), float(np.sqrt(e))


def fmt_pair(pair):
    if pair is None:
        return "(no pair touches)"
    (ka, ia), (kb, ib) = pair
    return f"{ka} {ia} / {kb} {ib}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=50, help="repetitions for our code (median)")
    ap.add_argument("--ref-repeat", type=int, default=1,
                    help="repetitions for the reference (median; ~10-20 s a call for the 6R)")
    ap.add_argument("--strict-targets", action="store_true",
                    help="exit with status 3 if the speed target is missed")
    args = ap.parse_args(argv)
    sys.stdout.reconfigure(line_buffering=True)

    # --- our mechanisms ---------------------------------------------------------------------
    poses = load_examples()["poses_eq4"]["poses"]
    six_r = RationalMechanism(FactorizationProvider.factorize_motion_curve(
        MotionInterpolation.interpolate(poses)))
    bennett_c = bennett_curve()
    bennett = RationalMechanism(FactorizationProvider.factorize_motion_curve(bennett_c))
    monic = np.asarray(bennett_c.normalized().coeffs, float)
    cases = [
        {"name": "6R (Eq. 4)", "mech": six_r,
         "ref": {"kind": "poses", "poses": poses}},
        {"name": "Bennett (Eq. 2)", "mech": bennett,
         "ref": {"kind": "coeffs", "coeffs": monic.tolist()}},
    ]

    python = ensure_reference_venv()
    payload = {"repeat": args.ref_repeat, "check_angles": CHECK_ANGLES, "cases": []}
    for case in cases:
        payload["cases"].append(dict(case["ref"], name=case["name"], models=[
            {"name": "ours", "points": ours_to_reference_points(case["mech"])},
            {"name": "ref", "points": None}]))
    sys.stderr.write(f"bench_collision: running the reference ({args.ref_repeat} timed "
                     "collision check(s) per model, 4 models; about a minute) ...\n")
    wall = time.perf_counter()
    ref = run_reference(python, payload, REFERENCE_SNIPPET, "bench_collision")
    wall = time.perf_counter() - wall

    checks = Checks()
    rows, details = [], []
    for case, ref_case in zip(cases, ref["cases"]):
        m = case["mech"]
        name = case["name"]
        # the same linkage: joint axes as lines, in loop order
        ours_axes = unit_lines(m.joint_axes())
        ref_axes = unit_lines(ref_case["axes"])
        dev = max(line_deviation(a, b) for a, b in zip(ours_axes, ref_axes)) \
            if len(ours_axes) == len(ref_axes) else float("inf")
        checks.add(f"{name}: {m.num_joints} joint axes agree as lines, in loop order "
                   "(ours F1..Fn, Gn..G1)", dev < 1e-8, f"max dev {dev:.1e}")
        if case["ref"]["kind"] == "poses":
            c_ours = np.asarray(m.curve().coeffs, float)
            e = float(np.abs(c_ours - np.asarray(ref_case["coeffs"])).max())
            checks.add(f"{name}: both interpolations of the poses give the same cubic",
                       e < 1e-12, f"max diff {e:.1e}")
        for ref_model in ref_case["models"]:
            label = f"{name}, model {ref_model['name']}"
            if ref_model["name"] == "ref":
                cp, off = reference_to_our_connection_points(m, ref_case["default_points"])
                checks.add(f"{label}: the reference's default points lie on our axes "
                           "(exact mapping)", off < 1e-9, f"max off-axis {off:.1e}")
                m_model = RationalMechanism(m.factorizations)
                m_model.set_connection_points(cp)
            else:
                m_model = m
            records, matched, only_ours, only_ref, dup, false_pos, size = compare_model(
                m_model, ref_model, checks, label)
            ok = not only_ours and not only_ref
            checks.add(f"{label}: same collisions (segment pair, joint-0 angle, tool pose)",
                       ok, f"ours {len(records)}, reference {len(ref_model['t'])} t values "
                       f"-> {len(matched)} matched, {len(only_ours)} only ours, "
                       f"{len(only_ref)} only reference"
                       + (f", {len(dup)} reference duplicates" if dup else "")
                       + (f"; {len(false_pos)} verified false positive(s) of the reference"
                          if false_pos else ""))
            # timing of ours (the reference's times come from its run)
            m_model.collision_check()  # warm-up
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                m_model.collision_check()
                times.append(time.perf_counter() - t0)
            o = 1e3 * statistics.median(times)
            r = statistics.median(ref_model["times"])
            rows.append((name, ref_model["name"], o, r, len(records), len(ref_model["t"]),
                         len(matched), len(false_pos), ok, name.startswith("6R")))
            details.append((label, matched, only_ours, only_ref, dup, false_pos, size))

    # --- report -------------------------------------------------------------------------------
    vr = ref["versions"]
    print(f"ours:      kinematics/ in-process (python {sys.version.split()[0]}, numpy "
          f"{np.__version__}); median of {args.repeat} calls after 1 warm-up")
    print(f"reference: rational-linkages {vr['rational_linkages']} in "
          f"{VENV.relative_to(REPO)} (python {vr['python']}, numpy {vr['numpy']}, sympy "
          f"{vr['sympy']}); median of {args.ref_repeat} call(s), each on a freshly built "
          f"mechanism (its relative motions are cached after a first call); reference process "
          f"{wall:.0f} s in all")
    print("models: 'ours' = our default physical model mapped into the reference; "
          "'ref' = the reference's\n  default model (points at the axes' feet from the "
          "origin, 1e-4 joint segments) mapped into ours\n"
          "columns: pairs = non-adjacent segment pairs checked; contacts = our records / the "
          "reference's t values;\n  ref FP = reference t values at which no segments touch "
          "(verified on both sides, see below)\n")
    header = (f"{'mechanism':<16} {'model':<5} {'pairs':>5} {'ours (ms)':>10} "
              f"{'reference (s)':>14} {'ref/ours':>9} {'contacts ours/ref(t)':>21} "
              f"{'matched':>8} {'ref FP':>6}  agree  target")
    print(header)
    print("-" * (len(header) + 22))
    missed = False
    for name, model, o, r, n_o, n_r, n_m, n_fp, ok, has_target in rows:
        ratio = r * 1e3 / o
        n_seg = 2 * (six_r if name.startswith("6R") else bennett).num_joints
        target = ""
        if has_target:
            met = ratio >= TARGET_RATIO
            missed |= not met
            target = f">= {TARGET_RATIO:.0f}x: {'met' if met else 'MISSED'}"
        print(f"{name:<16} {model:<5} {len(non_adjacent_pairs(n_seg)):>5} {o:>10.2f} "
              f"{r:>14.2f} {ratio:>8.0f}x {f'{n_o}/{n_r}':>21} {n_m:>8} {n_fp:>6}  "
              f"{'yes' if ok else 'NO':<5}  {target}")

    print("\nContacts (angle of joint 0 in degrees; segments in our numbering, loop order "
          "F1..Fn, Gn..G1):")
    for label, matched, only_ours, only_ref, dup, false_pos, size in details:
        print(f"  {label} (size {size:.3g}):")
        for rec, rc, pose_err in sorted(matched, key=lambda x: x[0]["angle"]):
            print(f"    {math.degrees(rec['angle']):11.6f} deg  {fmt_pair(rc['pair']):<18} "
                  f"t ours {rec['t']:.12g}, ref {rc['hit']['t']:.12g}; ref distance "
                  f"{rc['distance']:.1e}, tool poses differ {pose_err:.1e}")
        for rec in only_ours:
            extra = " (home)" if math.isinf(rec["t"]) else ""
            extra += f", interval {rec['interval']}" if "interval" in rec else ""
            print(f"    {math.degrees(rec['angle']):11.6f} deg  "
                  f"{fmt_pair(tuple(rec['segments'])):<18} ONLY OURS: t {rec['t']:.12g}{extra}")
        for rc in only_ref:
            print(f"    {math.degrees(rc['hit']['angle']):11.6f} deg  "
                  f"{fmt_pair(rc['pair'] or rc['nearest']):<18} ONLY REFERENCE: t "
                  f"{rc['hit']['t']:.12g}, ref distance {rc['distance']:.1e}; ours: closest "
                  f"{rc['ours_min']:.1e} at {math.degrees(rc['ours_min_angle']):.6f} deg")
        for rc in false_pos:
            gap, s_a, s_b, len_a, len_b = rc["lines"]
            inside = 0 <= s_a <= 1 and 0 <= s_b <= 1
            (ka, ia), (kb, ib) = rc["nearest"]
            if inside:
                why = (f"the closest points of the two lines lie inside both segments (s = "
                       f"{s_a:.7f}, {s_b:.7f}),\n{'':32}so there the lines do not meet: t is "
                       f"not a root of this pair's Eq. 3 condition")
            else:
                past = [f"{k[0]} {k[1]} at s = {x:.7f}" for k, x in
                        zip(rc["nearest"], (s_a, s_b)) if not 0 <= x <= 1]
                why = f"the lines meet outside a segment ({', '.join(past)})"
            print(f"    {math.degrees(rc['hit']['angle']):11.6f} deg  "
                  f"{fmt_pair(rc['nearest']):<18} REFERENCE FALSE POSITIVE: t "
                  f"{rc['hit']['t']:.12g}\n{'':32}there its own segments are "
                  f"{rc['distance']:.1e} apart, their lines {gap:.1e}; {why};\n{'':32}"
                  f"over the whole cycle these two lines are never more than "
                  f"{rc['cycle_max']:.1e} apart;\n{'':32}ours: that pair never closer than "
                  f"{rc['ours_min']:.1e} within "
                  f"+-{FP_WINDOW_DEG} deg")
        for rc in dup:
            print(f"    {math.degrees(rc['hit']['angle']):11.6f} deg  {fmt_pair(rc['pair']):<18} "
                  f"(reference reports it again: t {rc['hit']['t']:.12g})")
        if not (matched or only_ours or only_ref or false_pos):
            print("    collision-free in both")

    print("\nCross-checks:")
    for name, ok, detail in checks.items:
        print(f"  [{'ok' if ok else 'DISAGREE'}] {name}" + (f"  ({detail})" if detail else ""))
    failed = [c for c in checks.items if not c[1]]
    if failed:
        print(f"\nbench_collision: {len(failed)} cross-check(s) disagree (see above).")
        return 1
    print("\nAll cross-checks agree.")
    if missed and args.strict_targets:
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
