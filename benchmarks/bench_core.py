# SPDX-License-Identifier: GPL-3.0-or-later
"""Side-by-side speed benchmark of our kinematics core against the reference package.

Run (from the repository root):

    tools/run.sh /usr/bin/python3 benchmarks/bench_core.py [--repeat N] [--ref-repeat M]

Our package runs in this process.  The reference, `rational-linkages==3.0.1` (PyPI, GPL-3.0),
runs in a subprocess with the interpreter of a separate virtual environment,
benchmarks/.venv-reference, which this script creates (or reuses) and into which it
pip-installs the reference.  If that environment cannot be built the script exits with status 2
and says why; it never skips the reference silently.

The reference is only *called* through its public API (see REFERENCE_SNIPPET below); none of
its code is copied.  Timings are medians of several repetitions after one untimed warm-up call.

Tasks:
  1. factorization of the paper's Eq. 4 cubic (Eq. 5 with its dual coefficient corrected),
     from the same 8 x 4 float coefficient array: `from_coeffs` + `factorize_motion_curve`;
  2. the poses of all 6 links of that 6R for 1000 configurations;
  3. factorization of the Bennett motion of Eq. 2, given as sympy polynomials.

Cross-checks (printed, and the exit status is 1 if any fails): the reference's interpolation
of the Eq. 4 poses equals our corrected cubic; both packages' factors multiply back to the
input curve; the joint axes agree as unoriented lines; the link poses, the angle-to-t map and
the tool pose agree.
"""

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import sympy

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from kinematics import (DualQuaternion, FactorizationProvider, MotionFactorization,  # noqa: E402
                        RationalCurve, RationalMechanism)
from kinematics.dual_quaternion import dual_quaternion_multiply  # noqa: E402

REFERENCE_REQUIREMENT = "rational-linkages==3.0.1"
REFERENCE_VERSION = "3.0.1"
VENV = HERE / ".venv-reference"
BASE_PYTHONS = ["/root/.pyenv/versions/3.11.7/bin/python3", "/usr/bin/python3"]

N_CONFIGS = 1000
LINE_TOL = 1e-8
POSE_TOL = 1e-9


# --------------------------------------------------------------------------------------------
# The paper's inputs
# --------------------------------------------------------------------------------------------

F = Fraction
#: Eq. 5 of the paper, rows p0..p7, columns t^3..t^0.  The t^1 entry of p4 is printed as
#: 60.28125 (which violates the Study condition); it is left as None and solved for below.
EQ5_ROWS = [
    [F(1), F(-7, 16), F(-11, 64), F(0)],        # t^3 - 0.4375t^2 - 0.171875t
    [F(0), F(1, 4), F(-1, 4), F(-5, 64)],       # 0.25t^2 - 0.25t - 0.078125
    [F(0), F(5, 16), F(-5, 64), F(-5, 128)],    # 0.3125t^2 - 0.078125t - 0.0390625
    [F(0), F(-1, 16), F(7, 64), F(-5, 128)],    # -0.0625t^2 + 0.109375t - 0.0390625
    [F(0), F(0), None, F(0)],                   # "60.28125t"
    [F(0), F(1, 8), F(-1, 8), F(-5, 128)],      # 0.125t^2 - 0.125t - 0.0390625
    [F(0), F(-1), F(11, 32), F(5, 64)],         # -t^2 + 0.34375t + 0.078125
    [F(0), F(0), F(0), F(0)],                   # 0
]
EQ5_PRINTED_P4 = F(6028125, 100000)  # 60.28125

#: Eq. 4: the four poses (the first is the identity).
EQ4_POSES = [[1, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 1, 1, 0, 1, 0],
             [1, 2, 0, 0, -2, 1, 0, 0], [3, 0, 1, 0, 1, 0, -3, 0]]

#: Eq. 2: the Bennett motion, p0..p7 as polynomials in t.
EQ2_TEXT = ["0",
            "22134 + 39870*t + 4440*t**2",
            "-42966 + 9927*t + 16428*t**2",
            "-115878 - 73843*t - 37296*t**2",
            "0",
            "-7812 - 14586*t - 1332*t**2",
            "6510 - 1473*t - 2664*t**2",
            "-3906 - 1881*t - 1332*t**2"]


