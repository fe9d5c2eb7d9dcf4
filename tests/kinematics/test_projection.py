# SPDX-License-Identifier: GPL-3.0-or-later
"""Near-valid input: DualQuaternion.project_to_study_quadric and
DualQuaternion.from_matrix(m, orthonormalize=True).

Conventions: Study parameters p = a + eps b as in DESIGN.md; a pose is "rounded to k digits"
when each Study parameter of its unit-primal form is printed with k significant digits, a
frame "rounded to k decimals" when each entry of its 4x4 matrix is.  The independent checks
here are plain vector algebra: the Study condition a.b, the rotation and translation read off
the pose, distances of other points of the quadric, and the stationarity condition of the
nearest rotation (R^T M symmetric and positive definite).
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kinematics import DualQuaternion, InterpolationError, MotionInterpolation
from kinematics.dual_quaternion import MAX_CORRECTION, nearest_rotation, quaternion_multiply
from kin_support import EQ4_POSES, PROPERTY, exact_poses, poses, rodrigues


def exact_frame(primal, translation):
    """The exact rigid motion with primal part `primal` and translation `translation`."""
    a = np.array([Fraction(x) for x in primal], dtype=object)
    v = np.array([Fraction(0)] + [Fraction(x) for x in translation], dtype=object)
    return DualQuaternion(np.concatenate([a, -quaternion_multiply(v, a) / 2]))


#: The Eq. 4 poses seen from another (exact) frame: generic entries, the first the identity.
FRAME = exact_frame((1, 3, -2, 1), (Fraction(-9, 2), 1, Fraction(11, 3)))
EXACT_POSES = [FRAME.inverse() * DualQuaternion(p) * FRAME for p in EQ4_POSES]


def rounded(pose, digits):
    """The unit-primal Study parameters of `pose`, each to `digits` significant digits."""
    return [float(f"{x:.{digits}g}") for x in pose.normalized().array()]


def monic_coeffs(curve):
    c = np.asarray(curve.coeffs, dtype=float)
    return c / c[0, 0]


def off_quadric(p, size):
    """p moved off the Study quadric: its dual part plus `size` |b| along the primal part."""
    a, b = p.primal, p.dual
    return DualQuaternion(np.concatenate(
        [a, b + size * np.linalg.norm(p.array()) * a / np.linalg.norm(a)]))


# --- poses typed with 10 digits ---------------------------------------------------------------

def test_ten_digit_poses_are_accepted_after_projection():
    """Rounded to 10 digits, the poses are refused; projected, each is corrected by no more
    than the rounding can explain (10^-9 relative) and the cubic through them is the cubic
    through the exact poses up to that rounding."""
    typed = [rounded(p, 10) for p in EXACT_POSES]
    with pytest.raises(InterpolationError, match="off the Study quadric"):
        MotionInterpolation.interpolate(typed)
    projected = []
    for values in typed:
        pose = DualQuaternion(values)
        residual = pose.study_residual()
        q, correction = pose.project_to_study_quadric()
        assert correction.relative == residual <= 1e-9
        assert correction.absolute <= 1e-9 * np.linalg.norm(values)
        assert q.is_on_study_quadric(rtol=1e-15)
        projected.append(q)
    assert max(DualQuaternion(v).study_residual() for v in typed) > 1e-10  # why it was refused
    curve = MotionInterpolation.interpolate(projected)
    exact = MotionInterpolation.interpolate(EXACT_POSES)
    assert curve.degree == exact.degree == 3
    np.testing.assert_allclose(monic_coeffs(curve), monic_coeffs(exact), atol=1e-8)


@pytest.mark.parametrize("digits", [6, 8, 10, 12])
def test_rounding_stays_below_the_documented_bound(digits):
    """study_residual's bound 10^(1 - k) for k significant digits, and MAX_CORRECTION covers
    6 digits: every rounded pose projects with the default limit."""
    for pose in EXACT_POSES:
        typed = DualQuaternion(rounded(pose, digits))
        assert typed.study_residual() < 10.0 ** (1 - digits)
        _, correction = typed.project_to_study_quadric()
        assert correction.relative <= MAX_CORRECTION


def test_a_pose_1e3_off_is_refused_naming_its_residual():
    pose = off_quadric(EXACT_POSES[2].normalized(), 1e-3)
    residual = pose.study_residual()
    assert residual == pytest.approx(1e-3, rel=1e-6)
    with pytest.raises(ValueError, match="off the Study quadric") as refused:
        pose.project_to_study_quadric()
    assert f"{residual:.3g}" in str(refused.value)
    assert "max_correction" in str(refused.value)
    with pytest.raises(InterpolationError, match="off the Study quadric"):
        MotionInterpolation.interpolate([EXACT_POSES[0], EXACT_POSES[1], pose, EXACT_POSES[3]])
    with pytest.raises(ValueError, match="residual"):
        pose.matrix()
    # an explicit, larger limit (or none) projects it, and says by how much
    for limit in (1e-2, None):
        q, correction = pose.project_to_study_quadric(max_correction=limit)
        assert correction.relative == residual
        assert q.is_on_study_quadric(rtol=1e-15)


def test_the_limit_applies_to_the_relative_correction():
    pose = off_quadric(EXACT_POSES[3].normalized(), 3e-6)
    residual = pose.study_residual()
    pose.project_to_study_quadric(max_correction=residual)
    with pytest.raises(ValueError, match=f"{residual:.3g}"):
        pose.project_to_study_quadric(max_correction=residual / 2)


# --- the projection itself ----------------------------------------------------------------------

@PROPERTY
@given(poses(), st.floats(1e-9, 1e-2), st.sampled_from([1, -1]), st.integers(0, 2 ** 32 - 1))
def test_projection_is_the_nearest_point_with_the_same_primal_part(p, size, sign, seed):
    """On the quadric; same primal part, rotation and translation; no other point of the
    quadric with that primal part is nearer; the reported sizes are the change's."""
    pose = off_quadric(p, sign * size)
    q, correction = pose.project_to_study_quadric(max_correction=None)
    a = pose.primal
    assert np.array_equal(q.primal, a)
    assert abs(q.study_condition()) <= 1e-15 * np.linalg.norm(q.array()) ** 2
    np.testing.assert_allclose(q.rotation_matrix(), pose.rotation_matrix(), atol=1e-15)
    np.testing.assert_allclose(q.translation(), pose.translation(),
                               atol=1e-13 * (1 + np.linalg.norm(pose.translation())))
    change = np.linalg.norm(q.dual - pose.dual)
    assert correction.relative == pytest.approx(change / np.linalg.norm(pose.array()),
                                                rel=1e-6)
    assert correction.absolute == pytest.approx(change / np.linalg.norm(a), rel=1e-6)
    # other dual parts on the quadric (a . b' = 0) near the projection are farther away
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=(200, 4)) * max(change, 1e-12)
    steps -= np.outer(steps @ a, a) / (a @ a)
    others = q.dual + steps
    assert np.all(np.linalg.norm(others - pose.dual, axis=1) >= change * (1 - 1e-12))


