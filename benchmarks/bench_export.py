# SPDX-License-Identifier: GPL-3.0-or-later
"""Time of the print export of the paper's 6R (and Bennett), headless: every printed part
(link halves and pins) oriented and meshed, the STL and STEP files, the plates, and
PrusaSlicer's estimates per part and per plate.

    tools/run.sh /usr/bin/python3 benchmarks/bench_export.py [--repeat N] [--example six_r]

Prints, per stage, the median time over the repetitions and the time per printed part:
prepare_print (orientation, halves, meshes), STL + STEP, plates, slicing (two slicer
processes at a time).  The reference package rational-linkages has no print export (its
links are drawn for Onshape): no ratio is printed.  Exit status 0, or 1 when a part was
not sliced or needs support beyond the issue's limits (pins 0, links 5 %).
"""

import argparse
import os
import statistics
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "examples"))

import FreeCAD as App  # noqa: E402

import freecad_rl  # noqa: E402
from freecad_rl.export import export_plates, export_step, export_stl, slice_parts  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--example", choices=("six_r", "bennett"), default="six_r")
    args = parser.parse_args()
    mechanism, scale = ((six_r_mechanism(), SIX_R_DEMO_SCALE) if args.example == "six_r"
                        else (bennett_mechanism(), BENNETT_DEMO_SCALE))
    doc = App.newDocument("BenchExport")
    freecad_rl.make_mechanism(mechanism, doc, scale=scale, collision_free=True)
    stages = {"prepare_print": [], "STL + STEP": [], "plates": [], "slicing": []}
    failures = 0
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            job = freecad_rl.prepare_print(doc)
            stages["prepare_print"].append(time.perf_counter() - start)
            start = time.perf_counter()
            export_stl(doc, folder, job)
            export_step(doc, folder, job)
            stages["STL + STEP"].append(time.perf_counter() - start)
            start = time.perf_counter()
            export_plates(doc, folder, job=job)
            stages["plates"].append(time.perf_counter() - start)
            start = time.perf_counter()
            if not slice_parts(job, folder):
                print("prusa-slicer is not installed (tools/setup.sh installs it)")
                return 1
            stages["slicing"].append(time.perf_counter() - start)
    parts = len(job.parts)
    print(f"export of the {args.example} ({parts} printed parts, {len(job.plates)} plate(s)),"
          f" median of {args.repeat}:")
    total = 0.0
    for name, times in stages.items():
        median = statistics.median(times)
        total += median
        print(f"  {name:14s} {median:7.2f} s   {1000 * median / parts:7.0f} ms per part")
    print(f"  {'total':14s} {total:7.2f} s   {1000 * total / parts:7.0f} ms per part")
    for part in job.parts:
        cut = part.slice
        limit = 0.0 if part.kind == "pin" else 0.05
        flag = ""
        if cut is None or cut.support_fraction > limit:
            failures += 1
            flag = "  <-- over the limit"
        print(f"    {part.label:8s} {cut.text() if cut else 'not sliced'}{flag}")
    for k, cut in enumerate(job.plate_slices, start=1):
        print(f"    plate {k}: {cut.text() if cut else 'not sliced'}")
    App.closeDocument(doc.Name)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
