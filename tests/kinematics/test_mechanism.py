# SPDX-License-Identifier: GPL-3.0-or-later
"""RationalMechanism: the paper's Algorithm 1 and Table 1, rigidity, closure, loop order,
joint angles, vectorisation, and the versioned JSON file format."""

import json
import math
import pickle
import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kinematics import (DualQuaternion, FactorizationProvider, MotionFactorization,
                        RationalCurve, RationalMechanism, lines)
from kinematics.mechanism import FILE_FORMAT, FILE_VERSION
from kin_support import (PROPERTY, assert_projectively_equal, eq2_expressions, product_at,
                         rodrigues, unit)

TABLE1_A = [48.517961, 83.708761, 48.517961, 83.708761]     # mm at scale 200
TABLE1_ALPHA = [144.679172, 94.053746, 144.679172, 94.053746]  # degrees, up to sign/supplement

SAMPLE_T = [-50.0, -3.2, -1.0, -0.4, 0.0, 0.3, 1.7, 4.0, 123.0]


def consecutive_geometry(axes):
    """Distances and angles between consecutive axes (loop order, wrapping around)."""
    n = axes.shape[-2]
    nxt = np.roll(axes, -1, axis=-2)
    return lines.line_distance(axes, nxt), lines.line_angle(axes, nxt), n


def factor_arrays(m):
    f, g = m.factorizations
    return (np.asarray(f.factor_array(), float), np.asarray(g.factor_array(), float))


# --- Algorithm 1 of the paper -----------------------------------------------------------

def test_algorithm_1_runs_as_written():
    C = eq2_expressions()
    c = RationalCurve(C)
    factors = FactorizationProvider.factorize_motion_curve(c)
    m = RationalMechanism(factors)
    assert m.num_joints == 4
    assert m.joint_axes().shape == (4, 6)
    assert len(m.link_poses(0.5)) == 4


# --- the Bennett of Eq. 2 ----------------------------------------------------------------

def test_table1_distances_and_twists_at_scale_200(bennett):
    d, a, n = consecutive_geometry(bennett.joint_axes())
    assert n == 4
    np.testing.assert_allclose(200 * d, TABLE1_A, atol=2e-6)
    deg = np.degrees(a)
    for got, want in zip(deg, TABLE1_ALPHA):
        assert min(abs(got - want), abs(got - (180 - want))) < 2e-6, (got, want)
    # a Bennett linkage: opposite links equal
    assert d[0] == pytest.approx(d[2], rel=1e-10) and d[1] == pytest.approx(d[3], rel=1e-10)


