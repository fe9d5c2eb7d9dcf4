# SPDX-License-Identifier: GPL-3.0-or-later
"""MotionInterpolation.interpolate with two poses: the two-pose Bennett rule of
kinematics.interpolation (pose 0 at t = inf, pose 1 at t = 0) and third_pose=.

Conventions: DESIGN.md (Study parameters, loop order F1, F2, G2, G1, lengths in the poses'
units, angles in radians).  Poses are compared projectively, to 1e-9 relative.
"""

import math
from fractions import Fraction

import numpy as np
import pytest

from kinematics import (DualQuaternion, FactorizationProvider, MotionInterpolation,
                        RationalMechanism, lines)
from kinematics.interpolation import TWO_POSE_SPEED_RATIO, InterpolationError
from kin_support import assert_projectively_equal, product_at

IDENTITY = DualQuaternion()
SAMPLE_T = [-20.0, -1.3, -0.2, 0.0, 0.4, 2.5, 70.0]


def random_pose(rng, scale=2.0):
    """A random rigid motion, its Study parameters multiplied by a random non-zero factor."""
    pose = DualQuaternion.from_rotation_translation(rng.normal(size=4), rng.normal(size=3) * scale)
    return pose * (rng.uniform(0.3, 4.0) * rng.choice([-1.0, 1.0]))


def random_pairs(seed, count):
    rng = np.random.default_rng(seed)
    return [(random_pose(rng), random_pose(rng)) for _ in range(count)]


def screw(axis, angle, slide, point=(0.0, 0.0, 0.0)):
    """Rotation by `angle` about the line through `point` with direction `axis`, then `slide`
    along it."""
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    rotation = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * u])
    to_point = DualQuaternion.from_rotation_translation(None, point)
    return (DualQuaternion.from_rotation_translation(None, slide * u) * to_point
            * DualQuaternion.from_rotation_translation(rotation) * to_point.inverse())


HAND_MADE = {
    "quarter turn about z, slide 1": (IDENTITY, screw([0, 0, 1], math.pi / 2, 1.0)),
    "half-turn screw": (IDENTITY, screw([1, 0, 0], math.pi, 0.5, point=[0, 2, 0])),
    "small angle": (IDENTITY, screw([0, 1, 1], 0.01, 3.0, point=[1, 0, 0])),
    "large slide": (IDENTITY, screw([1, 2, 3], 2.0, 40.0, point=[-5, 1, 2])),
    "tiny slide": (IDENTITY, screw([3, -1, 2], 1.2, 1e-5, point=[0.5, 0.5, 0])),
    "pose 0 moved": (screw([1, 0, 0], 0.7, 2.0, point=[0, 1, 0]),
                     screw([0, 1, 0], -1.1, 0.3, point=[2, 0, 1])),
}
CASES = list(HAND_MADE.values()) + random_pairs(2024, 25)
CASE_IDS = list(HAND_MADE) + [f"random {i}" for i in range(25)]


def relative_screw(p0, p1):
    """(unit axis direction u, angle phi in [0, pi], slide d along u) of p0^-1 p1."""
    q = (p0.inverse() * p1).normalized()
    a = np.asarray(q.array(), float)
    if a[np.argmax(np.abs(a[:4]) > 1e-9)] < 0:  # the rule's sign: first entry not ~0 positive
        a = -a
    u = a[1:4] / np.linalg.norm(a[1:4])
    phi = 2 * math.atan2(np.linalg.norm(a[1:4]), a[0])
    return u, phi, float(DualQuaternion(a).translation() @ u)


def mechanism(curve):
    factorizations = FactorizationProvider.factorize_motion_curve(curve)
    return factorizations, RationalMechanism(factorizations)


def line_of(h):
    """Unit Pluecker coordinates (direction -h_vec / w, moment h_dual_vec / w) of t - h."""
    h = np.asarray(h, float)
    w = np.linalg.norm(h[1:4])
    return np.concatenate([-h[1:4], h[5:8]]) / w


