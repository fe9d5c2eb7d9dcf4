# SPDX-License-Identifier: GPL-3.0-or-later
"""Forward simulation of a linkage in Exudyn (the multibody engine the paper names): the
cross-check of kinematics.dynamics by an independent computation.

Model.  Every moving link is one Exudyn rigid body (kinematics.dynamics.RigidBody: its
parts' mass, centre and inertia), its frame the document's axes at the home pose, so that
all bodies start at the identity.  Link N-1, the base, is the ground; joint j is a revolute
joint between link j-1 and link j on its axis at the start pose, the closing joint N-1
included.  The loop is overconstrained (a Bennett or a 6R moves although
6 (N - 1) - 5 N < 1): its 5 N constraint equations have rank 6 (N - 1) - 1, so their
Jacobian is singular.  Exudyn solves them with its dense solver, which allows a singular
Jacobian (linearSolverType EigenDense, ignoreSingularJacobian): every joint holds exactly
and the redundant equations carry no extra load.  Dropping equations instead (a "relaxed"
closing joint) lets the loop leave its motion for another branch, which the checks here
would show.

Drive.  The drive applies the torque of kinematics.dynamics.inverse_dynamics for a constant
speed as a function of the driving angle, read from the simulated loop at every solver
iteration: tau(theta), the table a servo in torque mode would play.  With it the loop's
equation M theta'' + M' theta'^2 / 2 = M' omega^2 / 2 has the first integral
M (theta'^2 - omega^2) = const, so an integration error of the speed stays as small as it
was made and the angle error grows at most linearly.  Played by time instead, tau(omega t),
any error is amplified wherever gravity pulls the loop away from the prescribed motion
(exponentially in those phases), which makes it a check of the integrator's rounding, not
of the dynamics.

Accuracy (measured, one turn at 30 rpm, generalized-alpha with spectral radius 0.8):
the Bennett follows within 0.005-0.01 deg at 4000 steps.  The 6R of Eq. 4 is near a
singular configuration at 16 deg of joint 0 (its screws' sigma_5 / sigma_1 = 1e-3,
kinematics.dynamics.loop_singularities), where joints 2 and 5 turn 11 (driven at joint 1
or 4) to 41 (joint 0) times as fast as the driver; driven at joint 1 or 4 it follows within
0.02-0.19 deg at 23000 steps depending on the masses (0.063 deg on make demo's parts), and
more steps do not make it better (0.1 deg at 46000 where 23000 gave 0.07): the
error comes from resolving the redundant constraint near that configuration, not from the
step.  Spectral radius 1 (no numerical damping) stalls Newton's method there, and 0.6 or
0.9 follow less well (0.25-0.5 deg).  Driven at joint 0 the 6R is outside 0.1 deg.  Units:
SI in Exudyn (m, kg, s), mm and g outside.
"""

import math
from dataclasses import dataclass

import numpy as np

from .dynamics import (GRAVITY_MM_S2, _rotation_angle, combined_body, inverse_dynamics,
                       joint_rate_ratios, joint_turn_signs, link_motion)
from .mechanism import RationalMechanism

__all__ = ["ExudynSimulation", "SimulationCancelled", "simulate_drive",
           "simulate_free_swing", "exudyn_missing", "EXUDYN_PACKAGE"]

EXUDYN_PACKAGE = "exudyn"
#: Time steps per turn of the driver, times the loop's largest rate ratio (simulate_drive).
STEPS_PER_TURN = 2000


class SimulationCancelled(Exception):
    """simulate_drive stopped by its progress callback."""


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


def _link_body(bodies, link):
    """(mass kg, centre m (3,), inertia kg m^2 about the centre (3, 3)) of the bodies on
    `link` together; ValueError if they have no mass."""
    body = combined_body((b for b in bodies if b.link == link), link)
    if not body.mass_g > 0:
        raise ValueError(f"link {link} has no mass: every moving link needs one")
    return (body.mass_g * 1e-3, np.array(body.centre_mm) * 1e-3,
            np.array(body.inertia_gmm2) * 1e-9)


