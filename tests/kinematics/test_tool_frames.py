# SPDX-License-Identifier: GPL-3.0-or-later
"""The tool frame of a mechanism (RationalMechanism(..., tool=...), set_tool, tool,
tool_frame): the default is C(t) itself; "common_normal_middle" sits at the middle of the
tool link's common normal at every t; a user offset T gives tool_pose(t) = C(t) T; curve(),
the tool path NURBS and the motion table follow the tool frame; the file keeps it (version
4) and older files load with the default; bad tools are refused.

Poses are Study parameters (unit primal part where compared), lengths in the mechanism's
units (mm where a scale is applied)."""

import json
import math
import os
import sys

import numpy as np
import pytest

from kinematics import DualQuaternion, RationalMechanism, lines
from kinematics.mechanism import FILE_VERSION
from kinematics.motion_study import motion_table
from kinematics.tool_path_curve import tool_path_nurbs
from kin_support import assert_projectively_equal

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))
from paper import bennett_mechanism, six_r_mechanism  # noqa: E402

MECHANISMS = {"bennett": bennett_mechanism(), "six_r": six_r_mechanism()}
T_VALUES = np.array([-25.0, -2.0, -0.3, 0.0, 0.45, 1.7, 40.0, np.inf])
#: A tool offset: a turn about a skew axis and a shift, in the mechanism's units.
OFFSET = DualQuaternion.from_rotation_translation([0.8, -0.3, 0.5, 0.1], [0.12, -0.4, 0.25])


@pytest.fixture(params=list(MECHANISMS))
def mechanism(request):
    return MECHANISMS[request.param]


def rebuilt(mechanism, tool=None):
    """A new mechanism of the same factorizations (the shared ones stay untouched)."""
    return RationalMechanism(mechanism.factorizations, tool=tool)


def test_the_default_tool_frame_is_the_curve_itself(mechanism, exact_6r):
    for m in (mechanism, rebuilt(mechanism, "curve"), exact_6r):
        n = m.num_joints // 2
        assert m.tool_frame == "curve"
        assert m.tool.array().tolist() == [1.0, 0, 0, 0, 0, 0, 0, 0]
        np.testing.assert_array_equal(m.tool_pose(T_VALUES).array(),
                                      m.link_poses(T_VALUES)[n - 1].array())
        assert m.curve() == m.factorizations[0].curve() and m.curve().is_monic()
        for t in T_VALUES[:-1]:
            assert_projectively_equal(m.tool_pose(t), m.curve().evaluate(t), rtol=1e-9)
        assert "tool" not in m.to_dict()
    assert exact_6r.curve().is_exact


def test_common_normal_middle_lies_at_the_middle_of_the_tool_links_normal(mechanism):
    m = rebuilt(mechanism, "common_normal_middle")
    assert m.tool_frame == "common_normal_middle"
    n = m.num_joints // 2
    axes = m.joint_axes(T_VALUES)                      # (T, N, 6)
    foot0, foot1 = lines.common_normal(axes[:, n - 1], axes[:, n])
    normal = foot1 - foot0
    assert np.all(np.linalg.norm(normal, axis=1) > 1e-3)     # the axes do not meet
    pose = m.tool_pose(T_VALUES)
    np.testing.assert_allclose(pose.translation(), (foot0 + foot1) / 2, atol=1e-9)
    frame = pose.rotation_matrix()                     # columns: x, y, z of the tool frame
    np.testing.assert_allclose(frame[:, :, 0], normal / np.linalg.norm(normal, axis=1,
                                                                        keepdims=True),
                               atol=1e-9)
    np.testing.assert_allclose(frame[:, :, 2], axes[:, n - 1, :3], atol=1e-9)
    # it is a frame of the tool link: the default tool pose times a constant offset
    np.testing.assert_allclose(pose.array(), (mechanism.tool_pose(T_VALUES) * m.tool).array(),
                               atol=1e-12)


def test_a_user_offset_multiplies_the_default_tool_pose(mechanism):
    matrix = OFFSET.matrix()
    forms = {"dual quaternion": OFFSET, "scaled study": (-2.5 * OFFSET.array()).tolist(),
             "matrix": matrix, "nested lists": matrix.tolist()}
    default = mechanism.tool_pose(T_VALUES)
    for name, form in forms.items():
        m = rebuilt(mechanism, form)
        assert m.tool_frame == "offset", name
        assert_projectively_equal(m.tool, OFFSET, rtol=1e-12)
        pose = m.tool_pose(T_VALUES)
        for k in range(len(T_VALUES)):
            assert_projectively_equal(pose[k], default[k] * OFFSET, rtol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(pose.primal, axis=1), 1.0, atol=1e-14)
        # only the tool frame changes: links and joints stay where they are
        for before, after in zip(mechanism.link_poses(0.8), m.link_poses(0.8)):
            np.testing.assert_array_equal(before.array(), after.array())
        np.testing.assert_array_equal(m.joint_axes(0.8), mechanism.joint_axes(0.8))


