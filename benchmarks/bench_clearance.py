# SPDX-License-Identifier: GPL-3.0-or-later
"""Benchmark of the certified clearance and the collision-free search against the reference.

Run (from the repository root):

    tools/run.sh /usr/bin/python3 benchmarks/bench_clearance.py [--repeat N] [--search-repeat M]
                                                               [--strict-targets]

Environment: RL_BENCH_REFERENCE_CAP, the time cap (seconds) of each reference search
(default 900).

Ours, in this process, on the paper's Bennett (scale BENNETT_DEMO_SCALE) and 6R
(SIX_R_DEMO_SCALE) of examples/paper.py:
  1. the certified clearance of the printed bodies over the full cycle
     (kinematics.clearance.clearance of body_model(link_dimensions(...)), margin 1 mm), for
     the default design (m.get_design(scale)) and for the collision-free design of 2;
  2. the collision-free search kinematics.collision_free.collision_free_design(m, scale).
Reference: the combinatorial search of rational-linkages 3.0.1 (PyPI, GPL-3.0),
`CollisionFreeOptimization(m).optimize("combinatorial_search", ...)`, on the same linkages,
in a subprocess with the interpreter of benchmarks/.venv-reference (built or reused by
bench_core.ensure_reference_venv(); this script adds scipy, which the reference's search
imports and declares in its "opt" extra) and a time cap.  It is only called through its public
API (REFERENCE_PRELUDE, REFERENCE_AXES, REFERENCE_SEARCH); none of its code is copied.  It
gets the joint length of our designs (41 mm) as its min_joint_segment_length, in its units
(mm / scale), and the defaults of its RationalMechanism.collision_free_optimization for
step_length and max_iters.  Its search checks the line model (segments of zero thickness), so
when it finishes, the script maps its connection points to our design (the mapping of
bench_collision.py) and certifies the result as solids with our clearance.

Exit status: 0 all cross-checks agree, 1 a cross-check disagrees, 2 the reference cannot be
built or run, 3 (with --strict-targets) a speed target is missed.
"""

import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

# bench_core also puts the repository root on sys.path
from bench_collision import reference_to_our_connection_points  # noqa: E402
from bench_core import (REFERENCE_HEADER, REPO, VENV, _clean_env,  # noqa: E402
                        ensure_reference_venv, line_deviation, run_reference, timed,
                        unit_lines)

if str(REPO / "examples") not in sys.path:
    sys.path.insert(0, str(REPO / "examples"))

from kinematics import RationalMechanism  # noqa: E402
from kinematics.bodies import PhysicalParameters, link_dimensions  # noqa: E402
from kinematics.clearance import body_model, clearance  # noqa: E402
from kinematics.collision_free import collision_free_design  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_curve,  # noqa: E402
                   bennett_mechanism, load_examples, six_r_mechanism)

#: Clearance margin (mm) of every check.
MARGIN = 1.0
#: Joint length (mm) of our designs (RationalMechanism.get_design's default).
JOINT_LENGTH_MM = 41.0
#: Speed targets (issue): the 6R's certified clearance, and each search.
CLEARANCE_TARGET_MS = 50.0
SEARCH_TARGET_S = {"Bennett": 2.0, "6R": 10.0}
#: The reference's search parameters besides the joint length: the defaults of its
#: RationalMechanism.collision_free_optimization.
REFERENCE_STEP_LENGTH = 25.0
REFERENCE_MAX_ITERS = 10
#: Default time cap (seconds) of each reference search (RL_BENCH_REFERENCE_CAP).
DEFAULT_CAP = 900.0
#: The reference's search imports scipy, a requirement of its "opt" extra.
REFERENCE_SCIPY = "scipy>=1.10.0"


# --------------------------------------------------------------------------------------------
# The reference side: run by the venv's python.  Only public API calls of rational_linkages.
# --------------------------------------------------------------------------------------------

REFERENCE_PRELUDE = REFERENCE_HEADER + r'''
from rational_linkages import CollisionFreeOptimization

warnings.simplefilter("ignore")
'''

REFERENCE_AXES = REFERENCE_PRELUDE + r'''
out = {"versions": VERSIONS,
       "axes": [[np.asarray(l.screw, dtype=float).tolist()
                 for l in build(c)[1].get_screw_axes()] for c in inp["cases"]]}
json.dump(out, open(sys.argv[2], "w"))
'''