# --- both poses, a real Bennett linkage ---------------------------------------------------

@pytest.mark.parametrize("p0, p1", CASES, ids=CASE_IDS)
def test_both_poses_are_reached(p0, p1):
    curve = MotionInterpolation.interpolate([p0, p1])
    assert curve.degree == 2 and curve.is_on_study_quadric(rtol=1e-9)
    assert_projectively_equal(curve.leading_coefficient(), p0)
    assert_projectively_equal(curve.evaluate(0.0), p1)


@pytest.mark.parametrize("p0, p1", CASES, ids=CASE_IDS)
def test_the_result_is_a_closed_bennett_linkage(p0, p1):
    curve = MotionInterpolation.interpolate([p0, p1])
    (f, g), m = mechanism(curve)
    assert m.num_joints == 4 and f != g
    lead = curve.leading_coefficient()
    fa, ga = (np.asarray(x.factor_array(), float) for x in (f, g))
    for t in SAMPLE_T:
        tool = m.link_poses(t)[1]
        assert_projectively_equal(tool, product_at(fa, t))
        assert_projectively_equal(tool, product_at(ga, t))
        assert_projectively_equal(tool * lead, curve.evaluate(t))
    # Bennett: opposite links equal, a / sin(alpha) = b / sin(beta), no two axes alike
    axes = m.joint_axes()
    nxt = np.roll(axes, -1, axis=0)
    dist, angle = lines.line_distance(axes, nxt), lines.line_angle(axes, nxt)
    scale = max(1.0, float(dist.max()))
    np.testing.assert_allclose(dist[:2], dist[2:], atol=1e-9 * scale)
    np.testing.assert_allclose(np.sin(angle[:2]), np.sin(angle[2:]), atol=1e-9)
    assert dist.min() > 0 and np.sin(angle).min() > 1e-6
    assert dist[0] * math.sin(angle[1]) == pytest.approx(dist[1] * math.sin(angle[0]), rel=1e-8)
    # pose 1 through the mechanism: the tool at t = 0 in the base frame
    assert_projectively_equal(m.link_poses(0.0)[1] * lead, p1)


def test_deterministic():
    for p0, p1 in CASES[:10]:
        first = MotionInterpolation.interpolate([p0, p1]).coeffs
        again = MotionInterpolation.interpolate([p0, p1]).coeffs
        assert np.array_equal(first, again)


@pytest.mark.parametrize("p0, p1", CASES[:12], ids=CASE_IDS[:12])
def test_scale_and_sign_of_the_input_do_not_matter(p0, p1):
    curve = np.asarray(MotionInterpolation.interpolate([p0, p1]).coeffs, float)
    for f0, f1 in ((-0.5, -3.0), (1.0, -2.0), (-7.0, 1.0)):
        other = MotionInterpolation.interpolate([p0 * f0, p1 * f1]).coeffs
        assert_projectively_equal(curve.ravel(), np.asarray(other, float).ravel())
    mats = [p.matrix() for p in (p0, p1)]
    from_mats = np.asarray(MotionInterpolation.interpolate(mats).coeffs, float)
    assert_projectively_equal(curve.ravel(), from_mats.ravel())


@pytest.mark.parametrize("p0, p1", CASES[:12], ids=CASE_IDS[:12])
def test_a_change_of_the_fixed_frame_moves_the_result_along(p0, p1):
    g = DualQuaternion.from_rotation_translation([0.3, -1.0, 0.2, 0.5], [4.0, -1.0, 2.0])
    curve = MotionInterpolation.interpolate([p0, p1]).coeffs
    moved = np.asarray(MotionInterpolation.interpolate([g * p0, g * p1]).coeffs, float)
    want = np.stack([(g * DualQuaternion(np.asarray(c, float))).array() for c in curve.T],
                    axis=1)
    assert_projectively_equal(moved.ravel(), want.ravel())


