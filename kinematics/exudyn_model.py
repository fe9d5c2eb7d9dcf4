# SPDX-License-Identifier: GPL-3.0-or-later
"""Forward simulation of a linkage in Exudyn (the multibody engine the paper names): the
cross-check of kinematics.dynamics by an independent computation.

Model.  Every moving link is one Exudyn rigid body (kinematics.dynamics.RigidBody: its
parts' mass, centre and inertia), its frame the document's axes at the home pose, so that
all bodies start at the identity.  Joints 0..N-2 are revolute joints on the home joint
axes (joint j between link j-1 and link j; link N-1, the base, is the ground).  The loop is
overconstrained (a Bennett or 6R moves although 6 (N - 1) - 5 N < 1), so closing it with a
fifth revolute joint would give redundant constraints and a singular system.  The closing
joint N-1 keeps only as many constraints as the open chain has surplus freedoms (N - 2):
for N = 4 the two translations across the axis (the link's point on the axis stays on
it), for N = 6 also the two rotations across it (a cylindrical joint).  The loop's own
geometry supplies the rest: the simulated motion is the linkage's, and the check that it
is (the other joints' angles) is part of the result.  Units: SI in Exudyn (m, kg, s),
mm and g outside.
"""

import math
from dataclasses import dataclass

import numpy as np

from .dynamics import GRAVITY_MM_S2, RigidBody, inverse_dynamics, link_motion
from .mechanism import RationalMechanism

__all__ = ["ExudynSimulation", "simulate_drive", "simulate_free_swing", "exudyn_missing",
           "EXUDYN_PACKAGE"]

EXUDYN_PACKAGE = "exudyn"


def exudyn_missing():
    """None if Exudyn imports, else the error text naming the package."""
    try:
        import exudyn  # noqa: F401
    except ImportError as exc:
        return (f"the Exudyn forward simulation needs the Python package '{EXUDYN_PACKAGE}' "
                f"(pip install {EXUDYN_PACKAGE}; tools/setup.sh installs it): {exc}")
    return None


@dataclass
class ExudynSimulation:
    """A forward simulation: times_s, angle_deg (joint 0, unwrapped), expected_deg (the
    prescribed motion, for a drive), max_angle_error_deg, energy_J (total, free swing),
    max_energy_drift (relative), steps."""
    times_s: np.ndarray
    angle_deg: np.ndarray
    expected_deg: np.ndarray
    max_angle_error_deg: float
    energy_J: np.ndarray
    max_energy_drift: float
    steps: int


def _import_exudyn():
    missing = exudyn_missing()
    if missing:
        raise RuntimeError(missing)
    import exudyn as exu
    from exudyn.utilities import ObjectGround, RigidBodyInertia, SensorBody
    return exu, ObjectGround, RigidBodyInertia, SensorBody


