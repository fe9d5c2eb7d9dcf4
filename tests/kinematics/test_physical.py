# SPDX-License-Identifier: GPL-3.0-or-later
"""Physical line model and design parameters: the paper's Table 1, DH parameters (also for
parallel and intersecting axes), connection points fitted to the CAD joint length, the
closed polyline segments(t), setters, and the physical model in saved files."""

import csv
import io
import json
import math
import re

import numpy as np
import pytest

from kinematics import RationalMechanism, physical
from kinematics.mechanism import FILE_VERSION
from kinematics.physical import DEFAULT_JOINT_FRACTION
from kin_support import (eq4_mechanism, feet_of_common_normal, fresh_mechanism,
                         point_line_distance, random_pose_6r, rodrigues)

TABLE1_A = [48.517961, 83.708761, 48.517961, 83.708761]              # mm at scale 200
TABLE1_ALPHA = [-144.679172, -94.053746, -144.679172, -94.053746]    # degrees
MECHS = ["bennett", "eq4", "random6r"]


@pytest.fixture(scope="module")
def eq4():
    return eq4_mechanism()


@pytest.fixture(scope="module")
def random6r():
    return random_pose_6r(1)[0]


@pytest.fixture
def mech(request):
    """A fresh copy (default physical model) of the mechanism named by the parameter."""
    return fresh_mechanism(request.getfixturevalue(request.param))


def home_geometry(m):
    """Independent home geometry: axes (N, 6), unit directions g, feet F0 (on axis i) and
    F1 (on axis i+1) of link i's common normal."""
    axes = m.joint_axes()
    nxt = np.roll(axes, -1, axis=0)
    f0, f1 = feet_of_common_normal(axes, nxt)
    return axes, axes[:, :3], f0, f1


def own_dh(axes):
    """a_i and alpha_i between consecutive axes, computed here (common normal x_i from axis i
    to axis i+1; for intersecting axes x_i = g_i x g_{i+1}, so alpha_i in [0, pi])."""
    nxt = np.roll(axes, -1, axis=-2)
    f0, f1 = feet_of_common_normal(axes, nxt)
    normal = f1 - f0
    a = np.linalg.norm(normal, axis=-1)
    g0, g1 = axes[..., :3], nxt[..., :3]
    cross = np.cross(g0, g1)
    x = np.where(a[..., None] > 1e-12, normal / np.where(a > 1e-12, a, 1.0)[..., None],
                 cross / np.maximum(np.linalg.norm(cross, axis=-1), 1e-300)[..., None])
    alpha = np.arctan2(np.sum(cross * x, axis=-1), np.sum(g0 * g1, axis=-1))
    return a, alpha


def random_model(m, rng, spread=1.0):
    """Random connection points within +-spread x the longest common normal."""
    a, _ = own_dh(m.joint_axes())
    return rng.uniform(-spread * a.max(), spread * a.max(), size=(m.num_joints, 2))


# --- Table 1 -------------------------------------------------------------------------------------

def test_table1_at_scale_200(bennett):
    design = bennett.get_design(200)
    assert design.dh.shape == (4, 3) and design.connection_points.shape == (4, 2)
    assert [round(float(a), 6) for a in design.dh[:, 1]] == TABLE1_A
    assert [round(math.degrees(al), 6) for al in design.dh[:, 2]] == TABLE1_ALPHA
    np.testing.assert_allclose(design.dh[1:, 0], 0.0, atol=1e-9)
    assert design.scale == 200 and design.joint_length == 41.0


def test_table1_text(bennett):
    text = bennett.get_design(200).table()
    for number in TABLE1_A + TABLE1_ALPHA:
        assert f"{number:.6f}" in text
    rows = [line.split() for line in text.splitlines()]
    assert len(rows) == 5
    body = rows[1:]
    assert [int(r[0]) for r in body] == [0, 1, 2, 3]
    for i, r in enumerate(body):
        assert float(r[2]) == TABLE1_A[i] and float(r[3]) == TABLE1_ALPHA[i]
        if i >= 1:
            assert r[1] == "0.000000"  # d_i = 0, and no "-0.000000"
        assert all(re.fullmatch(r"-?\d+\.\d{6}", x) for x in r[1:]), r
    assert "-0.000000" not in text


