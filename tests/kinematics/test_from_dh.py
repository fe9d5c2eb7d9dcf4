# SPDX-License-Identifier: GPL-3.0-or-later
"""Mechanisms from DH tables (kinematics.dh_table): the paper's Table 1 gives the Bennett of
Eq. 2 up to a rigid motion and a reparametrisation, get_design(1).dh round-trips for Bennett
and 6R linkages, each violated Bennett condition is named, generic 6R tables have no closing
motion, and malformed input is refused.

"Same mechanism" is checked intrinsically: the pose of every link's DH frame relative to
link 0's, over the whole motion, configurations matched by the DH angle theta_0 of joint 0.
"""

import itertools
import json
import math
import os

import numpy as np
import pytest

from kinematics import FactorizationProvider, RationalMechanism, physical
from kinematics.dh_table import (DH_RTOL, HOME_DRIVING_ANGLE, check_bennett,
                                 closure_residual, dh_angles, mechanism_from_dh)
from kin_support import generic_product

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "paper_examples.json")


def _examples():
    with open(EXAMPLES, encoding="utf-8") as fh:
        return json.load(fh)


def _eq4_mechanism():
    from kinematics import MotionInterpolation
    poses = _examples()["poses_eq4"]["poses"]
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(
        MotionInterpolation.interpolate(poses)))


def _table1():
    """The paper's Table 1 as printed (mm, 6 decimals): d_i = 0, a_i, alpha_i."""
    data = _examples()["bennett_eq2"]
    return np.array([[0.0, a, math.radians(alpha)]
                     for a, alpha in zip(data["table1_a_mm"], data["table1_alpha_deg"])])


def _frames(mechanism, t):
    """(N, 4, 4) DH frames of the links at configuration t (origin on axis i at the foot of
    normal i, x along it, z along axis i)."""
    axes = mechanism.joint_axes(t)
    origins, xs = physical.dh_frames(axes)
    z = axes[:, :3]
    out = np.zeros((len(axes), 4, 4))
    out[:, :3, 0], out[:, :3, 1], out[:, :3, 2] = xs, np.cross(z, xs), z
    out[:, :3, 3], out[:, 3, 3] = origins, 1.0
    return out


def _relative_frames(mechanism, t, length_scale=1.0):
    """Every link's DH frame in link 0's, translations times length_scale: intrinsic to the
    configuration (no base frame, no parametrisation)."""
    frames = _frames(mechanism, t)
    relative = np.linalg.inv(frames[0]) @ frames
    relative[:, :3, 3] *= length_scale
    return relative


def _assert_same_motion(reference, built, length_scale=1.0, samples=25, atol=1e-7):
    """`built` moves as `reference` does (its lengths times length_scale): at every sampled
    configuration of `built`, the configuration of `reference` with the same theta_0 has
    the same relative link frames."""
    home_theta0 = dh_angles(reference)[0]
    for s in np.concatenate([[np.inf], np.linspace(-7.0, 7.0, samples)]):
        theta0 = dh_angles(built, s)[0]
        t = reference.t_from_angle(theta0 - home_theta0)
        np.testing.assert_allclose(_relative_frames(built, s),
                                   _relative_frames(reference, t, length_scale),
                                   atol=atol * max(1.0, length_scale))


def _closed_angles(table, start, free):
    """DH angles near `start` that close the loop of `table`, by the module's own solver
    (on the table with unit largest length, as mechanism_from_dh uses it)."""
    from kinematics import dh_table
    unit = np.array(table, dtype=float)
    unit[:, :2] /= np.abs(unit[:, :2]).max()
    return dh_table._close_loop(unit, start, free)


def _assert_same_table(built, dh, atol=1e-9, scale=1.0):
    got = built.get_design(scale).dh
    size = float(np.abs(dh[:, :2]).max())
    np.testing.assert_allclose(got[:, :2], dh[:, :2], atol=atol * size)
    np.testing.assert_allclose(np.angle(np.exp(1j * (got[:, 2] - dh[:, 2]))), 0, atol=atol)


@pytest.fixture(scope="module")
def eq4_6r():
    return _eq4_mechanism()


# --- the paper's Table 1 -----------------------------------------------------------------

def test_table1_gives_the_bennett_of_eq2(bennett):
    scale = _examples()["bennett_eq2"]["table1_scale"]
    table = _table1()
    built = mechanism_from_dh(table, scale=scale)
    assert built.num_joints == 4
    # its design is Table 1 and our own design of Eq. 2 (to the table's 6 decimals)
    _assert_same_table(built, table, atol=1e-7, scale=scale)
    _assert_same_table(built, bennett.get_design(scale).dh, atol=1e-7, scale=scale)
    # and it moves as Eq. 2 does, up to a rigid motion and a reparametrisation
    _assert_same_motion(bennett, built, atol=1e-6)