# --- the documented rule -------------------------------------------------------------------

@pytest.mark.parametrize("p0, p1", CASES, ids=CASE_IDS)
def test_link_lengths_and_twists_of_the_rule(p0, p1):
    """a = |d| / 2 and alpha = phi / 2 for the pair that takes pose 0 to pose 1; the other pair
    shorter, with tan(beta / 2) = tan(alpha / 2) (rho - 1) / (rho + 1)."""
    u, phi, d = relative_screw(p0, p1)
    _, m = mechanism(MotionInterpolation.interpolate([p0, p1]))
    axes = m.joint_axes()
    nxt = np.roll(axes, -1, axis=0)
    dist = lines.line_distance(axes, nxt)
    angle = lines.line_angle(axes, nxt)
    angle = np.minimum(angle, math.pi - angle)  # unoriented, in [0, pi/2]
    scale = max(1.0, abs(d))
    np.testing.assert_allclose(dist[[0, 2]], abs(d) / 2, atol=1e-8 * scale)
    assert np.all(dist[[1, 3]] < abs(d) / 2)
    np.testing.assert_allclose(angle[[0, 2]], phi / 2, atol=1e-8)
    rho = TWO_POSE_SPEED_RATIO
    np.testing.assert_allclose(np.tan(angle[[1, 3]] / 2),
                               math.tan(phi / 4) * (rho - 1) / (rho + 1), rtol=1e-7)


@pytest.mark.parametrize("p1", [p for p0, p in CASES if p0 is IDENTITY],
                         ids=[i for i, (p0, _) in zip(CASE_IDS, CASES) if p0 is IDENTITY])
def test_the_first_factor_is_the_documented_axis(p1):
    """C = (t - h1)(t - h2): h1 the unit half-turn axis through c + d u / 4 (c the point of the
    screw axis nearest the origin) in the direction u x e_k, h2 with speed ratio rho and zero
    scalar part (pose 1 at t = 0 with both joints at pi)."""
    u, phi, d = relative_screw(IDENTITY, p1)
    rotation, translation = p1.rotation_matrix(), p1.translation()
    # c: on the axis, nearest the origin: R c + v = c + d u and c . u = 0
    c = np.linalg.lstsq(np.vstack([rotation - np.eye(3), u[None]]),
                        np.concatenate([d * u - translation, [0.0]]), rcond=None)[0]
    e = np.eye(3)[np.argmax(np.abs(u) <= np.abs(u).min() + 1e-9)]  # first of the smallest
    direction = np.cross(u, e) / np.linalg.norm(np.cross(u, e))
    point = c + d * u / 4
    want = np.concatenate([direction, np.cross(point, direction)])
    factorizations, _ = mechanism(MotionInterpolation.interpolate([IDENTITY, p1]))
    ours = [f for f in factorizations
            if np.allclose(line_of(f.factor_array()[0]), want, atol=1e-8 * max(1.0, abs(d)))]
    assert len(ours) == 1
    h1, h2 = (np.asarray(h, float) for h in ours[0].factor_array())
    assert np.linalg.norm(h1[1:4]) == pytest.approx(1.0)
    assert np.linalg.norm(h2[1:4]) == pytest.approx(TWO_POSE_SPEED_RATIO)
    assert abs(h1[0]) < 1e-9 and abs(h2[0]) < 1e-9
    # the second axis: at c - d u / 4, at the angle phi / 2 to the first
    second = line_of(h2)
    np.testing.assert_allclose(np.cross(second[:3], second[3:]) @ u, -d / 4,
                               atol=1e-8 * max(1.0, abs(d)))
    assert abs(second[:3] @ direction) == pytest.approx(math.cos(phi / 2), abs=1e-8)