@pytest.mark.parametrize("mech", ["bennett", "eq4"], indirect=True)
def test_to_csv_round_trips_the_numbers(mech):
    mech.set_connection_points(random_model(mech, np.random.default_rng(3)))
    design = mech.get_design(123.25, joint_length=17.5)
    rows = list(csv.reader(io.StringIO(design.to_csv())))
    assert rows[0] == ["i", "d_mm", "a_mm", "alpha_deg", "cp0_mm", "cp1_mm"]
    assert len(rows) == mech.num_joints + 1
    for i, row in enumerate(rows[1:]):
        assert int(row[0]) == i
        d, a, alpha, c0, c1 = (float(x) for x in row[1:])
        assert (d, a) == tuple(design.dh[i, :2])
        assert alpha == math.degrees(design.dh[i, 2])
        assert (c0, c1) == tuple(design.connection_points[i])


@pytest.mark.parametrize("bad", [0, 0.0, -1.0, -200, math.nan, math.inf, -math.inf,
                                 np.float64("nan"), None, "200", True])
def test_bad_scale_raises(bennett, bad):
    with pytest.raises(ValueError, match="scale"):
        bennett.get_design(bad)


@pytest.mark.parametrize("bad", [0, 0.0, -41.0, math.nan, math.inf, True, "41"])
def test_bad_joint_length_raises(bennett, bad):
    with pytest.raises(ValueError, match="joint_length"):
        bennett.get_design(200, joint_length=bad)


