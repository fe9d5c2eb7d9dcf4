# SPDX-License-Identifier: GPL-3.0-or-later
"""Inverse kinematics on the motion (RationalMechanism.t_from_pose) on the paper's Bennett
(Eq. 2) and 6R (Eq. 4): round trips over random t, home (t = inf), the angles where the two
charts meet, poses off the motion against an independent metric from 4x4 matrices and dense
sampling of the cycle, the input forms, batches and bad input.

The metric (kinematics.mechanism): d^2 = |R_P - R_Q|_F^2 / 2 + (|x_P - x_Q| / length)^2,
lengths in the mechanism's units, angles in radians."""

import math
import os
import sys
from fractions import Fraction

import numpy as np
import pytest

from kinematics import DualQuaternion, RationalMechanism
from kinematics.physical import mechanism_size

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))
from paper import bennett_mechanism, six_r_mechanism  # noqa: E402

MECHANISMS = {"bennett": bennett_mechanism(), "six_r": six_r_mechanism()}


@pytest.fixture(params=list(MECHANISMS))
def mechanism(request):
    return MECHANISMS[request.param]


def oracle_distance(poses, targets, length):
    """(d, phi, |dx|) from the 4x4 matrices of two (batches of) poses."""
    p, q = poses.matrix(), targets.matrix()
    rotation = p[..., :3, :3] - q[..., :3, :3]
    shift = np.linalg.norm(p[..., :3, 3] - q[..., :3, 3], axis=-1)
    chord = (rotation ** 2).sum(axis=(-2, -1)) / 2          # 4 sin^2(phi / 2)
    relative = np.einsum("...ji,...jk->...ik", p[..., :3, :3], q[..., :3, :3])
    cosine = np.clip((np.trace(relative, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    return np.sqrt(chord + (shift / length) ** 2), np.arccos(cosine), shift


def wrapped(a, b):
    """|a - b| of angles modulo 2 pi."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def same_poses(p, q, tol):
    """Largest difference of two batches of poses, both scaled to unit primal part with the
    same sign."""
    a, b = p.normalized().array(), q.normalized().array()
    signs = np.sign((a[..., :4] * b[..., :4]).sum(axis=-1, keepdims=True))
    return np.abs(a - signs * b).max() <= tol


def random_poses(rng, count, spread):
    return DualQuaternion(np.array([DualQuaternion.from_rotation_translation(
        rng.normal(size=4), rng.normal(size=3) * spread).array() for _ in range(count)]))


# --- on the motion ----------------------------------------------------------------------------

def test_round_trip_over_200_random_t(mechanism):
    rng = np.random.default_rng(2024)
    t = rng.standard_cauchy(200) * 3.0          # the whole real line, large |t| included
    poses = mechanism.tool_pose(t)
    found = mechanism.t_from_pose(poses)
    assert found.t.shape == found.angle.shape == found.distance.shape == (200,)
    assert found.distance.max() <= 1e-9
    assert wrapped(found.angle, mechanism.angle_from_t(t)).max() <= 1e-9
    np.testing.assert_allclose(found.t, t, rtol=1e-7)
    assert same_poses(found.pose, poses, 1e-9)
    np.testing.assert_allclose(found.pose.array(), mechanism.tool_pose(found.t).array())
    # every joint's angle at the pose found: joint 0 is the driving angle
    assert wrapped(mechanism.joint_angles(found.t)[0], found.angle).max() <= 1e-12
    # one pose at a time gives the same as the batch
    for k in range(0, 200, 40):
        single = mechanism.t_from_pose(poses[k])
        assert isinstance(single.t, float) and isinstance(single.distance, float)
        assert single.t == pytest.approx(found.t[k], rel=1e-12)
        assert single.pose.shape == ()


def test_home_is_t_infinity(mechanism):
    for pose in (mechanism.tool_pose(np.inf), DualQuaternion(), np.eye(4),
                 [2.0, 0, 0, 0, 0, 0, 0, 0]):
        found = mechanism.t_from_pose(pose)
        assert found.t == math.inf and found.angle == 0.0
        assert found.distance <= 1e-15
    shifted = RationalMechanism(mechanism.factorizations, tool=DualQuaternion.
                                from_rotation_translation([1.0, 2.0, 0.5, -1.0], [0.3, 0, 1]))
    found = shifted.t_from_pose(shifted.tool)
    assert found.t == math.inf and found.angle == 0.0 and found.distance <= 1e-15


@pytest.mark.parametrize("theta", [1e-9, 0.5 * math.pi, math.pi, 1.5 * math.pi,
                                   2 * math.pi - 1e-9])
def test_where_the_charts_meet_and_near_home(mechanism, theta):
    """tau = cot(theta / 2) is +-1 at theta = pi/2, 3 pi/2 (both charts hold it), 0 at pi;
    theta near 0 and 2 pi is t near +-inf."""
    t = mechanism.t_from_angle(theta)
    found = mechanism.t_from_pose(mechanism.tool_pose(t))
    assert found.distance <= 1e-9
    assert wrapped(found.angle, theta) <= 1e-9


def test_the_tool_frame_is_what_is_found(mechanism):
    for tool in ("common_normal_middle", DualQuaternion.from_rotation_translation(
            [0.2, -1.0, 0.4, 0.3], [0.5, -0.2, 0.9])):
        m = RationalMechanism(mechanism.factorizations, tool=tool)
        t = np.array([-3.0, -0.4, 0.0, 0.7, 12.0])
        found = m.t_from_pose(m.tool_pose(t))
        assert found.distance.max() <= 1e-9
        np.testing.assert_allclose(found.t, t, rtol=1e-8, atol=1e-10)
        # C(t) itself is another frame: not on the motion of this tool frame
        assert np.all(m.t_from_pose(mechanism.tool_pose(t)).distance > 1e-3)


# --- off the motion ---------------------------------------------------------------------------

def test_off_motion_poses_get_the_nearest_pose_of_the_whole_cycle(mechanism):
    rng = np.random.default_rng(77)
    on = mechanism.tool_pose(rng.standard_cauchy(20))
    nudges = DualQuaternion(np.array([DualQuaternion.from_rotation_translation(
        np.concatenate([[1.0], rng.normal(size=3) * 0.05]), rng.normal(size=3) * 0.05).array()
        for _ in range(20)]))
    targets = DualQuaternion(np.concatenate([(on * nudges).normalized().array(),
                                             random_poses(rng, 20, 0.3).array(),
                                             random_poses(rng, 10, 3.0).array()]))
    found = mechanism.t_from_pose(targets)
    length = found.length
    assert length == mechanism_size(mechanism.joint_axes())
    assert np.all(found.distance > 1e-4)
    # the distance is the metric of the returned pose, and its two parts
    d, phi, shift = oracle_distance(found.pose, targets, length)
    np.testing.assert_allclose(found.distance, d, rtol=1e-9)
    np.testing.assert_allclose(found.rotation_angle, phi, atol=1e-7)
    np.testing.assert_allclose(found.translation_distance, shift, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(found.distance ** 2, 4 * np.sin(found.rotation_angle / 2) ** 2
                               + (found.translation_distance / length) ** 2, rtol=1e-9)
    # no sampled pose of the cycle (home included) is nearer, nor any nearby one
    cycle = mechanism.tool_pose(mechanism.t_from_angle(np.linspace(0, 2 * math.pi, 4001)))
    for k in range(len(targets)):
        target = targets[k]
        sampled, _, _ = oracle_distance(cycle, DualQuaternion(
            np.broadcast_to(target.array(), (4001, 8))), length)
        assert sampled.min() >= found.distance[k] - 1e-12
        nearby = found.angle[k] + np.linspace(-1e-3, 1e-3, 201)
        around, _, _ = oracle_distance(mechanism.tool_pose(mechanism.t_from_angle(nearby)),
                                       DualQuaternion(np.broadcast_to(target.array(),
                                                                      (201, 8))), length)
        assert around.min() >= found.distance[k] - 1e-12


def test_length_weighs_the_translation(mechanism):
    rng = np.random.default_rng(5)
    targets = random_poses(rng, 8, 0.5)
    for length in (0.01, 1.0, 250.0):
        found = mechanism.t_from_pose(targets, length=length)
        assert found.length == length
        d, _, _ = oracle_distance(found.pose, targets, length)
        np.testing.assert_allclose(found.distance, d, rtol=1e-9)
    # a long length: the rotation dominates, so the rotation error can only get smaller
    short = mechanism.t_from_pose(targets, length=0.01)
    long = mechanism.t_from_pose(targets, length=1e6)
    assert np.all(long.rotation_angle <= short.rotation_angle + 1e-9)
    assert np.all(short.translation_distance <= long.translation_distance + 1e-9)


# --- input --------------------------------------------------------------------------------------

def test_every_input_form_gives_the_same_answer(mechanism):
    pose = mechanism.tool_pose(0.37)
    target = (pose * DualQuaternion.from_rotation_translation([1, 0.1, 0, 0.05],
                                                              [0.02, 0, 0.01])).normalized()
    matrix = target.matrix()
    forms = [target, target.array().tolist(), -2.5 * target.array(), matrix,
             matrix.tolist(), DualQuaternion([Fraction(1), 0, 0, 0, 0, Fraction(-1, 4), 0, 0])]
    reference = mechanism.t_from_pose(target)
    for form in forms[:-1]:
        found = mechanism.t_from_pose(form)
        # off the motion the distance is stationary at t: t is found to about sqrt(eps)
        assert found.t == pytest.approx(reference.t, rel=1e-6)
        assert found.distance == pytest.approx(reference.distance, rel=1e-12)
    exact = mechanism.t_from_pose(forms[-1])        # an exact pose: a translation
    assert exact.distance == pytest.approx(mechanism.t_from_pose(
        [1.0, 0, 0, 0, 0, -0.25, 0, 0]).distance, rel=1e-12)


def test_batches_keep_their_shape(mechanism):
    t = np.array([[-1.0, 0.5, 2.0], [np.inf, 0.0, -7.0]])
    poses = mechanism.tool_pose(t)
    found = mechanism.t_from_pose(poses)
    for field in (found.t, found.angle, found.distance, found.rotation_angle,
                  found.translation_distance):
        assert field.shape == (2, 3)
    assert found.pose.shape == (2, 3)
    np.testing.assert_allclose(found.t, t, rtol=1e-8, atol=1e-12)
    matrices = mechanism.t_from_pose(poses.matrix())           # (2, 3, 4, 4)
    np.testing.assert_allclose(matrices.t, found.t, rtol=1e-10, atol=1e-12)


BAD_POSES = {
    "short": [1.0, 0, 0],
    "nine": [1.0] + [0.0] * 8,
    "nan": [math.nan] + [0.0] * 7,
    "inf": [1.0, 0, 0, 0, math.inf, 0, 0, 0],
    "zero-primal": [0.0, 0, 0, 0, 0, 1.0, 0, 0],
    "zeros": [0.0] * 8,
    "off-quadric": [1.0, 0, 0, 0, 0.5, 0, 0, 0],
    "3x3": np.eye(3),
    "last-row": np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]),
    "not-a-rotation": np.diag([2.0, 1.0, 1.0, 1.0]),
    "text": "identity",
    "none": None,
    "bools": [True] + [False] * 7,
    "dict": {"p0": 1},
    "ragged": [[1.0, 0, 0, 0], [0, 0, 0]],
    "empty-batch": np.zeros((0, 8)),
    "complex": np.array([1.0 + 1j] + [0.0] * 7),
    "huge-translation": [1e-80, 0, 0, 0, 0, 1.0, 0, 0],
}


@pytest.mark.parametrize("name", BAD_POSES, ids=list(BAD_POSES))
def test_bad_poses_are_refused(name):
    with pytest.raises(ValueError):
        MECHANISMS["bennett"].t_from_pose(BAD_POSES[name])


@pytest.mark.parametrize("length", [0.0, -1.0, math.nan, math.inf, "1", True])
def test_bad_lengths_are_refused(length):
    with pytest.raises(ValueError, match="length"):
        MECHANISMS["bennett"].t_from_pose(DualQuaternion(), length=length)