@pytest.mark.parametrize("mech", ["bennett", "exact_6r", "float_6r"])
def test_links_are_rigid(mech, request):
    m = request.getfixturevalue(mech)
    home_d, home_a, _ = consecutive_geometry(m.joint_axes())
    assert np.all(home_d > 1e-3)
    axes = m.joint_axes(np.array(SAMPLE_T))
    assert axes.shape == (len(SAMPLE_T), m.num_joints, 6)
    d, a, _ = consecutive_geometry(axes)
    np.testing.assert_allclose(d, np.broadcast_to(home_d, d.shape), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a, np.broadcast_to(home_a, a.shape), atol=1e-9)
    # Pluecker coordinates stay normalised lines
    np.testing.assert_allclose(np.linalg.norm(axes[..., :3], axis=-1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.sum(axes[..., :3] * axes[..., 3:], axis=-1), 0.0, atol=1e-9)


@pytest.mark.parametrize("mech", ["bennett", "exact_6r", "float_6r"])
def test_the_mechanism_moves(mech, request):
    m = request.getfixturevalue(mech)
    N = m.num_joints
    home = m.joint_axes()
    np.testing.assert_allclose(m.joint_axes(np.inf), home, atol=1e-12)
    for t in (-1.0, 0.3, 2.0):
        axes = m.joint_axes(t)
        # joints 0 and N-1 sit on the base link: fixed
        np.testing.assert_allclose(axes[0], home[0], atol=1e-12)
        np.testing.assert_allclose(axes[N - 1], home[N - 1], atol=1e-12)
        for j in range(1, N - 1):
            assert np.linalg.norm(axes[j] - home[j]) > 1e-3, (t, j)
    assert np.linalg.norm(m.joint_axes(0.3)[1] - m.joint_axes(0.4)[1]) > 1e-4


@pytest.mark.parametrize("mech", ["bennett", "exact_6r", "float_6r"])
def test_each_joint_is_fixed_by_the_motion_of_its_two_links(mech, request):
    """Joint j joins links j-1 and j: both carry the home axis j to the same current axis, and
    every point of it to the same point, i.e. their relative motion is a rotation about it."""
    m = request.getfixturevalue(mech)
    N = m.num_joints
    home = m.joint_axes()
    for t in (-2.5, -0.1, 0.0, 0.8, 6.0):
        poses = m.link_poses(t)
        axes = m.joint_axes(t)
        for j in range(N):
            before, after = poses[(j - 1) % N], poses[j]
            np.testing.assert_allclose(before.act_on_line(home[j]), axes[j], atol=1e-9)
            np.testing.assert_allclose(after.act_on_line(home[j]), axes[j], atol=1e-9)
            for s in (-1.0, 0.0, 2.0):
                x = lines.point_on_line(home[j]) + s * home[j][:3]
                np.testing.assert_allclose(before.act_on_point(x), after.act_on_point(x),
                                           atol=1e-9)
            # and the relative motion is not the identity: the joint really turns
            rel = before.inverse() * after
            assert np.linalg.norm(unit(rel) - unit(DualQuaternion())) > 1e-6


@pytest.mark.parametrize("mech", ["bennett", "exact_6r", "float_6r"])
def test_closure_both_branches_reach_the_tool_pose(mech, request):
    m = request.getfixturevalue(mech)
    n = m.num_joints // 2
    f, g = factor_arrays(m)
    curve = m.curve()
    assert curve.is_monic()
    for t in (-4.0, -0.7, 0.0, 0.45, 3.0, 1e3):
        poses = m.link_poses(t)
        tool = poses[n - 1]
        # computed here from F and from G, independently of link_poses
        assert_projectively_equal(tool, product_at(f, t), rtol=1e-9)
        assert_projectively_equal(tool, product_at(g, t), rtol=1e-9)
        assert_projectively_equal(tool, curve.evaluate(t), rtol=1e-9)
        assert_projectively_equal(poses[n] * DualQuaternion(-g[n - 1] + [t, 0, 0, 0, 0, 0, 0, 0]),
                                  tool, rtol=1e-9)
        # the loop order: link i < n-1 moves with F1..F(i+1), link i > n-1 with G1..G(N-1-i)
        for i in range(m.num_joints):
            want = product_at(f[:i + 1], t) if i < n else product_at(g[:m.num_joints - 1 - i], t)
            assert_projectively_equal(poses[i], want, rtol=1e-9)
        np.testing.assert_allclose(poses[-1].array(), DualQuaternion().array())
        for p in poses:
            assert p.is_rigid_motion()
            assert np.linalg.norm(p.primal) == pytest.approx(1.0)
        np.testing.assert_allclose(m.tool_pose(t).array(), tool.array())


def test_bennett_tool_pose_is_the_eq2_curve(bennett, eq2_curve):
    """C(t) of Eq. 2 = C_monic(t) L: the tool link moves along the given curve, up to the
    constant tool-frame change L."""
    lead = eq2_curve.leading_coefficient()
    for t in (-2.0, 0.0, 0.5, 5.0):
        assert_projectively_equal(bennett.tool_pose(t) * lead, eq2_curve.evaluate(t), rtol=1e-9)
        assert_projectively_equal(bennett.tool_pose(t), eq2_curve.normalized().evaluate(t),
                                  rtol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_random_6r_closes_at_random_t(seed):
    from kin_support import generic_product
    rng = np.random.default_rng(500 + seed)
    hs, c = generic_product(rng, 3, exact=bool(seed % 2))
    m = RationalMechanism(FactorizationProvider.factorize_motion_curve(c))
    assert m.num_joints == 6
    f, g = factor_arrays(m)
    home = m.joint_axes()
    for t in rng.normal(scale=3, size=6):
        poses = m.link_poses(t)
        assert_projectively_equal(product_at(f, t), product_at(g, t), rtol=1e-9)
        assert_projectively_equal(poses[2], c.evaluate(t), rtol=1e-9)
        # the closing joint 3 (G3) is carried alike by the F-side link 2 and the G-side link 3
        np.testing.assert_allclose(poses[2].act_on_line(home[3]), poses[3].act_on_line(home[3]),
                                   atol=1e-9)


# --- joint angle -------------------------------------------------------------------------

def test_angle_zero_is_t_infinity(bennett, float_6r):
    for m in (bennett, float_6r):
        assert m.t_from_angle(0.0) == math.inf
        assert m.t_from_angle(2 * math.pi) == math.inf
        assert m.angle_from_t(math.inf) == 0.0
        assert m.angle_from_t(-math.inf) == 0.0
        np.testing.assert_allclose(m.link_poses(m.t_from_angle(0.0))[0].array(),
                                   DualQuaternion().array())


@PROPERTY
@given(st.floats(min_value=1e-3, max_value=2 * math.pi - 1e-3))
def test_t_from_angle_and_angle_from_t_are_inverse(bennett, theta):
    t = bennett.t_from_angle(theta)
    assert math.isfinite(t)
    assert bennett.angle_from_t(t) == pytest.approx(theta, abs=1e-9)
    assert bennett.t_from_angle(theta + 2 * math.pi) == pytest.approx(t, rel=1e-9, abs=1e-9)


@PROPERTY
@given(st.floats(min_value=-1e4, max_value=1e4))
def test_angle_from_t_then_back(bennett, t):
    theta = bennett.angle_from_t(t)
    assert 0 <= theta < 2 * math.pi
    assert bennett.t_from_angle(theta) == pytest.approx(t, rel=1e-8, abs=1e-8)


def test_angles_vectorised(float_6r):
    thetas = np.linspace(0.1, 6.0, 50)
    ts = float_6r.t_from_angle(thetas)
    assert ts.shape == (50,)
    np.testing.assert_allclose(float_6r.angle_from_t(ts), thetas, atol=1e-10)
    assert np.all(np.diff(ts) < 0)       # t decreases monotonically as theta grows


@pytest.mark.parametrize("mech", ["bennett", "exact_6r"])
def test_driving_joint_turns_right_handed_by_theta(mech, request):
    """At t_from_angle(theta), link 0 is rotated by theta about joint axis 0 (right-handed
    about the axis' direction), as t - h0 = omega cot(theta/2) says."""
    m = request.getfixturevalue(mech)
    axis = m.joint_axes()[0]
    point = lines.point_on_line(axis)
    for theta in (0.2, 1.0, math.pi / 2, 3.0, 4.5):
        pose = m.link_poses(m.t_from_angle(theta))[0]
        mat = pose.matrix()
        np.testing.assert_allclose(mat[:3, :3], rodrigues(axis[:3], theta), atol=1e-9)
        np.testing.assert_allclose(pose.act_on_point(point), point, atol=1e-9)


# --- vectorisation ------------------------------------------------------------------------

def test_link_poses_for_1000_configurations(float_6r):
    ts = np.linspace(-20, 20, 1000)
    poses = float_6r.link_poses(ts)
    assert len(poses) == 6
    for p in poses:
        assert isinstance(p, DualQuaternion)
        assert p.shape == (1000,) and p.array().shape == (1000, 8)
    for k in (0, 1, 499, 998, 999):
        single = float_6r.link_poses(float(ts[k]))
        for i in range(6):
            np.testing.assert_allclose(poses[i].array()[k], single[i].array(), rtol=1e-12,
                                       atol=1e-14)
    axes = float_6r.joint_axes(ts)
    assert axes.shape == (1000, 6, 6)
    np.testing.assert_allclose(axes[321], float_6r.joint_axes(float(ts[321])), atol=1e-12)
    grid = float_6r.link_poses(ts.reshape(10, 100))
    assert grid[3].shape == (10, 100)
    np.testing.assert_allclose(grid[3].array().reshape(1000, 8), poses[3].array())


def test_link_poses_with_infinity_in_a_batch(bennett):
    ts = np.array([np.inf, 0.5, -np.inf])
    poses = bennett.link_poses(ts)
    for p in poses:
        np.testing.assert_allclose(p.array()[0], DualQuaternion().array())
        np.testing.assert_allclose(p.array()[2], DualQuaternion().array())
    np.testing.assert_allclose(poses[1].array()[1], bennett.link_poses(0.5)[1].array())


# --- constructor errors ----------------------------------------------------------------------

def test_constructor_rejects_bad_factorizations(bennett_factorizations, exact_6r):
    f, g = bennett_factorizations
    with pytest.raises(ValueError, match="two"):
        RationalMechanism([f])
    with pytest.raises(ValueError, match="two"):
        RationalMechanism([f, g, f])
    with pytest.raises(ValueError, match="degree"):
        RationalMechanism([f, exact_6r.factorizations[0]])
    with pytest.raises(ValueError, match="close"):
        RationalMechanism([f, exact_6r.factorizations[0].factor_array()[:2]])
    with pytest.raises(ValueError, match="share"):
        RationalMechanism([f, f])


# --- persistence ----------------------------------------------------------------------

@pytest.mark.parametrize("mech", ["bennett", "exact_6r", "float_6r"])
def test_save_and_load_round_trip_exactly(mech, request, tmp_path):
    m = request.getfixturevalue(mech)
    path = tmp_path / "mechanism.json"
    m.save(path)
    back = RationalMechanism.from_saved_file(path)
    assert back.to_dict() == m.to_dict()
    for a, b in zip(m.factorizations, back.factorizations):
        assert a == b
        fa, fb = a.factor_array(), b.factor_array()
        assert fa.dtype == fb.dtype
        assert [type(x) for x in fa.ravel()] == [type(x) for x in fb.ravel()]
        assert np.all(fa == fb)
    if mech == "exact_6r":
        assert all(isinstance(x, Fraction) for f in back.factorizations
                   for x in f.factor_array().ravel())
        assert any(x.denominator != 1 for f in back.factorizations
                   for x in f.factor_array().ravel())
    np.testing.assert_array_equal(back.joint_axes(), m.joint_axes())
    np.testing.assert_array_equal(back.joint_axes(0.7), m.joint_axes(0.7))
    # saving the loaded mechanism gives the identical file
    again = tmp_path / "again.json"
    back.save(again)
    assert again.read_bytes() == path.read_bytes()


def test_saved_file_is_plain_versioned_json(exact_6r, bennett, tmp_path, monkeypatch):
    def no_pickle(*args, **kwargs):
        raise AssertionError("pickle must not be used")
    for name in ("dump", "dumps", "load", "loads"):
        monkeypatch.setattr(pickle, name, no_pickle)
    for m in (exact_6r, bennett):
        path = tmp_path / "m.json"
        m.save(path)
        text = path.read_text(encoding="utf-8")
        data = json.loads(text)
        assert set(data) == {"format", "version", "factorizations", "physical_model"}
        assert data["format"] == FILE_FORMAT and data["version"] == FILE_VERSION == 4
        cps = data["physical_model"]["connection_points"]
        assert len(cps) == m.num_joints and all(len(row) == 2 for row in cps)
        assert len(data["factorizations"]) == 2
        for f in data["factorizations"]:
            assert len(f) == m.num_joints // 2
            for h in f:
                assert len(h) == 8
                for x in h:
                    assert isinstance(x, float) or (isinstance(x, str) and
                                                    re.fullmatch(r"-?\d+(/\d+)?", x))
        RationalMechanism.from_saved_file(path)


def test_a_pickle_file_is_rejected(bennett, tmp_path):
    path = tmp_path / "m.pickle"
    path.write_bytes(pickle.dumps(bennett.to_dict()))
    with pytest.raises(ValueError, match="not a valid mechanism file"):
        RationalMechanism.from_saved_file(path)


def _valid(m):
    return m.to_dict()


def _edit(data, **changes):
    out = json.loads(json.dumps(data))
    out.update(changes)
    return out


BAD_FILES = {
    "empty": ("", "JSON"),
    "garbage": ("not json at all", "JSON"),
    "truncated": (None, "JSON"),
    "list": ("[1, 2, 3]", "JSON object"),
    "no-format": (lambda d: {k: v for k, v in d.items() if k != "format"}, "format"),
    "wrong-format": (lambda d: _edit(d, format="freecad/other"), "format"),
    "no-version": (lambda d: {k: v for k, v in d.items() if k != "version"}, "version"),
    "version-5": (lambda d: _edit(d, version=5), "version 5"),
    "version-0": (lambda d: _edit(d, version=0), "version 0"),
    "version-text": (lambda d: _edit(d, version="1"), "version"),
    "version-float": (lambda d: _edit(d, version=1.0), "version"),
    "version-bool": (lambda d: _edit(d, version=True), "version"),
    "no-factorizations": (lambda d: {k: v for k, v in d.items() if k != "factorizations"},
                          "factorizations"),
    "one-factorization": (lambda d: _edit(d, factorizations=d["factorizations"][:1]),
                          "two factorizations"),
    "three-factorizations": (lambda d: _edit(d, factorizations=d["factorizations"]
                                             + d["factorizations"][:1]), "two factorizations"),
    "factorization-not-list": (lambda d: _edit(d, factorizations=[5, d["factorizations"][1]]),
                               "factorization 0"),
    "empty-factorization": (lambda d: _edit(d, factorizations=[[], d["factorizations"][1]]),
                            "factorization 0"),
    "short-factor": (lambda d: _edit(d, factorizations=[
        [d["factorizations"][0][0][:7]] + d["factorizations"][0][1:], d["factorizations"][1]]),
        "8 numbers"),
    "long-factor": (lambda d: _edit(d, factorizations=[
        d["factorizations"][0], [d["factorizations"][1][0] + [0.0]]
        + d["factorizations"][1][1:]]), "8 numbers"),
    "different-degrees": (lambda d: _edit(d, factorizations=[
        d["factorizations"][0][:1], d["factorizations"][1]]), "degree"),
    "text-entry": (lambda d: _bad_entry(d, "abc"), "not a number"),
    "null-entry": (lambda d: _bad_entry(d, None), "not a number"),
    "bool-entry": (lambda d: _bad_entry(d, True), "not a number"),
    "list-entry": (lambda d: _bad_entry(d, [1.0]), "not a number"),
    "zero-denominator": (lambda d: _bad_entry(d, "1/0"), "factor 0 of factorization 0"),
    "does-not-close": (lambda d: _bad_scalar_part(d, 0.123456), "close"),
    "not-revolute": (lambda d: _bad_entry(d, 0.123456), "not a revolute joint"),
}


def _bad_scalar_part(data, value):
    """A factor changed in its scalar part: still revolute, but the loop no longer closes."""
    out = json.loads(json.dumps(data))
    out["factorizations"][0][0][0] = value
    return out


def _bad_entry(data, value):
    out = json.loads(json.dumps(data))
    out["factorizations"][0][0][1] = value
    return out


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_malformed_files_raise_value_error(case, bennett, tmp_path):
    content, match = BAD_FILES[case]
    path = tmp_path / "bad.json"
    good = tmp_path / "good.json"
    bennett.save(good)
    if content is None:
        text = good.read_text(encoding="utf-8")
        path.write_text(text[: len(text) // 2], encoding="utf-8")
    elif callable(content):
        path.write_text(json.dumps(content(bennett.to_dict())), encoding="utf-8")
    else:
        path.write_text(content, encoding="utf-8")
    with pytest.raises(ValueError, match=match) as info:
        RationalMechanism.from_saved_file(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_numbers_are_rejected(bennett, tmp_path, value):
    text = json.dumps(_bad_entry(bennett.to_dict(), value))   # NaN / Infinity tokens
    assert "NaN" in text or "Infinity" in text
    path = tmp_path / "bad.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError, match="finite"):
        RationalMechanism.from_saved_file(path)


def test_binary_file_is_rejected(tmp_path):
    path = tmp_path / "bad.json"
    path.write_bytes(b"\xff\xfe\x00\x80 not utf-8")
    with pytest.raises(ValueError, match="not a valid mechanism file"):
        RationalMechanism.from_saved_file(path)


def test_from_dict_rejects_non_objects():
    for data in (None, [], "text", 3):
        with pytest.raises(ValueError):
            RationalMechanism.from_dict(data)


def test_a_factorization_as_plain_lists_is_accepted(exact_6r):
    f, g = exact_6r.factorizations
    m = RationalMechanism([f.factor_array().tolist(), MotionFactorization(g.factor_array())])
    assert m.to_dict() == exact_6r.to_dict()
