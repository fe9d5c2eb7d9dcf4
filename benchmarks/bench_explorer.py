# SPDX-License-Identifier: GPL-3.0-or-later
"""Speed of the solution explorer (kinematics.solution_explorer.explore_solutions) against
what the reference package rational-linkages 3.0.1 needs for the same members; prints times
and ratios.

Run from the repository root:

    tools/run.sh /usr/bin/python3 benchmarks/bench_explorer.py [--repeat N] [--ref-repeat M]
        [--strict-targets]

Tasks (ours; times in seconds, medians of --repeat runs after one untimed warm-up run):

  1. the paper's Eq. 4 poses (exact integers), samples=200: 200 members in two families;
     target (issue 14): 2 s or less without clearance.  The first call in the process is
     also printed ("cold": it imports sympy for the exact lambda = 0 members);
  2. the same with samples=400: 400 members (reported, no target);
  3. four seeded random float poses (bench_interpolation's set, the first the identity, as
     the reference requires), samples=200;
  4. Eq. 4 with clearance=True at scale 25, samples=10 (10 members): the cost of the
     certified clearance per member (no target).

The reference has no explorer of the families: for a side-by-side number it runs, in the
virtual environment of bench_core.py (benchmarks/.venv-reference, built or reused), its
interpolation of the same poses, factorization and mechanism for its one cubic (public API
only: MotionInterpolation.interpolate, FactorizationProvider.factorize_motion_curve,
RationalMechanism), and that time times the member count is printed as its estimate -- a
lower bound, without any criterion.  Where its factorization fails, the estimate is that of
its interpolation alone, marked "(interp. only)".  If that environment cannot be built
(offline), our times are printed alone and the script says so.

Cross-checks (exit status 1 if one fails): every member of ours passes through its poses;
the reference's cubic for the Eq. 4 poses is our lambda = 0 member of family 0 (the same
motion up to t -> a t + b).  Exit status 3 with --strict-targets when task 1 misses 2 s.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from bench_core import REFERENCE_HEADER, ensure_reference_venv, run_reference, timed  # noqa: E402
from bench_interpolation import EQ4, same_motion, solvable_random_poses  # noqa: E402
from kinematics.solution_explorer import explore_solutions  # noqa: E402

TARGET_SECONDS = 2.0

REFERENCE_SNIPPET = REFERENCE_HEADER + r'''
out = {"versions": VERSIONS}
for name, task in inp["tasks"].items():
    poses = [DualQuaternion(p) for p in task["poses"]]
    interpolation, whole, error, coeffs = [], [], None, None
    for _ in range(task["repeat"]):
        LineSegment.reset_counter()
        t0 = time.perf_counter()
        try:
            curve = MotionInterpolation.interpolate(poses)
            interpolation.append(time.perf_counter() - t0)
            coeffs = np.asarray(curve.coeffs, float).tolist()
            RationalMechanism(FactorizationProvider().factorize_motion_curve(curve))
            whole.append(time.perf_counter() - t0)
        except Exception as exc:  # report, do not hide
            error = f"{type(exc).__name__}: {exc}"
    out[name] = {"interpolation": interpolation, "whole": whole, "error": error,
                 "coeffs": coeffs}
json.dump(out, open(sys.argv[2], "w"))
'''


def projective_gap(u, v):
    """Distance of two 8-vectors as projective points (unit vectors, either sign)."""
    u = np.asarray(u, float) / np.linalg.norm(np.asarray(u, float))
    v = np.asarray(v, float) / np.linalg.norm(np.asarray(v, float))
    return min(np.abs(u - v).max(), np.abs(u + v).max())


def through_poses(table, poses, rtol=1e-9):
    """True if every member reaches pose 0 at t = inf (its leading coefficient) and poses
    1..3 at its family's parameters, to rtol as projective points."""
    for member in table:
        values = [member.curve.coeffs[:, 0]] + [
            member.curve.evaluate(t).array() for t in table.families[member.family].parameters]
        if max(projective_gap(v, p) for v, p in zip(values, poses)) > rtol:
            return False
    return True


