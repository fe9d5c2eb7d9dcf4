# SPDX-License-Identifier: GPL-3.0-or-later
"""`make demo`: the paper's pipeline on its examples.

1. Algorithm 1 on the Bennett curve of Eq. 2 (curve -> factorization -> mechanism): the joint
   axes and link poses at a few angles;
2. the four poses of Eq. 4 -> cubic motion (Eq. 5) -> factorization -> 6R linkage;
3. for both: a collision-free design (kinematics.collision_free: every pair of printed parts
   1 mm apart over the whole cycle, certified), its design table (DH parameters and
   connection points, like the paper's Table 1), its clearance report and the line-model
   check of the same connection points;
4. for both, in FreeCAD (its GUI under Xvfb, no display needed; examples/render_demo.py):
   the parametric document (Design sheet, links, pins, Assembly, Motion) saved as FCStd,
   one STL and one STEP per printed part in print orientation, the plates (3MF), the parts
   list, the design table as CSV, the assembly order, PNG renders at three angles and an
   exploded view, the motion study (plot and CSV of every joint angle, the tool speed and
   the clearance over the cycle), the dynamics study (torque, power and joint loads at
   30 rpm under gravity: plot and CSV), the tool path as a BSpline with tool frames, and an
   animated GIF of one cycle;
5. the four poses of Eq. 4 as Pose objects driving the 6R (Synthesis feature): a pose moved,
   the mechanism following, and the solution explorer's table and plot of both families.
Everything lands in build/demo/.  Each stage says what it does as it goes (no stage is
silent for more than QUIET_AFTER seconds), and the run ends with a summary: what was
written where and the time of each stage.  The FreeCAD stage has no time limit (a slow
machine is not a broken one); it runs in a process group of its own, killed on Ctrl-C or
failure, so that no FreeCAD or Xvfb outlives the demo.
"""

import json
import math
import os
import sys
import time
from contextlib import contextmanager

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from kinematics import (FactorizationProvider, MotionInterpolation,  # noqa: E402
                        RationalMechanism)
from kinematics.lines import line_angle, line_distance  # noqa: E402
from kinematics.collision_free import collision_free_design  # noqa: E402
from kinematics.process_group import run_in_group  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_curve,  # noqa: E402
                   load_examples)

OUT_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                       "build", "demo")
#: Longest silence (s) of a stage: then the demo says what it is still waiting for.
QUIET_AFTER = 20.0
STAGES = ("Bennett of Eq. 2: factorization, collision-free design",
          "6R of Eq. 4: interpolation, factorization, collision-free design",
          "FreeCAD (GUI under Xvfb): documents, print files, renders, motion studies, "
          "animations, synthesis")
#: (stage, seconds) of the stages done so far.
stage_times = []


@contextmanager
def stage(name):
    """Announce a stage, time it, and say when it is done."""
    number = f"[{len(stage_times) + 1}/{len(STAGES)}]"
    print(f"\n{number} {name} ...")
    start = time.perf_counter()
    yield
    seconds = time.perf_counter() - start
    stage_times.append((name, seconds))
    print(f"{number} done in {seconds:.0f} s")


def bennett_demo():
    print("== Bennett linkage of Eq. 2 (paper's Algorithm 1) ==")
    c = bennett_curve()
    factors = FactorizationProvider.factorize_motion_curve(c)
    m = RationalMechanism(factors)
    print(f"degree {c.degree}, exact input: {c.is_exact}, on the Study quadric: "
          f"{c.is_on_study_quadric()}, joints: {m.num_joints}")
    for k, f in enumerate(factors):
        print(f"factorization {k}: h_i =")
        print(np.asarray(f.factor_array(), dtype=float))
    scale = BENNETT_DEMO_SCALE
    for deg in (0.0, 60.0, 121.5, 240.0):
        t = m.t_from_angle(math.radians(deg))
        axes = m.joint_axes(t)
        print(f"\n-- angle of joint 0: {deg:.1f} deg (t = {t:.6g}) --")
        print("joint axes (unit direction, moment):")
        print(axes)
        print("link poses (Study parameters, unit primal part), link 3 = base:")
        for i, pose in enumerate(m.link_poses(t)):
            print(f"  link {i}: {pose.array()}")
        n = m.num_joints
        a = [float(line_distance(axes[i], axes[(i + 1) % n])) * scale for i in range(n)]
        alpha = [math.degrees(float(line_angle(axes[i], axes[(i + 1) % n]))) for i in range(n)]
        print(f"  axis distances at scale {scale} (mm): " + ", ".join(f"{x:.6f}" for x in a))
        print("  axis angles (deg): " + ", ".join(f"{x:.6f}" for x in alpha))
    report(m, "bennett", scale)
    return m, scale


