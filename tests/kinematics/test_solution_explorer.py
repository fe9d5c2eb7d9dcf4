# SPDX-License-Identifier: GPL-3.0-or-later
"""Solution explorer over the cubic families through four poses: the paper's Eq. 4 -> Eq. 5
member, every member through the poses, closed 6R loops, the criteria checked against
independent computations (DH design, finite differences, joint angles, sampled clearance),
the table's sequence and row interface, and bad input."""

import json
import math
from fractions import Fraction as F

import numpy as np
import pytest

import kinematics.solution_explorer as explorer
from kinematics import DualQuaternion, FactorizationProvider, RationalMechanism
from kinematics.bodies import PhysicalParameters, link_dimensions
from kinematics.clearance import body_model, clearance_by_angle
from kinematics.interpolation import CubicFamily, InterpolationError, MotionInterpolation
from kinematics.solution_explorer import MAX_SAMPLES, explore_solutions, fairness
from kin_support import (EQ4_POSES as EQ4, EQ5_COEFFS as EQ5, assert_projectively_equal,
                         product_at, product_curve, random_rotation_factor)

EQ4_SAMPLES = 12
SCALE = 2.0


def random_poses(seed):
    """Four seeded random float poses, the first not the identity."""
    rng = np.random.default_rng(seed)
    return [DualQuaternion.from_rotation_translation(rng.normal(size=4), 2 * rng.normal(size=3))
            for _ in range(4)]


@pytest.fixture(scope="module")
def eq4_table():
    return explore_solutions(EQ4, samples=EQ4_SAMPLES, scale=SCALE)


@pytest.fixture(scope="module")
def random_table():
    return explore_solutions(random_poses(1), samples=6)


@pytest.fixture(params=["eq4", "random"])
def table_and_poses(request, eq4_table, random_table):
    if request.param == "eq4":
        return eq4_table, EQ4
    return random_table, [p.array() for p in random_poses(1)]


def factorizable(table):
    members = [m for m in table if m.factorizable]
    assert members, "the test needs factorizable members"
    return members


def _unit(v):
    v = np.asarray([float(x) for x in v])
    return v / np.linalg.norm(v)


def projective_gap(u, v):
    """Distance of two 8-vectors as projective points (unit vectors, either sign)."""
    u, v = _unit(u), _unit(v)
    return min(np.abs(u - v).max(), np.abs(u + v).max())


# --- the default member ------------------------------------------------------------------

def test_lambda_zero_member_of_family_0_is_eq5_exactly(eq4_table):
    member = eq4_table.member(0, 0)
    assert member.lam == 0 and member.family == 0
    coeffs = member.curve.coeffs
    assert member.curve.is_exact
    factor = coeffs[0, 0] / EQ5[0][0]
    assert isinstance(factor, F) and factor != 0
    assert coeffs.tolist() == [[factor * x for x in row] for row in EQ5]


def test_every_family_has_its_exact_lambda_zero_member(eq4_table):
    for index, family in enumerate(eq4_table.families):
        zeros = [m for m in eq4_table if m.family == index and m.lam == 0]
        assert len(zeros) == 1
        assert zeros[0].curve.coeffs.tolist() == family.curve(F(0)).coeffs.tolist()


def test_float_input_gives_eq5_to_rounding():
    member = explore_solutions(np.array(EQ4, dtype=float), samples=3).member(0, 0)
    assert not member.curve.is_exact
    np.testing.assert_allclose(np.asarray(member.curve.coeffs, float),
                               np.array(EQ5, dtype=float), atol=1e-13)


# --- every member --------------------------------------------------------------------------

def test_every_member_passes_through_the_four_poses(table_and_poses):
    table, poses = table_and_poses
    assert len(table) > 0
    for member in table:
        curve = member.curve
        params = table.families[member.family].parameters
        assert projective_gap(curve.coeffs[:, 0], poses[0]) <= 1e-9    # pose 0 at t = inf
        for pose, t in zip(poses[1:], params):
            assert projective_gap(curve.evaluate(t).array(), pose) <= 1e-9


