# SPDX-License-Identifier: GPL-3.0-or-later
"""kinematics.dynamics: the exact pose derivatives against finite differences of
link_poses, the torque against the energy balance, a pendulum with a closed form, the joint
rate ratios (never zero or infinite) and bad input."""

import math

import numpy as np
import pytest

from kinematics.dynamics import (GRAVITY_MM_S2, RigidBody, inverse_dynamics,
                                 joint_rate_ratios, link_motion)


def _pose(mechanism, theta, scale):
    poses = mechanism.link_poses(mechanism.t_from_angle(np.asarray(theta)))
    return (np.array([p.rotation_matrix() for p in poses]),
            np.array([p.translation() for p in poses]) * scale)


def _random_bodies(mechanism, seed=1):
    rng = np.random.default_rng(seed)
    bodies = []
    for link in range(mechanism.num_joints - 1):
        a = rng.normal(size=(3, 3))
        second = a @ a.T + np.eye(3)
        inertia = np.trace(second) * np.eye(3) - second
        bodies.append(RigidBody(link, float(rng.uniform(5, 20)),
                                tuple(rng.normal(size=3) * 30), tuple(map(tuple, inertia * 100))))
    return bodies


def test_pose_derivatives_are_those_of_link_poses(bennett, float_6r):
    for mechanism in (bennett, float_6r):
        theta = np.array([0.0, 0.3, 1.7, 3.0, math.pi, 5.5])
        r, r1, r2, d, d1, d2 = link_motion(mechanism, theta, scale=2.0)
        h = 1e-5
        r0, t0 = _pose(mechanism, theta, 2.0)
        rp, tp = _pose(mechanism, theta + h, 2.0)
        rm, tm = _pose(mechanism, theta - h, 2.0)
        assert np.allclose(r, r0, atol=1e-12) and np.allclose(d, t0, atol=1e-12)
        size = 1 + np.abs(r1).max() + np.abs(d1).max()
        assert np.allclose(r1, (rp - rm) / (2 * h), atol=1e-6 * size)
        assert np.allclose(d1, (tp - tm) / (2 * h), atol=1e-6 * size)
        size2 = 1 + np.abs(r2).max() + np.abs(d2).max()
        assert np.allclose(r2, (rp - 2 * r0 + rm) / h ** 2, atol=1e-3 * size2)
        assert np.allclose(d2, (tp - 2 * t0 + tm) / h ** 2, atol=1e-3 * size2)
        assert np.allclose(r[-1], np.eye(3)) and not np.any(r1[-1])   # the base link


@pytest.mark.parametrize("gravity", [(0.0, 0.0, 0.0), (0.0, 0.0, -GRAVITY_MM_S2),
                                     (3000.0, -2000.0, 500.0)])
def test_torque_is_the_energy_balance(bennett, gravity):
    """At a constant speed of joint 0, tau = dE/dtheta (the power balance)."""
    bodies = _random_bodies(bennett)
    samples = 3600
    result = inverse_dynamics(bennett, bodies, scale=50.0, speed_rpm=60.0, samples=samples,
                              gravity=gravity)
    energy = result.kinetic_J + result.potential_J
    step = 2 * math.pi / samples
    balance = (np.roll(energy, -1) - np.roll(energy, 1)) / (2 * step) * 1e3   # N mm
    assert np.abs(result.torque_Nmm - balance).max() <= 1e-4 * result.peak_torque_Nmm
    assert result.power_W == pytest.approx(result.torque_Nmm * 1e-3 * 2 * math.pi)
    assert result.rms_torque_Nmm <= result.peak_torque_Nmm


def test_a_pendulum_on_the_driving_joint(bennett):
    """A point mass m on link 0 at distance r from joint 0's axis, nothing else moving
    with mass: tau = m g . (u x (c - q)) (u, q: the axis), with gravity perpendicular to u
    a sine of amplitude m |g| r; at any constant speed (no centripetal torque)."""
    axis = bennett.joint_axes()[0]
    u, moment = axis[:3], axis[3:]
    q = np.cross(u, moment)                      # the foot of the axis nearest the origin
    scale = 40.0
    side = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    r = 25.0
    centre = q * scale + r * side
    mass = 30.0
    gravity = -GRAVITY_MM_S2 * np.cross(u, side)        # perpendicular to the axis
    body = RigidBody(0, mass, tuple(centre), ((0.0,) * 3,) * 3)
    for speed in (0.0, 45.0):
        result = inverse_dynamics(bennett, [body], scale=scale, speed_rpm=speed, samples=72,
                                  gravity=tuple(gravity))
        theta = np.radians(result.angles_deg)
        # c(theta) = q + Rot(u, theta)(c0 - q): the lever turns about the axis
        lever = np.outer(np.cos(theta), side * r) + np.outer(np.sin(theta), np.cross(u, side) * r)
        expected = np.array([mass * gravity @ np.cross(u, lv) for lv in lever]) * 1e-6
        assert np.allclose(result.torque_Nmm, -expected, atol=1e-9 * mass * GRAVITY_MM_S2 * r)
        assert result.peak_torque_Nmm == pytest.approx(mass * GRAVITY_MM_S2 * r * 1e-6,
                                                       rel=1e-3)


