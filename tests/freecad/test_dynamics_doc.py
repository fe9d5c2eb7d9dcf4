# SPDX-License-Identifier: GPL-3.0-or-later
"""Dynamics of the paper's prototypes (issue 23), against computations independent of
kinematics.dynamics: the parts' mass properties against OCC, and the driving torque
against the power balance of the placed solids, by finite differences of their energies
(OCC centres and inertias at each Motion angle, velocities from the placements)."""

import math

import numpy as np
import pytest

import FreeCAD as App

import freecad_rl
from freecad_rl import dynamics_doc
from freecad_rl.mechanism_document import joint_pins
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,
                   six_r_mechanism)

DENSITY = 1.24e-3       # g/mm^3 (PLA)


@pytest.fixture(scope="module", params=["bennett", "six_r"])
def prototype(request):
    mechanism, scale = ((bennett_mechanism(), BENNETT_DEMO_SCALE) if request.param == "bennett"
                        else (six_r_mechanism(), SIX_R_DEMO_SCALE))
    doc = App.newDocument(f"Dynamics_{request.param}")
    motion = freecad_rl.make_mechanism(mechanism, doc, scale=scale)
    motion.Angle = 40.0
    doc.recompute()
    yield doc, motion
    App.closeDocument(doc.Name)


def _parts(doc, motion):
    return list(freecad_rl.mechanism_parts(doc, motion)[1]) + list(joint_pins(doc, motion))


def _local_mass_properties(doc, motion):
    """Every part's OCC volume, centre and inertia (unit density) in its own axes (its
    Placement undone, by FreeCAD's Placement arithmetic)."""
    out = []
    for part in _parts(doc, motion):
        solid = part.Shape.Solids[0] if len(part.Shape.Solids) == 1 else part.Shape
        matrix = solid.MatrixOfInertia
        inertia = np.array([[matrix.A[4 * r + c] for c in range(3)] for r in range(3)])
        back = part.Placement.inverse()
        turn = np.array(back.Rotation.toMatrix().A).reshape(4, 4)[:3, :3]
        out.append((solid.Volume, back.multVec(solid.CenterOfMass), turn @ inertia @ turn.T))
    return out


def _placed_state(doc, motion, angle, local):
    """Every part's volume, centre, inertia (unit density) and rotation at `angle`
    (degrees), from its Placement there."""
    motion.Angle = angle
    doc.recompute()
    out = []
    for part, (volume, centre, inertia) in zip(_parts(doc, motion), local):
        rotation = np.array(part.Placement.Rotation.toMatrix().A).reshape(4, 4)[:3, :3]
        out.append((volume, np.array(tuple(part.Placement.multVec(centre))),
                    rotation @ inertia @ rotation.T, rotation))
    return out


def _energy(doc, motion, angle, rate, gravity, local, delta=1e-4):
    """Kinetic + potential energy (g mm^2 / s^2) of the placed parts at `angle` (degrees)
    moving at `rate` rad/s of joint 0: velocities by central differences of placements."""
    before = _placed_state(doc, motion, angle - math.degrees(delta), local)
    after = _placed_state(doc, motion, angle + math.degrees(delta), local)
    now = _placed_state(doc, motion, angle, local)
    energy = 0.0
    for (v, c, inertia, rot), (_, c0, _, r0), (_, c1, _, r1) in zip(now, before, after):
        m = v * DENSITY
        velocity = (c1 - c0) / (2 * delta) * rate
        spin = (r1 - r0) / (2 * delta) @ rot.T * rate
        omega = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
        energy += 0.5 * m * velocity @ velocity + 0.5 * omega @ (inertia * DENSITY) @ omega
        energy -= m * c @ gravity
    return energy


def test_part_masses_are_occ_volume_times_density(prototype):
    doc, motion = prototype
    masses = dynamics_doc.part_masses(doc)
    parts = _parts(doc, motion)
    assert [m.label for m in masses] == [p.Label for p in parts]
    for m, part in zip(masses, parts):
        assert m.volume_mm3 == pytest.approx(part.Shape.Volume, rel=1e-12)
        assert m.mass_g == pytest.approx(part.Shape.Volume * DENSITY, rel=1e-12)
    assert float(motion.Angle) == 40.0      # the document is as it was