def test_lambda_values_fill_the_real_line_with_zero_among_them(eq4_table):
    for index, family in enumerate(eq4_table.families):
        lams = [m.lam for m in eq4_table if m.family == index]
        refused = [lam for f, lam, _ in eq4_table.skipped if f == index]
        assert len(lams) + len(refused) == EQ4_SAMPLES // 2   # shared by the two families
        assert lams == sorted(lams) and len(set(lams)) == len(lams)
        assert 0.0 in lams
        params = [float(t) for t in family.parameters]
        spread = max(params) - min(params)
        assert min(lams) < -3 * spread and max(lams) > 3 * spread


def test_families_are_computed_once(monkeypatch):
    calls = []
    original = MotionInterpolation.interpolate

    def counting(*args, **kwargs):
        calls.append(kwargs)
        return original(*args, **kwargs)

    monkeypatch.setattr(explorer.MotionInterpolation, "interpolate", staticmethod(counting))
    table = explore_solutions(EQ4, samples=4)
    assert len(table) == 4 and len(calls) == 1 and calls[0].get("all_solutions") is True


def test_every_factorizable_mechanism_closes_its_loop(table_and_poses):
    table, _ = table_and_poses
    for member in factorizable(table):
        m = member.mechanism
        f, g = (np.asarray(fac.factor_array(), float) for fac in m.factorizations)
        home = m.joint_axes()
        monic = member.curve.normalized()
        for t in (-2.3, 0.37, 1.9):
            poses = m.link_poses(t)
            assert_projectively_equal(product_at(f, t), product_at(g, t), rtol=1e-8)
            assert_projectively_equal(poses[2], monic.evaluate(t), rtol=1e-8)
            # the closing joint 3 is carried alike by link 2 (F side) and link 3 (G side)
            np.testing.assert_allclose(poses[2].act_on_line(home[3]),
                                       poses[3].act_on_line(home[3]), atol=1e-8)


def test_members_that_do_not_factorize_say_why_and_rank_out(monkeypatch):
    original = explorer.FactorizationProvider.factorize_motion_curve
    calls = []

    def every_other(curve):
        calls.append(curve)
        if len(calls) % 2:
            raise ValueError("no factorization (test)")
        return original(curve)

    monkeypatch.setattr(explorer.FactorizationProvider, "factorize_motion_curve",
                        staticmethod(every_other))
    table = explore_solutions(EQ4, samples=6)
    bad = [m for m in table if not m.factorizable]
    assert len(bad) == len(table) // 2
    for m in bad:
        assert m.mechanism is None and m.error == "no factorization (test)"
        assert m.size is m.total_rotation is m.fairness is None
    assert all(m.error is None and m.mechanism is not None for m in table if m.factorizable)
    for criterion in table.criteria:
        assert table.best_by(criterion).factorizable


def test_refused_lambda_values_are_skipped_and_listed(monkeypatch):
    original = CubicFamily.curve

    def refuse_negative(family, lam=0):
        if lam < 0:
            raise InterpolationError("refused (test)")
        return original(family, lam)

    monkeypatch.setattr(CubicFamily, "curve", refuse_negative)
    table = explore_solutions(EQ4, samples=13)     # 7 lambda values in each family
    assert all(m.lam >= 0 for m in table)
    assert table.skipped and all(lam < 0 and reason == "refused (test)"
                                 for _, lam, reason in table.skipped)
    for family in (0, 1):
        assert (sum(m.family == family for m in table)
                + sum(f == family for f, _, _ in table.skipped)) == 7


# --- criteria --------------------------------------------------------------------------------

def test_size_is_the_dh_lengths_of_the_design(eq4_table):
    for member in factorizable(eq4_table):
        dh = member.mechanism.get_design(SCALE).dh      # mm: already times the scale
        assert member.size == pytest.approx(float(np.abs(dh[:, :2]).sum()), rel=1e-12)


def test_best_by_size_is_the_smallest(eq4_table):
    best = eq4_table.best_by("size")
    assert best.factorizable
    assert best.size <= eq4_table.member(0, 0).size
    assert best.size == min(m.size for m in factorizable(eq4_table))


def test_best_by_each_criterion_is_extreme(eq4_table):
    for criterion in eq4_table.criteria:
        best = eq4_table.best_by(criterion)
        values = [getattr(m, criterion) for m in factorizable(eq4_table)
                  if getattr(m, criterion) is not None]
        assert getattr(best, criterion) == min(values)


