# SPDX-License-Identifier: GPL-3.0-or-later
"""The paper's inputs (examples/paper_examples.json) as kinematics objects."""

import json
import os

from kinematics import RationalCurve

EXAMPLES_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "paper_examples.json")


def load_examples():
    with open(EXAMPLES_FILE, encoding="utf-8") as fh:
        return json.load(fh)


def bennett_curve():
    """The Bennett motion polynomial of Eq. 2 (exact, not monic)."""
    data = load_examples()["bennett_eq2"]
    return RationalCurve(data["polynomials"], variable=data["variable"])


def six_r_mechanism():
    """The 6R linkage of the four poses of Eq. 4 (interpolated cubic, Eq. 5)."""
    from kinematics import FactorizationProvider, MotionInterpolation, RationalMechanism
    poses = load_examples()["poses_eq4"]["poses"]
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(
        MotionInterpolation.interpolate(poses)))


def bennett_mechanism():
    """The Bennett linkage of Eq. 2 (Algorithm 1)."""
    from kinematics import FactorizationProvider, RationalMechanism
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(bennett_curve()))


#: Scales (mm per unit) of make demo's collision-free prototypes.
BENNETT_DEMO_SCALE = float(load_examples()["bennett_eq2"]["table1_scale"])
SIX_R_DEMO_SCALE = float(load_examples()["poses_eq4"]["demo_scale"])