def six_r_demo():
    print("\n== 6R linkage from the four poses of Eq. 4 ==")
    poses = load_examples()["poses_eq4"]["poses"]
    families = MotionInterpolation.interpolate(poses, all_solutions=True)
    for i, fam in enumerate(families):
        print(f"family {i}: half-turn k = {np.asarray(fam.half_turn.array(), float)}, "
              f"poses 1..3 at t = {[str(t) for t in fam.parameters]}")
    curve = families[0].curve()
    print("default cubic (family 0, lam = 0), rows p0..p7, columns t^3..t^0 "
          "(Eq. 5 with its p4 coefficient 60.28125 read as 0.28125):")
    for i, row in enumerate(curve.coeffs):
        print(f"  p{i}: " + "  ".join(f"{str(c):>8}" for c in row))
    m = RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))
    print(f"on the Study quadric: {curve.is_on_study_quadric()}, joints: {m.num_joints}")
    print("joint axes at home (unit direction, moment):")
    print(m.joint_axes())
    for k, (pose, t) in enumerate(zip(poses[1:], families[0].parameters), start=1):
        tool = m.tool_pose(float(t)).array()
        p = np.array(pose, float) / np.linalg.norm(pose[:4])
        err = min(np.abs(tool - p).max(), np.abs(tool + p).max())
        print(f"pose {k}: t = {t}, angle of joint 0 = "
              f"{math.degrees(m.angle_from_t(float(t))):.6f} deg, tool pose error {err:.2e}")
    report(m, "six_r", SIX_R_DEMO_SCALE)
    return m


def report(m, name, scale):
    """Collision-free design, design table, clearance report and files of a mechanism."""
    start = time.perf_counter()
    found = collision_free_design(m, scale)
    elapsed = time.perf_counter() - start
    m.set_connection_points(found.connection_points / scale)
    print(f"\ncollision-free search at scale {scale:g} ({elapsed:.1f} s, "
          f"{found.evaluations} sampled designs): arms {found.arm_length:.1f} mm in all")
    design = m.get_design(scale, None)
    print(f"design at scale {scale:g} (mm, degrees; joint segments of "
          f"{design.joint_length:g} mm):")
    print(design.table())
    result = found.clearance  # the search's certificate of exactly these connection points
    print("clearance of the printed parts over the cycle (certified):")
    print(result.text())
    for pair in result.pairs:
        print(f"  {pair.parts[0]}-{pair.parts[1]}: {pair.min_clearance:8.3f} mm at "
              f"{pair.angle:6.1f} deg")
    start = time.perf_counter()
    contacts = m.collision_check(records=True)
    elapsed = (time.perf_counter() - start) * 1e3
    print(f"line-model check (Eq. 3) of the same connection points ({elapsed:.1f} ms): "
          + ("collision-free" if not contacts else f"{len(contacts)} contact(s)"))
    for rec in contacts:
        (ka, ia), (kb, ib) = rec["segments"]
        print(f"  t = {rec['t']:.9g} (joint 0 at {math.degrees(rec['angle']):.3f} deg): "
              f"{ka} segment {ia} meets {kb} segment {ib} at "
              f"{np.array2string(rec['point'] * scale, precision=3)} mm")
    if not result.collision_free:
        raise SystemExit(f"{name}: the collision-free design is not certified")
    path = os.path.join(OUT_DIR, f"{name}.json")
    m.save(path)
    with open(os.path.join(OUT_DIR, f"{name}_design.csv"), "w", encoding="utf-8") as fh:
        fh.write(design.to_csv())
    print(f"saved: {path}, {name}_design.csv")