def test_joint_rate_ratios_are_exact_and_never_zero(bennett, float_6r):
    for mechanism in (bennett, float_6r):
        theta = np.linspace(0.01, 2 * math.pi - 0.01, 97)
        rate, rate1 = joint_rate_ratios(mechanism, theta)
        h = 1e-6

        def angles(x):
            return np.asarray(mechanism.joint_angles(mechanism.t_from_angle(x)))
        diff = np.mod(angles(theta + h) - angles(theta - h) + math.pi, 2 * math.pi) - math.pi
        assert np.allclose(rate, diff / (2 * h), rtol=1e-5, atol=1e-7)
        assert np.allclose(rate[0], 1.0) and np.allclose(rate1[0], 0.0)
        # D_j > 0: bounded away from zero and infinity over the whole turn
        fine = np.linspace(0.0, 2 * math.pi, 10001)
        ratios, _ = joint_rate_ratios(mechanism, fine)
        assert np.all(np.isfinite(ratios)) and np.abs(ratios).min() > 0


def test_a_driver_other_than_joint_0(bennett):
    """Driving joint j at a constant speed: the power tau_j q_dot equals dE/dt along that
    motion (E from the same result, t from the driver's constant rate)."""
    bodies = _random_bodies(bennett, seed=4)
    result = inverse_dynamics(bennett, bodies, scale=50.0, speed_rpm=20.0, samples=7200,
                              driving_joint=1, gravity=(0.0, 0.0, -GRAVITY_MM_S2))
    energy = result.kinetic_J + result.potential_J       # J
    driver = np.unwrap(np.radians(result.driver_deg))
    q_dot = 20.0 * 2 * math.pi / 60.0
    de_dq = np.gradient(energy, driver)                   # J per rad of the driver
    torque = result.torque_Nmm * 1e-3                      # N m
    inner = slice(5, -5)
    assert np.abs(torque[inner] - de_dq[inner]).max() <= 2e-3 * np.abs(torque).max()
    assert result.speed_rad_s[0] == pytest.approx(q_dot)


@pytest.mark.parametrize("change, words", [
    (dict(speed_rpm=float("nan")), "speed"),
    (dict(speed_rpm=1e9), "speed"),
    (dict(scale=-1.0), "scale"),
    (dict(samples=3), "samples"),
    (dict(driving_joint=7), "driving joint"),
    (dict(gravity=(0.0, 0.0)), "gravity"),
    (dict(bodies=[]), "body"),
    (dict(bodies=[RigidBody(0, -1.0, (0.0, 0.0, 0.0), ((0.0,) * 3,) * 3)]), "mass"),
    (dict(bodies=[RigidBody(0, 1.0, (0.0, 0.0, float("nan")), ((0.0,) * 3,) * 3)]), "centre"),
    (dict(bodies=[RigidBody(0, 1.0, (0.0, 0.0, 0.0),
                            ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 5.0)))]), "inertia"),
])
def test_bad_input_is_a_clear_error(bennett, change, words):
    args = dict(bodies=_random_bodies(bennett), scale=50.0, speed_rpm=30.0, samples=36,
                driving_joint=0, gravity=(0.0, 0.0, -GRAVITY_MM_S2))
    args.update(change)
    with pytest.raises(ValueError) as info:
        inverse_dynamics(bennett, **args)
    assert words in str(info.value)