def test_table1_in_mm_without_scale_is_the_bennett_in_mm(bennett):
    scale = _examples()["bennett_eq2"]["table1_scale"]
    built = mechanism_from_dh(_table1())
    _assert_same_motion(bennett, built, length_scale=scale, atol=1e-6)


def test_home_of_a_table_without_angles_has_the_documented_driving_angle(bennett):
    built = mechanism_from_dh(bennett.get_design(1).dh)
    assert dh_angles(built)[0] == pytest.approx(HOME_DRIVING_ANGLE, abs=1e-12)
    theta = 1.1
    assert dh_angles(built, built.t_from_angle(theta))[0] == pytest.approx(
        HOME_DRIVING_ANGLE + theta, abs=1e-9)


# --- round trips -------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["bennett", "eq4_6r", "exact_6r", "float_6r"])
def test_design_round_trip(name, request):
    mechanism = request.getfixturevalue(name)
    dh = mechanism.get_design(1).dh
    built = mechanism_from_dh(dh)
    _assert_same_table(built, dh)
    _assert_same_motion(mechanism, built)


@pytest.mark.parametrize("name", ["bennett", "eq4_6r"])
def test_round_trip_with_home_angles_keeps_home_and_driving_angle(name, request):
    mechanism = request.getfixturevalue(name)
    built = mechanism_from_dh(mechanism.get_design(1).dh, dh_angles(mechanism))
    np.testing.assert_allclose(dh_angles(built), dh_angles(mechanism), atol=1e-9)
    angles = np.linspace(0, 2 * math.pi, 37)[1:-1]
    np.testing.assert_allclose(built.joint_angles(built.t_from_angle(angles)),
                               mechanism.joint_angles(mechanism.t_from_angle(angles)),
                               atol=1e-8)


def test_design_sheet_in_mm_with_its_scale_round_trips(eq4_6r):
    scale = 25.0
    dh_mm = eq4_6r.get_design(scale).dh
    built = mechanism_from_dh(dh_mm, dh_angles(eq4_6r), scale=scale)
    _assert_same_table(built, dh_mm, scale=scale)
    _assert_same_motion(eq4_6r, built)


def test_home_angles_as_a_fourth_column(bennett):
    dh = bennett.get_design(1).dh
    angles = dh_angles(bennett)
    by_column = mechanism_from_dh(np.column_stack([dh, angles]))
    by_argument = mechanism_from_dh(dh, angles)
    np.testing.assert_allclose(by_column.joint_axes(), by_argument.joint_axes(), atol=1e-12)


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_random_bennett_round_trip(seed):
    _, curve = generic_product(np.random.default_rng(seed), 2, exact=False)
    mechanism = RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))
    dh = mechanism.get_design(1).dh
    built = mechanism_from_dh(dh)
    _assert_same_table(built, dh)
    _assert_same_motion(mechanism, built)


def _proper_pairs(mechanism):
    """6R linkages of one cubic from the factor order 123 with each other order that gives a
    proper loop (first and last factors differ)."""
    factorizations = FactorizationProvider.factorize_motion_curve(mechanism.curve(),
                                                                  all_factorizations=True)
    orders = list(itertools.permutations(range(3)))  # the order of all_factorizations
    first = factorizations[orders.index((0, 1, 2))]
    return [RationalMechanism([first, factorizations[k]])
            for k, order in enumerate(orders) if order[0] != 0 and order[-1] != 2]


def test_every_proper_pairing_of_a_6r_round_trips(eq4_6r):
    pairs = _proper_pairs(eq4_6r)
    assert len(pairs) == 3
    for mechanism in pairs:
        dh = mechanism.get_design(1).dh
        built = mechanism_from_dh(dh)
        _assert_same_table(built, dh, atol=1e-8)
        _assert_same_motion(mechanism, built)


def test_dh_angles_close_the_loop_over_the_motion(eq4_6r, bennett):
    for mechanism in (eq4_6r, bennett):
        dh = mechanism.get_design(1).dh
        for t in (np.inf, -3.0, 0.25, 11.0):
            assert closure_residual(dh, dh_angles(mechanism, t)) < 1e-12


def test_rounded_6r_table_is_projected_onto_a_closing_loop(eq4_6r):
    dh = eq4_6r.get_design(1).dh
    rounded = np.column_stack([np.round(dh[:, :2], 6),
                               np.radians(np.round(np.degrees(dh[:, 2]), 6))])
    built = mechanism_from_dh(rounded)
    # the exact closure is RationalMechanism's own check; the table stays near the input
    _assert_same_table(built, rounded, atol=1e-4)
    _assert_same_motion(eq4_6r, built, atol=1e-4)