def reference_times(tasks, ref_repeat):
    """{name: reference result} or (None, why) when the reference cannot be built or run."""
    try:
        python = ensure_reference_venv()
        return run_reference(python, {"tasks": {name: {"poses": poses, "repeat": ref_repeat}
                                                for name, poses in tasks.items()}},
                             REFERENCE_SNIPPET, "bench_explorer"), None
    except SystemExit as exc:  # bench_core explains on stderr and exits 2
        return None, f"the reference environment could not be built or run (exit {exc.code})"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--ref-repeat", type=int, default=3)
    parser.add_argument("--strict-targets", action="store_true")
    args = parser.parse_args(argv)
    sys.stdout.reconfigure(line_buffering=True)

    start = time.perf_counter()
    explore_solutions(EQ4, samples=200)
    cold = time.perf_counter() - start

    random_set = solvable_random_poses(4, 7)
    tasks = [  # label, poses, keyword arguments, reference task
        ("Eq. 4, samples=200", EQ4, {"samples": 200}, "eq4"),
        ("Eq. 4, samples=400", EQ4, {"samples": 400}, "eq4"),
        ("random float poses, samples=200", random_set, {"samples": 200}, "random"),
        ("Eq. 4, clearance, scale 25, samples=10", EQ4,
         {"samples": 10, "scale": 25.0, "clearance": True}, None),
    ]
    ref, why = reference_times({"eq4": EQ4, "random": random_set}, args.ref_repeat)
    if ref is None:
        print(f"REFERENCE UNAVAILABLE: {why}; our times only")
    else:
        print("reference: rational-linkages " + ref["versions"]["rational_linkages"]
              + f" (Python {ref['versions']['python']}, numpy {ref['versions']['numpy']})")

    print(f"{'task':<40}{'members':>8}{'ours (s)':>10}{'ms/member':>11}"
          f"{'reference est. (s)':>26}{'ratio':>8}  checks")
    failures, missed = 0, False
    for label, poses, kwargs, ref_name in tasks:
        times, table = timed(lambda: explore_solutions(poses, **kwargs), args.repeat)
        ours = statistics.median(times)
        through = through_poses(table, poses)
        checks = [f"{sum(m.factorizable for m in table)} factorizable",
                  f"every member through the poses: {through}"]
        failures += not through
        ref_text, ratio_text = "n/a", ""
        if ref is not None and ref_name is not None:
            r = ref[ref_name]
            per_member = r["whole"] or r["interpolation"]
            if r["error"]:
                checks.append(f"reference failed: {r['error']}"[:160])
            if per_member:
                estimate = statistics.median(per_member) * len(table)
                ref_text = f"{estimate:.1f}" + ("" if r["whole"] else " (interp. only)")
                ratio_text = f"{estimate / ours:.0f}x"
            else:
                ref_text = "failed"
            if ref_name == "eq4" and r["coeffs"] is not None:
                same = same_motion(np.asarray(table.member(0, 0).curve.coeffs, float),
                                   r["coeffs"])
                checks.append(f"reference's cubic = our family 0, lambda 0: {same}")
                failures += not same
        if label == tasks[0][0]:
            met = ours <= TARGET_SECONDS
            missed = not met
            checks.append(f"<= {TARGET_SECONDS:g} s: {'met' if met else 'MISSED'}; "
                          f"cold first call {cold:.2f} s")
        print(f"{label:<40}{len(table):>8}{ours:>10.2f}{1e3 * ours / len(table):>11.2f}"
              f"{ref_text:>26}{ratio_text:>8}  " + "; ".join(checks))
    if failures:
        return 1
    return 3 if missed and args.strict_targets else 0


if __name__ == "__main__":
    sys.exit(main())