def test_home_inertia_follows_the_parallel_axis_theorem(prototype):
    """The whole loop's inertia about its centre of mass at the home pose: from the parts'
    PartMass (shifted by the parallel-axis theorem) and from OCC on the fused home solids."""
    doc, motion = prototype
    masses = dynamics_doc.part_masses(doc)
    total = sum(m.mass_g for m in masses)
    centre = sum(np.array(m.centre_mm) * m.mass_g for m in masses) / total
    inertia = sum(np.array(m.inertia_gmm2) + m.mass_g * (
        (np.array(m.centre_mm) - centre) @ (np.array(m.centre_mm) - centre) * np.eye(3)
        - np.outer(np.array(m.centre_mm) - centre, np.array(m.centre_mm) - centre))
        for m in masses)
    motion.Angle = 0.0
    doc.recompute()
    try:
        # the placed solids themselves (a compound of copies crashed FreeCAD 1.0 here)
        solids = [s for p in _parts(doc, motion) for s in p.Shape.Solids]
        volume = sum(s.Volume for s in solids)
        occ_centre = sum(np.array(tuple(s.CenterOfMass)) * s.Volume for s in solids) / volume
        assert total == pytest.approx(volume * DENSITY, rel=1e-12)
        assert np.allclose(centre, occ_centre, atol=1e-6)
        # about the centre, by OCC's own inertia of each solid shifted there
        occ = np.zeros((3, 3))
        for s in solids:
            matrix = s.MatrixOfInertia
            own = np.array([[matrix.A[4 * r + c] for c in range(3)] for r in range(3)])
            r = np.array(tuple(s.CenterOfMass)) - occ_centre
            occ += own + s.Volume * (r @ r * np.eye(3) - np.outer(r, r))
        assert np.allclose(inertia, occ * DENSITY, rtol=1e-9, atol=1e-9 * np.abs(occ).max())
    finally:
        motion.Angle = 40.0
        doc.recompute()


@pytest.mark.parametrize("gravity, payload_g", [((0.0, 0.0, 0.0), 0.0),
                                                ((0.0, 0.0, -9806.65), 50.0)],
                         ids=["no-gravity", "gravity-payload"])
def test_torque_is_the_power_balance_of_the_placed_solids(prototype, gravity, payload_g):
    """tau = dE/dtheta at a constant speed of joint 0 (the power balance tau theta_dot =
    dE/dt), E from the placed OCC solids by finite differences, at 72 angles: within 0.5 %
    of the peak torque.  The payload (a point mass at the tool frame) is added to E."""
    doc, motion = prototype
    speed_rpm = 30.0
    study = freecad_rl.dynamics_study(doc, speed_rpm=speed_rpm, payload_g=payload_g,
                                      gravity=gravity, samples=72)
    rate = speed_rpm * 2 * math.pi / 60.0
    mechanism = motion.Proxy.mechanism(motion)
    scale = float(motion.Scale)
    g = np.array(gravity)
    step = 2e-3        # rad, the difference of the energies
    errors = []
    local = _local_mass_properties(doc, motion)
    try:
        for angle, torque in zip(study.angles_deg, study.torque_Nmm):
            energies = []
            for sign in (-1, 1):
                a = angle + sign * math.degrees(step)
                e = _energy(doc, motion, a, rate, g, local)
                if payload_g:
                    t = mechanism.t_from_angle(math.radians(a))
                    tool = np.array(mechanism.tool_pose(t).translation()) * scale
                    tp = np.array(mechanism.tool_pose(mechanism.t_from_angle(
                        math.radians(a) + 1e-5)).translation()) * scale
                    tm = np.array(mechanism.tool_pose(mechanism.t_from_angle(
                        math.radians(a) - 1e-5)).translation()) * scale
                    v = (tp - tm) / 2e-5 * rate
                    e += 0.5 * payload_g * v @ v - payload_g * tool @ g
                energies.append(e)
            balance = (energies[1] - energies[0]) / (2 * step) * 1e-6      # N mm
            errors.append(abs(balance - torque))
    finally:
        motion.Angle = 40.0
        doc.recompute()
    assert max(errors) <= 0.005 * study.peak_torque_Nmm, (max(errors), study.peak_torque_Nmm)