# --- orientation -------------------------------------------------------------------------

@pytest.mark.parametrize("shifts", [(0, 1, 0, 1), (1, 1, 0, 0), (0, 0, 1, 1)])
def test_bennett_with_axes_oriented_otherwise_is_the_same_linkage(bennett, shifts):
    """Reversing axes 0 and 1 (or 3 and 0, or 1 and 2) shifts two twists by 180 deg: the
    same lines, so the same motion; the result's axes follow its own orientation."""
    dh = bennett.get_design(1).dh
    reoriented = dh.copy()
    reoriented[:, 2] += math.pi * np.array(shifts)
    built = mechanism_from_dh(reoriented)
    got = built.get_design(1).dh
    np.testing.assert_allclose(got[:, 1], dh[:, 1], atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sin(got[:, 2])), np.abs(np.sin(dh[:, 2])), atol=1e-12)
    _assert_same_motion(bennett, built)


# --- Bennett conditions ------------------------------------------------------------------

def _violations(dh):
    """(table, the words the message must contain) for every Bennett condition."""
    def changed(i, k, delta):
        out = dh.copy()
        out[i, k] += delta
        return out

    ratio = dh.copy()
    ratio[[1, 3], 1] *= 1.1
    half_turn = dh.copy()
    half_turn[0, 2] += math.pi
    return [
        (changed(2, 1, 0.05), ["a_0 =", "a_2 =", "equal opposite normals"]),
        (changed(1, 1, 0.05), ["a_1 =", "a_3 =", "equal opposite normals"]),
        (changed(0, 2, 0.1), ["alpha_0 =", "alpha_2 =", "equal opposite twists"]),
        (changed(3, 2, 0.1), ["alpha_1 =", "alpha_3 =", "equal opposite twists"]),
        (half_turn, ["alpha_0 and alpha_2 are 180 deg apart", "alpha_1 and alpha_3"]),
        (ratio, ["|a_0 / sin(alpha_0)| = |a_1 / sin(alpha_1)|"]),
        (changed(0, 0, 0.01), ["d_0 = 0.01", "every offset d_i = 0"]),
        (changed(3, 0, -0.02), ["d_3 = -0.02", "every offset d_i = 0"]),
    ]


def test_each_violated_bennett_condition_is_named(bennett):
    for table, words in _violations(bennett.get_design(1).dh):
        for build in (check_bennett, mechanism_from_dh):
            with pytest.raises(ValueError) as info:
                build(table)
            for word in words:
                assert word in str(info.value), (word, str(info.value))


def test_the_violating_tables_really_do_not_move(bennett):
    """Independent of the conditions: none of those tables closes with joint 0 turned to
    two different angles (a mobile Bennett closes at every angle)."""
    for table, _ in _violations(bennett.get_design(1).dh):
        closes = []
        for theta0 in (0.4, 2.0):
            gaps = [_closed_angles(table, np.concatenate([[theta0], start]), range(1, 4))[1]
                    for start in np.random.default_rng(5).uniform(-3, 3, (12, 3))]
            closes.append(min(gaps) < 1e-9)
        assert not all(closes)


def test_bennett_tolerance_is_relative(bennett):
    dh = bennett.get_design(1).dh
    big = dh.copy()
    big[:, :2] *= 1e4
    big[2, 1] *= 1 + 0.1 * DH_RTOL  # within the tolerance at any size
    mechanism_from_dh(big)
    big[2, 1] *= 1 + 10 * DH_RTOL
    with pytest.raises(ValueError, match="equal opposite normals"):
        mechanism_from_dh(big)
    mechanism_from_dh(big, rtol=1e-4)


PLANAR = np.array([[0, 1.0, 0], [0, 2.0, 0], [0, 1.0, 0], [0, 2.0, 0]])


def test_planar_4r_needs_home_angles():
    with pytest.raises(ValueError, match="planar 4R"):
        mechanism_from_dh(PLANAR)


def test_planar_4r_home_angles_choose_the_assembly():
    """Parallelogram (interior angles supplementary): link 2 keeps link 0's orientation;
    the anti-parallelogram of the same table does not."""
    parallelogram = np.array([1.0, math.pi - 1.0, 1.0, math.pi - 1.0])
    crossed, _ = _closed_angles(PLANAR, [1.0, 2.8, -1.0, -2.8], range(1, 4))
    for angles, translating in ((parallelogram, True), (crossed, False)):
        assert closure_residual(PLANAR, angles) < 1e-12
        mechanism = mechanism_from_dh(PLANAR, angles)
        turns = []
        for t in (0.3, -2.0, 5.0):
            poses = mechanism.link_poses(t)
            relative = (poses[0].conjugate() * poses[2]).array()[:4]
            turns.append(abs(relative[3] / np.linalg.norm(relative)))
        assert (max(turns) < 1e-9) == translating


