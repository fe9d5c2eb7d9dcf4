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
   the clearance over the cycle), the tool path as a BSpline with tool frames, and an
   animated GIF of one cycle;
5. the four poses of Eq. 4 as Pose objects driving the 6R (Synthesis feature): a pose moved,
   the mechanism following, and the solution explorer's table and plot of both families.
Everything lands in build/demo/.
"""

import json
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from kinematics import (FactorizationProvider, MotionInterpolation,  # noqa: E402
                        RationalMechanism)
from kinematics.lines import line_angle, line_distance  # noqa: E402
from kinematics.collision_free import collision_free_design  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_curve,  # noqa: E402
                   load_examples)

OUT_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                       "build", "demo")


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
    document saved as FCStd, one STL and one STEP per link, the design CSV and PNG renders."""
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "render_demo.py")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(QTWEBENGINE_DISABLE_SANDBOX="1", RL_DEMO_JOBS=json.dumps(jobs),
               RL_DEMO_OUT=OUT_DIR)
    done = os.path.join(OUT_DIR, "freecad_demo.txt")
    if os.path.exists(done):
        os.remove(done)
    proc = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad",
                           script], env=env, capture_output=True, text=True, timeout=900)
    if not os.path.exists(done):
        raise SystemExit(f"the FreeCAD part of the demo failed:\n{proc.stdout}\n{proc.stderr}")
    with open(done, encoding="utf-8") as fh:
        text = fh.read()
    print("\n== FreeCAD documents, print files and renders ==\n" + text)
    if "ERROR" in text:
        raise SystemExit("the FreeCAD part of the demo failed")


def main():
    np.set_printoptions(precision=6, suppress=True, linewidth=120)
    os.makedirs(OUT_DIR, exist_ok=True)
    _, bennett_scale = bennett_demo()
    six_r_demo()
    freecad_demo([{"name": "bennett", "mechanism": os.path.join(OUT_DIR, "bennett.json"),
                   "scale": bennett_scale},
                  {"name": "six_r", "mechanism": os.path.join(OUT_DIR, "six_r.json"),
                   "scale": SIX_R_DEMO_SCALE},
                  {"name": "six_r_synthesis", "poses": load_examples()["poses_eq4"]["poses"],
                   "scale": SIX_R_DEMO_SCALE}])


if __name__ == "__main__":
    main()
