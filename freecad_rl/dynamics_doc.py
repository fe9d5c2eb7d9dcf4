# SPDX-License-Identifier: GPL-3.0-or-later
"""Dynamics of a mechanism document: the parts' mass properties from their OCC solids, and
the driving torque over the cycle (kinematics.dynamics, exact inverse dynamics).

Mass model.  A printed part's mass is its solid's volume times density x fill, with
density the Design cell `density` (g/cm^3; PLA's 1.24 without the cell) and fill the
optional cell `infill` (0..1, the share of the volume that is filled; 1 without the cell:
solid parts, the heaviest and so the most demanding case).  The fill is spread evenly
through the part, so its centre of mass stays the solid's and its inertia scales with the
mass; a real print's walls are solid, so for infill < 1 this slightly underestimates the
inertia about far axes.  Each link is one rigid body with the pins it carries.  A payload
(payload_g, at the tool frame plus payload_offset_mm in the tool frame's axes, a point
mass unless payload_inertia_gmm2 is given) moves with the tool link.  Every one of these
may come from an optional Design cell instead of an argument (dynamics_study).
"""

import math
from dataclasses import dataclass, field

import numpy as np

import FreeCAD as App

from kinematics.dynamics import (GRAVITY_MM_S2, InverseDynamics, RigidBody, combined_body,
                                 inverse_dynamics, joint_reactions, loop_singularities,
                                 transmission)
from kinematics.limits import real_number

from .mechanism_document import (current_mechanism, joint_pins, mechanism_parts,
                                 pose_placement)

__all__ = ["PartMass", "part_masses", "link_bodies", "dynamics_study", "DynamicsStudy",
           "design_inputs",
           "PLA_DENSITY_G_CM3"]

#: PLA's density (g/cm^3): the default without a `density` cell.
PLA_DENSITY_G_CM3 = 1.24
_MAX_DENSITY = 25.0      # g/cm^3: above osmium's, no printable material
_MAX_PAYLOAD_G = 1.0e6
#: loop_singularities by mechanism data (a pure function of it; seconds for a 6R)
_SINGULARITIES = {}


@dataclass(frozen=True)
class PartMass:
    """One printed part: label, link (the link it moves with), volume_mm3, mass_g, and its
    centre_mm (3,) and inertia_gmm2 (3, 3) (about the centre) in document axes at the home
    pose (driving angle 0)."""
    label: str
    link: int
    volume_mm3: float
    mass_g: float
    centre_mm: tuple
    inertia_gmm2: tuple


def _cell(sheet, alias, default):
    if sheet is None or not sheet.getCellFromAlias(alias):
        return default
    value = sheet.get(alias)
    return float(getattr(value, "Value", value)) if not isinstance(value, str) else value


def _density(sheet, density):
    """g/mm^3 from the argument or the `density` cell (g/cm^3) and the `infill` cell."""
    if density is None:
        density = _cell(sheet, "density", PLA_DENSITY_G_CM3)
    density = real_number(density, "the density (g/cm^3)", 0.0, _MAX_DENSITY, low_open=True)
    fill = real_number(_cell(sheet, "infill", 1.0), "the infill (a share 0..1 of the volume)",
                       0.0, 1.0, low_open=True)
    return density * fill * 1e-3


def design_inputs(doc, motion=None):
    """The dynamics inputs the mechanism's Design cells give (for a panel's defaults):
    {"density": g/cm^3, "payload_g": g, "gravity": True unless the cell gravity is 0}; a
    missing or unusable cell gives the default (PLA, none, on)."""
    sheet = mechanism_parts(doc, motion)[2]
    out = {"density": PLA_DENSITY_G_CM3, "payload_g": 0.0, "gravity": True}
    for key, alias, low, high in (("density", "density", 0.0, _MAX_DENSITY),
                                  ("payload_g", "payload_g", -1.0, _MAX_PAYLOAD_G)):
        try:
            value = float(_cell(sheet, alias, out[key]))
        except (TypeError, ValueError):
            continue
        if low < value <= high:
            out[key] = value
    try:
        out["gravity"] = float(_cell(sheet, "gravity", 1.0)) != 0.0
    except (TypeError, ValueError):
        pass
    return out