@PROPERTY
@given(poses(), st.floats(0.1, 10.0))
def test_projection_commutes_with_scaling(p, scale):
    pose = off_quadric(p, 1e-6)
    q, correction = pose.project_to_study_quadric()
    qs, correction_s = (pose * scale).project_to_study_quadric()
    np.testing.assert_allclose(qs.array(), scale * q.array(), rtol=1e-12, atol=1e-14)
    assert correction_s.relative == pytest.approx(correction.relative, rel=1e-9)
    assert correction_s.absolute == pytest.approx(correction.absolute, rel=1e-9)


@PROPERTY
@given(exact_poses())
def test_exact_input_on_the_quadric_stays_exact_and_unchanged(p):
    q, correction = p.project_to_study_quadric()
    assert q.is_exact and q == p
    assert correction == (0.0, 0.0)


@PROPERTY
@given(exact_poses(), st.integers(1, 10 ** 6))
def test_exact_input_off_the_quadric_projects_exactly(p, denominator):
    a = p.primal
    pose = DualQuaternion(np.concatenate([a, p.dual + a * Fraction(1, denominator)]))
    assert pose.study_condition() != 0
    q, correction = pose.project_to_study_quadric(max_correction=None)
    assert q.is_exact and q.study_condition() == 0
    assert np.array_equal(q.dual, p.dual)  # exactly the component along a is removed
    assert correction.relative == pytest.approx(pose.study_residual(), rel=1e-12)


def test_float_input_on_the_quadric_is_returned_bit_for_bit():
    for p in EXACT_POSES:
        pose = DualQuaternion(np.asarray(p.array(), dtype=float))
        if pose.study_condition() != 0:
            continue
        q, correction = pose.project_to_study_quadric()
        assert np.array_equal(q.array(), pose.array()) and correction == (0.0, 0.0)
    identity, correction = DualQuaternion().project_to_study_quadric()
    assert identity == DualQuaternion() and correction == (0.0, 0.0)


def test_a_batch_is_projected_elementwise_and_a_refusal_names_the_element():
    typed = [DualQuaternion(rounded(p, 8)) for p in EXACT_POSES]
    batch = DualQuaternion(np.array([p.array() for p in typed]))
    q, correction = batch.project_to_study_quadric()
    assert correction.relative.shape == correction.absolute.shape == (4,)
    for k, pose in enumerate(typed):
        qk, ck = pose.project_to_study_quadric()
        np.testing.assert_allclose(q[k].array(), qk.array(), rtol=1e-15, atol=0)
        assert correction.relative[k] == ck.relative
    bad = DualQuaternion(np.array([typed[0].array(), off_quadric(typed[1], 1e-3).array()]))
    with pytest.raises(ValueError, match="batch element 1"):
        bad.project_to_study_quadric()


