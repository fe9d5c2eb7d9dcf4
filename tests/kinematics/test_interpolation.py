# SPDX-License-Identifier: GPL-3.0-or-later
"""Motion interpolation: the paper's Eq. 4 -> Eq. 5, random pose sets, points, bad input."""

import math
from fractions import Fraction as F

import numpy as np
import pytest

from kinematics import DualQuaternion, FactorizationProvider, RationalMechanism
from kinematics.interpolation import CubicFamily, InterpolationError, MotionInterpolation
from kin_support import EQ4_POSES as EQ4, EQ5_COEFFS as EQ5


def _study_poly(c):
    total = np.zeros(2 * c.shape[1] - 1, dtype=object)
    for i in range(4):
        total = total + np.convolve(c[i], c[i + 4])
    return total


def test_eq5_misprint():
    printed = np.array(EQ5, dtype=object)
    printed[4, 2] = F(6028125, 100000)
    assert any(x != 0 for x in _study_poly(printed))
    assert all(x == 0 for x in _study_poly(np.array(EQ5, dtype=object)))


def test_eq4_gives_eq5_exactly():
    curve = MotionInterpolation.interpolate(EQ4)
    assert curve.is_exact and curve.is_monic()
    assert curve.coeffs.tolist() == np.array(EQ5, dtype=object).tolist()


def test_eq4_float_input_gives_eq5():
    curve = MotionInterpolation.interpolate(np.array(EQ4, dtype=float))
    assert not curve.is_exact
    np.testing.assert_allclose(np.asarray(curve.coeffs, float), np.array(EQ5, dtype=float),
                               atol=1e-14)


def test_eq4_families_and_parameters():
    families = MotionInterpolation.interpolate(EQ4, all_solutions=True)
    assert len(families) == 2 and all(isinstance(f, CubicFamily) for f in families)
    assert families[0].parameters == (F(-1, 4), F(1, 2), F(5, 4))
    for fam in families:
        k = fam.half_turn.array()
        assert k[0] == 0 and k[4] == 0 and fam.half_turn.study_condition() == 0
        for lam in (0, F(1, 3), -2):
            curve = fam.curve(lam)
            assert curve.is_on_study_quadric()
            for pose, t in zip(EQ4[1:], fam.parameters):
                value = np.asarray(curve.evaluate(t).array(), float)
                pose = np.array(pose, float)
                assert np.allclose(np.cross(value[:3], pose[:3]), 0, atol=1e-12)
                assert np.allclose(value * np.linalg.norm(pose) / np.linalg.norm(value),
                                   pose * np.sign(value @ pose), atol=1e-12)
            # the family member passes through lam - k at t = lam
            through = np.asarray(curve.evaluate(lam).array(), float)
            target = np.asarray((DualQuaternion(None) * float(lam) - fam.half_turn).array(),
                                float)
            assert abs(abs(through @ target) - np.linalg.norm(through)
                       * np.linalg.norm(target)) < 1e-9 * np.linalg.norm(target) ** 2


def test_eq4_cubic_factorizes_into_a_closed_6r_reaching_the_poses():
    family = MotionInterpolation.interpolate(EQ4, all_solutions=True)[0]
    m = RationalMechanism(FactorizationProvider.factorize_motion_curve(family.curve()))
    assert m.num_joints == 6
    for pose, t in zip(EQ4[1:], family.parameters):
        tool = m.tool_pose(float(t)).array()
        pose = np.array(pose, float) / np.linalg.norm(pose[:4])
        assert min(np.abs(tool - pose).max(), np.abs(tool + pose).max()) < 1e-9


def _random_pose(rng):
    q = rng.normal(size=4)
    return DualQuaternion.from_rotation_translation(q, rng.normal(size=3) * 2.0)