def _conv(p, q):
    out = [F(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(q):
            out[i + j] += a * b
    return out


def _study_poly(rows):
    total = None
    for i in range(4):
        term = _conv(rows[i], rows[i + 4])
        total = term if total is None else [a + b for a, b in zip(total, term)]
    return total


def corrected_cubic():
    """Solve for the t^1 coefficient x of p4 in Eq. 5 that makes the Study polynomial
    p0p4 + p1p5 + p2p6 + p3p7 vanish identically.  It is linear in x:
    S(x) = S(0) + x * (p0 * t), so each coefficient gives one linear equation."""
    rows0 = [[F(0) if c is None else c for c in r] for r in EQ5_ROWS]
    s0 = _study_poly(rows0)
    s1 = _conv(rows0[0], [F(1), F(0)])  # p0 * t, the coefficient of x
    s1 = [F(0)] * (len(s0) - len(s1)) + s1
    candidates = {-a / b for a, b in zip(s0, s1) if b != 0}
    if len(candidates) != 1:
        raise SystemExit(f"Eq. 5: no single p4 coefficient satisfies the Study condition: "
                         f"{sorted(candidates)}")
    x = candidates.pop()
    rows = [[x if c is None else c for c in r] for r in EQ5_ROWS]
    if any(v != 0 for v in _study_poly(rows)):
        raise SystemExit("Eq. 5: the solved coefficient does not satisfy the Study condition")
    printed = [[EQ5_PRINTED_P4 if c is None else c for c in r] for r in EQ5_ROWS]
    return x, rows, _study_poly(printed)


# --------------------------------------------------------------------------------------------
# The reference environment
# --------------------------------------------------------------------------------------------

def _clean_env():
    """Environment for the reference's interpreter: none of our PYTHONPATH (tools/run.sh puts
    our dependency folder there, whose numpy would shadow the venv's)."""
    env = dict(os.environ)
    for key in list(env):
        if key.startswith("PYTHON") or key.startswith("PIP_") or key == "RL_SITE_PACKAGES":
            del env[key]
    return env


def _reference_version(python):
    try:
        out = subprocess.run(
            [str(python), "-I", "-c",
             "import importlib.metadata as m, rational_linkages; "
             "print(m.version('rational-linkages'))"],
            env=_clean_env(), capture_output=True, text=True, timeout=300)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _fail_venv(message, detail=""):
    sys.stderr.write(f"\nbench_core: ERROR: cannot build the reference environment {VENV}\n"
                     f"  {message}\n")
    if detail:
        sys.stderr.write("  ---- output ----\n" + "\n".join(
            "  " + line for line in detail.strip().splitlines()[-30:]) + "\n")
    sys.stderr.write("  The benchmark needs the reference package; nothing was skipped. Fix the "
                     "cause (or delete the folder) and run again.\n")
    sys.exit(2)


def ensure_reference_venv():
    """The python of benchmarks/.venv-reference with rational-linkages==3.0.1 (built if needed)."""
    python = VENV / "bin" / "python"
    if python.exists() and _reference_version(python) == REFERENCE_VERSION:
        return python
    if VENV.exists():
        sys.stderr.write(f"bench_core: {VENV} exists but has no working "
                         f"{REFERENCE_REQUIREMENT}; rebuilding it\n")
        shutil.rmtree(VENV)
    errors = []
    for base in BASE_PYTHONS:
        if not os.access(base, os.X_OK):
            errors.append(f"{base}: not found")
            continue
        sys.stderr.write(f"bench_core: creating {VENV} with {base} -m venv\n")
        res = subprocess.run([base, "-m", "venv", str(VENV)], env=_clean_env(),
                             capture_output=True, text=True)
        if res.returncode == 0 and python.exists():
            break
        errors.append(f"{base} -m venv failed: {(res.stderr or res.stdout).strip()[-500:]}")
        shutil.rmtree(VENV, ignore_errors=True)
    else:
        _fail_venv("no base interpreter could create a virtual environment", "\n".join(errors))
    sys.stderr.write(f"bench_core: pip install {REFERENCE_REQUIREMENT} (from PyPI) ...\n")
    res = subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check",
                          "--quiet", REFERENCE_REQUIREMENT],
                         env=_clean_env(), capture_output=True, text=True)
    if res.returncode != 0:
        _fail_venv(f"pip install {REFERENCE_REQUIREMENT} failed (exit {res.returncode})",
                   res.stdout + res.stderr)
    version = _reference_version(python)
    if version != REFERENCE_VERSION:
        _fail_venv(f"after installing, `import rational_linkages` gives version {version!r}, "
                   f"not {REFERENCE_VERSION}")
    return python