@pytest.mark.parametrize("driver", [0, 1, 2, 3])
def test_joint_reactions_balance_only_with_the_right_torque(bennett, float_6r, driver):
    """The Newton-Euler equations of every link (an independent computation) balance with
    inverse_dynamics' torque at the driving joint to rounding, and not with a torque 1 %
    off or at the wrong joint."""
    import dataclasses
    from kinematics.dynamics import joint_reactions
    for mechanism, scale in ((bennett, 50.0), (float_6r, 30.0)):
        bodies = _random_bodies(mechanism, seed=2)
        result = inverse_dynamics(mechanism, bodies, scale=scale, speed_rpm=20.0, samples=36,
                                  gravity=(0.0, 0.0, -GRAVITY_MM_S2), driving_joint=driver)
        other = dataclasses.replace(result, driving_joint=(driver + 1) % mechanism.num_joints)
        misplaced = joint_reactions(mechanism, bodies, scale, other).residual
        loads = joint_reactions(mechanism, bodies, scale, result)
        peak = np.abs(loads.force_N).max()
        assert loads.residual <= 1e-9 * max(peak, 1.0)
        assert loads.force_N.shape == (36, mechanism.num_joints, 3)
        wrong = dataclasses.replace(result, torque_Nmm=result.torque_Nmm * 1.01)
        assert joint_reactions(mechanism, bodies, scale, wrong).residual > 1e3 * loads.residual
        assert misplaced > 1e3 * loads.residual
        assert np.all(loads.shear_N <= np.linalg.norm(loads.force_N, axis=-1) + 1e-12)
        factors = loads.pin_safety_factors(3.0)
        stress = 4 / 3 * loads.shear_N.max(axis=0) / (math.pi * 9.0)
        assert np.allclose(factors, 30.0 / stress)


@pytest.mark.parametrize("driver", [0, 2])
def test_a_speed_profile_keeps_the_power_balance(bennett, driver):
    """With a speed that varies over the turn (rpm as a function of the driver's angle),
    dE/dtheta = tau phi_j' (the power balance tau q' = dE/dt), and the speed is the
    profile's."""
    bodies = _random_bodies(bennett)
    samples = 7200

    def profile(angle_deg):
        return 40.0 + 15.0 * math.sin(math.radians(angle_deg)) + 5.0 * math.cos(
            math.radians(2 * angle_deg))
    result = inverse_dynamics(bennett, bodies, scale=50.0, speed_rpm=profile,
                              samples=samples, driving_joint=driver)
    expected = np.array([profile(a) for a in result.driver_deg]) * 2 * math.pi / 60
    assert np.allclose(result.speed_rad_s, expected, rtol=1e-12)
    energy = result.kinetic_J + result.potential_J
    step = 2 * math.pi / samples
    slope = (np.roll(energy, -1) - np.roll(energy, 1)) / (2 * step)      # J per rad of theta
    rate = joint_rate_ratios(bennett, np.radians(result.angles_deg))[0][driver]
    work = result.torque_Nmm * 1e-3 * rate                              # J per rad of theta
    assert np.abs(slope - work).max() <= 1e-4 * np.abs(work).max()
    constant = inverse_dynamics(bennett, bodies, scale=50.0, speed_rpm=40.0, samples=samples,
                                driving_joint=driver)
    assert not np.allclose(constant.torque_Nmm, result.torque_Nmm)


@pytest.mark.parametrize("profile, words", [
    (lambda a: 0.0, "never stop"), (lambda a: math.sin(math.radians(a)), "never stop"),
    (lambda a: float("nan"), "finite"), (lambda a: "fast", "number of rpm"),
    (lambda a: 1e9, "finite")])
def test_bad_speed_profiles(bennett, profile, words):
    with pytest.raises(ValueError, match=words):
        inverse_dynamics(bennett, _random_bodies(bennett), scale=50.0, speed_rpm=profile)


def test_joint_turn_signs(bennett, float_6r):
    """Each joint's angle turns its link about its home axis, one way or the other."""
    from kinematics.dynamics import joint_turn_signs
    for mechanism in (bennett, float_6r):
        signs = joint_turn_signs(mechanism)
        assert len(signs) == mechanism.num_joints and set(signs) <= {-1.0, 1.0}


def test_a_static_load_hangs_on_the_joints(bennett):
    """At rest, the joints hold a mass's weight: the force the base exerts through joints 0
    and N-1 on the loop is the weight, upwards."""
    from kinematics.dynamics import joint_reactions
    zero = ((0.0,) * 3,) * 3
    bodies = [RigidBody(1, 40.0, (10.0, 20.0, 5.0), zero)]
    result = inverse_dynamics(bennett, bodies, scale=50.0, speed_rpm=0.0, samples=12,
                              gravity=(0.0, 0.0, -GRAVITY_MM_S2))
    loads = joint_reactions(bennett, bodies, 50.0, result)
    n = bennett.num_joints
    from_base = loads.force_N[:, 0] - loads.force_N[:, n - 1]     # on link 0, and on link N-2
    assert np.allclose(from_base, [0.0, 0.0, 40e-3 * 9.80665], atol=1e-9)
