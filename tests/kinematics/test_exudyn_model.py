# SPDX-License-Identifier: GPL-3.0-or-later
"""kinematics.exudyn_model: Exudyn's forward simulation against kinematics.dynamics, two
independent computations.  Driven by the computed torque, the loop follows the prescribed
constant speed within 0.1 deg over a full turn (the Bennett here; the 6R on its real parts
in tests/freecad/test_dynamics_doc.py); released from rest under gravity it keeps its
total energy within 0.1 % over one second; bad input and a missing Exudyn give clear errors."""

import math
import os
import sys

import numpy as np
import pytest

from kinematics import exudyn_model
from kinematics.dynamics import RigidBody, inverse_dynamics

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples"))
import paper  # noqa: E402

exudyn = pytest.importorskip("exudyn")      # a skip fails the run (conftest.py)


def _rods(mechanism, scale):
    """Each moving link as a rod between its two joints' home feet (PLA-like: 5 g + 0.1 g
    per mm, plus the pins' share), inertia of a rod with a 2 mm radius of gyration."""
    axes = mechanism.joint_axes()
    feet = [np.cross(a[:3], a[3:]) * scale for a in axes]
    bodies = []
    for link in range(mechanism.num_joints - 1):
        a, b = feet[link], feet[link + 1]
        length = float(np.linalg.norm(b - a)) + 10.0
        mass = 5.0 + 0.1 * length
        u = (b - a) / max(np.linalg.norm(b - a), 1e-9)
        inertia = mass * length ** 2 / 12 * (np.eye(3) - np.outer(u, u)) + 4 * mass * np.eye(3)
        bodies.append(RigidBody(link, mass, tuple((a + b) / 2), tuple(map(tuple, inertia))))
    return bodies


DESIGNS = {"bennett": (paper.bennett_mechanism, paper.BENNETT_DEMO_SCALE),
           "six_r": (paper.six_r_mechanism, paper.SIX_R_DEMO_SCALE)}


@pytest.fixture(scope="module", params=sorted(DESIGNS))
def design(request):
    make, scale = DESIGNS[request.param]
    mechanism = make()
    return request.param, mechanism, float(scale), _rods(mechanism, float(scale))


@pytest.mark.parametrize("joint", [0, 1])
def test_the_computed_torque_drives_the_prescribed_motion(joint):
    """The Bennett driven at two of its joints (the 6R, a minute, is checked on its real
    parts in tests/freecad/test_dynamics_doc.py)."""
    mechanism, scale = paper.bennett_mechanism(), float(paper.BENNETT_DEMO_SCALE)
    bodies = _rods(mechanism, scale)
    sim = exudyn_model.simulate_drive(mechanism, bodies, scale, speed_rpm=30.0,
                                      driving_joint=joint)
    assert sim.times_s[-1] == pytest.approx(2.0)                # one turn at 30 rpm
    assert abs(sim.angle_deg[-1] - 360.0) < 0.1
    assert sim.max_angle_error_deg < 0.1, (joint, sim.max_angle_error_deg)


def test_a_wrong_torque_does_not_follow():
    """The check can fail: half the computed torque (an under-powered drive) falls behind."""
    mechanism, scale = paper.bennett_mechanism(), float(paper.BENNETT_DEMO_SCALE)
    heavy = [RigidBody(b.link, 2 * b.mass_g, b.centre_mm,
                       tuple(map(tuple, 2 * np.array(b.inertia_gmm2))))
             for b in _rods(mechanism, scale)]
    light = _rods(mechanism, scale)
    # drive the heavy loop with the light loop's torque: it must lag or run away
    table = inverse_dynamics(mechanism, light, scale, 30.0, 360)
    assert table.peak_torque_Nmm > 0
    sim = exudyn_model.simulate_drive(mechanism, heavy, scale, speed_rpm=30.0,
                                      torque_bodies=light)
    assert sim.max_angle_error_deg > 1.0


def test_a_free_swing_keeps_its_energy(design):
    name, mechanism, scale, bodies = design
    sim = exudyn_model.simulate_free_swing(mechanism, bodies, scale, start_deg=60.0,
                                           seconds=1.0)
    assert sim.max_energy_drift < 1e-3, (name, sim.max_energy_drift)
    kinetic_range = np.ptp(sim.energy_J)
    assert np.isfinite(sim.energy_J).all() and sim.steps >= 1000
    assert kinetic_range <= 1e-3 * np.abs(sim.energy_J).max() + 1e-12


@pytest.mark.parametrize("kwargs, message", [
    ({"speed_rpm": -5.0}, "speed"), ({"speed_rpm": math.nan}, "speed"),
    ({"speed_rpm": "fast"}, "speed"), ({"driving_joint": 7}, "driving joint"),
    ({"turns": 0}, "turns"), ({"steps": 3}, "steps")])
def test_bad_drive_input(kwargs, message):
    mechanism, scale = paper.bennett_mechanism(), float(paper.BENNETT_DEMO_SCALE)
    with pytest.raises(ValueError, match=message):
        exudyn_model.simulate_drive(mechanism, _rods(mechanism, scale), scale, **kwargs)


@pytest.mark.parametrize("kwargs, message", [
    ({"start_deg": math.inf}, "start angle"), ({"seconds": -1.0}, "seconds"),
    ({"steps": 2.5}, "steps")])
def test_bad_swing_input(kwargs, message):
    mechanism, scale = paper.bennett_mechanism(), float(paper.BENNETT_DEMO_SCALE)
    with pytest.raises(ValueError, match=message):
        exudyn_model.simulate_free_swing(mechanism, _rods(mechanism, scale), scale, **kwargs)


def test_a_missing_exudyn_names_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "exudyn", None)        # import exudyn -> ImportError
    assert "exudyn" in exudyn_model.exudyn_missing()
    mechanism, scale = paper.bennett_mechanism(), float(paper.BENNETT_DEMO_SCALE)
    with pytest.raises(RuntimeError, match="pip install exudyn"):
        exudyn_model.simulate_drive(mechanism, _rods(mechanism, scale), scale)


def test_progress_and_cancel():
    mechanism, scale = paper.bennett_mechanism(), float(paper.BENNETT_DEMO_SCALE)
    bodies = _rods(mechanism, scale)
    shares = []
    sim = exudyn_model.simulate_drive(mechanism, bodies, scale, steps=2000,
                                      progress=lambda share: shares.append(share))
    assert len(shares) >= 99 and shares == sorted(shares) and 0 < shares[0] <= shares[-1] <= 1
    assert shares[-1] > 0.98 and sim.max_angle_error_deg < 0.1
    with pytest.raises(exudyn_model.SimulationCancelled, match="stopped at"):
        exudyn_model.simulate_drive(mechanism, bodies, scale, steps=2000,
                                    progress=lambda share: share < 0.3)