def test_study_reports_and_writes_csv_and_plot(prototype, tmp_path):
    doc, motion = prototype
    study = freecad_rl.dynamics_study(doc, speed_rpm=30.0, payload_g=20.0)
    n = len(motion.LinkNames)
    assert study.peak_torque_Nmm == pytest.approx(np.abs(study.torque_Nmm).max())
    assert study.peak_torque_kgcm == pytest.approx(study.peak_torque_Nmm / 98.0665)
    # the recommendation: the lowest peak torque among the joints whose worst transmission
    # is within 10 % of the best one's
    worst = study.transmission_by_joint
    assert len(worst) == n and all(0 < w <= 1 for w in worst)
    good = [j for j in range(n) if worst[j] >= 0.9 * max(worst)]
    assert study.best_driving_joint in good
    assert study.peak_torque_by_joint_Nmm[study.best_driving_joint] == \
        min(study.peak_torque_by_joint_Nmm[j] for j in good)
    assert len(study.peak_torque_by_joint_Nmm) == n and study.dead_points_deg == [[]] * n
    sing = study.singularities
    assert sing.rank == n - 1 and sing.singular_deg == ()
    if n == 4:                                   # the Bennett: proved regular everywhere
        assert sing.certified and sing.lower_bound > 0
    else:                                        # the 6R: close to singular near 16 deg
        assert sing.closest_ratio > 1e-6
    assert study.reactions.residual <= 1e-9 * max(np.abs(study.reactions.force_N).max(), 1)
    assert 0 < study.pin_safety_factor < math.inf
    # driven at another joint: the loads of that drive (they balance with its torque)
    third = freecad_rl.dynamics_study(doc, speed_rpm=30.0, payload_g=20.0, driving_joint=2)
    assert third.reactions.residual <= 1e-9 * max(np.abs(third.reactions.force_N).max(), 1)
    assert not np.allclose(third.reactions.shear_N, study.reactions.shear_N)
    path = study.csv(tmp_path / "dynamics.csv")
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    assert lines[0] == "# rational-linkages dynamics study v1"
    assert lines[1].split(",")[:3] == ["angle_deg", "joint0_deg", "torque_Nmm"]
    assert len(lines) == 2 + len(study.angles_deg)
    torque = np.array([float(line.split(",")[2]) for line in lines[2:]])
    assert np.allclose(torque, study.torque_Nmm, rtol=1e-11)
    picture = study.plot(tmp_path / "dynamics.png")
    with open(picture, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    assert float(motion.Angle) == 40.0


@pytest.mark.parametrize("change, words", [
    (dict(speed_rpm=float("nan")), "speed"),
    (dict(payload_g=-1.0), "payload"),
    (dict(density=0.0), "density"),
    (dict(density=1e6), "density"),
    (dict(driving_joint=99), "driving joint"),
    (dict(payload_g=10.0, payload_inertia_gmm2=[[1.0, 0.0], [0.0, 1.0]]), "inertia"),
    (dict(payload_g=10.0, payload_inertia_gmm2=-5.0), "inertia"),
    (dict(payload_g=10.0, payload_offset_mm="up"), "offset"),
    (dict(speed_rpm=-30.0, simulate=True), "speed"),
])
def test_bad_input_leaves_the_document(prototype, change, words):
    doc, motion = prototype
    before = (float(motion.Angle), doc.UndoCount, [o.Name for o in doc.Objects])
    with pytest.raises(ValueError) as info:
        freecad_rl.dynamics_study(doc, **change)
    assert words in str(info.value)
    assert (float(motion.Angle), doc.UndoCount, [o.Name for o in doc.Objects]) == before


def _with_cells(sheet, cells):
    """Put `cells` (alias -> content) in free cells of the Design sheet; returns an undo."""
    placed = []
    for k, (alias, content) in enumerate(cells.items()):
        address = f"K{200 + k}"
        sheet.set(address, content)
        sheet.setAlias(address, alias)
        placed.append(address)
    sheet.recompute()

    def undo():
        for address in placed:
            sheet.setAlias(address, "")
            sheet.clear(address)
        sheet.recompute()
    return undo


def test_design_cells_give_the_inputs(prototype):
    """density, infill, payload_g, payload_dx/dy/dz, payload_inertia and gravity cells
    give what the arguments give; text in one is an error naming the cell."""
    doc, motion = prototype
    sheet = freecad_rl.mechanism_parts(doc, motion)[2]
    by_arguments = freecad_rl.dynamics_study(
        doc, density=1.0 * 0.5, payload_g=25.0, payload_offset_mm=(0.0, 0.0, 5.0),
        payload_inertia_gmm2=40.0, gravity=(0.0, 0.0, -2 * dynamics_doc.GRAVITY_MM_S2))
    undo = _with_cells(sheet, {"density": "1.0", "infill": "0.5", "payload_g": "25",
                               "payload_dz": "5", "payload_inertia": "40", "gravity": "2"})
    try:
        assert dynamics_doc.design_inputs(doc, motion) == {"density": 1.0, "payload_g": 25.0,
                                                           "gravity": True}
        by_cells = freecad_rl.dynamics_study(doc)
        assert np.allclose(by_cells.torque_Nmm, by_arguments.torque_Nmm, rtol=1e-12,
                           atol=1e-12 * by_arguments.peak_torque_Nmm)
        default = freecad_rl.dynamics_study(doc, density=1.24, payload_g=0.0,
                                            gravity=(0.0, 0.0, -dynamics_doc.GRAVITY_MM_S2))
        assert not np.allclose(default.torque_Nmm, by_cells.torque_Nmm)
        sheet.set("K202", "lots")
        sheet.recompute()
        with pytest.raises(ValueError, match="Design cell payload_g"):
            freecad_rl.dynamics_study(doc)
    finally:
        undo()
    assert dynamics_doc.design_inputs(doc, motion) == {"density": 1.24, "payload_g": 0.0,
                                                       "gravity": True}


def test_exudyn_follows_the_computed_torque(prototype):
    """The forward check on the real parts (their OCC mass properties), driven at the
    recommended joint: the driving angle stays within 0.1 deg of the prescribed motion."""
    doc, motion = prototype
    before = (float(motion.Angle), doc.UndoCount)
    plain = freecad_rl.dynamics_study(doc, speed_rpm=30.0)
    study = freecad_rl.dynamics_study(doc, speed_rpm=30.0, simulate=True,
                                      driving_joint=plain.best_driving_joint)
    sim = study.simulation
    assert sim.times_s[-1] == pytest.approx(2.0) and abs(sim.angle_deg[-1] - 360.0) < 0.1
    print(f"[exudyn] {len(motion.LinkNames)}R driven at joint {study.driving_joint}: "
          f"{sim.max_angle_error_deg:.4f} deg over {sim.steps} steps")
    assert sim.max_angle_error_deg < 0.1, sim.max_angle_error_deg
    assert (float(motion.Angle), doc.UndoCount) == before