def _finite_difference_fairness(member, scale, samples=20000):
    """Periodic central second differences of the tool origin's path, rectangle rule."""
    m = member.mechanism
    theta = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    p = member.curve.evaluate(m.t_from_angle(theta)).translation() * scale
    h = 2 * math.pi / samples
    second = (np.roll(p, -1, axis=0) - 2 * p + np.roll(p, 1, axis=0)) / h ** 2
    return float((second ** 2).sum()) * h


@pytest.mark.parametrize("which", ["eq4 lam 0", "eq4 smoothest", "random first pose"])
def test_fairness_agrees_with_finite_differences(which, eq4_table, random_table):
    if which == "eq4 lam 0":
        member, scale = eq4_table.member(0, 0), SCALE
    elif which == "eq4 smoothest":
        member, scale = eq4_table.best_by("fairness"), SCALE
    else:
        member, scale = random_table.best_by("fairness"), 1.0
    assert member.fairness > 0
    assert member.fairness == pytest.approx(_finite_difference_fairness(member, scale),
                                            rel=0.005)


def near_degenerate_drive(omega):
    """(curve, 6R) of (t - h1)(t - h2)(t - h3) with |vector part of h2| = omega: while the
    factor of h2 turns through most of a turn, the others barely turn."""
    rng = np.random.default_rng(11)
    hs = [random_rotation_factor(rng, exact=False) for _ in range(3)]
    hs[0][0], hs[1][0], hs[2][0] = -1.0, 0.5, 2.0
    shrink = omega / np.linalg.norm(hs[1][1:4])
    hs[1][1:4] *= shrink
    hs[1][5:8] *= shrink
    curve = product_curve(hs)
    return curve, RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))


def test_fairness_of_a_sharp_drive_is_resolved():
    curve, m = near_degenerate_drive(1e-3)
    value = fairness(curve, m)
    theta = np.linspace(0.0, 2 * math.pi, 400000, endpoint=False)
    p = curve.evaluate(m.t_from_angle(theta)).translation()
    h = theta[1]
    second = (np.roll(p, -1, axis=0) - 2 * p + np.roll(p, 1, axis=0)) / h ** 2
    assert value == pytest.approx(float((second ** 2).sum()) * h, rel=0.005)


def test_fairness_of_a_degenerate_drive_is_none():
    curve, m = near_degenerate_drive(1e-5)
    assert fairness(curve, m) is None


def test_fairness_scales_with_the_square_of_the_scale(eq4_table):
    member = eq4_table.member(1, 0)
    one = fairness(member.curve, member.mechanism, 1.0)
    assert member.fairness == pytest.approx(SCALE ** 2 * one, rel=1e-9)


def test_total_rotation_is_the_driving_angle_at_the_last_pose(table_and_poses):
    table, poses = table_and_poses
    for member in factorizable(table):
        m = member.mechanism
        t_last = float(table.families[member.family].parameters[-1])
        assert 0 <= member.total_rotation < 2 * math.pi
        assert member.total_rotation == pytest.approx(float(m.joint_angles(t_last)[0]),
                                                      abs=1e-12)
        # from the driving factor t - h directly: t - h0 = omega cot(theta / 2)
        h = np.asarray(m.factorizations[0].factor_array()[0], float)
        own = 2 * math.atan2(np.linalg.norm(h[1:4]), t_last - h[0]) % (2 * math.pi)
        assert member.total_rotation == pytest.approx(own, abs=1e-12)
        # turning joint 0 by that angle from home brings the tool to the last pose
        reached = member.curve.evaluate(m.t_from_angle(member.total_rotation)).array()
        assert projective_gap(reached, poses[-1]) <= 1e-8


# --- clearance ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def clearance_table():
    return explore_solutions(EQ4, samples=3, scale=25.0, clearance=True,
                             physical={"arm_radius": 4.0})


