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
a report to RL_DEMO_OUT/freecad_demo.txt; quit.  A job with "poses" (Study parameters) and
scale instead builds them as Pose objects driving a mechanism (synthesis_job).  Every line
of the report, and the progress of the long steps, goes to standard output as it comes
(examples/demo.py shows it)."""

import json
import math
import os
import time
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore

ANGLES = (0.0, 120.0, 240.0)
#: Step (degrees) of the demo's OCC sweep: a sampled cross-check of the certified clearance
#: (the tests sweep at 2 degrees).
SWEEP_STEP = 30.0
#: Least time (s) between two progress lines of one step.
PROGRESS_EVERY = 5.0


def show(text):
    """Write a line to the process's standard output, which the demo reads as it comes
    (FreeCAD's GUI sends print() to its report view instead)."""
    os.write(1, (text + "\n").encode("utf-8", "replace"))


def say(lines, text):
    """A line of the report: kept for freecad_demo.txt and shown now."""
    lines.append(text)
    show(text)


class Progress:
    """A progress(...) callback for a long step: shows "what: how far" at most every
    PROGRESS_EVERY seconds, and whenever the text changes."""

    def __init__(self, what):
        self.what, self.shown, self.text = what, 0.0, None

    def __call__(self, done, total_or_text):
        if isinstance(total_or_text, str):          # (fraction, text)
            text = f"{100 * done:.0f} %, {total_or_text}"
            key = total_or_text
        else:                                       # (done, total)
            text = f"{done} of {total_or_text}"
            key = None
        now = time.monotonic()
        if key != self.text or now - self.shown >= PROGRESS_EVERY:
            self.text, self.shown = key, now
            show(f"    {self.what}: {text}")
        return True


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
    say(lines, f"{name}: clearance of the document's parts: " + report.text())
    if not report.collision_free:
        say(lines, f"ERROR: {name} is not collision-free")
    start = time.perf_counter()
    sweep = freecad_rl.solid_sweep(doc, step=SWEEP_STEP,
                                   progress=Progress(f"{name}: OCC sweep, angles"))
    say(lines, f"  FreeCAD's solids (OCC) at every {SWEEP_STEP:g} deg "
               f"({time.perf_counter() - start:.0f} s): largest common volume of two parts "
               f"{sweep.overlap:.3g} mm^3, smallest distance of parts that share no joint "
               f"{sweep.gap:.2f} mm (at {sweep.gap_angle:g} deg)")
    if sweep.overlap > 1e-6 or sweep.gap < 0.9 * report.margin:
        say(lines, f"ERROR: {name}: the solids collide")
    folder = os.path.join(out, name)
    start = time.perf_counter()
    exported = freecad_rl.export_mechanism(doc, folder,
                                           progress=Progress(f"{name}: print files"))
    printing = exported.job
    say(lines, f"  print files ({time.perf_counter() - start:.1f} s): {len(printing.parts)} "
               f"parts on {len(printing.plates)} plate(s) of "
               + " x ".join(f"{b:g}" for b in printing.bed) + " mm")
    for part in printing.parts:
        say(lines, "    " + part.text())
    for text, count in printing.hardware:
        say(lines, f"    {count} x {text}")
    for warning in exported.warnings:
        say(lines, f"  WARNING: {warning}")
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
    say(lines, f"  motion study ({time.perf_counter() - start:.1f} s): joint angles, tool "
               "speed and clearance over the cycle: "
               + ", ".join(os.path.basename(p) for p in studies))
    start = time.perf_counter()
    # the Exudyn forward check for the Bennett (seconds); the 6R's fastest phase needs
    # about 23000 steps (a minute), so its check runs in the tests, not here
    simulate = len(freecad_rl.mechanism_parts(doc)[1]) == 4
    study = freecad_rl.dynamics_study(doc, speed_rpm=30.0, simulate=simulate)
    files = [study.plot(os.path.join(out, f"{name}_dynamics.png")),
             study.csv(os.path.join(out, f"{name}_dynamics.csv"))]
    sing = study.singularities
    checked = (f"; Exudyn driven by that torque: angle within "
               f"{study.simulation.max_angle_error_deg:.3f} deg over one turn "
               f"({study.simulation.steps} steps)" if study.simulation else "")
    say(lines, f"  dynamics ({time.perf_counter() - start:.1f} s), joint 0 at 30 rpm, "
               f"gravity -z: peak torque {study.peak_torque_Nmm:.3g} N mm "
               f"({study.peak_torque_kgcm:.3g} kg cm), peak power {study.peak_power_W:.3g} W, "
               f"lowest pin safety factor {study.pin_safety_factor:.3g}, best driving joint "
               f"{study.best_driving_joint} "
               f"({study.peak_torque_by_joint_Nmm[study.best_driving_joint]:.3g} N mm), no "
               f"dead point (proved), "
               + ("no singular configuration (certified)" if sing.certified else
                  f"closest to singular at {sing.closest_deg:.1f} deg (screw condition "
                  f"{sing.closest_ratio:.1e})") + checked + ": "
               + ", ".join(os.path.basename(p) for p in files))
    curve = freecad_rl.make_tool_path_curve(doc)
    frames = freecad_rl.make_pose_frames(doc, 12)
    say(lines, f"  tool path as a BSpline (degree {curve.Shape.Edges[0].Curve.Degree}) and "
               f"{len(frames.Group)} tool frames as placements, in the FCStd")
    start = time.perf_counter()
    gif = freecad_rl.export_animation(doc, os.path.join(out, f"{name}.gif"), view="Isometric",
                                      progress=Progress(f"{name}: animation frames"))
    say(lines, f"  animation ({time.perf_counter() - start:.1f} s): {os.path.basename(gif)}")
    fcstd = os.path.join(out, f"{name}.FCStd")
    doc.saveAs(fcstd)
    sizes = sum(os.path.getsize(p) for p in exported.paths)
    say(lines, f"{name}: {fcstd} ({os.path.getsize(fcstd) // 1024} kB), scale "
               f"{motion.Scale:.6g} mm per unit")
    say(lines, f"  {len(exported.paths)} files in {folder} ({sizes // 1024} kB): "
               + ", ".join(sorted({os.path.splitext(p)[1] for p in exported.paths}))
               + ", assembly.txt")
    say(lines, f"  renders ({render_s:.1f} s): " + ", ".join(os.path.basename(p)
                                                          for p in pngs))
    App.closeDocument(doc.Name)


def synthesis_job(job, out, lines):
    """The paper's four poses as Pose objects driving a 6R (the Synthesis feature): pose 2
    turned by 3 degrees, recompute, the tool frame checked at every pose; the solution
    explorer's table (CSV) and plot; the document saved and rendered with its preview."""
    import freecad_rl
    from kinematics.solution_plot import plot_solutions
    from freecad_rl.mechanism_document import pose_placement
    from freecad_rl.workflow import pose_families, poses_from_placements
    from kinematics import DualQuaternion
    name, scale = job["name"], job["scale"]
    doc = App.newDocument(name)
    start = time.perf_counter()
    poses = [freecad_rl.make_pose(pose_placement(DualQuaternion(p), scale), doc)
             for p in job["poses"]]
    synthesis = freecad_rl.make_synthesis(poses, doc=doc, unit=scale)
    turn = App.Rotation(App.Vector(1, 0, 0), 3.0)
    poses[1].Placement = App.Placement(poses[1].Placement.Base,
                                       turn.multiply(poses[1].Placement.Rotation))
    doc.recompute()
    seconds = time.perf_counter() - start
    motion = doc.getObject(synthesis.MotionName)
    mechanism = motion.Proxy.mechanism(motion)
    kinematic_poses, _ = poses_from_placements([p.Placement for p in poses], unit=scale)
    tool = doc.getObject(motion.ToolFrameName)
    gaps = []
    for pose, t in zip(poses[1:], pose_families(kinematic_poses)[0].parameters):
        motion.Angle = math.degrees(float(mechanism.angle_from_t(float(t))))
        doc.recompute()
        gaps.append((tool.Placement.Base - pose.Placement.Base).Length)
    motion.Angle = 0.0
    doc.recompute()
    say(lines, f"{name}: Pose objects at Eq. 4 x {scale:g} mm, pose 2 turned 3 deg, "
               f"recomputed ({seconds:.1f} s): {synthesis.Status}; tool frame to poses "
               f"2-4: {', '.join(f'{g:.1e}' for g in gaps)} mm")
    start = time.perf_counter()
    table = freecad_rl.explore_solutions(synthesis, samples=200)
    explore_s = time.perf_counter() - start
    csv_path = os.path.join(out, f"{name}_explorer.csv")
    table.write_csv(csv_path)
    png = plot_solutions(table, os.path.join(out, f"{name}_explorer.png"))
    best = table.best_by("size")
    say(lines, f"  explorer ({explore_s:.1f} s): {len(table)} members, "
               f"{sum(m.factorizable for m in table)} factorizable; best by size: family "
               f"{best.family}, lambda {best.lam:.4g}, {best.size:.1f} mm (lambda 0: "
               f"{table.member(0, 0.0).size:.1f} mm); {os.path.basename(csv_path)}, "
               f"{os.path.basename(png)}")
    fcstd = os.path.join(out, f"{name}.FCStd")
    doc.saveAs(fcstd)
    gui_doc = Gui.getDocument(doc.Name)
    Gui.getMainWindow().setFocus()
    view = gui_doc.ActiveView
    view.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    Gui.updateGui()
    shot = os.path.join(out, f"{name}.png")
    view.saveImage(shot, 1024, 768, "White")
    say(lines, f"  {fcstd}, render {os.path.basename(shot)}")
    App.closeDocument(doc.Name)


def run():
    out = os.environ["RL_DEMO_OUT"]
    lines = []
    try:
        Gui.activateWorkbench("RationalLinkagesWorkbench")
        for job in json.loads(os.environ["RL_DEMO_JOBS"]):
            show(f"  -- {job['name']} --")
            (synthesis_job if "poses" in job else run_job)(job, out, lines)
    except Exception:
        say(lines, "ERROR\n" + traceback.format_exc())
    with open(os.path.join(out, "freecad_demo.txt"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    QtCore.QTimer.singleShot(0, Gui.getMainWindow().close)


QtCore.QTimer.singleShot(500, run)
