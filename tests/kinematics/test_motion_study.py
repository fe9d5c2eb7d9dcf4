# SPDX-License-Identifier: GPL-3.0-or-later
"""Motion study (kinematics.motion_study, kinematics.motion_plot): joint angles in closed
form against the relative rotations of the links measured from link_poses, exact half-angle
cotangents, the tool-point speed against central differences, the sampled clearance
against kinematics.clearance, the CSV round trip and its refusals, and the plot files."""

import math
import os
import struct
import sys
import xml.etree.ElementTree as ElementTree
from fractions import Fraction

import numpy as np
import pytest
import sympy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))

from kinematics import FactorizationProvider, RationalMechanism  # noqa: E402
from kinematics.bodies import PhysicalParameters, link_dimensions  # noqa: E402
from kinematics.clearance import body_model, clearance, clearance_by_angle  # noqa: E402
from kinematics.dual_quaternion import quaternion_multiply  # noqa: E402
from kinematics.motion_plot import draw_joint_angles, motion_figure, plot_motion  # noqa: E402
from kinematics.motion_study import (CSV_FIRST_LINE, MotionTable,  # noqa: E402
                                     joint_angles, joint_half_angle_cotangents, motion_table,
                                     read_motion_csv, write_motion_csv)
from kin_support import product_curve  # noqa: E402
from paper import (BENNETT_DEMO_SCALE, SIX_R_DEMO_SCALE, bennett_mechanism,  # noqa: E402
                   six_r_mechanism)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def paper_mechanisms():
    return {"bennett": (bennett_mechanism(), BENNETT_DEMO_SCALE),
            "six_r": (six_r_mechanism(), SIX_R_DEMO_SCALE)}


@pytest.fixture(scope="module", params=["bennett", "six_r"])
def paper(request, paper_mechanisms):
    """(mechanism, demo scale) of a paper example."""
    return paper_mechanisms[request.param]


@pytest.fixture(scope="module")
def six_r_with_clearance(paper_mechanisms):
    """(mechanism, scale, capsule model, table with clearance) of the paper's 6R."""
    m, scale = paper_mechanisms["six_r"]
    design = m.get_design(scale)
    model = body_model(m, scale, link_dimensions(design.dh, design.connection_points,
                                                 PhysicalParameters()))
    table = motion_table(m, 361, scale, clearance=lambda deg: clearance_by_angle(
        m, scale, model, deg))
    return m, scale, model, table


def _wrapped(a):
    """Angles (radians) to (-pi, pi]."""
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def measured_joint_angles(mechanism, t):
    """Oracle: joint j's angle as the rotation of link j relative to link j-1, measured from
    link_poses(t) (world frame: q_j q_{j-1}^-1) and signed about joint_axes(t)[j]."""
    poses = mechanism.link_poses(t)
    axes = mechanism.joint_axes(t)
    out = []
    for j in range(mechanism.num_joints):
        here = np.asarray(poses[j].primal, dtype=float)
        before = np.asarray(poses[j - 1].primal, dtype=float) * np.array([1, -1, -1, -1])
        q = quaternion_multiply(here, before)
        q = q / np.linalg.norm(q)
        # the relative rotation turns about the joint's axis: its vector part is parallel
        assert np.linalg.norm(np.cross(q[1:], axes[j, :3])) < 1e-9
        out.append(2 * math.atan2(float(q[1:] @ axes[j, :3]), float(q[0])))
    return np.array(out)


# --- joint angles ---------------------------------------------------------------------------

def test_joint_angles_are_the_relative_rotations_of_the_links(paper):
    m, _ = paper
    rng = np.random.default_rng(13)
    driving = rng.uniform(0.0, 2 * math.pi, 100)
    ts = np.asarray(m.t_from_angle(driving))
    batch = joint_angles(m, ts)
    assert batch.shape == (m.num_joints, 100)
    assert np.all((batch >= 0) & (batch < 2 * math.pi))
    for k, t in enumerate(ts):
        single = joint_angles(m, float(t))
        assert single.shape == (m.num_joints,)
        np.testing.assert_array_equal(single, batch[:, k])
        err = np.abs(_wrapped(single - measured_joint_angles(m, float(t)))).max()
        assert err < 1e-9, (t, err)
    np.testing.assert_array_equal(m.joint_angles(ts), batch)     # the method delegates


