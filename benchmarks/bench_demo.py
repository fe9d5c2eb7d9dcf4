# SPDX-License-Identifier: GPL-3.0-or-later
"""Time of `make demo`'s stages, and of the test suite's slowest modules.

    tools/run.sh /usr/bin/python3 benchmarks/bench_demo.py [--tests MODULE ...]

Runs examples/demo.py (as `make demo` does, in a process group of its own) and prints the
time of each of its stages from the demo's own summary, and the whole run's; with --tests,
runs pytest on the given test modules (e.g. tests/freecad/test_clearance_doc.py) and prints
each module's total time (setup, calls and teardown of its tests, from pytest's
--durations=0 report).  The reference package has no such main job: no ratio is printed.
Exit status 0, or 1 when the demo or a test failed.
"""

import argparse
import os
import re
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from kinematics.process_group import run_in_group  # noqa: E402

#: A stage line of the demo's closing summary: "  <seconds> s  <stage>".
STAGE_LINE = re.compile(r"^\s+(\d+) s  (.+)$")
#: A line of pytest's durations report: "<seconds>s <when> <module>::<test>".
DURATION_LINE = re.compile(r"^(\d+\.\d+)s (setup|call|teardown)\s+([^:\s]+)::")


def demo_stages():
    """(exit status, [(stage, seconds)], total seconds) of one run of examples/demo.py."""
    start = time.perf_counter()
    code, output = run_in_group([sys.executable, os.path.join(ROOT, "examples", "demo.py")],
                                env=dict(os.environ), on_line=_progress)
    total = time.perf_counter() - start
    summary = output.split("== make demo: done", 1)
    stages = [(m.group(2), float(m.group(1))) for m in
              (STAGE_LINE.match(line) for line in summary[-1].splitlines()[1:])
              if m] if len(summary) == 2 else []
    return code, stages, total


def _progress(line):
    if re.match(r"^\[\d+/\d+\]", line):
        print(f"  demo: {line}", flush=True)


def module_times(modules):
    """(exit status, {module: seconds}) of one pytest run over `modules`."""
    code, output = run_in_group([sys.executable, "-m", "pytest", "-q", "--durations=0",
                                 "-p", "no:cacheprovider", *modules], env=dict(os.environ),
                                cwd=ROOT)
    times = {}
    for line in output.splitlines():
        match = DURATION_LINE.match(line.strip())
        if match:
            times[match.group(3)] = times.get(match.group(3), 0.0) + float(match.group(1))
    return code, times


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tests", nargs="*", default=[],
                        help="test modules to time (default: none)")
    args = parser.parse_args()
    status = 0
    code, stages, total = demo_stages()
    print(f"make demo: {total:.0f} s in all (exit status {code})")
    for name, seconds in stages:
        print(f"  {seconds:6.0f} s  {name}")
    if code != 0 or not stages:
        status = 1
    if args.tests:
        code, times = module_times(args.tests)
        print(f"tests (exit status {code}):")
        for module, seconds in sorted(times.items(), key=lambda item: -item[1]):
            print(f"  {seconds:7.1f} s  {module}")
        status = status or (1 if code != 0 else 0)
    return status


if __name__ == "__main__":
    sys.exit(main())
