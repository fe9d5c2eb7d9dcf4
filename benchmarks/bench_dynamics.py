# SPDX-License-Identifier: GPL-3.0-or-later
"""Inverse dynamics of the paper's prototypes (kinematics.dynamics): the driving torque over
360 angles of the 6R and the Bennett, and the joints' loads, with the parts' mass
properties of make demo's documents replaced by fixed bodies (10 g per link).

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

from kinematics.dynamics import RigidBody, inverse_dynamics, joint_reactions  # noqa: E402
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


if __name__ == "__main__":
    main()