def test_clearance_is_a_certified_lower_bound(clearance_table):
    rated = [m for m in factorizable(clearance_table) if m.clearance is not None]
    assert rated
    for member in rated:
        assert math.isfinite(member.clearance)
        m = member.mechanism
        design = m.get_design(25.0)
        model = body_model(m, 25.0, link_dimensions(design.dh, design.connection_points,
                                                    PhysicalParameters()))
        sampled = clearance_by_angle(m, 25.0, model, np.linspace(0.0, 360.0, 120,
                                                                 endpoint=False))
        assert member.clearance <= float(sampled.min()) + 1e-9


def test_best_by_clearance_is_the_largest(clearance_table, eq4_table):
    assert "clearance" in clearance_table.criteria
    best = clearance_table.best_by("clearance")
    assert best.clearance == max(m.clearance for m in clearance_table
                                 if m.clearance is not None)
    assert "clearance" not in eq4_table.criteria
    assert all(m.clearance is None for m in eq4_table)
    with pytest.raises(ValueError, match="clearance=True"):
        eq4_table.best_by("clearance")


# --- the table ---------------------------------------------------------------------------------

def test_table_is_a_sequence_in_family_then_lambda_order(eq4_table):
    members = list(eq4_table)
    assert len(members) == len(eq4_table) == EQ4_SAMPLES - len(eq4_table.skipped)
    assert [eq4_table[i] for i in range(len(eq4_table))] == members
    assert eq4_table[-1] is members[-1]
    keys = [(m.family, m.lam) for m in members]
    assert keys == sorted(keys)


def test_member_is_the_nearest_lambda(eq4_table):
    rng = np.random.default_rng(5)
    for family in (0, 1):
        lams = np.array([m.lam for m in eq4_table if m.family == family])
        for query in rng.normal(scale=5, size=10):
            found = eq4_table.member(family, query)
            assert found.family == family
            assert abs(found.lam - query) == np.abs(lams - query).min()
    for bad in (2, -1, True, "0", 0.5):
        with pytest.raises(ValueError):
            eq4_table.member(bad, 0.0)
    with pytest.raises(ValueError):
        eq4_table.member(0, math.nan)


def test_rows_are_json_safe_and_match_the_members(clearance_table, eq4_table):
    for table in (clearance_table, eq4_table):
        rows = table.rows()
        assert len(rows) == len(table)
        text = json.dumps(rows, allow_nan=False)
        assert json.loads(text) == rows
        for row, member in zip(rows, table):
            assert set(row) == {"family", "lam", "factorizable", "error", "size",
                                "total_rotation", "fairness", "clearance", "notes"}
            for key, value in row.items():
                assert value == getattr(member, key)
                assert value is None or type(value) in (int, float, bool, str)


def test_best_by_rejects_unknown_criteria(eq4_table):
    for bad in ("speed", "", None, 3):
        with pytest.raises(ValueError, match="criteri"):
            eq4_table.best_by(bad)


# --- bad input -----------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    ({"poses": EQ4[:3]}, "unique Bennett"),
    ({"poses": EQ4 + [[1, 1, 0, 0, 0, 0, 0, 0]]}, "4 poses, got 5"),
    ({"poses": EQ4[:2]}, "4 poses, got 2"),
    ({"poses": "abcd"}, "sequence"),
    ({"poses": None}, "sequence"),
    ({"poses": 42}, "sequence"),
    ({"poses": [[1, 2], "x", None, {}]}, "pose"),
    ({"poses": [[1, 0, 0, 0, 0, 0, 0, 0]] * 4}, "same pose"),
    ({"samples": 0}, "samples"),
    ({"samples": -3}, "samples"),
    ({"samples": 10 ** 7}, str(MAX_SAMPLES)),
    ({"samples": True}, "samples"),
    ({"samples": 2.5}, "samples"),
    ({"samples": "10"}, "samples"),
    ({"scale": 0}, "scale"),
    ({"scale": -1.0}, "scale"),
    ({"scale": math.nan}, "scale"),
    ({"scale": "big"}, "scale"),
    ({"clearance": "yes"}, "clearance"),
    ({"clearance": True, "physical": "garbage"}, "physical"),
    ({"physical": {"no_such_cell": 1.0}}, "unknown"),
    ({"physical": {1: 2.0}}, "physical"),
])
def test_bad_input_raises_value_error(kwargs, match):
    args = {"poses": EQ4, "samples": 2}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        explore_solutions(**args)