REFERENCE_SEARCH = REFERENCE_PRELUDE + r'''
m = build(inp["case"])[1]
t0 = time.perf_counter()
params = CollisionFreeOptimization(m).optimize(
    "combinatorial_search", step_length=inp["step_length"],
    min_joint_segment_length=inp["min_joint_segment_length"], max_iters=inp["max_iters"])
seconds = time.perf_counter() - t0
out = {"seconds": seconds, "found": params is not None}
if params is not None:  # the mechanism keeps the points of the design it returns
    out["points"] = [[[np.asarray(p.normalized_euclidean(), dtype=float).tolist()
                       for p in lk.points] for lk in f.linkage] for f in m.factorizations]
json.dump(out, open(sys.argv[2], "w"))
'''

#: The reference's progress lines ("--- iteration: i, ... sequence k of n" and "--- joint
#: search. ... sequence k of n").
PROGRESS = re.compile(r"^--- (?:iteration: (\d+)|joint search).*sequence (\d+) of (\d+)", re.M)


def ensure_reference_scipy(python):
    """Install REFERENCE_SCIPY into the reference venv if it cannot import scipy (exit 2 if
    that fails)."""
    def importable():
        return subprocess.run([str(python), "-I", "-c", "import scipy.optimize"],
                              env=_clean_env(), capture_output=True).returncode == 0
    if importable():
        return
    sys.stderr.write(f"bench_clearance: pip install {REFERENCE_SCIPY} into {VENV} (the "
                     "reference's search needs it) ...\n")
    res = subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check",
                          "--quiet", REFERENCE_SCIPY],
                         env=_clean_env(), capture_output=True, text=True)
    if res.returncode != 0 or not importable():
        sys.stderr.write(f"bench_clearance: ERROR: cannot install {REFERENCE_SCIPY} into "
                         f"{VENV} (exit {res.returncode})\n{res.stdout[-3000:]}\n"
                         f"{res.stderr[-3000:]}\n")
        sys.exit(2)


def run_reference_capped(python, payload, cap):
    """Run REFERENCE_SEARCH in the reference venv with a time cap (seconds): (its JSON output
    or None if capped, wall seconds, its last progress line as text)."""
    with tempfile.TemporaryDirectory(prefix="bench_clearance_") as tmp:
        path = Path(tmp) / "reference_search.py"
        path.write_text(REFERENCE_SEARCH)
        inp, outp = Path(tmp) / "in.json", Path(tmp) / "out.json"
        inp.write_text(json.dumps(payload))
        start = time.perf_counter()
        try:
            res = subprocess.run([str(python), "-I", "-u", str(path), str(inp), str(outp)],
                                 env=_clean_env(), capture_output=True, text=True, cwd=tmp,
                                 timeout=cap)
        except subprocess.TimeoutExpired as exc:  # run() has killed and reaped the child
            stdout = exc.stdout or ""
            if isinstance(stdout, bytes):
                stdout = stdout.decode(errors="replace")
            return None, time.perf_counter() - start, progress_text(stdout)
        wall = time.perf_counter() - start
        if res.returncode != 0 or not outp.exists():
            sys.stderr.write(f"bench_clearance: ERROR: the reference search failed "
                             f"(exit {res.returncode})\n{res.stdout[-3000:]}\n"
                             f"{res.stderr[-5000:]}\n")
            sys.exit(2)
        return json.loads(outp.read_text()), wall, progress_text(res.stdout)


def progress_text(stdout):
    hits = list(PROGRESS.finditer(stdout))
    if not hits:
        return "no combination tried yet"
    iteration, k, n = hits[-1].groups()
    stage = f"link search, iteration {iteration}" if iteration else "joint search"
    return f"{stage}, combination {k} of {n}"


# --------------------------------------------------------------------------------------------
# Our side
# --------------------------------------------------------------------------------------------

def certified_clearance(m, scale, dh, connection_points):
    """Certified clearance (kinematics.clearance.ClearanceResult) of the printed bodies of a
    design (dh, connection points in mm) with the default physical cells."""
    dims = link_dimensions(dh, connection_points, PhysicalParameters())
    return clearance(m, scale, body_model(m, scale, dims), margin=MARGIN)