def test_no_bennett_through_the_two_poses_has_a_shorter_longest_link():
    """The bound behind the rule: for any third pose, the Bennett through p0, p1, p2 has the
    links of the pair that takes pose 0 to pose 1 at least |d| / 2 long."""
    rng = np.random.default_rng(11)
    checked = 0
    for p0, p1 in CASES[:8]:
        _, _, d = relative_screw(p0, p1)
        rule = mechanism(MotionInterpolation.interpolate([p0, p1]))[1].get_design().dh[:, 1]
        assert rule.max() == pytest.approx(abs(d) / 2, rel=1e-8)
        for _ in range(6):
            p2 = p0 * random_pose(rng)
            try:
                curve = MotionInterpolation.interpolate([p0, p1], third_pose=p2,
                                                        parameters=(0, 1))
                _, m = mechanism(curve)
            except ValueError:
                continue
            links = m.get_design().dh[:, 1]
            assert links[0] >= abs(d) / 2 * (1 - 1e-9)
            assert links.max() >= rule.max() * (1 - 1e-9)
            checked += 1
    assert checked >= 30


# --- third_pose= ----------------------------------------------------------------------------

@pytest.mark.parametrize("p0, p1", CASES[6:14], ids=CASE_IDS[6:14])
def test_third_pose_gives_the_quadratic_through_all_three(p0, p1):
    p2 = p0 * random_pose(np.random.default_rng(5))
    curve = MotionInterpolation.interpolate([p0, p1], third_pose=p2)
    assert_projectively_equal(curve.leading_coefficient(), p0)
    assert_projectively_equal(curve.evaluate(-1.0), p1)
    assert_projectively_equal(curve.evaluate(1.0), p2)
    same = MotionInterpolation.interpolate([p0, p1, p2])
    np.testing.assert_allclose(np.asarray(curve.coeffs, float), np.asarray(same.coeffs, float))
    other = MotionInterpolation.interpolate([p0, p1], third_pose=p2, parameters=(0.5, 3))
    assert_projectively_equal(other.evaluate(0.5), p1)
    assert_projectively_equal(other.evaluate(3.0), p2)
    (f, g), m = mechanism(curve)
    assert m.num_joints == 4 and f != g


def test_all_solutions_is_the_one_curve():
    p0, p1 = CASES[0]
    [curve] = MotionInterpolation.interpolate([p0, p1], all_solutions=True)
    assert curve == MotionInterpolation.interpolate([p0, p1])


# --- exact input ----------------------------------------------------------------------------

def exact_pose(primal, translation):
    """Exact Study parameters (a, -v a / 2) of the pose with primal a and translation v."""
    a = DualQuaternion([Fraction(x) for x in primal] + [Fraction(0)] * 4)
    v = DualQuaternion([0, *(Fraction(x) for x in translation), 0, 0, 0, 0])
    return DualQuaternion(list(a.array()[:4]) + list((v * a).array()[:4] * Fraction(-1, 2)))


def assert_exactly_proportional(p, q):
    p, q = list(p), list(q)
    i = next(i for i, x in enumerate(q) if x != 0)
    assert all(x * q[i] == y * p[i] for x, y in zip(p, q))


@pytest.mark.parametrize("p0, p1", [
    ([1, 0, 0, 0, 0, 0, 0, 0], [3, 0, 0, 4, 4, 1, 0, -3]),
    (exact_pose([1, 0, 0, 0], [2, 0, 0]), exact_pose([0, 0, 3, 4], [1, Fraction(1, 3), -2])),
    # p0^-1 p1 has the primal part (3, 0, 0, 4) |a0|^2
    (exact_pose([1, 2, 0, 2], [0, 1, 0]), exact_pose([-5, 6, -8, 10], [Fraction(1, 2), 1, 3])),
], ids=["identity and ints", "translated pose 0", "rational rotations"])
def test_exact_input_stays_exact_when_the_roots_are_rational(p0, p1):
    curve = MotionInterpolation.interpolate([p0, p1])
    assert curve.is_exact
    arrays = [p.array() if isinstance(p, DualQuaternion) else p for p in (p0, p1)]
    assert_exactly_proportional(curve.coeffs[:, 0], arrays[0])
    assert_exactly_proportional(curve.coeffs[:, 2], arrays[1])  # C(0)
    assert all(x == 0 for x in curve.study_polynomial())
    floats = MotionInterpolation.interpolate([np.asarray(a, float) for a in arrays])
    assert not floats.is_exact
    np.testing.assert_allclose(np.asarray(floats.coeffs, float), np.asarray(curve.coeffs, float),
                               atol=1e-12 * float(np.abs(np.asarray(curve.coeffs, float)).max()))
    f, g = FactorizationProvider.factorize_motion_curve(curve)
    assert RationalMechanism([f, g]).num_joints == 4