def test_joint_zero_is_the_driving_angle_and_home_is_zero(paper):
    m, _ = paper
    rng = np.random.default_rng(5)
    ts = np.concatenate([rng.normal(0.0, 3.0, 50), rng.normal(0.0, 1e6, 10), [np.inf, -np.inf]])
    np.testing.assert_array_equal(joint_angles(m, ts)[0], m.angle_from_t(ts))
    np.testing.assert_array_equal(joint_angles(m, np.inf), np.zeros(m.num_joints))
    assert joint_angles(m, ts.reshape(2, -1)).shape == (m.num_joints, 2, len(ts) // 2)


def test_joint_angles_refuse_nan_and_non_mechanisms(paper):
    m, _ = paper
    with pytest.raises(ValueError, match="NaN"):
        joint_angles(m, [0.0, math.nan])
    with pytest.raises(ValueError, match="RationalMechanism"):
        joint_angles("six_r", 0.0)
    with pytest.raises(ValueError, match="real numbers"):
        joint_angles(m, "1.5x")


def test_float_cotangents_are_the_half_angle_cotangents(paper):
    m, _ = paper
    ts = np.random.default_rng(3).normal(0.0, 2.0, 40)
    cot = joint_half_angle_cotangents(m, ts)
    np.testing.assert_allclose(cot, 1 / np.tan(joint_angles(m, ts) / 2), rtol=1e-9,
                               atol=1e-12)
    assert np.all(np.isinf(joint_half_angle_cotangents(m, np.inf)))


def _exact_bennett_with_rational_omegas():
    """A Bennett linkage from exact factors whose rotation parts (1, 2, 2) and (2, 3, 6)
    have rational norms 3 and 7: every half-angle cotangent is rational at rational t."""
    def factor(h0, vec, w):
        return np.array([Fraction(h0), *map(Fraction, vec), Fraction(0),
                         *(Fraction(int(x)) for x in np.cross(vec, w))], dtype=object)
    curve = product_curve([factor(Fraction(1, 2), (1, 2, 2), (1, 0, 3)),
                           factor(Fraction(-1, 3), (2, 3, 6), (0, 1, -1))])
    return RationalMechanism(FactorizationProvider.factorize_motion_curve(curve))


@pytest.mark.parametrize("t", [Fraction(3, 7), sympy.Rational(-5, 2), 2,
                               [Fraction(1, 9), Fraction(-40, 3)]],
                         ids=["fraction", "sympy", "int", "list"])
def test_exact_cotangents_are_rational_and_equal_the_float_ones(t):
    m = _exact_bennett_with_rational_omegas()
    assert all(f.is_exact for f in m.factorizations)
    exact = joint_half_angle_cotangents(m, t)
    assert exact.shape == (4,) + np.shape(np.asarray(t, dtype=object))
    assert all(isinstance(x, sympy.Rational) for x in exact.ravel())
    as_float = np.asarray(t, dtype=object).astype(float)
    np.testing.assert_allclose(exact.astype(float), joint_half_angle_cotangents(m, as_float),
                               rtol=1e-14)
    np.testing.assert_allclose(exact.astype(float),
                               1 / np.tan(joint_angles(m, as_float) / 2), rtol=1e-9)


def test_exact_cotangents_with_irrational_norms_are_exact_surds(exact_6r):
    """Rational factors whose rotation parts have irrational norms: cot is a rational times
    a square root, exactly (its square is rational)."""
    exact = joint_half_angle_cotangents(exact_6r, Fraction(7, 5))
    assert all(isinstance(x ** 2, sympy.Rational) for x in exact)
    np.testing.assert_allclose(exact.astype(float),
                               joint_half_angle_cotangents(exact_6r, 1.4), rtol=1e-14)
    # float t: the float formula
    assert joint_half_angle_cotangents(exact_6r, 1.4).dtype == float


# --- the table --------------------------------------------------------------------------------

def test_table_columns_follow_the_mechanism(paper):
    m, scale = paper
    table = motion_table(m, 361, scale)
    N = m.num_joints
    assert table.values.shape == (361, 2 + N + 8) and not table.has_clearance
    assert table.num_joints == N
    assert table.columns[:3] == ("driving_angle", "t", "joint0")
    assert table.units[table.columns.index("tool_speed")] == "mm/deg"
    driving = table.column("driving_angle")
    np.testing.assert_array_equal(driving, np.linspace(0.0, 360.0, 361))
    t = table.column("t")
    assert t[0] == np.inf and t[-1] == np.inf and np.all(np.isfinite(t[1:-1]))
    np.testing.assert_array_equal(t[1:-1], m.t_from_angle(np.radians(driving[1:-1])))
    joints = table.joint_angles_deg()
    # modulo 360 the closed-form angles; joint 0 is the driving angle; continuous and
    # monotone over the cycle, the F joints forwards, the G joints backwards
    np.testing.assert_allclose(np.mod(joints[:-1], 360.0) % 360.0,
                               np.degrees(joint_angles(m, t[:-1])).T, atol=1e-9)
    np.testing.assert_allclose(joints[:, 0], driving, atol=1e-9)
    steps = np.diff(joints, axis=0)
    assert np.all(steps[:, :N // 2] > 0) and np.all(steps[:, N // 2:] < 0)
    np.testing.assert_allclose(joints[-1], [360.0] * (N // 2) + [-360.0] * (N // 2))
    assert not np.any(np.signbit(joints[0]))          # 0, not -0
    # tool pose: scale * translation of the tool pose, its unit quaternion with qw >= 0
    pose = m.tool_pose(t)
    position = np.stack([table.column(c) for c in "xyz"], axis=1)
    np.testing.assert_allclose(position, pose.translation() * scale, atol=1e-9 * scale)
    q = np.stack([table.column(c) for c in ("qw", "qx", "qy", "qz")], axis=1)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert np.all(q[:, 0] >= 0)
    primal = np.asarray(pose.primal, dtype=float)
    np.testing.assert_allclose(np.abs(np.sum(q * primal, axis=1)), 1.0, atol=1e-12)


@pytest.mark.parametrize("tool_point", [(0.0, 0.0, 0.0), (12.0, -30.0, 45.0)])
def test_tool_speed_is_the_derivative_of_the_tool_path(paper, tool_point):
    """The analytic speed (mm per degree) against a central difference (step 1e-5 rad) of the
    tool point's position from tool_pose, at every sample (0 and 360 degrees included)."""
    m, scale = paper
    table = motion_table(m, 181, scale, tool_point)
    theta = np.radians(table.column("driving_angle"))
    home = np.asarray(tool_point) / scale

    def position(angles):
        pose = m.tool_pose(np.asarray(m.t_from_angle(angles)))
        return pose.act_on_point(np.broadcast_to(home, (len(angles), 3))) * scale

    step = 1e-5
    central = np.linalg.norm(position(theta + step) - position(theta - step), axis=1) / (
        2 * step) * math.pi / 180
    speed = table.column("tool_speed")
    assert np.all(speed >= 0) and speed.max() > 0
    np.testing.assert_allclose(speed, central, rtol=0, atol=1e-6 * speed.max())
    np.testing.assert_allclose(np.stack([table.column(c) for c in "xyz"], axis=1),
                               position(theta), atol=1e-9 * scale)


def test_clearance_column_is_the_clearance_modules_sampled_minimum(six_r_with_clearance):
    m, scale, model, table = six_r_with_clearance
    assert table.has_clearance and table.units[-1] == "mm"
    column = table.column("min_clearance")
    np.testing.assert_allclose(column, clearance_by_angle(m, scale, model,
                                                          table.column("driving_angle")))
    result = clearance(m, scale, model, margin=1.0)
    angles, profile = result.profile(360)
    np.testing.assert_allclose(column[:-1], profile, rtol=1e-12, atol=1e-12)
    # the certified lower bound holds at every sample
    assert column.min() >= result.lower_bound - 1e-9
    assert column[0] == pytest.approx(column[-1], abs=1e-9)   # 0 and 360 degrees: one pose


def test_clearance_by_angle_without_pairs_is_infinite(paper):
    m, scale = paper
    empty = body_model(m, scale, link_dimensions(*_design(m, scale), PhysicalParameters()))
    empty.pairs = np.zeros((0, 2), dtype=int)
    np.testing.assert_array_equal(clearance_by_angle(m, scale, empty, [0.0, 90.0]),
                                  [np.inf, np.inf])
    with pytest.raises(ValueError, match="finite"):
        clearance_by_angle(m, scale, empty, [math.nan])


def _design(m, scale):
    design = m.get_design(scale)
    return design.dh, design.connection_points


@pytest.mark.parametrize("kwargs, match", [
    ({"samples": 0}, "samples must be an integer from 2"),
    ({"samples": 1}, "samples must be an integer from 2"),
    ({"samples": True}, "samples must be an integer"),
    ({"samples": 36.0}, "samples must be an integer"),
    ({"samples": 10 ** 6}, "samples must be an integer from 2 to 36001"),
    ({"scale": math.nan}, "scale"),
    ({"scale": -1.0}, "scale"),
    ({"scale": "200"}, "scale"),
    ({"tool_point": (1.0, 2.0)}, "tool_point must be 3 finite numbers"),
    ({"tool_point": (1.0, math.inf, 0.0)}, "tool_point must be 3 finite numbers"),
    ({"tool_point": "origin"}, "tool_point"),
    ({"clearance": 1.0}, "clearance must be a function"),
    ({"clearance": lambda deg: deg[:-1]}, "must give 11 numbers"),
    ({"clearance": lambda deg: deg * math.nan}, "with NaN"),
], ids=lambda x: repr(x)[:30])
def test_motion_table_refuses_bad_input(paper, kwargs, match):
    m, _ = paper
    arguments = {"samples": 11}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        motion_table(m, **arguments)


# --- CSV ----------------------------------------------------------------------------------------

def test_csv_round_trip_is_exact(six_r_with_clearance, paper, tmp_path):
    m, scale = paper
    for table in (six_r_with_clearance[3], motion_table(m, 73, scale, (1.0, 2.0, 3.0))):
        path = tmp_path / "motion.csv"
        assert write_motion_csv(table, path) == str(path)
        back = read_motion_csv(path)
        assert isinstance(back, MotionTable) and back == table
        assert back.values.tobytes() == table.values.tobytes()
        lines = path.read_text(encoding="utf-8").splitlines()
        assert lines[0] == CSV_FIRST_LINE == "# rational-linkages motion table v1"
        assert lines[1].startswith("driving_angle [deg],t,joint0 [deg],joint1 [deg]")
        assert lines[2].startswith("0.0,inf,0.0,")
        assert len(lines) == 2 + len(table.values)
    assert [p.name for p in tmp_path.iterdir()] == ["motion.csv"]   # no temporary files


@pytest.fixture
def good_csv(paper, tmp_path):
    m, scale = paper
    path = tmp_path / "good.csv"
    write_motion_csv(motion_table(m, 5, scale), path)
    return path.read_text(encoding="utf-8").splitlines()


def _bad(tmp_path, lines):
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _cells(line):
    return line.split(",")


@pytest.mark.parametrize("change, match", [
    (lambda L: ["# rational-linkages motion table v2"] + L[1:],
     r"line 1: motion table version '2' is not supported \(this program reads version 1\)"),
    (lambda L: L[1:], "line 1: not a motion table"),
    (lambda L: [], "line 1: not a motion table"),
    (lambda L: L[:1], "line 2: not a motion table's header"),
    (lambda L: L[:1] + [L[1].replace("joint1 [deg]", "joint1 [rad]")] + L[2:],
     "line 2: not a motion table's header"),
    (lambda L: L[:1] + [",".join(_cells(x)[:5] + _cells(x)[6:]) for x in L[1:]],
     "line 2: not a motion table's header"),
    (lambda L: L[:2], "without rows"),
    (lambda L: L[:4] + [",".join(_cells(L[4])[:-1])] + L[5:], "line 5: .* cells, the header"),
    (lambda L: L[:3] + [",".join(_cells(L[3])[:3] + ["abc"] + _cells(L[3])[4:])] + L[4:],
     r"line 4, column 'joint1 \[deg\]': 'abc' is not a finite number"),
    (lambda L: L[:3] + [",".join(_cells(L[3])[:2] + ["nan"] + _cells(L[3])[3:])] + L[4:],
     r"line 4, column 'joint0 \[deg\]': 'nan'"),
    (lambda L: L[:6] + [",".join(["inf"] + _cells(L[6])[1:])],
     r"line 7, column 'driving_angle \[deg\]': 'inf' is not a finite number"),
    (lambda L: L[:6] + [",".join(_cells(L[6])[:1] + ['"1,5'] + _cells(L[6])[2:])],
     "line 7"),
], ids=["version", "no-first-line", "empty", "no-header", "header-unit", "odd-joints", "no-rows",
        "cell-count", "text", "nan", "inf", "quote"])
def test_bad_csv_is_refused_with_the_line(good_csv, tmp_path, change, match):
    path = _bad(tmp_path, change(good_csv))
    with pytest.raises(ValueError, match=match) as info:
        read_motion_csv(path)
    assert str(path) in str(info.value)


def test_csv_reader_refuses_files_above_the_cap(good_csv, tmp_path, monkeypatch):
    from kinematics import motion_study
    path = _bad(tmp_path, good_csv)
    read_motion_csv(path)
    monkeypatch.setattr(motion_study, "MAX_CSV_BYTES", os.path.getsize(path) - 1)
    with pytest.raises(ValueError, match="larger than .* bytes, the cap"):
        read_motion_csv(path)


def test_csv_reader_refuses_folders_and_binary_and_names_missing_files(tmp_path):
    with pytest.raises(ValueError, match="not a regular file"):
        read_motion_csv(tmp_path)
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ValueError, match="not UTF-8"):
        read_motion_csv(binary)
    with pytest.raises(OSError, match="cannot read .*missing.csv"):
        read_motion_csv(tmp_path / "missing.csv")


def test_csv_writer_refuses_other_objects_and_keeps_the_old_file(paper, tmp_path):
    m, scale = paper
    with pytest.raises(ValueError, match="needs a MotionTable"):
        write_motion_csv({"t": [1.0]}, tmp_path / "x.csv")
    with pytest.raises(OSError, match="nowhere"):      # the folder does not exist
        write_motion_csv(motion_table(m, 5, scale), tmp_path / "nowhere" / "x.csv")
    path = tmp_path / "old.csv"
    path.write_text("old\n")
    table = motion_table(m, 5, scale)
    broken = MotionTable(table.columns, table.units, np.array([["not a number"] * 3],
                                                              dtype=object))
    with pytest.raises(ValueError):
        write_motion_csv(broken, path)
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.csv"]


# --- plots ------------------------------------------------------------------------------------

def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24]), len(data)


def _svg_axes(path):
    root = ElementTree.parse(path).getroot()
    assert root.tag.endswith("svg")
    return [g for g in root.iter() if g.tag.endswith("g")
            and (g.get("id") or "").startswith("axes_")]


def test_plot_png_and_svg_with_and_without_clearance(six_r_with_clearance, tmp_path):
    m, scale, _, with_clearance = six_r_with_clearance
    without = motion_table(m, 361, scale)
    for table, panels, margin in ((with_clearance, 3, 1.0), (without, 2, None)):
        png = tmp_path / f"plot{panels}.png"
        assert plot_motion(table, png, margin=margin) == str(png)
        (width, height), size = _png_size(png)
        assert (width, height) == (800, 260 * panels)
        assert size > 20000                       # a real picture, not an empty canvas
        svg = tmp_path / f"plot{panels}.SVG"
        plot_motion(table, svg, margin=margin)
        assert len(_svg_axes(svg)) == panels
        figure = motion_figure(table, margin)
        assert len(figure.axes) == panels
        assert len(figure.axes[0].get_lines()) == m.num_joints + 1     # joints and cursor
    figure = motion_figure(with_clearance, 2.5)
    margin_lines = [line for line in figure.axes[2].get_lines()
                    if list(line.get_ydata()) == [2.5, 2.5]]
    assert len(margin_lines) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "plot2.SVG", "plot2.png", "plot3.SVG", "plot3.png"]


def test_plot_refuses_unknown_formats_and_bad_margins(six_r_with_clearance, tmp_path):
    m, scale, _, table = six_r_with_clearance
    for name in ("plot.pdf", "plot", "plot.png.txt"):
        with pytest.raises(ValueError, match=r"must end in \.png or \.svg"):
            plot_motion(table, tmp_path / name)
    with pytest.raises(ValueError, match="margin"):
        plot_motion(table, tmp_path / "plot.png", margin=math.nan)
    with pytest.raises(ValueError, match="a margin needs a motion table with the clearance"):
        plot_motion(motion_table(m, 11, scale), tmp_path / "plot.png", margin=1.0)
    with pytest.raises(ValueError, match="needs a MotionTable"):
        plot_motion(table.values, tmp_path / "plot.png")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_plot_leaves_the_old_file_intact(six_r_with_clearance, tmp_path,
                                                  monkeypatch):
    """Rendering that fails halfway (a partial file, then an error, as on a full disk)."""
    from matplotlib.figure import Figure
    table = six_r_with_clearance[3]
    path = tmp_path / "plot.png"
    plot_motion(table, path)
    before = path.read_bytes()

    def failing_savefig(self, fname, **kwargs):
        with open(fname, "wb") as fh:
            fh.write(PNG_SIGNATURE + b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", failing_savefig)
    with pytest.raises(OSError, match="cannot write .*plot.png: No space left"):
        plot_motion(table, path, margin=1.0)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["plot.png"]


def test_plot_without_matplotlib_names_it(six_r_with_clearance, tmp_path, monkeypatch):
    for name in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, name, None)     # import fails as if not installed
    with pytest.raises(ImportError, match="needs matplotlib"):
        plot_motion(six_r_with_clearance[3], tmp_path / "plot.png")
    assert list(tmp_path.iterdir()) == []


def test_draw_joint_angles_returns_a_movable_cursor(paper):
    from matplotlib.figure import Figure
    m, scale = paper
    table = motion_table(m, 91, scale)
    axes = Figure().add_subplot(111)
    cursor = draw_joint_angles(axes, table, cursor_deg=120.0)
    assert cursor.get_visible() and list(cursor.get_xdata()) == [120.0, 120.0]
    joints = [line for line in axes.get_lines() if line is not cursor]
    assert len(joints) == m.num_joints
    for j, line in enumerate(joints):
        np.testing.assert_array_equal(line.get_ydata(), table.column(f"joint{j}"))
    cursor.set_xdata([200.0, 200.0])
    assert list(cursor.get_xdata()) == [200.0, 200.0]
    hidden = draw_joint_angles(axes, table)
    assert not hidden.get_visible() and len(axes.get_lines()) == m.num_joints + 1
    with pytest.raises(ValueError, match="cursor angle"):
        draw_joint_angles(axes, table, cursor_deg=math.inf)