def test_numpy_scalars_are_accepted(bennett):
    reference = bennett.get_design(200.0, joint_length=41.0)
    for scale, length in ((np.int64(200), np.int64(41)), (np.float32(200), np.float32(41)),
                          (200, 41)):
        d = bennett.get_design(scale, joint_length=length)
        np.testing.assert_allclose(d.dh, reference.dh, rtol=1e-12)
        np.testing.assert_allclose(d.connection_points, reference.connection_points,
                                   rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_design_scales_lengths_only(mech):
    one = mech.get_design(1.0)
    big = mech.get_design(37.5)
    np.testing.assert_allclose(big.dh[:, :2], 37.5 * one.dh[:, :2], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(big.dh[:, 2], one.dh[:, 2])
    assert np.all(one.dh[:, 1] >= 0)
    assert np.all(np.abs(one.dh[:, 2]) <= math.pi)


# --- connection points of the design: fitted to the CAD joint length -------------------------

@pytest.mark.parametrize("mech", MECHS, indirect=True)
@pytest.mark.parametrize("model", ["default", "random"])
@pytest.mark.parametrize("scale,joint_length", [(200.0, 41.0), (1.0, 0.05), (75.0, 123.4)])
def test_design_joint_segments_have_the_joint_length(mech, model, scale, joint_length):
    if model == "random":
        mech.set_connection_points(random_model(mech, np.random.default_rng(11)))
    design = mech.get_design(scale, joint_length=joint_length)
    cp = design.connection_points
    dh = design.dh
    axes, g, f0, f1 = home_geometry(mech)
    N = mech.num_joints
    # the model's own joint segments (mechanism units), from the model's connection points
    mcp = mech.connection_points
    model_P = f0 + mcp[:, :1] * g
    model_Q = f1 + mcp[:, 1:] * np.roll(g, -1, axis=0)
    for j in range(N):
        # the design's points in mm along the home axes: P_j on axis j (link j), Q_{j-1} on
        # axis j (link j-1)
        P = scale * f0[j] + cp[j, 0] * g[j]
        Q = scale * f1[j - 1] + cp[j - 1, 1] * g[j]
        assert np.linalg.norm(P - Q) == pytest.approx(joint_length, rel=1e-9)
        # from the DH table alone: d_j separates the feet along axis j
        assert abs(dh[j, 0] + cp[j, 0] - cp[j - 1, 1]) == pytest.approx(joint_length,
                                                                        rel=1e-9)
        # same centre and orientation as the physical model's joint segment
        mP, mQ = scale * model_P[j], scale * model_Q[j - 1]
        np.testing.assert_allclose((P + Q) / 2, (mP + mQ) / 2,
                                   atol=1e-9 * max(1.0, scale * np.abs(f0).max()))
        if np.linalg.norm(mP - mQ) > 1e-9 * scale:
            assert (P - Q) @ (mP - mQ) > 0


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_dh_rows_match_an_independent_computation(mech):
    axes, g, f0, f1 = home_geometry(mech)
    dh = mech.get_design(1.0).dh
    a, alpha = own_dh(axes)
    np.testing.assert_allclose(dh[:, 1], a, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(dh[:, 2], alpha, atol=1e-9)
    N = mech.num_joints
    for i in range(N):  # d_i from the foot of normal (i-1, i) to that of (i, i+1), d_0 too
        assert dh[i, 0] == pytest.approx(float((f0[i] - f1[i - 1]) @ g[i]), abs=1e-9)


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_dh_invariants_at_random_configurations(mech):
    """Rigid links: a_i and alpha_i from the moved axes equal the design's at every t."""
    design = mech.get_design(1.0)
    rng = np.random.default_rng(5)
    ts = np.concatenate([rng.normal(scale=3.0, size=8), [1e6, -1e6, 0.0]])
    for t in ts:
        axes = mech.joint_axes(float(t))
        moved = physical.dh_parameters(axes)
        np.testing.assert_allclose(moved[:, 1], design.dh[:, 1], rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(moved[:, 2], design.dh[:, 2], atol=1e-8)
        a, alpha = own_dh(axes)
        np.testing.assert_allclose(a, design.dh[:, 1], rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(alpha, design.dh[:, 2], atol=1e-8)
        # d_i is a distance along a moving axis between feet on the links either side: also
        # invariant
        np.testing.assert_allclose(moved[:, 0], design.dh[:, 0], atol=1e-8)
    # vectorised axes agree
    batch = mech.joint_axes(ts)
    a, alpha = own_dh(batch)
    np.testing.assert_allclose(a, np.broadcast_to(design.dh[:, 1], a.shape), rtol=1e-8,
                               atol=1e-10)


def _line(point, direction):
    g = np.asarray(direction, float) / np.linalg.norm(direction)
    return np.concatenate([g, np.cross(np.asarray(point, float), g)])


def test_dh_of_parallel_and_intersecting_axes():
    s2 = math.sqrt(0.5)
    axes = np.array([
        _line([0, 0, 0], [0, 0, 1]),        # 0
        _line([2, 0, 5], [0, 0, 1]),        # 1: parallel to 0, distance 2
        _line([2, 0, 1], [0, s2, s2]),      # 2: meets 1 in (2, 0, 1) at 45 degrees
        _line([2, 3, 4], [0, -s2, -s2]),    # 3: antiparallel to 2, distance |(0,3,3) x g|
        _line([-1, 1, 0], [1, 0.5, -2]),    # 4: skew to 3 and to 0
    ])
    dh = physical.dh_parameters(axes)
    assert np.all(np.isfinite(dh))
    # parallel axes 0, 1
    assert dh[0, 1] == pytest.approx(2.0, rel=1e-12)
    assert dh[0, 2] == pytest.approx(0.0, abs=1e-12)
    # intersecting axes 1, 2: a = 0, |alpha| = 45 degrees
    assert dh[1, 1] == pytest.approx(0.0, abs=1e-12)
    assert abs(dh[1, 2]) == pytest.approx(math.pi / 4, rel=1e-12)
    # antiparallel axes 2, 3: alpha = +-180 degrees
    d23 = np.linalg.norm(np.cross([0, 3, 3], [0, s2, s2]))
    assert dh[2, 1] == pytest.approx(d23, rel=1e-12)
    assert abs(dh[2, 2]) == pytest.approx(math.pi, rel=1e-12)
    # skew rows agree with the independent computation
    a, alpha = own_dh(axes)
    np.testing.assert_allclose(dh[:, 1], a, atol=1e-12)
    np.testing.assert_allclose(dh[3:, 2], alpha[3:], atol=1e-12)
    # d along axis 2: foot of (1,2) is (2,0,1); foot of (2,3) from the same computation
    f0, f1 = feet_of_common_normal(axes[2], axes[3])
    assert dh[2, 0] == pytest.approx(float((f0 - [2, 0, 1]) @ axes[2, :3]), abs=1e-12)
    # rigid motions do not change a, alpha (here applied to the constructed axes)
    rot = rodrigues([0.3, -1.0, 0.4], 1.1)
    shift = np.array([0.5, -2.0, 3.0])
    moved = []
    for line in axes:
        g = rot @ line[:3]
        point = rot @ np.cross(line[:3], line[3:]) + shift
        moved.append(_line(point, g))
    dh_moved = physical.dh_parameters(np.array(moved))
    np.testing.assert_allclose(dh_moved[:, 1], dh[:, 1], atol=1e-12)
    np.testing.assert_allclose(np.abs(dh_moved[:, 2]), np.abs(dh[:, 2]), atol=1e-12)
    # d_i between two well-defined feet (row 4: normals (3, 4) and (4, 0) of skew axes); rows
    # next to a parallel pair use a normal chosen through the point nearest the origin
    assert dh_moved[4, 0] == pytest.approx(dh[4, 0], abs=1e-9)


def test_design_of_a_mechanism_with_parallel_and_intersecting_axes():
    from kin_support import special_6r
    for kind in ("parallel", "intersecting"):
        m = special_6r(kind)
        design = m.get_design(100.0)
        assert np.all(np.isfinite(design.dh)) and np.all(np.isfinite(design.connection_points))
        if kind == "parallel":
            assert design.dh[0, 2] == pytest.approx(0.0, abs=1e-9)
            assert design.dh[0, 1] > 1.0
        else:
            assert design.dh[0, 1] == pytest.approx(0.0, abs=1e-9)
            assert 0 < design.dh[0, 2] < math.pi
        for t in (-1.3, 0.2, 4.0):
            moved = physical.dh_parameters(m.joint_axes(t))
            np.testing.assert_allclose(moved[:, 1] * 100.0, design.dh[:, 1], atol=1e-7)
            np.testing.assert_allclose(moved[:, 2], design.dh[:, 2], atol=1e-8)


# --- segments(t) -----------------------------------------------------------------------------

SAMPLE_T = [np.inf, -50.0, -2.0, -0.3, 0.0, 0.45, 1.7, 9.0, 1e5]


@pytest.mark.parametrize("mech", MECHS, indirect=True)
@pytest.mark.parametrize("model", ["default", "random"])
def test_segments_form_a_closed_polyline_on_the_axes(mech, model):
    if model == "random":
        mech.set_connection_points(random_model(mech, np.random.default_rng(2)))
    N = mech.num_joints
    home = mech.segments()
    assert [(k, i) for k, i, _, _ in home] == [(k, j) for j in range(N)
                                             for k in ("joint", "link")]
    lengths = [np.linalg.norm(q - p) for _, _, p, q in home]
    size = max(np.ptp(np.array([p for _, _, p, _ in home]), axis=0).max(), 1.0)
    for t in SAMPLE_T:
        segs = mech.segments(t)
        axes = mech.joint_axes(t) if math.isfinite(t) else mech.joint_axes()
        for k, (kind, index, p, q) in enumerate(segs):
            assert p.shape == (3,) and q.shape == (3,)
            nxt = segs[(k + 1) % len(segs)]
            np.testing.assert_allclose(q, nxt[2], atol=1e-12 * size)  # closed polyline
            assert np.linalg.norm(q - p) == pytest.approx(lengths[k], rel=1e-9,
                                                          abs=1e-12 * size)  # rigid
            if kind == "joint":
                assert point_line_distance(p, axes[index]) < 1e-9 * size
                assert point_line_distance(q, axes[index]) < 1e-9 * size
            else:  # a link segment runs from axis i to axis i+1
                assert point_line_distance(p, axes[index]) < 1e-9 * size
                assert point_line_distance(q, axes[(index + 1) % N]) < 1e-9 * size


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_segments_vectorised(mech):
    mech.set_connection_points(random_model(mech, np.random.default_rng(4)))
    ts = np.linspace(-6.0, 6.0, 41)
    ts[7] = np.inf
    batch = mech.segments(ts)
    axes = mech.joint_axes(ts)
    for k, (kind, index, p, q) in enumerate(batch):
        assert p.shape == (len(ts), 3) and q.shape == (len(ts), 3)
        nxt = batch[(k + 1) % len(batch)]
        np.testing.assert_allclose(q, nxt[2], atol=1e-12)
        length = np.linalg.norm(q - p, axis=-1)
        np.testing.assert_allclose(length, length[7], rtol=1e-9, atol=1e-12)
        if kind == "joint":
            assert np.all(point_line_distance(p, axes[:, index]) < 1e-9)
            assert np.all(point_line_distance(q, axes[:, index]) < 1e-9)
    for i in (0, 7, 20, 40):
        single = mech.segments(float(ts[i]))
        for (_, _, p, q), (_, _, sp, sq) in zip(batch, single):
            np.testing.assert_allclose(p[i], sp, atol=1e-12)
            np.testing.assert_allclose(q[i], sq, atol=1e-12)
    grid = mech.segments(ts[:40].reshape(4, 10))
    assert grid[3][2].shape == (4, 10, 3)
    np.testing.assert_allclose(grid[3][2].reshape(40, 3), batch[3][2][:40], atol=1e-14)
    # None is home, like inf
    for (_, _, p, q), (_, _, hp, hq) in zip(mech.segments(None), mech.segments(np.inf)):
        np.testing.assert_array_equal(p, hp)
        np.testing.assert_array_equal(q, hq)


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_home_segments_follow_the_connection_points(mech):
    """P_i = F0_i + cp0_i g_i on axis i, Q_i = F1_i + cp1_i g_{i+1} on axis i+1 (DESIGN.md)."""
    cp = random_model(mech, np.random.default_rng(8))
    mech.set_connection_points(cp)
    axes, g, f0, f1 = home_geometry(mech)
    N = mech.num_joints
    segs = mech.segments()
    for j in range(N):
        P = f0[j] + cp[j, 0] * g[j]
        Q = f1[j] + cp[j, 1] * g[(j + 1) % N]
        _, _, lp, lq = segs[2 * j + 1]
        np.testing.assert_allclose(lp, P, atol=1e-10)
        np.testing.assert_allclose(lq, Q, atol=1e-10)


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_default_joint_segments(mech):
    """Default: joint segments of DEFAULT_JOINT_FRACTION x the longest common normal, centred
    between the two feet on their axis."""
    axes, g, f0, f1 = home_geometry(mech)
    longest = np.linalg.norm(f1 - f0, axis=1).max()
    segs = mech.segments()
    N = mech.num_joints
    for j in range(N):
        kind, index, p, q = segs[2 * j]
        assert (kind, index) == ("joint", j)
        assert np.linalg.norm(q - p) == pytest.approx(DEFAULT_JOINT_FRACTION * longest,
                                                      rel=1e-9)
        np.testing.assert_allclose((p + q) / 2, (f1[j - 1] + f0[j]) / 2, atol=1e-9)
    assert DEFAULT_JOINT_FRACTION == 0.41


@pytest.mark.parametrize("mech", MECHS, indirect=True)
def test_setters_change_exactly_one_end(mech):
    N = mech.num_joints
    default = mech.connection_points
    t = 0.7
    for link in range(N):
        for which in (0, 1):
            before_home = mech.segments()
            before_t = mech.segments(t)
            old = mech.connection_points
            mech.set_connection_point(link, which, old[link, which] + 0.123)
            new = mech.connection_points
            changed = np.argwhere(new != old)
            assert changed.tolist() == [[link, which]]
            assert new[link, which] == old[link, which] + 0.123
            # which segment ends moved: P_link is the end of joint segment `link` and the
            # start of link segment `link`; Q_link the end of link segment `link` and the
            # start of joint segment link+1
            S = 2 * N
            if which == 0:
                moved = {(2 * link, 1), (2 * link + 1, 0)}
                axis = link
            else:
                moved = {(2 * link + 1, 1), ((2 * link + 2) % S, 0)}
                axis = (link + 1) % N
            for before, segs in ((before_home, mech.segments()), (before_t, mech.segments(t))):
                for k in range(S):
                    for e in (0, 1):
                        same = np.array_equal(before[k][2 + e], segs[k][2 + e])
                        assert same == ((k, e) not in moved), (link, which, k, e)
            # at home the end moved by 0.123 along its axis
            k, e = sorted(moved)[0]
            shift = mech.segments()[k][2 + e] - before_home[k][2 + e]
            np.testing.assert_allclose(shift, 0.123 * mech.joint_axes()[axis, :3], atol=1e-12)
    mech.reset_physical_model()
    np.testing.assert_array_equal(mech.connection_points, default)


def test_connection_points_are_copies(bennett):
    m = fresh_mechanism(bennett)
    cp = m.connection_points
    cp[0, 0] = 99.0
    assert m.connection_points[0, 0] != 99.0
    values = np.full((4, 2), 0.01)
    m.set_connection_points(values)
    values[1, 1] = 5.0
    assert m.connection_points[1, 1] == 0.01
    m.set_connection_points(values.tolist())
    assert m.connection_points[1, 1] == 5.0


@pytest.mark.parametrize("args", [(-1, 0, 0.1), (4, 0, 0.1), (0, 2, 0.1), (0, -1, 0.1),
                                  (1.5, 0, 0.1), (0, 0.5, 0.1), (0, 0, math.nan),
                                  (0, 0, math.inf), (0, 0, -math.inf), (0, 0, "abc")])
def test_bad_connection_point_raises(bennett, args):
    m = fresh_mechanism(bennett)
    before = m.connection_points
    with pytest.raises(ValueError):
        m.set_connection_point(*args)
    np.testing.assert_array_equal(m.connection_points, before)


@pytest.mark.parametrize("values", [np.zeros((4, 3)), np.zeros((3, 2)), np.zeros(8),
                                    [[0.0, 0.0]] * 3 + [[0.0]],
                                    [[0.0, math.nan]] + [[0.0, 0.0]] * 3,
                                    [[math.inf, 0.0]] + [[0.0, 0.0]] * 3,
                                    [["a", "b"]] * 4, 1.0])
def test_bad_connection_points_raise(bennett, values):
    m = fresh_mechanism(bennett)
    before = m.connection_points
    with pytest.raises(ValueError):
        m.set_connection_points(values)
    np.testing.assert_array_equal(m.connection_points, before)


# --- persistence of the physical model -------------------------------------------------------

@pytest.mark.parametrize("mech", ["bennett", "eq4", "random6r", "exact_6r"], indirect=True)
def test_save_load_keeps_connection_points_exactly(mech, tmp_path):
    rng = np.random.default_rng(17)
    cp = random_model(mech, rng) * (1 + rng.random((mech.num_joints, 2)) * 1e-7)
    cp[0, 0] = 1 / 3
    cp[-1, 1] = -0.0
    mech.set_connection_points(cp)
    path = tmp_path / "m.json"
    mech.save(path)
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["physical_model"]["connection_points"] == cp.tolist()
    back = RationalMechanism.from_saved_file(path)
    np.testing.assert_array_equal(back.connection_points, cp)
    assert back.connection_points.tobytes() == cp.tobytes()  # bit for bit (also -0.0)
    for (_, _, p, q), (_, _, bp, bq) in zip(mech.segments(0.3), back.segments(0.3)):
        np.testing.assert_array_equal(p, bp)
        np.testing.assert_array_equal(q, bq)
    again = tmp_path / "again.json"
    back.save(again)
    assert again.read_bytes() == path.read_bytes()
    assert back.collision_check() == mech.collision_check()


@pytest.mark.parametrize("mech", ["bennett", "eq4"], indirect=True)
def test_version_1_file_loads_with_the_default_model(mech, tmp_path):
    default = mech.connection_points
    mech.set_connection_points(random_model(mech, np.random.default_rng(1)))
    data = mech.to_dict()
    data["version"] = 1
    del data["physical_model"]
    path = tmp_path / "v1.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    back = RationalMechanism.from_saved_file(path)
    np.testing.assert_array_equal(back.connection_points, default)
    assert back.to_dict()["version"] == FILE_VERSION
    np.testing.assert_array_equal(RationalMechanism.from_dict(data).connection_points, default)


def _with_model(data, model):
    out = json.loads(json.dumps(data))
    if model is _MISSING:
        del out["physical_model"]
    else:
        out["physical_model"] = model
    return out


_MISSING = object()


def _cp_edit(data, edit):
    cps = json.loads(json.dumps(data["physical_model"]["connection_points"]))
    edit(cps)
    return {"connection_points": cps}


BAD_MODELS = {
    "missing": lambda d: _MISSING,
    "null": lambda d: None,
    "list": lambda d: d["physical_model"]["connection_points"],
    "text": lambda d: "default",
    "no-connection-points": lambda d: {"points": d["physical_model"]["connection_points"]},
    "connection-points-null": lambda d: {"connection_points": None},
    "connection-points-dict": lambda d: {"connection_points": {"0": [0, 0]}},
    "too-few-rows": lambda d: _cp_edit(d, lambda c: c.pop()),
    "too-many-rows": lambda d: _cp_edit(d, lambda c: c.append([0.0, 0.0])),
    "short-row": lambda d: _cp_edit(d, lambda c: c[1].pop()),
    "long-row": lambda d: _cp_edit(d, lambda c: c[1].append(0.0)),
    "row-not-list": lambda d: _cp_edit(d, lambda c: c.__setitem__(2, 0.5)),
    "text-entry": lambda d: _cp_edit(d, lambda c: c[0].__setitem__(0, "0.1")),
    "null-entry": lambda d: _cp_edit(d, lambda c: c[0].__setitem__(1, None)),
    "bool-entry": lambda d: _cp_edit(d, lambda c: c[3].__setitem__(0, True)),
    "nan-entry": lambda d: _cp_edit(d, lambda c: c[0].__setitem__(0, math.nan)),
    "inf-entry": lambda d: _cp_edit(d, lambda c: c[0].__setitem__(0, math.inf)),
}


@pytest.mark.parametrize("case", sorted(BAD_MODELS))
def test_malformed_physical_model_raises(bennett, tmp_path, case):
    data = bennett.to_dict()
    bad = _with_model(data, BAD_MODELS[case](data))
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad), encoding="utf-8")
    with pytest.raises(ValueError) as info:
        RationalMechanism.from_saved_file(path)
    assert str(path) in str(info.value)
    with pytest.raises(ValueError):
        RationalMechanism.from_dict(bad)


def test_design_without_refit_keeps_the_model(bennett):
    from kin_support import fresh_mechanism
    m = fresh_mechanism(bennett)
    m.set_connection_point(2, 1, m.connection_points[2, 1] - 0.03)
    kept = m.get_design(200.0, None)
    assert np.allclose(kept.connection_points, m.connection_points * 200.0)
    fitted = m.get_design(200.0, 41.0)
    assert not np.allclose(fitted.connection_points, kept.connection_points)
    assert kept.joint_length != 41.0 and kept.joint_length > 0