def test_exact_input_with_an_irrational_root_gives_floats_through_both_poses():
    p1 = exact_pose([1, 1, 0, 0], [1, 2, 3])  # |a| = sqrt(2)
    curve = MotionInterpolation.interpolate([[1, 0, 0, 0, 0, 0, 0, 0], p1])
    assert not curve.is_exact
    assert_projectively_equal(curve.evaluate(0.0), p1)
    assert curve.is_monic()


# --- bad input ------------------------------------------------------------------------------

P1 = screw([0, 0, 1], math.pi / 2, 1.0)


@pytest.mark.parametrize("poses, message", [
    ([P1, P1], "same pose"),
    ([P1, P1 * -2.0], "same pose"),
    ([P1], "need 3 or 4 poses, or 2"),
    ([], "need 3 or 4 poses, or 2"),
    ([IDENTITY, P1, P1 * P1, P1 * P1 * P1, IDENTITY * 2.0], "need 3 or 4 poses, or 2"),
    ("ab", "not text"),
    (5, "must be a sequence"),
    ([IDENTITY, ["x"] * 8], "must be numbers"),
    ([IDENTITY, [float("nan")] * 8], "NaN"),
    ([IDENTITY, [1, 2, 3]], "8 entries"),
    ([IDENTITY, [0] * 8], "zero primal"),
    ([IDENTITY, [1, 0, 0, 1, 0, 1, 0, 5]], "off the Study quadric"),
    ([IDENTITY, [1, 0, 0, 0, 0, 1, 0, 0]], "pure translation"),
    ([IDENTITY, screw([0, 0, 1], math.pi / 2, 0.0, point=[1, 0, 0])], "pure rotation"),
    ([IDENTITY, screw([1, 1, 0], math.pi, 0.0, point=[0, 0, 3])], "pure rotation"),
    ([P1, P1 * screw([1, 0, 0], 0.4, 0.0, point=[0, 2, 0])], "pure rotation"),
])
def test_bad_poses(poses, message):
    with pytest.raises(InterpolationError, match=message):
        MotionInterpolation.interpolate(poses)


@pytest.mark.parametrize("kwargs, message", [
    (dict(parameters=(0, 1)), "parameters= needs 3 poses or third_pose="),
    (dict(parameters=None), "parameters= needs 3 poses or third_pose="),
    (dict(third_pose=P1), "same pose"),
    (dict(third_pose=screw([0, 0, 1], math.pi / 4, 0.5)), "planar"),  # on the screw motion
    (dict(third_pose=IDENTITY * 3.0), "same pose"),
    (dict(third_pose=[1, 2]), "pose 2: .*8 entries"),
    (dict(third_pose=screw([1, 0, 0], 1.0, 1.0), parameters=(2, 2)), "distinct parameters"),
])
def test_bad_two_pose_options(kwargs, message):
    with pytest.raises(InterpolationError, match=message):
        MotionInterpolation.interpolate([IDENTITY, P1], **kwargs)


def test_third_pose_needs_two_poses():
    with pytest.raises(InterpolationError, match="third_pose= goes with 2 poses, got 3"):
        MotionInterpolation.interpolate([IDENTITY, P1, P1 * P1], third_pose=P1 * P1 * P1)