def test_set_tool_switches_and_switches_back(mechanism):
    m = rebuilt(mechanism)
    m.set_tool(OFFSET)
    assert m.tool_frame == "offset"
    m.set_tool("common_normal_middle")
    assert m.tool_frame == "common_normal_middle"
    m.set_tool(None)
    assert m.tool_frame == "curve"
    np.testing.assert_array_equal(m.tool_pose(T_VALUES).array(),
                                  mechanism.tool_pose(T_VALUES).array())
    assert m.curve() == mechanism.curve()


def test_the_papers_own_curve_as_tool_frame(bennett, eq2_curve):
    """Eq. 2 is C_monic(t) L (L its leading coefficient): with L as the tool offset the tool
    moves exactly along the paper's polynomial."""
    lead = eq2_curve.leading_coefficient()
    m = RationalMechanism(bennett.factorizations, tool=lead)
    for t in (-3.0, -0.5, 0.0, 0.8, 6.0):
        assert_projectively_equal(m.tool_pose(t), eq2_curve.evaluate(t), rtol=1e-9)
    assert m.curve().degree == eq2_curve.degree
    assert_projectively_equal(m.curve().coeffs.ravel(),
                              np.asarray(eq2_curve.coeffs, dtype=float).ravel(), rtol=1e-9)


@pytest.mark.parametrize("tool", ["common_normal_middle", OFFSET], ids=["middle", "offset"])
def test_curve_is_the_tool_frames_motion_polynomial(mechanism, tool):
    m = rebuilt(mechanism, tool)
    curve = m.curve()
    assert curve.degree == m.num_joints // 2 and not curve.is_monic()
    assert_projectively_equal(curve.leading_coefficient(), m.tool, rtol=1e-12)
    for t in T_VALUES[:-1]:
        assert_projectively_equal(curve.evaluate(t), m.tool_pose(t), rtol=1e-9)


@pytest.mark.parametrize("tool", ["common_normal_middle", OFFSET], ids=["middle", "offset"])
def test_the_tool_path_follows_the_tool_frame(mechanism, tool):
    m = rebuilt(mechanism, tool)
    scale = 40.0
    angles = np.random.default_rng(3).uniform(0.0, 2 * math.pi, 25)
    for point in ((0.0, 0.0, 0.0), (0.3, -0.2, 0.5)):
        nurbs = tool_path_nurbs(m, scale=scale, tool_point=point)
        expected = m.tool_pose(m.t_from_angle(angles)).act_on_point(point) * scale
        found = nurbs.evaluate(nurbs.parameter_from_angle(angles))
        np.testing.assert_allclose(found, expected, atol=1e-9 * scale)
        # and not the path of the default frame
        default = mechanism.tool_pose(mechanism.t_from_angle(angles)).act_on_point(point)
        assert np.abs(found - default * scale).max() > 1e-3 * scale


@pytest.mark.parametrize("tool", ["common_normal_middle", OFFSET], ids=["middle", "offset"])
def test_the_motion_table_follows_the_tool_frame(mechanism, tool):
    m = rebuilt(mechanism, tool)
    scale = 40.0
    tool_point = np.array([4.0, -8.0, 2.0])           # mm, in the tool frame
    table = motion_table(m, 73, scale, tool_point)
    theta = np.radians(table.column("driving_angle"))

    def position(angles):
        pose = m.tool_pose(np.asarray(m.t_from_angle(angles)))
        return pose.act_on_point(np.broadcast_to(tool_point / scale, (len(angles), 3))) * scale

    np.testing.assert_allclose(np.stack([table.column(c) for c in "xyz"], axis=1),
                               position(theta), atol=1e-9 * scale)
    quaternion = np.stack([table.column(c) for c in ("qw", "qx", "qy", "qz")], axis=1)
    primal = m.tool_pose(table.column("t")).primal
    np.testing.assert_allclose(np.abs((quaternion * primal).sum(axis=1)), 1.0, atol=1e-12)
    step = 1e-5
    central = np.linalg.norm(position(theta + step) - position(theta - step), axis=1) / (
        2 * step) * math.pi / 180
    speed = table.column("tool_speed")
    np.testing.assert_allclose(speed, central, rtol=0, atol=1e-6 * speed.max())


