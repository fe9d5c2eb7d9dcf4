# SPDX-License-Identifier: GPL-3.0-or-later
"""Inverse dynamics of the paper's prototypes (kinematics.dynamics): the driving torque over
360 angles of the 6R and the Bennett, the joints' loads, the loop's singular configurations
(certified where it can be), and one turn of the Exudyn forward simulation driven by that
torque (kinematics.exudyn_model; once: seconds for the Bennett, a minute or two for the
6R), with the parts' mass properties of make demo's documents replaced by fixed bodies
(10 g per link).

    tools/run.sh /usr/bin/python3 benchmarks/bench_dynamics.py

No reference: the reference package only prepares parameters for a hand-written Exudyn
script and has no inverse dynamics of its own.
"""

import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "examples"))

from kinematics.dynamics import (RigidBody, inverse_dynamics, joint_reactions,  # noqa: E402
                                 loop_singularities, transmission)
from kinematics.exudyn_model import exudyn_missing, simulate_drive  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)

RUNS = 30


def bodies(mechanism):
    rng = np.random.default_rng(1)
    out = []
    for link in range(mechanism.num_joints - 1):
        a = rng.normal(size=(3, 3))
        second = a @ a.T + np.eye(3)
        out.append(RigidBody(link, 10.0, tuple(rng.normal(size=3) * 30),
                             tuple(map(tuple, (np.trace(second) * np.eye(3) - second) * 100))))
    return out


def timed(call):
    call()
    times = []
    for _ in range(RUNS):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


def main():
    for name, mechanism, scale in (("6R (Eq. 4)", six_r_mechanism(), SIX_R_DEMO_SCALE),
                                   ("Bennett (Eq. 2)", bennett_mechanism(), BENNETT_DEMO_SCALE)):
        parts = bodies(mechanism)
        best, median = timed(lambda: inverse_dynamics(mechanism, parts, scale, 30.0, 360))
        print(f"{name}: torque over 360 angles {best * 1e3:.1f} ms (median "
              f"{median * 1e3:.1f} ms)")
        result = inverse_dynamics(mechanism, parts, scale, 30.0, 360)
        best, median = timed(lambda: joint_reactions(mechanism, parts, scale, result))
        print(f"{name}: joint loads over 360 angles {best * 1e3:.1f} ms (median "
              f"{median * 1e3:.1f} ms)")
        start = time.perf_counter()
        sing = loop_singularities(mechanism)
        print(f"{name}: singular configurations in {time.perf_counter() - start:.2f} s, "
              f"{sing.samples} samples: " + ("none (certified)" if sing.certified else
                                             f"not certified, closest at "
                                             f"{sing.closest_deg:.1f} deg (condition "
                                             f"{sing.closest_ratio:.1e})"))
        if exudyn_missing():
            print(f"{name}: Exudyn not installed, no forward simulation")
            continue
        theta = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
        joint = int(np.argmax([transmission(mechanism, theta, j).min()
                               for j in range(mechanism.num_joints)]))
        start = time.perf_counter()
        sim = simulate_drive(mechanism, parts, scale, 30.0, driving_joint=joint)
        print(f"{name}: Exudyn, one turn driven at joint {joint}: "
              f"{time.perf_counter() - start:.1f} s, {sim.steps} steps, angle error "
              f"{sim.max_angle_error_deg:.4f} deg")


if __name__ == "__main__":
    main()