def _reaches(curve, pose, t, lead_inverse=None):
    value = curve.evaluate(t)
    v = np.asarray(value.array(), float)
    p = np.asarray(pose.array(), float)
    v, p = v / np.linalg.norm(v), p / np.linalg.norm(p)
    return min(np.abs(v - p).max(), np.abs(v + p).max()) < 1e-8


@pytest.mark.parametrize("seed", range(200))
def test_random_four_poses(seed):
    rng = np.random.default_rng(seed)
    poses = [_random_pose(rng) for _ in range(4)]
    if seed % 2:
        poses[0] = DualQuaternion()  # identity first pose: monic result
    try:
        families = MotionInterpolation.interpolate(poses, all_solutions=True)
    except InterpolationError as exc:
        assert "no real cubic" in str(exc)
        return
    for fam in families:
        curve = fam.curve()
        assert curve.is_on_study_quadric(rtol=1e-9)
        assert curve.is_monic() == bool(seed % 2)
        assert _reaches(curve, poses[0], np.inf)
        for pose, t in zip(poses[1:], fam.parameters):
            assert _reaches(curve, pose, float(t))
        m = RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))
        lead = curve.leading_coefficient()
        for pose, t in zip(poses[1:], fam.parameters):
            # the tool link's pose is C(t) L^-1; the user's tool frame is that times L
            tool = m.tool_pose(float(t)) * lead
            assert _reaches_dq(tool, pose)


def _reaches_dq(a, b):
    v = np.asarray(a.array(), float)
    p = np.asarray(b.array(), float)
    v, p = v / np.linalg.norm(v), p / np.linalg.norm(p)
    return min(np.abs(v - p).max(), np.abs(v + p).max()) < 1e-8


def test_random_four_poses_both_outcomes_occur():
    outcomes = set()
    for seed in range(200):
        rng = np.random.default_rng(seed)
        try:
            MotionInterpolation.interpolate([_random_pose(rng) for _ in range(4)])
            outcomes.add("solved")
        except InterpolationError:
            outcomes.add("none")
    assert outcomes == {"solved", "none"}


@pytest.mark.parametrize("seed", range(100))
def test_random_three_poses_give_a_bennett(seed):
    rng = np.random.default_rng(1000 + seed)
    poses = [_random_pose(rng) for _ in range(3)]
    curve = MotionInterpolation.interpolate(poses)
    assert curve.degree == 2 and curve.is_on_study_quadric(rtol=1e-9)
    assert _reaches(curve, poses[0], np.inf)
    assert _reaches(curve, poses[1], -1.0) and _reaches(curve, poses[2], 1.0)
    m = RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))
    assert m.num_joints == 4
    lead = curve.leading_coefficient()
    assert _reaches_dq(m.tool_pose(-1.0) * lead, poses[1])
    assert _reaches_dq(m.tool_pose(1.0) * lead, poses[2])


def test_three_poses_exact_and_matrix_input():
    exact = MotionInterpolation.interpolate(EQ4[:3])
    assert exact.is_exact
    mats = [DualQuaternion(p).matrix() for p in EQ4[:3]]
    from_mats = MotionInterpolation.interpolate(mats)
    np.testing.assert_allclose(np.asarray(from_mats.coeffs, float),
                               np.asarray(exact.normalized().coeffs, float), atol=1e-12)


@pytest.mark.parametrize("count", [5, 7])
def test_points(count):
    rng = np.random.default_rng(count)
    pts = rng.normal(size=(count, 3)) * 3
    curve = MotionInterpolation.interpolate_points(pts)
    assert curve.degree == (count - 1) // 2 and curve.is_on_study_quadric(rtol=1e-9)
    origin = np.zeros(3)
    assert np.allclose(curve.evaluate(np.inf).act_on_point(origin), pts[0])
    for i, p in enumerate(pts[1:]):
        assert np.allclose(curve.evaluate(float(i)).act_on_point(origin), p, atol=1e-9)
    params = np.linspace(-2, 3, count - 1)
    other = MotionInterpolation.interpolate_points(pts, parameters=params)
    for t, p in zip(params, pts[1:]):
        assert np.allclose(other.evaluate(t).act_on_point(origin), p, atol=1e-9)
    assert len(FactorizationProvider.factorize_motion_curve(curve)) == 2