def _build(mechanism, bodies, scale, theta0, rate0, gravity_mm_s2):
    """The Exudyn system at driving angle theta0 (rad) moving at rate0 (rad/s of joint 0):
    (SystemContainer, mbs, {link: body index}, link-0 body, joint 0's axis)."""
    exu, ObjectGround, RigidBodyInertia, SensorBody = _import_exudyn()
    n_links = mechanism.num_joints
    r, r1, _, d, d1, _ = link_motion(mechanism, np.array([theta0]), scale)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    gravity = np.asarray(gravity_mm_s2, dtype=float) * 1e-3
    index = {}
    for link in range(n_links - 1):
        mass, centre, inertia = _link_body(bodies, link)
        rot, move = r[link, 0], d[link, 0] * 1e-3
        spin = r1[link, 0] @ rot.T * rate0
        omega = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
        velocity = d1[link, 0] * 1e-3 * rate0     # of the frame's origin (the world origin)
        index[link] = mbs.CreateRigidBody(
            inertia=RigidBodyInertia(mass=mass, inertiaTensor=inertia, com=centre,
                                     inertiaTensorAtCOM=True),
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
    settings.timeIntegration.generalizedAlpha.spectralRadius = 0.8  # (module docstring)
    settings.timeIntegration.newton.relativeTolerance = 1e-11
    settings.timeIntegration.newton.absoluteTolerance = 1e-15   # forces of mN, in N
    settings.solutionSettings.sensorsWritePeriod = float(end_time) / int(steps)
    settings.displayComputationTime = False
    # the loop's redundant constraints: a dense solver that allows a singular Jacobian
    settings.linearSolverType = exu.LinearSolverType.EigenDense
    settings.linearSolverSettings.ignoreSingularJacobian = True  # linearSolver in 1.14
    return settings


def _angles_of(rotations, axis):
    """Rotation angle about `axis` of each 3x3 rotation (radians, unwrapped)."""
    return np.unwrap(_rotation_angle(rotations, axis))


def _relative_angles(r, prev, joint, axis):
    """Joint `joint`'s angle about its home axis (radians, unwrapped, 0 at the first
    sample): the rotation of link `joint` relative to link `prev`, r (links, K, 3, 3)."""
    rel = np.transpose(r[prev], (0, 2, 1)) @ r[joint]
    angle = _angles_of(rel, axis)
    return angle - angle[0]


def simulate_drive(mechanism, bodies, scale=1.0, speed_rpm=30.0, driving_joint=0, turns=1.0,
                   steps=None, gravity=(0.0, 0.0, -GRAVITY_MM_S2), torque_bodies=None,
                   progress=None):
    """Drive `driving_joint` with the torque of kinematics.dynamics.inverse_dynamics for a
    constant speed_rpm, as a function of its simulated angle (module docstring), and
    simulate `turns` turns in Exudyn from the home pose at the prescribed speed: the
    driver's angle should follow omega t.  steps: time steps (None: STEPS_PER_TURN per
    turn times the largest rate of another joint per unit of the driver's, which resolves
    the loop's fastest phase; module docstring: accuracy).  Returns an ExudynSimulation
    (max_angle_error_deg, the largest deviation of the driving angle).  torque_bodies:
    the bodies the torque is computed for (None: `bodies`; others show how a wrong torque
    fails the check).  progress: called
    with the share of the simulated time done (0..1) every 1 % of the steps; when it
    returns False the simulation stops and SimulationCancelled is raised."""
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("the Exudyn model needs a kinematics.RationalMechanism")
    links = mechanism.num_joints
    if not (isinstance(driving_joint, (int, np.integer)) and 0 <= driving_joint < links):
        raise ValueError(f"the driving joint must be 0..{links - 1}, got {driving_joint!r}")
    omega = speed_rpm * 2 * math.pi / 60.0 if isinstance(speed_rpm, (int, float)) else math.nan
    if not (math.isfinite(omega) and omega > 0):
        raise ValueError(f"the speed must be a positive number of rpm, got {speed_rpm!r}")
    if not (isinstance(turns, (int, float)) and 0 < turns <= 100):
        raise ValueError(f"turns must be a number in (0, 100], got {turns!r}")
    samples = 3600
    missing = exudyn_missing()
    if missing:
        raise RuntimeError(missing)
    table = inverse_dynamics(mechanism, bodies if torque_bodies is None else torque_bodies,
                             scale, speed_rpm, samples, driving_joint, gravity)
    theta = np.radians(table.angles_deg)
    rates = joint_rate_ratios(mechanism, theta)[0]
    if steps is None:
        ratio = np.abs(rates / rates[driving_joint]).max()
        steps = int(math.ceil(STEPS_PER_TURN * turns * max(1.0, ratio)))
    if not (isinstance(steps, (int, np.integer)) and 10 <= steps <= 10 ** 7):
        raise ValueError(f"steps must be a whole number 10..1e7, got {steps!r}")
    # the driver's angle q_u about its home axis u, and how it relates to inverse_dynamics'
    # driving angle q: q_u' = sign q' (sign = +-1), so the torque about u is sign tau_q;
    # the table is read by q = sign q_u (mod 2 pi: it runs over one turn, up or down in
    # theta with rate_j's sign), linearly between its 3600 samples
    joint, prev = driving_joint, (links - 1 if driving_joint == 0 else driving_joint - 1)
    axis = mechanism.joint_axes()[joint, :3]
    r = link_motion(mechanism, theta)[0]
    q_u = _relative_angles(r, prev, joint, axis)
    sign = joint_turn_signs(mechanism)[joint]
    table_q = np.mod(sign * q_u, 2 * math.pi)
    order = np.argsort(table_q)
    table_q = table_q[order]
    table_tau = sign * table.torque_Nmm[order] * 1e-3               # N m about u

    exu, SensorBody, sc, mbs, index, _ = _build(mechanism, bodies, scale, 0.0,
                                                float(table.theta_dot[0]), gravity)
    current = exu.ConfigurationType.Current
    rotation = exu.OutputVariableType.RotationMatrix

    def rotation_of(mbs_, link, configuration):
        if link == links - 1:
            return np.eye(3)
        return np.asarray(mbs_.GetObjectOutputBody(index[link], rotation,
                                                   configuration=configuration)).reshape(3, 3)

    def torque_now(mbs_):
        rel = rotation_of(mbs_, prev, current).T @ rotation_of(mbs_, joint, current)
        angle = (sign * float(_angles_of(rel[None], axis)[0])) % (2 * math.pi)
        return float(np.interp(angle, table_q, table_tau, period=2 * math.pi))

    # the torque acts across the joint: +tau u on the driven link, -tau u on the carrier
    # (u is fixed in both links' frames, so the loads are given in the bodies' frames)
    for link, direction in ((joint, 1.0), (prev, -1.0)):
        if link != links - 1:
            mbs.CreateTorque(itemNumber=index[link], bodyFixed=True,
                             loadVectorUserFunction=lambda mbs_, t, load, k=direction:
                             list(k * axis * torque_now(mbs_)))
    sensors = {link: mbs.AddSensor(SensorBody(bodyNumber=index[link], storeInternal=True,
                                              outputVariableType=rotation))
               for link in (joint, prev) if link != links - 1}
    end = turns * 2 * math.pi / omega
    stopped = []
    if progress is not None:
        every = max(1, steps // 100)
        counter = [0]

        def report(mbs_, t):
            counter[0] += 1
            if counter[0] % every == 0 and progress(min(1.0, t / end)) is False:
                stopped.append(t)
                return False
            return True
        mbs.SetPreStepUserFunction(report)
    mbs.Assemble()
    mbs.SolveDynamic(_settings(exu, end, steps))
    if stopped:
        raise SimulationCancelled(f"the simulation was stopped at {stopped[0]:.3f} s of "
                                  f"{end:.3f} s")
    stored = {link: np.asarray(mbs.GetSensorStoredData(s)) for link, s in sensors.items()}
    times = next(iter(stored.values()))[:, 0]
    rots = np.stack([stored[link][:, 1:10].reshape(-1, 3, 3) if link in stored else
                     np.broadcast_to(np.eye(3), (len(times), 3, 3))
                     for link in range(links)])
    angle = sign * _relative_angles(rots, prev, joint, axis)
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
    if not isinstance(mechanism, RationalMechanism):
        raise ValueError("the Exudyn model needs a kinematics.RationalMechanism")
    if not (isinstance(start_deg, (int, float)) and math.isfinite(start_deg)):
        raise ValueError(f"the start angle must be a finite number of degrees, got "
                         f"{start_deg!r}")
    if not (isinstance(seconds, (int, float)) and 0 < seconds <= 60):
        raise ValueError(f"seconds must be a number in (0, 60], got {seconds!r}")
    if not (isinstance(steps, (int, np.integer)) and 10 <= steps <= 10 ** 7):
        raise ValueError(f"steps must be a whole number 10..1e7, got {steps!r}")
    exu, SensorBody, sc, mbs, index, axis = _build(
        mechanism, bodies, scale, math.radians(start_deg), 0.0, gravity)
    g = np.asarray(gravity, dtype=float) * 1e-3
    sensors = {}
    for link, body in index.items():
        mass, centre, inertia = _link_body(bodies, link)
        kinds = {"position": exu.OutputVariableType.Position,
                 "velocity": exu.OutputVariableType.Velocity,
                 "omega": exu.OutputVariableType.AngularVelocity,
                 "rotation": exu.OutputVariableType.RotationMatrix}
        sensors[link] = (mass, centre, inertia, {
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
