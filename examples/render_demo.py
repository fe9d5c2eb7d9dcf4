# SPDX-License-Identifier: GPL-3.0-or-later
"""Run inside FreeCAD's GUI by examples/demo.py (under Xvfb).  For each job of RL_DEMO_JOBS
(JSON list of {name, mechanism (JSON file, with its collision-free connection points),
scale}): build the parametric document with freecad_rl.make_mechanism (keeping the file's
connection points), check its clearance from the document's own cells (links and pins) and
with FreeCAD's solids, export everything to print (freecad_rl.export_mechanism: STL and STEP
per part in print orientation, the plates as 3MF, the parts list, the design CSV), warn about
parts that do not fit the bed, save the document as FCStd, render the assembly at three
angles of joint 0 and an exploded view (pins pulled out along their axes), plot and tabulate
the motion (joint angles, tool speed, clearance), add the tool path as a BSpline and tool
frames as placements, export an animated GIF of one cycle, write the assembly order; write
a report to RL_DEMO_OUT/freecad_demo.txt; quit."""

import json
import os
import time
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore

ANGLES = (0.0, 120.0, 240.0)


def render(doc, view, png):
    """Fit the view to the mechanism's solid parts and save it as a 1024 x 768 PNG."""
    import freecad_rl
    Gui.Selection.clearSelection()
    for part, _ in freecad_rl.physical_parts(doc):
        Gui.Selection.addSelection(part)
    Gui.SendMsgToActiveView("ViewSelection")
    Gui.Selection.clearSelection()
    Gui.updateGui()
    view.saveImage(png, 1024, 768, "White")
    return png


def run_job(job, out, lines):
    import freecad_rl
    from freecad_rl.printing import assembly_instructions, explode_pins
    from kinematics import RationalMechanism
    m = RationalMechanism.from_saved_file(job["mechanism"])
    name = job["name"]
    doc = App.newDocument(name)
    motion = freecad_rl.make_mechanism(m, doc, scale=job["scale"], joint_length=None)
    report = freecad_rl.clearance_report(doc, margin=1.0)
    lines.append(f"{name}: clearance of the document's parts: " + report.text())
    if not report.collision_free:
        lines.append(f"ERROR: {name} is not collision-free")
    start = time.perf_counter()
    sweep = freecad_rl.solid_sweep(doc, step=2.0)
    lines.append(f"  FreeCAD's solids (OCC) at every 2 deg ({time.perf_counter() - start:.0f} s): "
                 f"largest common volume of two parts {sweep.overlap:.3g} mm^3, smallest "
                 f"distance of parts that share no joint {sweep.gap:.2f} mm "
                 f"(at {sweep.gap_angle:g} deg)")
    if sweep.overlap > 1e-6 or sweep.gap < 0.9 * report.margin:
        lines.append(f"ERROR: {name}: the solids collide")
    folder = os.path.join(out, name)
    start = time.perf_counter()
    exported = freecad_rl.export_mechanism(doc, folder)
    printing = exported.job
    lines.append(f"  print files ({time.perf_counter() - start:.1f} s): {len(printing.parts)} "
                 f"parts on {len(printing.plates)} plate(s) of "
                 + " x ".join(f"{b:g}" for b in printing.bed) + " mm")
    for part in printing.parts:
        lines.append("    " + part.text())
    for text, count in printing.hardware:
        lines.append(f"    {count} x {text}")
    for warning in exported.warnings:
        lines.append(f"  WARNING: {warning}")
    instructions = os.path.join(folder, "assembly.txt")
    with open(instructions, "w", encoding="utf-8") as fh:
        fh.write("\n".join(assembly_instructions(doc)) + "\n")
    gui_doc = Gui.getDocument(doc.Name)
    for obj in doc.Objects:  # the Assembly's origin would dominate the view's extent
        if obj.TypeId in ("App::Origin", "App::Line", "App::Plane"):
            gui_doc.getObject(obj.Name).Visibility = False
    view = gui_doc.ActiveView
    view.viewIsometric()
    start = time.perf_counter()
    pngs = []
    for angle in ANGLES:
        motion.Angle = angle
        doc.recompute()
        pngs.append(render(doc, view, os.path.join(out, f"{name}_{int(angle):03d}deg.png")))
    motion.Angle = 0.0
    doc.recompute()
    explode_pins(doc)
    pngs.append(render(doc, view, os.path.join(out, f"{name}_exploded.png")))
    render_s = time.perf_counter() - start
    doc.recompute()      # the Motion driver puts the pins back
    start = time.perf_counter()
    studies = [freecad_rl.plot_motion(doc, os.path.join(out, f"{name}_motion.png")),
               freecad_rl.export_motion_csv(doc, os.path.join(out, f"{name}_motion.csv"))]
    lines.append(f"  motion study ({time.perf_counter() - start:.1f} s): joint angles, tool "
                 "speed and clearance over the cycle: "
                 + ", ".join(os.path.basename(p) for p in studies))
    curve = freecad_rl.make_tool_path_curve(doc)
    frames = freecad_rl.make_pose_frames(doc, 12)
    lines.append(f"  tool path as a BSpline (degree {curve.Shape.Edges[0].Curve.Degree}) and "
                 f"{len(frames.Group)} tool frames as placements, in the FCStd")
    start = time.perf_counter()
    gif = freecad_rl.export_animation(doc, os.path.join(out, f"{name}.gif"), view="Isometric")
    lines.append(f"  animation ({time.perf_counter() - start:.1f} s): {os.path.basename(gif)}")
    fcstd = os.path.join(out, f"{name}.FCStd")
    doc.saveAs(fcstd)
    sizes = sum(os.path.getsize(p) for p in exported.paths)
    lines.append(f"{name}: {fcstd} ({os.path.getsize(fcstd) // 1024} kB), scale "
                 f"{motion.Scale:.6g} mm per unit")
    lines.append(f"  {len(exported.paths)} files in {folder} ({sizes // 1024} kB): "
                 + ", ".join(sorted({os.path.splitext(p)[1] for p in exported.paths}))
                 + ", assembly.txt")
    lines.append(f"  renders ({render_s:.1f} s): " + ", ".join(os.path.basename(p)
                                                              for p in pngs))
    App.closeDocument(doc.Name)


def run():
    out = os.environ["RL_DEMO_OUT"]
    lines = []
    try:
        Gui.activateWorkbench("RationalLinkagesWorkbench")
        for job in json.loads(os.environ["RL_DEMO_JOBS"]):
            run_job(job, out, lines)
    except Exception:
        lines.append("ERROR\n" + traceback.format_exc())
    with open(os.path.join(out, "freecad_demo.txt"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    QtCore.QTimer.singleShot(0, Gui.getMainWindow().close)


QtCore.QTimer.singleShot(500, run)