# --- the file ---------------------------------------------------------------------------------

@pytest.mark.parametrize("tool", [None, "common_normal_middle", OFFSET],
                         ids=["curve", "middle", "offset"])
def test_the_file_keeps_the_tool_frame(mechanism, tool, tmp_path):
    m = rebuilt(mechanism, tool)
    data = m.to_dict()
    assert data["version"] == FILE_VERSION == 4
    if tool is None:
        assert "tool" not in data
    elif tool == "common_normal_middle":
        assert data["tool"] == {"frame": "common_normal_middle"}
    else:
        assert data["tool"]["frame"] == "offset" and len(data["tool"]["offset"]) == 8
    path = tmp_path / "m.json"
    m.save(path)
    back = RationalMechanism.from_saved_file(path)
    assert back.tool_frame == m.tool_frame
    np.testing.assert_array_equal(back.tool.array(), m.tool.array())
    np.testing.assert_array_equal(back.tool_pose(T_VALUES).array(),
                                  m.tool_pose(T_VALUES).array())
    again = tmp_path / "again.json"
    back.save(again)
    assert again.read_bytes() == path.read_bytes()


@pytest.mark.parametrize("version", [1, 2, 3])
def test_older_files_load_with_the_default_tool_frame(mechanism, version):
    data = rebuilt(mechanism, OFFSET).to_dict()
    assert "tool" in data
    data["version"] = version
    if version == 1:
        del data["physical_model"]
    back = RationalMechanism.from_dict(json.loads(json.dumps(data)))
    assert back.tool_frame == "curve"
    np.testing.assert_array_equal(back.tool_pose(T_VALUES).array(),
                                  mechanism.tool_pose(T_VALUES).array())
    assert back.to_dict()["version"] == FILE_VERSION and "tool" not in back.to_dict()


BAD_SECTIONS = {
    "not-an-object": (["offset"], "JSON object"),
    "unknown-frame": ({"frame": "flange"}, "unknown frame"),
    "no-frame": ({}, "unknown frame"),
    "unknown-field": ({"frame": "common_normal_middle", "offset": [1, 0, 0, 0, 0, 0, 0, 0]},
                      "unknown field"),
    "short-offset": ({"frame": "offset", "offset": [1.0, 0, 0]}, "8 numbers"),
    "text-offset": ({"frame": "offset", "offset": ["1", 0, 0, 0, 0, 0, 0, 0]}, "8 numbers"),
    "bool-offset": ({"frame": "offset", "offset": [True, 0, 0, 0, 0, 0, 0, 0]}, "8 numbers"),
    "off-quadric": ({"frame": "offset", "offset": [1.0, 0, 0, 0, 1.0, 0, 0, 0]}, "Study"),
    "zero-primal": ({"frame": "offset", "offset": [0, 0, 0, 0, 0, 1, 0, 0]}, "primal"),
}


@pytest.mark.parametrize("name", BAD_SECTIONS, ids=list(BAD_SECTIONS))
def test_bad_tool_sections_are_refused(bennett, name, tmp_path):
    section, message = BAD_SECTIONS[name]
    data = bennett.to_dict()
    data["tool"] = section
    with pytest.raises(ValueError, match=message):
        RationalMechanism.from_dict(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ValueError, match="bad.json"):
        RationalMechanism.from_saved_file(path)


BAD_TOOLS = {
    "unknown-name": "flange",
    "short": [1.0, 0, 0, 0, 0, 0, 0],
    "zero-primal": [0.0, 0, 0, 0, 0, 1.0, 0, 0],
    "off-quadric": [1.0, 0, 0, 0, 1.0, 0, 0, 0],
    "nan": [1.0, math.nan, 0, 0, 0, 0, 0, 0],
    "two-poses": [[1.0, 0, 0, 0, 0, 0, 0, 0]] * 2,
    "not-a-rotation": np.diag([1.0, 2.0, 1.0, 1.0]),
    "3x3": np.eye(3),
    "bools": [True] + [False] * 7,
    "object": object(),
}


@pytest.mark.parametrize("name", BAD_TOOLS, ids=list(BAD_TOOLS))
def test_bad_tools_are_refused(bennett, name):
    with pytest.raises(ValueError):
        RationalMechanism(bennett.factorizations, tool=BAD_TOOLS[name])
    m = rebuilt(bennett, OFFSET)
    with pytest.raises(ValueError):
        m.set_tool(BAD_TOOLS[name])
    assert m.tool_frame == "offset"                    # unchanged after a refusal
    assert_projectively_equal(m.tool, OFFSET, rtol=1e-12)