@pytest.mark.parametrize("poses, message", [
    (EQ4 + [EQ4[1]], "need 3 or 4 poses"),
    ([EQ4[0], EQ4[1], EQ4[1], EQ4[2]], "same pose"),
    ([EQ4[0], EQ4[1], [0, 0, 0, -2, -2, 0, -2, 0], EQ4[2]], "same pose"),
    ([EQ4[0], [float("nan")] * 8, EQ4[2], EQ4[3]], "NaN"),
    ([EQ4[0], [0] * 8, EQ4[2], EQ4[3]], "zero primal"),
    ([EQ4[0], [0, 0, 0, 1, 1, 0, 1, 5], EQ4[2], EQ4[3]], "off the Study quadric"),
    ([EQ4[0], [1, 0, 0, 0, 0, 1, 0, 0], EQ4[2], EQ4[3]], "pure translation"),
    ([EQ4[0], [1, 0, 0, 1, 0, 1, 0, 0], [1, 0, 0, 2, 0, 0, 3, 0], [2, 0, 0, 1, 0, 1, 1, 0]],
     "planar"),
    ([EQ4[0], [1, 1, 0, 0, 0, 0, 0, 0], [1, 0, 1, 0, 0, 0, 0, 0], [1, 0, 0, 1, 0, 0, 0, 0]],
     "spherical"),
    ([EQ4[0], [1, 2, 0, 0], EQ4[2], EQ4[3]], "8 entries"),
    ("abc", "not text"),
    ([EQ4[0], ["x"] * 8, EQ4[2], EQ4[3]], "must be numbers"),
])
def test_bad_poses(poses, message):
    with pytest.raises(InterpolationError, match=message):
        MotionInterpolation.interpolate(poses)


def test_three_poses_a_quarter_turn_apart_are_said_to_be_a_pure_rotation():
    """Two poses related by a 90 degree rotation with no slide lie on a line of the Study
    quadric (the polar form of 1 and q is q's dual scalar part, -d/2 sin(phi/2): zero for
    d = 0 at any angle): the message says a pure rotation, not a half-turn."""
    quarter = [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4), 0, 0, 0, 0]
    with pytest.raises(InterpolationError, match="pure rotation, with no slide") as error:
        MotionInterpolation.interpolate([EQ4[0], quarter, EQ4[2]])
    assert "half-turn" not in str(error.value)


def test_interpolation_error_is_a_value_error():
    assert issubclass(InterpolationError, ValueError)


def test_bad_points():
    pts = np.random.default_rng(0).normal(size=(5, 3))
    with pytest.raises(InterpolationError, match="5 or 7 points"):
        MotionInterpolation.interpolate_points(pts[:4])
    with pytest.raises(InterpolationError, match="same point"):
        MotionInterpolation.interpolate_points(np.vstack([pts[:4], pts[1:2]]))
    with pytest.raises(InterpolationError, match="distinct"):
        MotionInterpolation.interpolate_points(pts, parameters=[0, 1, 1, 2])
    bad = pts.copy()
    bad[2, 1] = math.inf
    with pytest.raises(InterpolationError, match="NaN or infinite"):
        MotionInterpolation.interpolate_points(bad)


def test_family_parameter_bad_values():
    family = MotionInterpolation.interpolate(EQ4, all_solutions=True)[0]
    with pytest.raises(InterpolationError, match="differ"):
        family.curve(F(1, 2))
    with pytest.raises(InterpolationError, match="finite"):
        family.curve(float("inf"))
    with pytest.raises(InterpolationError, match="family 5"):
        MotionInterpolation.interpolate(EQ4, family=5)