def freecad_demo(jobs):
    """In FreeCAD's GUI under Xvfb (examples/render_demo.py): per mechanism the parametric
    document saved as FCStd, one STL and one STEP per link, the design CSV and PNG renders.
    Its lines are shown as they come; no time limit."""
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "render_demo.py")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(QTWEBENGINE_DISABLE_SANDBOX="1", RL_DEMO_JOBS=json.dumps(jobs),
               RL_DEMO_OUT=OUT_DIR)
    done = os.path.join(OUT_DIR, "freecad_demo.txt")
    if os.path.exists(done):
        os.remove(done)
    last = ["starting FreeCAD"]

    def line(text):
        if text.startswith(" ") or text.startswith("ERROR") or text.startswith("WARNING"):
            print(text)
        elif text.split(":")[0] in {job["name"] for job in jobs}:
            print("  " + text)
        else:
            return           # FreeCAD's own messages: kept for an error report only
        last[0] = text.strip()

    def quiet(seconds):
        print(f"    ... still working ({seconds:.0f} s in this stage; last: {last[0][:70]})")

    code, output = run_in_group(["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad",
                                 script], env=env, on_line=line, quiet_after=QUIET_AFTER,
                                on_quiet=quiet)
    if not os.path.exists(done):
        raise SystemExit(f"the FreeCAD part of the demo failed (exit status {code}):\n"
                         f"{output}")
    with open(done, encoding="utf-8") as fh:
        if "ERROR" in fh.read():
            raise SystemExit(f"the FreeCAD part of the demo failed: see {done}")


def summary(total):
    """What was written where, and the time of each stage."""
    counts = {}
    size = 0
    for folder, _, files in os.walk(OUT_DIR):
        for name in files:
            kind = os.path.splitext(name)[1].lower() or name
            counts[kind] = counts.get(kind, 0) + 1
            size += os.path.getsize(os.path.join(folder, name))
    print(f"\n== make demo: done in {total:.0f} s ==")
    for name, seconds in stage_times:
        print(f"  {seconds:6.0f} s  {name}")
    print(f"written to {OUT_DIR} ({size / 2 ** 20:.1f} MiB): "
          + ", ".join(f"{n} {kind}" for kind, n in sorted(counts.items())))
    for name in ("bennett", "six_r"):
        print(f"  {name}: {name}.FCStd, {name}/ (STL, STEP, 3MF plates, parts.txt, "
              f"design.csv, assembly.txt), {name}_design.csv, {name}_*.png, {name}.gif, "
              f"{name}_motion.csv, {name}_dynamics.png/.csv")
    print("  six_r_synthesis: six_r_synthesis.FCStd, six_r_synthesis_explorer.csv/.png; "
          "freecad_demo.txt: the FreeCAD stage's report")


def main():
    sys.stdout.reconfigure(line_buffering=True)      # progress shows at once through make
    np.set_printoptions(precision=6, suppress=True, linewidth=120)
    os.makedirs(OUT_DIR, exist_ok=True)
    start = time.perf_counter()
    with stage(STAGES[0]):
        _, bennett_scale = bennett_demo()
    with stage(STAGES[1]):
        six_r_demo()
    with stage(STAGES[2]):
        freecad_demo([{"name": "bennett", "mechanism": os.path.join(OUT_DIR, "bennett.json"),
                       "scale": bennett_scale},
                      {"name": "six_r", "mechanism": os.path.join(OUT_DIR, "six_r.json"),
                       "scale": SIX_R_DEMO_SCALE},
                      {"name": "six_r_synthesis",
                       "poses": load_examples()["poses_eq4"]["poses"],
                       "scale": SIX_R_DEMO_SCALE}])
    summary(time.perf_counter() - start)


if __name__ == "__main__":
    main()