# --------------------------------------------------------------------------------------------
# The reference side: run by the venv's python.  Only public API calls of rational_linkages.
# --------------------------------------------------------------------------------------------

#: The start of every reference-side script: imports, the input (argv[1], JSON), VERSIONS
#: (of Python, numpy, sympy and the package) and build(case) -> (curve, mechanism) for a case
#: {"kind": "poses", "poses": [...]} or {"kind": "coeffs", "coeffs": 8 x (n+1)}.
REFERENCE_HEADER = r'''
import importlib.metadata, json, platform, sys, time, warnings
import numpy as np
import sympy
from rational_linkages import (DualQuaternion, LineSegment, MotionInterpolation, RationalCurve,
                               RationalMechanism)
try:  # in 3.0.1 the name FactorizationProvider in the package is the module of that class
    from rational_linkages.FactorizationProvider import FactorizationProvider
except ImportError:
    from rational_linkages import FactorizationProvider

inp = json.load(open(sys.argv[1]))
VERSIONS = {"python": platform.python_version(), "numpy": np.__version__,
            "sympy": sympy.__version__,
            "rational_linkages": importlib.metadata.version("rational-linkages")}

def build(case):
    LineSegment.reset_counter()  # documented: call when building several mechanisms
    if case["kind"] == "poses":
        c = MotionInterpolation.interpolate([DualQuaternion(p) for p in case["poses"]])
    else:
        c = RationalCurve.from_coeffs(np.array(case["coeffs"], dtype=float))
    return c, RationalMechanism(FactorizationProvider().factorize_motion_curve(c))
'''

REFERENCE_SNIPPET = REFERENCE_HEADER + r'''
import rational_linkages as rl
reps = inp["repeat"]
out = {"versions": VERSIONS}

def timed(fn):
    fn()  # warm-up, untimed
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        res = fn()
        times.append(time.perf_counter() - t0)
    return times, res

def fac_data(fs):
    return {"h": [[np.asarray(a.array(), float).tolist() for a in f.dq_axes] for f in fs],
            "product": [np.asarray(f.coeffs, dtype=float).tolist() for f in fs]}

def screw_axes(m):
    return [np.asarray(l.screw, float).tolist() for l in m.get_screw_axes()]

# Interpolation of the Eq. 4 poses (check only, untimed)
ic = MotionInterpolation.interpolate([DualQuaternion(p) for p in inp["eq4_poses"]])
out["interpolated"] = np.asarray(ic.coeffs, dtype=float).tolist()

# 1. cubic: from_coeffs + factorize_motion_curve
C = np.array(inp["cubic"], dtype=float)
def task1():
    return FactorizationProvider().factorize_motion_curve(RationalCurve.from_coeffs(C.copy()))
out["t1_times"], fs = timed(task1)
out["t1"] = fac_data(fs)
m = RationalMechanism(fs)
out["t1_axes"] = screw_axes(m)
angles = inp["angles"]
out["t_of_angle"] = [float(fs[0].joint_angle_to_t_param(a)) for a in angles]
out["fk"] = [np.asarray(m.forward_kinematics(a).array(), float).tolist() for a in angles]

# 2. link poses for N parameters: the reference has no vectorised evaluation (its
# RationalCurve.evaluate takes one parameter), so loop over the configurations, evaluate the
# linear factors (t - h_i) of both factorizations and multiply them up: link i < n-1 moves with
# F1...F(i+1), the tool with F1...Fn, link i > n-1 with G1...G(N-1-i), the base is fixed.
ts = inp["t"]
fa, fb = m.factorizations
n = len(fa.dq_axes)
def task2():
    per_t = []
    for t in ts:
        ff = fa.get_numerical_factors(t)
        gg = fb.get_numerical_factors(t)
        poses = []
        p = ff[0]
        poses.append(p)
        for q in ff[1:]:
            p = p * q
            poses.append(p)            # links 1..n-1 (n-1: tool)
        q = gg[0]
        back = [q]
        for r in gg[1:n - 1]:
            q = q * r
            back.append(q)             # G1, G1G2, ... -> links N-2, N-3, ...
        poses.extend(reversed(back))   # links n..N-2
        per_t.append(poses)
    return per_t
out["t2_times"], per_t = timed(task2)
N = 2 * n
arr = np.zeros((N, len(ts), 8))
arr[N - 1, :, 0] = 1.0
for k, poses in enumerate(per_t):
    for i, p in enumerate(poses):
        arr[i, k] = np.asarray(p.array(), float)
out["t2_poses"] = arr.tolist()

# 3. Bennett (Eq. 2) from sympy polynomials
t = sympy.Symbol("t")
exprs = [sympy.sympify(s) for s in inp["bennett"]]
def task3():
    c = RationalCurve([sympy.Poly(e, t) for e in exprs])
    return FactorizationProvider().factorize_motion_curve(c)
out["t3_times"], fs3 = timed(task3)
out["t3"] = fac_data(fs3)
out["t3_axes"] = screw_axes(RationalMechanism(fs3))
try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        FactorizationProvider(use_rationals=True).factorize_motion_curve(
            RationalCurve([sympy.Poly(e, t) for e in exprs]))
    out["t3_rational"] = "succeeded"
except Exception as exc:
    out["t3_rational"] = f"{type(exc).__name__}: {exc}"

# A generic non-monic input (check only, untimed)
Cn = np.array(inp["nonmonic"], dtype=float)
out["nonmonic_axes"] = screw_axes(RationalMechanism(
    FactorizationProvider().factorize_motion_curve(RationalCurve.from_coeffs(Cn))))

json.dump(out, open(sys.argv[2], "w"))
'''


