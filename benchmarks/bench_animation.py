# SPDX-License-Identifier: GPL-3.0-or-later
"""Time of freecad_rl.export_animation in FreeCAD's GUI under Xvfb: the 120-frame 800 x 600
GIF (the issue's target: 15 s or less) and MP4 of the paper's Bennett and 6R.

    tools/run.sh /usr/bin/python3 benchmarks/bench_animation.py [--repeat N] [--strict-targets]

The script runs itself as a GUI session (tests/gui/launcher.run_session; inside FreeCAD the
environment variable RL_BENCH_ANIMATION_SESSION is set) with a user.cfg of its own, exports
each animation `--repeat` times (view "Isometric", as make demo does), and prints the median
time, the frames per second and the file size; the files are checked here (frame count and
size with Pillow, ffprobe for the MP4).  The reference package rational-linkages has no GIF
or MP4 export (it saves PNG frames of its matplotlib plots only): no ratio is printed.

Exit status: 0 all files are right, 1 a file is wrong or the session failed, 3 (with
--strict-targets) a GIF took longer than the target.
"""

import os
import sys

FRAMES, SIZE = 120, (800, 600)
GIF_TARGET_S = 15.0
EXAMPLES = ("bennett", "six_r")


def _session():
    """Inside FreeCAD: export every example's GIF and MP4, record the times."""
    import statistics
    import time

    sys.path.insert(0, os.environ["RL_GUI_TESTS"])
    import FreeCADGui as Gui
    import session_support as support

    repeat = int(os.environ["RL_BENCH_REPEAT"])

    def export(checks, example):
        import freecad_rl
        Gui.activateWorkbench("RationalLinkagesWorkbench")
        doc = support.new_document(f"Bench_{example}")
        freecad_rl.open_mechanism_file(os.path.join(support.OUT, f"{example}.json"), doc)
        Gui.SendMsgToActiveView("ViewFit")
        support.process_events(0.3)
        for extension in ("gif", "mp4"):
            path = os.path.join(support.OUT, f"{example}.{extension}")
            times = []
            for _ in range(repeat):
                start = time.perf_counter()
                freecad_rl.export_animation(doc, path, FRAMES, 30, SIZE, view="Isometric")
                times.append(time.perf_counter() - start)
            checks[extension] = {"path": path, "seconds": statistics.median(times),
                                 "all": times}

    steps = []
    for example in EXAMPLES:
        step = (lambda e: lambda checks: export(checks, e))(example)
        step.__name__ = example
        steps.append(step)
    support.start(steps)


def _probe(path):
    import json
    import subprocess
    text = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams",
                           "v:0", "-show_entries", "stream=width,height,nb_read_frames",
                           "-of", "json", path], capture_output=True, text=True).stdout
    stream = json.loads(text or "{}").get("streams", [{}])[0]
    return int(stream.get("nb_read_frames", 0)), (stream.get("width"), stream.get("height"))


def _gif(path):
    from PIL import Image
    with Image.open(path) as image:
        return image.n_frames, image.size


def _reference_note():
    """What the reference package offers here (it is only imported if it is installed)."""
    import importlib.util
    installed = importlib.util.find_spec("rational_linkages") is not None
    return ("reference rational-linkages " + ("installed" if installed else
            "not installed in the deps folder") + ": it has no GIF or MP4 export (it saves "
            "PNG frames of its matplotlib plots only), so there is no ratio")


def main(argv):
    import argparse
    import tempfile
    from pathlib import Path

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="exports per file (median)")
    parser.add_argument("--strict-targets", action="store_true")
    args = parser.parse_args(argv)
    repo = Path(__file__).resolve().parent.parent
    sys.path.insert(0, str(repo / "tests" / "gui"))
    from launcher import run_session, save_mechanism_file

    with tempfile.TemporaryDirectory(prefix="bench_animation_") as out:
        for example in EXAMPLES:
            save_mechanism_file(os.path.join(out, f"{example}.json"), example)
        results = run_session(os.path.abspath(__file__), out,
                              env={"RL_BENCH_ANIMATION_SESSION": "1",
                                   "RL_BENCH_REPEAT": str(max(args.repeat, 1))},
                              user_cfg=os.path.join(out, "user.cfg"), timeout=1800)
        if results["errors"] or results["steps"][-1:] != ["done"]:
            print("the GUI session failed:", *results["errors"], sep="\n")
            return 1
        print(f"export_animation, {FRAMES} frames of {SIZE[0]} x {SIZE[1]}, view Isometric, "
              f"FreeCAD GUI under Xvfb (median of {max(args.repeat, 1)}):")
        wrong, slow = [], []
        for example in EXAMPLES:
            for extension, read in (("gif", _gif), ("mp4", _probe)):
                row = results["checks"][example][extension]
                frames, size = read(row["path"])
                seconds = row["seconds"]
                target = f" (target <= {GIF_TARGET_S:g} s)" if extension == "gif" else ""
                print(f"  {example:<8} {extension.upper()}  {seconds:6.2f} s  "
                      f"{FRAMES / seconds:5.1f} frames/s  "
                      f"{os.path.getsize(row['path']) / 1e6:5.2f} MB{target}")
                if (frames, tuple(size)) != (FRAMES, SIZE):
                    wrong.append(f"{example}.{extension}: {frames} frames of {size}")
                if extension == "gif" and seconds > GIF_TARGET_S:
                    slow.append(f"{example}.gif: {seconds:.1f} s")
        print(_reference_note())
    for text in wrong:
        print(f"WRONG FILE {text}")
    for text in slow:
        print(f"TARGET MISSED {text}")
    if wrong:
        return 1
    return 3 if slow and args.strict_targets else 0


if os.environ.get("RL_BENCH_ANIMATION_SESSION"):
    _session()
elif __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