def _axis_frame(direction):
    """A rotation matrix whose third column is `direction`."""
    z = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _build(mechanism, bodies, scale, theta0, rate0, gravity_mm_s2):
    """The Exudyn system at driving angle theta0 (rad) moving at rate0 (rad/s of joint 0):
    (SystemContainer, mbs, {link: body index}, link-0 body, joint 0's axis)."""
    exu, ObjectGround, RigidBodyInertia, SensorBody = _import_exudyn()
    n_links = mechanism.num_joints
    r, r1, _, d, d1, _ = link_motion(mechanism, np.array([theta0]), scale)
    per_link = {}
    for body in bodies:
        if body.link != n_links - 1:
            per_link.setdefault(body.link, []).append(body)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    gravity = np.asarray(gravity_mm_s2, dtype=float) * 1e-3
    index = {}
    for link in range(n_links - 1):
        mass = sum(b.mass_g for b in per_link.get(link, [])) * 1e-3
        if mass <= 0:
            raise ValueError(f"link {link} has no mass: every moving link needs one")
        centre = sum(np.array(b.centre_mm) * b.mass_g for b in per_link[link]) / (mass * 1e3)
        inertia = np.zeros((3, 3))
        for b in per_link[link]:
            off = np.array(b.centre_mm) - centre
            inertia += np.array(b.inertia_gmm2) + b.mass_g * (off @ off * np.eye(3)
                                                              - np.outer(off, off))
        rot, move = r[link, 0], d[link, 0] * 1e-3
        spin = r1[link, 0] @ rot.T * rate0
        omega = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
        velocity = d1[link, 0] * 1e-3 * rate0     # of the frame's origin (the world origin)
        index[link] = mbs.CreateRigidBody(
            inertia=RigidBodyInertia(mass=mass, inertiaTensor=inertia * 1e-9,
                                     com=centre * 1e-3, inertiaTensorAtCOM=True),
            referencePosition=[0.0, 0.0, 0.0], referenceRotationMatrix=np.eye(3),
            initialDisplacement=list(move), initialRotationMatrix=rot,
            initialVelocity=list(velocity + np.cross(omega, [0.0, 0.0, 0.0])),
            initialAngularVelocity=list(omega), gravity=list(gravity))
    axes = mechanism.joint_axes()          # home Pluecker lines, loop order
    for j in range(n_links):
        u, moment = axes[j, :3], axes[j, 3:]
        point = np.cross(u, moment) * scale * 1e-3
        first = ground if j == 0 else index[j - 1]
        second = ground if j == n_links - 1 else index[j]
        mbs.CreateRevoluteJoint(bodyNumbers=[first, second], position=list(point),
                                axis=list(u), useGlobalFrame=True)
    return exu, SensorBody, sc, mbs, index, axes[0, :3]


def _settings(exu, end_time, steps):
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = int(steps)
    settings.timeIntegration.endTime = float(end_time)
    settings.timeIntegration.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False
    settings.timeIntegration.generalizedAlpha.spectralRadius = 1.0   # no numerical damping
    settings.timeIntegration.newton.relativeTolerance = 1e-8
    settings.solutionSettings.sensorsWritePeriod = float(end_time) / int(steps)
    settings.displayComputationTime = False
    # the loop's redundant constraints: a dense solver that allows a singular Jacobian
    settings.linearSolverType = exu.LinearSolverType.EigenDense
    settings.linearSolverSettings.ignoreSingularJacobian = True
    return settings


def _angles_of(rotations, axis):
    """Rotation angle about `axis` of each 3x3 rotation (radians, unwrapped)."""
    vee = np.stack([rotations[:, 2, 1] - rotations[:, 1, 2], rotations[:, 0, 2] - rotations[:, 2, 0],
                    rotations[:, 1, 0] - rotations[:, 0, 1]], axis=-1) / 2
    cos = (np.trace(rotations, axis1=1, axis2=2) - 1) / 2
    return np.unwrap(np.arctan2(vee @ axis, cos))


def simulate_drive(mechanism, bodies, scale=1.0, speed_rpm=30.0, turns=1.0, steps=4000,
                   gravity=(0.0, 0.0, -GRAVITY_MM_S2)):
    """Drive joint 0 with the torque of kinematics.dynamics.inverse_dynamics (a function of
    time: the prescribed motion theta = omega t) and simulate `turns` turns in Exudyn from
    the home pose at the prescribed speed: the simulated angle should follow omega t.
    Returns an ExudynSimulation (max_angle_error_deg the largest deviation)."""
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("the Exudyn model needs a kinematics.RationalMechanism")
    omega = speed_rpm * 2 * math.pi / 60.0
    if not (math.isfinite(omega) and omega > 0):
        raise ValueError(f"the speed must be a positive number of rpm, got {speed_rpm!r}")
    samples = 3600
    table = inverse_dynamics(mechanism, bodies, scale, speed_rpm, samples, 0, gravity)
    grid = np.radians(table.angles_deg)
    torque = table.torque_Nmm * 1e-3           # N m

    def torque_at(time):
        angle = (omega * time) % (2 * math.pi)
        return float(np.interp(angle, np.append(grid, 2 * math.pi),
                               np.append(torque, torque[0])))
    exu, SensorBody, sc, mbs, index, axis = _build(mechanism, bodies, scale, 0.0, omega, gravity)
    mbs.CreateTorque(bodyNumber=index[0], loadVector=[0.0, 0.0, 0.0],
                     loadVectorUserFunction=lambda mbs_, t, load: list(axis * torque_at(t)))
    sensor = mbs.AddSensor(SensorBody(bodyNumber=index[0], storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.RotationMatrix))
    mbs.Assemble()
    end = turns * 2 * math.pi / omega
    mbs.SolveDynamic(_settings(exu, end, steps))
    data = np.asarray(mbs.GetSensorStoredData(sensor))
    times = data[:, 0]
    angle = _angles_of(data[:, 1:10].reshape(-1, 3, 3), axis)
    expected = omega * times
    error = np.degrees(np.abs(angle - expected))
    return ExudynSimulation(times, np.degrees(angle), np.degrees(expected), float(error.max()),
                            np.array([]), math.nan, int(steps))