def certify_reference_design(m, scale, ref_points):
    """Our certified clearance of the reference's design (its per-joint point pairs): (max
    off-axis distance of its points, our design, ClearanceResult or None, why not)."""
    cp, off = reference_to_our_connection_points(m, ref_points)
    mapped = RationalMechanism(m.factorizations)
    mapped.set_connection_points(cp)
    design = mapped.get_design(scale, joint_length=None)  # keep its joint segments
    try:
        return off, design, certified_clearance(mapped, scale, design.dh,
                                                design.connection_points), ""
    except ValueError as exc:  # e.g. a joint segment too short for two hubs
        return off, design, None, str(exc)


def reference_cap():
    text = os.environ.get("RL_BENCH_REFERENCE_CAP", "")
    if not text:
        return DEFAULT_CAP
    try:
        cap = float(text)
    except ValueError:
        cap = math.nan
    if not (math.isfinite(cap) and cap > 0):
        sys.exit(f"bench_clearance: RL_BENCH_REFERENCE_CAP must be a positive number of "
                 f"seconds, got {text!r}")
    return cap


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5,
                    help="repetitions of each certified clearance (median)")
    ap.add_argument("--search-repeat", type=int, default=1,
                    help="repetitions of each of our searches (median)")
    ap.add_argument("--strict-targets", action="store_true",
                    help="exit with status 3 if a speed target is missed")
    args = ap.parse_args(argv)
    sys.stdout.reconfigure(line_buffering=True)
    cap = reference_cap()

    cases = [
        {"name": "Bennett", "mech": bennett_mechanism(), "scale": BENNETT_DEMO_SCALE,
         "ref": {"kind": "coeffs",
                 "coeffs": np.asarray(bennett_curve().normalized().coeffs, float).tolist()}},
        {"name": "6R", "mech": six_r_mechanism(), "scale": SIX_R_DEMO_SCALE,
         "ref": {"kind": "poses", "poses": load_examples()["poses_eq4"]["poses"]}},
    ]

    # --- ours -----------------------------------------------------------------------------
    sys.stderr.write("bench_clearance: timing our clearance and search ...\n")
    for case in cases:
        m, scale = case["mech"], case["scale"]
        default = m.get_design(scale)
        times, found = timed(lambda: collision_free_design(m, scale), args.search_repeat)
        case["search_ms"], case["design"] = 1e3 * statistics.median(times), found
        for key, cp in (("default", default.connection_points),
                        ("collision-free", found.connection_points)):
            times, result = timed(lambda: certified_clearance(m, scale, default.dh, cp),
                                  args.repeat)
            case[key] = (1e3 * statistics.median(times), result)

    # --- the reference ----------------------------------------------------------------------
    python = ensure_reference_venv()
    ensure_reference_scipy(python)
    ref = run_reference(python, {"cases": [c["ref"] for c in cases]}, REFERENCE_AXES,
                        "bench_clearance")
    checks = []
    for case, axes in zip(cases, ref["axes"]):
        ours = unit_lines(case["mech"].joint_axes())
        theirs = unit_lines(axes)
        dev = max(line_deviation(a, b) for a, b in zip(ours, theirs)) \
            if len(ours) == len(theirs) else math.inf
        case["same_axes"] = dev < 1e-8
        checks.append((f"{case['name']}: {len(ours)} joint axes agree as lines, in loop order",
                       case["same_axes"], f"max dev {dev:.1e}"))
    for case in cases:
        scale = case["scale"]
        sys.stderr.write(f"bench_clearance: the reference's combinatorial search on the "
                         f"{case['name']} (cap {cap:g} s) ...\n")
        out, wall, progress = run_reference_capped(python, {
            "case": case["ref"], "step_length": REFERENCE_STEP_LENGTH,
            "min_joint_segment_length": JOINT_LENGTH_MM / scale,
            "max_iters": REFERENCE_MAX_ITERS}, cap)
        case["ref_out"], case["ref_wall"], case["ref_progress"] = out, wall, progress
        if out is not None and out["found"] and case["same_axes"]:
            off, design, result, why = certify_reference_design(case["mech"], scale,
                                                                out["points"])
            checks.append((f"{case['name']}: the reference's points lie on our axes "
                           "(exact mapping)", off < 1e-9, f"max off-axis {off:.1e}"))
            case["ref_design"] = (design, result, why)

    # --- report -----------------------------------------------------------------------------
    vr = ref["versions"]
    print(f"ours:      kinematics/ in-process (python {sys.version.split()[0]}, numpy "
          f"{np.__version__}); clearance: median of {args.repeat} calls, search: median of "
          f"{args.search_repeat}, each after 1 warm-up call")
    print(f"reference: rational-linkages {vr['rational_linkages']} in "
          f"{VENV.relative_to(REPO)} (python {vr['python']}, numpy {vr['numpy']}); "
          f"CollisionFreeOptimization.optimize('combinatorial_search', step_length="
          f"{REFERENCE_STEP_LENGTH:g}, min_joint_segment_length={JOINT_LENGTH_MM:g} mm / scale, "
          f"max_iters={REFERENCE_MAX_ITERS}), one call, capped at {cap:g} s\n")
    header = f"{'task':<42} {'ours (ms)':>10} {'reference (ms)':>26} {'ref/ours':>9}  target"
    print(header)
    print("-" * (len(header) + 20))
    missed = False
    for case in cases:
        for key in ("default", "collision-free"):
            ms = case[key][0]
            target = ""
            if case["name"] == "6R":
                met = ms <= CLEARANCE_TARGET_MS
                missed |= not met
                target = f"<= {CLEARANCE_TARGET_MS:g} ms: {'met' if met else 'MISSED'}"
            print(f"{'clearance, ' + case['name'] + ', ' + key + ' design':<42} {ms:>10.1f} "
                  f"{'n/a':>26} {'':>9}  {target}")
    for case in cases:
        ms, out = case["search_ms"], case["ref_out"]
        limit = SEARCH_TARGET_S[case["name"]]
        met = ms <= 1e3 * limit
        missed |= not met
        if out is None:
            ref_text, ratio = f"did not finish in {cap:g} s", f">{1e3 * cap / ms:.0f}x"
        else:
            ref_text, ratio = f"{1e3 * out['seconds']:.0f}", f"{1e3 * out['seconds'] / ms:.1f}x"
        print(f"{'search, ' + case['name']:<42} {ms:>10.0f} {ref_text:>26} {ratio:>9}  "
              f"<= {limit:g} s: {'met' if met else 'MISSED'}")
    print("\nclearance: the reference has no clearance of solids (its line-model collision "
          "check is timed\n  in bench_collision.py), so these rows have no reference time.")

    print(f"\nCertified clearance (margin {MARGIN:g} mm): minimum / certified lower bound, mm")
    for case in cases:
        for key in ("default", "collision-free"):
            r = case[key][1]
            print(f"  {case['name']:<8} {key + ' design':<22} {r.min_clearance:8.3f} / "
                  f"{r.lower_bound:8.3f}  {'collision-free' if r.collision_free else 'collides'}"
                  f"  ({r.evaluations} evaluations)")

    print("\nSearches:")
    for case in cases:
        found = case["design"]
        print(f"  ours, {case['name']}: {case['search_ms'] / 1e3:.2f} s, {found.evaluations} "
              f"sampled designs evaluated, certified clearance {found.clearance.min_clearance:.3f}"
              f" mm (>= {found.clearance.lower_bound:.3f} mm), arm length {found.arm_length:.1f}"
              f" mm, scale {found.scale:g}")
        out = case["ref_out"]
        if out is None:
            print(f"  reference, {case['name']}: did not finish within {cap:g} s (killed "
                  f"after {case['ref_wall']:.0f} s; last reported: {case['ref_progress']})")
            continue
        print(f"  reference, {case['name']}: {out['seconds']:.1f} s (process "
              f"{case['ref_wall']:.1f} s; last reported: {case['ref_progress']}), "
              + ("found a design collision-free as lines" if out["found"]
                 else "returned no design (None)"))
        if "ref_design" in case:
            design, result, why = case["ref_design"]
            print(f"    mapped to our design at scale {case['scale']:g} (joint length "
                  f"{design.joint_length:.2f} mm):")
            if result is None:
                print(f"    not a valid design of printed links: {why}")
            else:
                print("    as solids: " + result.text().replace("\n", "\n    "))

    print("\nCross-checks:")
    for name, ok, detail in checks:
        print(f"  [{'ok' if ok else 'DISAGREE'}] {name}" + (f"  ({detail})" if detail else ""))
    if not all(ok for _, ok, _ in checks):
        print("\nbench_clearance: a cross-check disagrees (see above).")
        return 1
    if missed and args.strict_targets:
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