def run_reference(python, payload, snippet=None, name="bench_core"):
    """Run a reference snippet (default: this script's) in the reference venv with `payload`
    as its JSON input; its JSON output, or exit 2 with the reference's output on failure."""
    with tempfile.TemporaryDirectory(prefix=f"{name}_") as tmp:
        path = Path(tmp) / "reference_snippet.py"
        path.write_text(REFERENCE_SNIPPET if snippet is None else snippet)
        inp, outp = Path(tmp) / "in.json", Path(tmp) / "out.json"
        inp.write_text(json.dumps(payload))
        res = subprocess.run([str(python), "-I", str(path), str(inp), str(outp)],
                             env=_clean_env(), capture_output=True, text=True, cwd=tmp)
        if res.returncode != 0 or not outp.exists():
            sys.stderr.write(f"{name}: ERROR: the reference run failed "
                             f"(exit {res.returncode})\n{res.stdout[-3000:]}\n"
                             f"{res.stderr[-5000:]}\n")
            sys.exit(2)
        return json.loads(outp.read_text())


# --------------------------------------------------------------------------------------------
# Our side
# --------------------------------------------------------------------------------------------

def timed(fn, reps):
    fn()  # warm-up, untimed
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        res = fn()
        times.append(time.perf_counter() - t0)
    return times, res


# --------------------------------------------------------------------------------------------
# Cross-check helpers (numpy, our conventions)
# --------------------------------------------------------------------------------------------

def unit_lines(lines):
    lines = np.asarray(lines, float)
    return lines / np.linalg.norm(lines[:, :3], axis=1, keepdims=True)


def line_deviation(a, b):
    """Distance between two unit-direction Pluecker lines, up to orientation."""
    return min(float(np.max(np.abs(a - b))), float(np.max(np.abs(a + b))))


def line_sets_deviation(ours, theirs):
    """Max over the reference's lines of the distance to the nearest of ours (and back)."""
    ours, theirs = unit_lines(ours), unit_lines(theirs)
    d1 = max(min(line_deviation(x, y) for y in ours) for x in theirs)
    d2 = max(min(line_deviation(x, y) for y in theirs) for x in ours)
    return max(d1, d2)