def test_a_zero_primal_part_is_refused():
    with pytest.raises(ValueError, match="zero primal part"):
        DualQuaternion([0, 0, 0, 0, 1, 2, 3, 4]).project_to_study_quadric()


# --- matrices from other programs ----------------------------------------------------------------

def frame_matrix(seed):
    rng = np.random.default_rng(seed)
    m = np.eye(4)
    m[:3, :3] = rodrigues(rng.normal(size=3), rng.uniform(0.1, 3.0))
    m[:3, 3] = rng.normal(size=3) * 50
    return m


@pytest.mark.parametrize("seed", range(8))
def test_frames_rounded_to_6_decimals(seed):
    """Refused as they are (the message names the residual and the option); with
    orthonormalize=True a proper rigid motion whose rotation is the nearest one, about 1e-6
    from the rounded matrix, and the translation kept."""
    exact = frame_matrix(seed)
    m = np.round(exact, 6)
    with pytest.raises(ValueError, match=r"orthonormalize=True") as refused:
        DualQuaternion.from_matrix(m)
    assert "R R^T - I" in str(refused.value)
    pose, correction = DualQuaternion.from_matrix(m, orthonormalize=True)
    assert 1e-8 < correction <= 1.5e-6     # rounding moves 9 entries by at most 5e-7 each
    assert pose.is_rigid_motion(rtol=1e-15)
    got = pose.matrix()
    r = got[:3, :3]
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)
    assert np.linalg.norm(r - m[:3, :3]) == pytest.approx(correction, rel=1e-6)
    np.testing.assert_allclose(r, exact[:3, :3], atol=2e-6)
    np.testing.assert_allclose(got[:3, 3], m[:3, 3], rtol=1e-13, atol=1e-12)
    # the nearest rotation: R^T M is symmetric and positive definite
    s = r.T @ m[:3, :3]
    np.testing.assert_allclose(s, s.T, atol=1e-14)
    assert np.all(np.linalg.eigvalsh((s + s.T) / 2) > 0)


def test_poses_given_as_matrices_with_6_decimals_interpolate_after_orthonormalizing():
    exact = MotionInterpolation.interpolate(EXACT_POSES)
    matrices = [np.round(p.matrix(), 6) for p in EXACT_POSES]
    with pytest.raises(InterpolationError, match="orthonormalize=True"):
        MotionInterpolation.interpolate(matrices)
    poses_ = [DualQuaternion.from_matrix(m, orthonormalize=True)[0] for m in matrices]
    curve = MotionInterpolation.interpolate(poses_)
    np.testing.assert_allclose(monic_coeffs(curve), monic_coeffs(exact), atol=1e-4)


@PROPERTY
@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3), st.floats(-math.pi, math.pi),
       st.integers(0, 2 ** 32 - 1))
def test_nearest_rotation_beats_nearby_rotations(axis, angle, seed):
    if np.linalg.norm(axis) < 1e-3:
        axis = [0, 0, 1]
    rng = np.random.default_rng(seed)
    m = rodrigues(axis, angle) + rng.normal(size=(3, 3)) * 1e-4
    r, correction = nearest_rotation(m)
    assert correction == pytest.approx(np.linalg.norm(r - m), rel=1e-12)
    for _ in range(20):
        other = r @ rodrigues(rng.normal(size=3), rng.uniform(1e-6, 1e-3))
        assert np.linalg.norm(other - m) > correction


def test_exactly_orthonormal_matrices_are_kept():
    m = np.array([[0.0, -1, 0, 1.5], [0, 0, -1, -2], [1, 0, 0, 0.25], [0, 0, 0, 1]])
    pose, correction = DualQuaternion.from_matrix(m, orthonormalize=True)
    assert correction == 0.0
    assert pose == DualQuaternion.from_matrix(m)
    assert np.array_equal(pose.matrix(), m)


def test_the_default_from_matrix_is_unchanged_for_rotations():
    """No orthonormalize: the rotation is used as given (the same pose as
    from_rotation_translation), and the return value is a DualQuaternion."""
    m = frame_matrix(3)
    pose = DualQuaternion.from_matrix(m)
    assert isinstance(pose, DualQuaternion)
    assert pose == DualQuaternion.from_rotation_translation(m[:3, :3], m[:3, 3])


@pytest.mark.parametrize("rotation, correction", [
    (np.diag([1.0, 1.0, -1.0]), 2.0),     # a reflection: the nearest rotation flips one axis
    (2 * np.eye(3), math.sqrt(3)),        # a scaling
])
def test_matrices_far_from_a_rotation_are_refused(rotation, correction):
    m = np.eye(4)
    m[:3, :3] = rotation
    with pytest.raises(ValueError, match=f"{correction:.3g}"):
        DualQuaternion.from_matrix(m, orthonormalize=True)
    pose, got = DualQuaternion.from_matrix(m, orthonormalize=True, max_correction=None)
    assert got == pytest.approx(correction, rel=1e-12)
    assert pose.is_rigid_motion()