def simulate_free_swing(mechanism, bodies, scale=1.0, start_deg=60.0, seconds=1.0,
                        steps=4000, gravity=(0.0, 0.0, -GRAVITY_MM_S2)):
    """Release the loop from rest at joint 0's angle start_deg under gravity, no drive, and
    simulate `seconds`: the total energy (from Exudyn's body states) stays constant.
    Returns an ExudynSimulation (energy_J, max_energy_drift relative to the largest kinetic
    energy reached)."""
    exu, SensorBody, sc, mbs, index, axis = _build(
        mechanism, bodies, scale, math.radians(start_deg), 0.0, gravity)
    g = np.asarray(gravity, dtype=float) * 1e-3
    sensors = {}
    for link, body in index.items():
        mine = [b for b in bodies if b.link == link]
        mass = sum(b.mass_g for b in mine) * 1e-3
        centre = sum(np.array(b.centre_mm) * b.mass_g for b in mine) / (mass * 1e3)
        inertia = np.zeros((3, 3))
        for b in mine:
            off = np.array(b.centre_mm) - centre * 1e3
            inertia += np.array(b.inertia_gmm2) + b.mass_g * (off @ off * np.eye(3)
                                                              - np.outer(off, off))
        kinds = {"position": exu.OutputVariableType.Position,
                 "velocity": exu.OutputVariableType.Velocity,
                 "omega": exu.OutputVariableType.AngularVelocity,
                 "rotation": exu.OutputVariableType.RotationMatrix}
        sensors[link] = (mass, centre, inertia * 1e-9, {
            key: mbs.AddSensor(SensorBody(bodyNumber=body, storeInternal=True,
                                          localPosition=list(centre) if key != "omega" else
                                          [0.0, 0.0, 0.0], outputVariableType=kind))
            for key, kind in kinds.items()})
    mbs.Assemble()
    mbs.SolveDynamic(_settings(exu, seconds, steps))
    energy, kinetic_total = None, None
    for mass, centre, inertia, found in sensors.values():
        pos = np.asarray(mbs.GetSensorStoredData(found["position"]))
        vel = np.asarray(mbs.GetSensorStoredData(found["velocity"]))[:, 1:]
        omg = np.asarray(mbs.GetSensorStoredData(found["omega"]))[:, 1:]
        rot = np.asarray(mbs.GetSensorStoredData(found["rotation"]))[:, 1:].reshape(-1, 3, 3)
        world_inertia = rot @ inertia @ np.transpose(rot, (0, 2, 1))
        kinetic = 0.5 * mass * (vel * vel).sum(-1) + 0.5 * np.einsum(
            "ka,kab,kb->k", omg, world_inertia, omg)
        part = kinetic - mass * pos[:, 1:] @ g
        energy = part if energy is None else energy + part
        kinetic_total = kinetic if kinetic_total is None else kinetic_total + kinetic
        times = pos[:, 0]
    drift = np.abs(energy - energy[0]).max() / max(float(kinetic_total.max()), 1e-300)
    return ExudynSimulation(times, np.array([]), np.array([]), math.nan, energy, float(drift),
                            int(steps))