def _solid_mass_properties(shape):
    """(volume mm^3, centre (3,), inertia (3, 3) mm^5 about the centre) of a shape's solids,
    for unit density, in the shape's placed (document) axes."""
    solids = shape.Solids
    if not solids:
        raise ValueError("a part has no solid")
    volume = sum(s.Volume for s in solids)
    centre = sum((np.array(tuple(s.CenterOfMass)) * s.Volume for s in solids),
                 np.zeros(3)) / volume
    inertia = np.zeros((3, 3))
    for s in solids:
        matrix = s.MatrixOfInertia
        own = np.array([[matrix.A[4 * r + c] for c in range(3)] for r in range(3)])
        offset = np.array(tuple(s.CenterOfMass)) - centre
        inertia += own + s.Volume * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    return volume, centre, 0.5 * (inertia + inertia.T)


def part_masses(doc, density=None, motion=None):
    """PartMass of every printed part (links, then pins and screws) of the document's
    mechanism, from its OCC solids (module docstring: density, fill); the document does not
    change.  ValueError for a mechanism that is out of date or a bad density."""
    motion, links, sheet = current_mechanism(doc, motion)
    per_mm3 = _density(sheet, density)
    out = []
    for part in list(links) + list(joint_pins(doc, motion)):
        volume, centre, inertia = _solid_mass_properties(part.Shape)
        # the link's pose now: Placement = pose x HomeFrame (MotionDriver.execute)
        pose = part.Placement.multiply(part.HomeFrame.inverse())
        back = pose.inverse()
        rotation = np.array(back.Rotation.toMatrix().A).reshape(4, 4)[:3, :3]
        home_centre = np.array(tuple(back.multVec(App.Vector(*centre))))
        home_inertia = rotation @ inertia @ rotation.T
        out.append(PartMass(part.Label, int(part.LinkIndex), float(volume),
                            float(volume * per_mm3), tuple(home_centre),
                            tuple(map(tuple, home_inertia * per_mm3))))
    return out


def link_bodies(masses, num_links, payload=None):
    """One RigidBody per moving link (a link and the pins it carries), plus the payload
    (a RigidBody) on its link; the base link N-1 does not move and is left out."""
    bodies = []
    for link in range(num_links - 1):
        mine = [m for m in masses if m.link == link]
        if mine:
            bodies.append(combined_body(mine, link))
    if payload is not None and payload.mass_g > 0:
        bodies.append(payload)
    return bodies


def _sheet_number(sheet, alias, default):
    """A Design cell's plain number (default without the cell); ValueError naming the
    cell for text."""
    value = _cell(sheet, alias, default)
    if isinstance(value, str):
        raise ValueError(f"Design cell {alias} must hold a number, not {value!r}")
    return value


def _payload_inputs(sheet, payload_g, offset_mm, inertia_gmm2):
    """The payload's mass, offset and inertia: the arguments, else the optional Design
    cells payload_g, payload_dx / payload_dy / payload_dz (mm) and payload_inertia
    (g mm^2, the same about every axis through its centre), else none."""
    if payload_g is None:
        payload_g = _sheet_number(sheet, "payload_g", 0.0)
    if offset_mm is None:
        offset_mm = tuple(_sheet_number(sheet, f"payload_d{axis}", 0.0) for axis in "xyz")
    if inertia_gmm2 is None and sheet is not None and sheet.getCellFromAlias("payload_inertia"):
        inertia_gmm2 = _sheet_number(sheet, "payload_inertia", 0.0)
    return payload_g, offset_mm, inertia_gmm2


def _gravity_input(sheet, gravity):
    """Gravity (mm/s^2): the argument, else standard gravity along -z times the optional
    Design cell `gravity` (1 without it, 0 for none)."""
    if gravity is not None:
        return gravity
    factor = real_number(_sheet_number(sheet, "gravity", 1.0),
                         "Design cell gravity (a multiple of standard gravity along -z)",
                         -100.0, 100.0)
    return (0.0, 0.0, -GRAVITY_MM_S2 * factor)