# --- no closing motion -------------------------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2])
def test_generic_6r_table_has_no_closing_motion(seed):
    rng = np.random.default_rng(seed)
    table = np.column_stack([rng.normal(size=6), rng.uniform(0.5, 2.0, 6),
                             rng.uniform(-3.0, 3.0, 6)])
    with pytest.raises(ValueError, match="no closing motion"):
        mechanism_from_dh(table)


@pytest.mark.parametrize("row, column", [(2, 1), (4, 0), (5, 2)])
def test_perturbed_6r_table_has_no_closing_motion(eq4_6r, row, column):
    table = eq4_6r.get_design(1).dh
    table[row, column] += 1e-3
    with pytest.raises(ValueError, match="no closing motion.*t\\^2 coefficients"):
        mechanism_from_dh(table)


def test_6r_with_angles_at_an_isolated_closure_has_no_closing_motion():
    """A generic 6R closes at isolated configurations: giving one as home still has no
    closing motion (found through the module's own closure solver)."""
    rng = np.random.default_rng(0)
    table = np.column_stack([rng.normal(size=6), rng.uniform(0.5, 2.0, 6),
                             rng.uniform(-3.0, 3.0, 6)])
    for start in np.random.default_rng(1).uniform(-3, 3, (40, 6)):
        theta, gap = _closed_angles(table, start, range(6))
        if gap < 1e-12:
            break
    assert gap < 1e-12, "the solver found no closed configuration of this table"
    assert closure_residual(table, theta) < 1e-10
    with pytest.raises(ValueError, match="no closing motion.*given home angles"):
        mechanism_from_dh(table, theta)


# --- malformed input ---------------------------------------------------------------------

@pytest.mark.parametrize("table, words", [
    ("bennett", "real numbers"),
    (None, "N x 3"),
    ([1.0, 2.0, 3.0], "N x 3"),
    ([[0, 1, 1]] * 5, "4 or 6 rows"),
    ([[0, 1, 1]] * 8, "4 or 6 rows"),
    ([[0, 1, 1, 0, 0]] * 4, "N x 3"),
    ([[0, 1, 1], [0, 1, 1], [0, float("nan"), 1], [0, 1, 1]], "a_2 is not a finite"),
    ([[0, 1, 1], [0, 1, 1], [0, 1, float("inf")], [0, 1, 1]], "alpha_2 is not a finite"),
    ([[0, -1, 1], [0, 1, 1], [0, 1, 1], [0, 1, 1]], "a_0 = -1 is negative"),
    ([[0, 1, 144.7], [0, 2, 94], [0, 1, 144.7], [0, 2, 94]], "degrees?"),
    ([[0, 0, 0], [0, 1, 1], [0, 1, 1], [0, 1, 1]], "axes 0 and 1 coincide"),
    ([[0, 1e70, 1]] * 4, "largest length"),
    ([[0, "x", 1]] * 4, "real numbers"),
])
def test_malformed_tables_are_refused(table, words):
    with pytest.raises(ValueError) as info:
        mechanism_from_dh(table)
    assert words in str(info.value)


def test_malformed_angles_scale_and_tolerance_are_refused(bennett):
    dh = bennett.get_design(1).dh
    angles = dh_angles(bennett)
    for kwargs, words in [
        ({"angles": angles[:3]}, "need 4 numbers"),
        ({"angles": [0, 0, 0, float("nan")]}, "finite"),
        ({"angles": angles + 0.1}, "do not close the loop"),
        ({"scale": 0}, "scale"),
        ({"scale": "200"}, "scale"),
        ({"rtol": -1}, "rtol"),
    ]:
        with pytest.raises(ValueError) as info:
            mechanism_from_dh(dh, **kwargs)
        assert words in str(info.value), (kwargs, str(info.value))
    with pytest.raises(ValueError, match="given twice"):
        mechanism_from_dh(np.column_stack([dh, angles]), angles)
    with pytest.raises(ValueError, match="RationalMechanism"):
        dh_angles(dh)



def test_rational_mechanism_from_dh_is_this_entry_point(bennett):
    dh = bennett.get_design(1).dh
    np.testing.assert_allclose(RationalMechanism.from_dh(dh).joint_axes(),
                               mechanism_from_dh(dh).joint_axes(), atol=1e-12)