def same_cycle(ours, theirs, tol=LINE_TOL):
    """True if the two loops list the same lines in the same cyclic order (any rotation or
    reversal of the loop)."""
    ours, theirs = unit_lines(ours), unit_lines(theirs)
    n = len(ours)
    for seq in (list(range(n)), list(range(n))[::-1]):
        for shift in range(n):
            idx = [seq[(k + shift) % n] for k in range(n)]
            if all(line_deviation(ours[k], theirs[j]) <= tol for k, j in enumerate(idx)):
                return True
    return False


def product_coeffs(h_list):
    """Coefficients of (t - h1)...(t - hn), multiplied with our polynomial arithmetic."""
    return np.asarray(MotionFactorization(np.asarray(h_list, float)).curve().coeffs, float)


def rel_err(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def left_multiply(q, coeffs):
    return dual_quaternion_multiply(np.asarray(q, float)[None, :], np.asarray(coeffs, float).T).T


def right_multiply(coeffs, q):
    return dual_quaternion_multiply(np.asarray(coeffs, float).T, np.asarray(q, float)[None, :]).T


# --------------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=50, help="repetitions for our code (median)")
    ap.add_argument("--ref-repeat", type=int, default=5,
                    help="repetitions for the reference (median; it takes ~0.5 s a call)")
    ap.add_argument("--strict-targets", action="store_true",
                    help="exit with status 3 if a speed target is missed")
    args = ap.parse_args(argv)
    sys.stdout.reconfigure(line_buffering=True)  # keep stdout and stderr in order when piped

    # --- inputs ---------------------------------------------------------------------------
    x, cubic_rows, printed_study = corrected_cubic()
    cubic_float = np.array([[float(c) for c in r] for r in cubic_rows])
    bennett_exprs = [sympy.sympify(s) for s in EQ2_TEXT]
    while printed_study and printed_study[0] == 0:
        printed_study = printed_study[1:]
    print("Eq. 5 correction: the t^1 coefficient of p4 printed as 60.28125 gives the Study "
          "polynomial\n  [" + ", ".join(str(v) for v in printed_study) + "] (highest first);\n"
          f"  it vanishes identically for p4 = {x} t = {float(x)} t (used below).")

    python = ensure_reference_venv()

    # --- our runs -------------------------------------------------------------------------
    def ours1():
        return FactorizationProvider.factorize_motion_curve(RationalCurve.from_coeffs(cubic_float))
    o1_times, o_fs = timed(ours1, args.repeat)
    o_mech = RationalMechanism(o_fs)
    thetas = np.linspace(0.0, 2 * math.pi, N_CONFIGS + 2)[1:-1]  # a full cycle, t = inf left out
    t_array = np.asarray(o_mech.t_from_angle(thetas), float)
    o2_times, o_poses = timed(lambda: o_mech.link_poses(t_array), max(args.repeat, 100))

    def ours3():
        return FactorizationProvider.factorize_motion_curve(RationalCurve(bennett_exprs))
    o3_times, o_fs3 = timed(ours3, args.repeat)
    check_angles = [0.5, 2.0, 4.0]
    # C L for a generic pose L (times 2, so not unit): the same 6R with another tool frame.
    nonmonic_lead = 2.0 * DualQuaternion.from_rotation_translation(
        [0.3, 0.5, -0.2, 0.7], [0.4, -1.0, 0.25]).array()
    nonmonic = right_multiply(cubic_float, nonmonic_lead)
    o_axes_nm = RationalMechanism(FactorizationProvider.factorize_motion_curve(
        RationalCurve.from_coeffs(nonmonic))).joint_axes()

    # --- reference run --------------------------------------------------------------------
    sys.stderr.write(f"bench_core: running the reference ({args.ref_repeat} repetitions a task, "
                     "this takes a while) ...\n")
    ref = run_reference(python, {
        "repeat": args.ref_repeat, "cubic": cubic_float.tolist(), "eq4_poses": EQ4_POSES,
        "t": t_array.tolist(), "bennett": EQ2_TEXT, "angles": check_angles,
        "nonmonic": nonmonic.tolist()})

    # --- cross-checks ---------------------------------------------------------------------
    checks = []

    def check(name, ok, detail):
        checks.append((name, bool(ok), detail))

    err = rel_err(ref["interpolated"], cubic_float)
    check("reference MotionInterpolation of Eq. 4 poses == corrected Eq. 5", err < 1e-12,
          f"max rel. diff {err:.1e}")

    # task 1
    for k, f in enumerate(o_fs):
        e = rel_err(f.curve().coeffs, cubic_float)
        check(f"cubic, ours: factorization {k} multiplies back to C", e < 1e-10, f"{e:.1e}")
    for k, h in enumerate(ref["t1"]["h"]):
        e = rel_err(product_coeffs(h), cubic_float)
        check(f"cubic, reference: factorization {k} multiplies back to C", e < 1e-10,
              f"{e:.1e} (our arithmetic)")
        e2 = rel_err(ref["t1"]["product"][k], cubic_float)
        check(f"cubic, reference: its own product of factorization {k} == C", e2 < 1e-10,
              f"{e2:.1e}")
    o_axes = o_mech.joint_axes()
    dev = line_sets_deviation(o_axes, ref["t1_axes"])
    check("cubic: 6 joint axes agree as unoriented lines", dev < LINE_TOL, f"max dev {dev:.1e}")
    check("cubic: same loop order (up to rotation/reversal)",
          same_cycle(o_axes, ref["t1_axes"]), "")
    same_factors = all(
        np.allclose(np.asarray(f.factor_array(), float), np.asarray(h, float), atol=1e-10)
        for f, h in zip(o_fs, ref["t1"]["h"]))
    check("cubic: identical factors h_i in identical order", same_factors, "")
    t_err = max(abs(a - b) for a, b in zip(o_mech.t_from_angle(np.array(check_angles)),
                                           ref["t_of_angle"]))
    check("angle -> t map agrees (joint_angle_to_t_param)", t_err < 1e-12, f"{t_err:.1e}")
    fk_err = 0.0
    for a, fk in zip(check_angles, ref["fk"]):
        fk = np.asarray(fk) / np.linalg.norm(np.asarray(fk)[:4])
        fk_err = max(fk_err, float(np.max(np.abs(o_mech.tool_pose(o_mech.t_from_angle(a)).array()
                                                  - fk))))
    check("tool pose at 3 angles agrees (forward_kinematics)", fk_err < 1e-12, f"{fk_err:.1e}")

    # task 2
    ours_arr = np.stack([p.array() for p in o_poses])          # (N, 1000, 8)
    ref_arr = np.asarray(ref["t2_poses"], float)
    ref_arr = ref_arr / np.linalg.norm(ref_arr[..., :4], axis=-1, keepdims=True)
    shape_ok = ours_arr.shape == ref_arr.shape == (6, N_CONFIGS, 8)
    pose_err = float(np.max(np.abs(ours_arr - ref_arr))) if shape_ok else float("inf")
    check(f"link poses of all 6 links at {N_CONFIGS} configurations agree", shape_ok and
          same_factors and pose_err < POSE_TOL, f"max diff {pose_err:.1e} (unit primal)")

    # task 3
    b_coeffs = np.asarray(RationalCurve(bennett_exprs).coeffs, float)
    lead = RationalCurve(bennett_exprs).leading_coefficient()
    lead_f = np.asarray(lead.array(), float)
    for k, f in enumerate(o_fs3):
        e = rel_err(right_multiply(f.curve().coeffs, lead_f), b_coeffs)
        check(f"Bennett, ours: factorization {k} times L == C (C L^-1 = product)", e < 1e-10,
              f"{e:.1e}")
    for k, h in enumerate(ref["t3"]["h"]):
        prod = product_coeffs(h)
        e_left = rel_err(left_multiply(lead_f, prod), b_coeffs)
        e_own = rel_err(ref["t3"]["product"][k], prod)
        check(f"Bennett, reference: L times factorization {k} == C (L^-1 C = product)",
              e_left < 1e-10 and e_own < 1e-10, f"{e_left:.1e} (own product {e_own:.1e})")
    o_axes3 = RationalMechanism(o_fs3).joint_axes()
    dev3 = line_sets_deviation(o_axes3, ref["t3_axes"])
    check("Bennett: 4 joint axes agree as unoriented lines", dev3 < LINE_TOL,
          f"max dev {dev3:.1e}")
    check("Bennett: same loop order (up to rotation/reversal)",
          same_cycle(o_axes3, ref["t3_axes"]), "")

    # a generic non-monic input: the two packages normalise on different sides
    dev_nm = line_sets_deviation(o_axes_nm, o_axes)
    check("non-monic C L (generic L), ours: same axes as for C (base frame kept)",
          dev_nm < LINE_TOL, f"max dev {dev_nm:.1e}")
    moved = DualQuaternion(nonmonic_lead).inverse().act_on_line(o_axes_nm)
    dev_mv = line_sets_deviation(moved, ref["nonmonic_axes"])
    dev_direct = line_sets_deviation(o_axes_nm, ref["nonmonic_axes"])
    check("non-monic C L, reference: axes == ours moved by L^-1 (documented difference)",
          dev_mv < LINE_TOL, f"max dev {dev_mv:.1e}; unmoved they differ by {dev_direct:.2f}")

    # --- report ---------------------------------------------------------------------------
    med = lambda ts: 1e3 * statistics.median(ts)  # noqa: E731
    rows = []
    o1, r1 = med(o1_times), med(ref["t1_times"])
    rows.append(("1 factorize Eq.4 cubic (from_coeffs+factorize)", o1, r1,
                 "ours >= 10x faster", r1 / o1 >= 10))
    o2, r2 = med(o2_times), med(ref["t2_times"])
    rows.append((f"2 link poses, 6R, {N_CONFIGS} configs [ref: loop]", o2, r2,
                 "ours < 5 ms", o2 < 5.0))
    o3, r3 = med(o3_times), med(ref["t3_times"])
    rows.append(("3 factorize Eq.2 Bennett (sympy input)", o3, r3, "(none)", None))

    vo = f"python {sys.version.split()[0]}, numpy {np.__version__}, sympy {sympy.__version__}"
    vr = ref["versions"]
    print(f"\nours:      kinematics/ in-process ({vo}); {args.repeat} reps "
          f"({max(args.repeat, 100)} for task 2), median after 1 warm-up")
    print(f"reference: rational-linkages {vr['rational_linkages']} in {VENV.relative_to(REPO)} "
          f"(python {vr['python']}, numpy {vr['numpy']}, sympy {vr['sympy']}); "
          f"{args.ref_repeat} reps, median after 1 warm-up\n")
    header = f"{'task':<50} {'ours (ms)':>10} {'reference (ms)':>15} {'ref/ours':>9}  target"
    print(header)
    print("-" * len(header) + "-" * 12)
    missed = False
    for name, o, r, target, met in rows:
        status = "" if met is None else (": met" if met else ": MISSED")
        missed |= met is False
        print(f"{name:<50} {o:>10.3f} {r:>15.1f} {r / o:>8.0f}x  {target}{status}")
    print(f"\nTask 2: the reference has no vectorised pose evaluation (RationalCurve.evaluate "
          f"takes one\n  parameter), so it loops over the {N_CONFIGS} parameters with "
          "MotionFactorization.get_numerical_factors\n  and DualQuaternion products; ours is "
          "one call m.link_poses(t_array).")
    print(f"Task 3: our factors are {'exact' if o_fs3[0].is_exact else 'float'} (the norm "
          "polynomial of Eq. 2 is irreducible over Q, so no\n  rational factorization exists); "
          "the reference with use_rationals=True: " + ref["t3_rational"])
    print("Non-monic input (leading coefficient L): ours factorizes C L^-1 (the base frame is "
          "kept), the\n  reference L^-1 C (as its products of factors show), so its joint axes "
          "are ours moved by L^-1\n  (checked below on a generic C L). For Eq. 2 that move maps "
          "the set of axes onto itself\n  (C(t) is a curve of half-turns, p0 = p4 = 0), so "
          "there the line sets agree.")

    print("\nCross-checks:")
    for name, ok, detail in checks:
        print(f"  [{'ok' if ok else 'DISAGREE'}] {name}" + (f"  ({detail})" if detail else ""))
    failed = [c for c in checks if not c[1]]
    if failed:
        print(f"\n{len(failed)} cross-check(s) disagree.")
        return 1
    print("\nAll cross-checks agree.")
    if missed and args.strict_targets:
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