def _payload(mechanism, scale, payload_g, offset_mm, inertia_gmm2):
    mass = real_number(payload_g, "the payload (g)", 0.0, _MAX_PAYLOAD_G)
    try:
        offset = np.asarray(offset_mm, dtype=float)
    except (TypeError, ValueError):
        offset = np.full(1, np.nan)
    if offset.shape != (3,) or not np.all(np.isfinite(offset)) or \
            np.abs(offset).max() > 1e5:
        raise ValueError("the payload's offset must be three finite numbers (mm)")
    try:
        inertia = np.zeros((3, 3)) if inertia_gmm2 is None else \
            np.asarray(inertia_gmm2, dtype=float)
    except (TypeError, ValueError):
        inertia = np.full(1, np.nan)
    if inertia.shape == ():
        inertia = float(inertia) * np.eye(3)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)) or \
            not np.allclose(inertia, inertia.T, atol=1e-9 * (1 + np.abs(inertia).max())) or \
            np.linalg.eigvalsh(0.5 * (inertia + inertia.T)).min() < \
            -1e-9 * (1 + np.abs(inertia).max()) or np.abs(inertia).max() > 1e15:
        raise ValueError("the payload's inertia must be a number or a symmetric, positive "
                         "semi-definite 3 x 3 matrix of finite g mm^2")
    tool = pose_placement(mechanism.tool_pose(math.inf), scale)   # the home tool frame
    centre = np.array(tuple(tool.multVec(App.Vector(*offset))))
    turn = np.array(tool.Rotation.toMatrix().A).reshape(4, 4)[:3, :3]
    return RigidBody(mechanism.num_joints // 2 - 1, mass, tuple(centre),
                     tuple(map(tuple, turn @ inertia @ turn.T)))


@dataclass
class DynamicsStudy:
    """What dynamics_study found: angles_deg (joint 0, over one turn), torque_Nmm at the
    driving joint, power_W, peak_torque_Nmm (and peak_torque_kgcm, a servo's unit),
    peak_power_W, rms_torque_Nmm, parts (PartMass), driving_joint, speed_rpm, dynamics
    (the kinematics.dynamics.InverseDynamics), dead_points_deg (per joint as the driver:
    none, kinematics.dynamics proves it), best_driving_joint (the lowest peak torque),
    reactions (the joints' loads with that joint driving: kinematics.dynamics.
    JointReactions, minimum-norm) and pin_safety_factors (per joint, for the Design cell
    pin_radius);
    transmission_by_joint (per joint as the driver: its worst transmission over the turn,
    kinematics.dynamics.transmission), singularities (kinematics.dynamics.
    LoopSingularities: the loop's singular configurations, certified where it can be),
    bodies (the RigidBody list of the links and payload) and simulation (the Exudyn check,
    kinematics.exudyn_model.ExudynSimulation, when asked for: max_angle_error_deg);
    csv(path) and plot(path) write it."""
    angles_deg: np.ndarray
    torque_Nmm: np.ndarray
    power_W: np.ndarray
    peak_torque_Nmm: float
    rms_torque_Nmm: float
    peak_power_W: float
    parts: list
    driving_joint: int
    speed_rpm: float
    dynamics: InverseDynamics
    dead_points_deg: list
    best_driving_joint: int
    peak_torque_by_joint_Nmm: list = field(default_factory=list)
    reactions: object = None          # kinematics.dynamics.JointReactions
    pin_safety_factors: list = field(default_factory=list)
    transmission_by_joint: list = field(default_factory=list)
    singularities: object = None
    bodies: list = field(default_factory=list)
    simulation: object = None

    def csv(self, path):
        """Write the study as a CSV file (kinematics.dynamics_plot.write_dynamics_csv):
        atomically; returns the path."""
        from kinematics.dynamics_plot import write_dynamics_csv
        return write_dynamics_csv(self.dynamics, path, self.reactions)

    def plot(self, path):
        """Plot torque, power and the joints' loads (PNG or SVG by the extension),
        atomically; returns the path."""
        from kinematics.dynamics_plot import plot_dynamics
        return plot_dynamics(self.dynamics, path, self.reactions)

    @property
    def pin_safety_factor(self):
        """The lowest of the joints' pin safety factors (PLA's shear strength over the
        largest shear stress in the pin, over the cycle)."""
        return float(min(self.pin_safety_factors)) if self.pin_safety_factors else math.inf

    @property
    def peak_torque_kgcm(self):
        """The peak torque in kg cm (1 kg cm = 98.0665 N mm)."""
        return self.peak_torque_Nmm / (GRAVITY_MM_S2 * 1e-2)


def dynamics_study(doc, speed_rpm=30.0, payload_g=None, driving_joint=0, density=None,
                   gravity=None, payload_offset_mm=None,
                   payload_inertia_gmm2=None, samples=360, motion=None, simulate=False,
                   progress=None):
    """The torque that drives the document's mechanism at a constant speed_rpm of
    `driving_joint` (or a speed profile: a function of its angle in degrees giving rpm; the
    Exudyn check needs a constant speed), with a payload_g (g) at the tool frame
    (+ payload_offset_mm, in the tool frame's axes; payload_inertia_gmm2 about its centre),
    gravity (mm/s^2, document axes; (0, 0, 0) for none) and the parts' densities (module
    docstring), at `samples` angles of joint 0. An argument left None takes the Design cell
    of that name where the sheet has one (density, infill, payload_g, payload_dx/dy/dz,
    payload_inertia, gravity: a multiple of standard gravity along -z), else the default:
    PLA, no payload, standard gravity along -z; also every joint's peak torque as the driver
    and the best one (the lowest peak torque among the joints with the best worst
    transmission, within 10 %), the transmission and the loop's singular configurations.
    simulate: also run the Exudyn forward check (kinematics.exudyn_model.simulate_drive;
    RuntimeError naming the package if Exudyn is missing; progress(share) is called as it
    goes, and returning False stops it: kinematics.exudyn_model.SimulationCancelled). The
    document does not change. Returns a DynamicsStudy; ValueError for bad input or a
    mechanism that is out of date."""
    motion, links, sheet = current_mechanism(doc, motion)
    mechanism = motion.Proxy.mechanism(motion)
    scale = float(motion.Scale)
    masses = part_masses(doc, density, motion)
    payload = _payload(mechanism, scale, *_payload_inputs(sheet, payload_g, payload_offset_mm,
                                                          payload_inertia_gmm2))
    gravity = _gravity_input(sheet, gravity)
    bodies = link_bodies(masses, len(links), payload)
    peaks = []
    chosen = loads = None
    for joint in range(len(links)):
        result = inverse_dynamics(mechanism, bodies, scale, speed_rpm, samples, joint, gravity)
        peaks.append(result.peak_torque_Nmm)
        if joint == driving_joint:
            chosen = result
            loads = joint_reactions(mechanism, bodies, scale, result)
    if chosen is None:
        raise ValueError(f"the driving joint must be 0..{len(links) - 1}, got "
                         f"{driving_joint!r}")
    theta = np.radians(chosen.angles_deg)
    worst = [float(transmission(mechanism, theta, j).min()) for j in range(len(links))]
    good = [j for j in range(len(links)) if worst[j] >= 0.9 * max(worst)]
    best = min(good, key=lambda j: peaks[j])
    simulation = None
    if simulate:
        from kinematics.exudyn_model import simulate_drive
        simulation = simulate_drive(mechanism, bodies, scale, speed_rpm, driving_joint,
                                    gravity=gravity, progress=progress)
    return DynamicsStudy(
        angles_deg=chosen.angles_deg, torque_Nmm=chosen.torque_Nmm, power_W=chosen.power_W,
        peak_torque_Nmm=chosen.peak_torque_Nmm, rms_torque_Nmm=chosen.rms_torque_Nmm,
        peak_power_W=chosen.peak_power_W, parts=masses, driving_joint=int(driving_joint),
        speed_rpm=speed_rpm if callable(speed_rpm) else float(speed_rpm), dynamics=chosen,
        dead_points_deg=[[] for _ in links],
        best_driving_joint=int(best), peak_torque_by_joint_Nmm=peaks,
        reactions=loads, pin_safety_factors=list(loads.pin_safety_factors(
            float(links[0].PinRadius.Value))), transmission_by_joint=worst,
        singularities=_singularities(motion.MechanismData, mechanism), bodies=bodies,
        simulation=simulation)


def _singularities(data, mechanism):
    """loop_singularities of the mechanism, cached by its data (the last few)."""
    if data not in _SINGULARITIES:
        if len(_SINGULARITIES) >= 8:
            _SINGULARITIES.pop(next(iter(_SINGULARITIES)))
        _SINGULARITIES[data] = loop_singularities(mechanism)
    return _SINGULARITIES[data]
