# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 15, items 2 and 3, headless: the tool frame chosen when building a mechanism (the
ToolFrame, the tool path and the tool-path BSpline follow it), and inverse kinematics on the
motion from a FreeCAD Placement (nearest_motion_pose, go_to_pose)."""

import math

import numpy as np
import pytest

import FreeCAD as App
import Part

import freecad_rl
from freecad_rl.mechanism_document import pose_placement, tool_offset
from freecad_rl.workflow import go_to_pose, nearest_motion_pose

SCALE = 200.0


def _tool_frame(doc, motion):
    return doc.getObject(motion.ToolFrameName)


@pytest.mark.parametrize("tool", ["common_normal_middle", "placement"])
def test_the_tool_frame_follows_the_choice(doc, bennett, tool):
    offset = App.Placement(App.Vector(10, -5, 20), App.Rotation(App.Vector(1, 1, 0), 30))
    motion = freecad_rl.make_mechanism(bennett, doc, scale=SCALE,
                                       tool=offset if tool == "placement" else tool)
    mechanism = motion.Proxy.mechanism(motion)
    reference = bennett.__class__.from_dict(bennett.to_dict())
    reference.set_tool(tool_offset(offset, SCALE) if tool == "placement" else tool)
    assert mechanism.tool_frame == reference.tool_frame
    frame = _tool_frame(doc, motion)
    for angle in (0.0, 77.0, 200.0):
        freecad_rl.set_angle(doc, angle)
        t = mechanism.t_from_angle(math.radians(angle))
        want = pose_placement(reference.tool_pose(t), SCALE)
        assert (frame.Placement.Base - want.Base).Length < 1e-9 * SCALE
        # and it differs from the default frame C(t)
        default = pose_placement(bennett.tool_pose(t), SCALE)
        assert (frame.Placement.Base - default.Base).Length > 1.0
    # the BSpline of the tool path passes through the chosen tool origin
    curve = freecad_rl.make_tool_path_curve(doc)
    for angle in (15.0, 190.0):
        t = mechanism.t_from_angle(math.radians(angle))
        point = App.Vector(*(reference.tool_pose(t).translation() * SCALE))
        assert curve.Shape.distToShape(Part.Vertex(point))[0] < 1e-6 * SCALE
    # a file keeps it
    again = bennett.__class__.from_dict(mechanism.to_dict())
    assert again.tool_frame == reference.tool_frame


def test_a_placement_tool_needs_a_scale(doc, bennett):
    with pytest.raises(ValueError, match="scale="):
        freecad_rl.make_mechanism(bennett, doc, tool=App.Placement())


def test_go_to_a_placement_on_and_off_the_motion(doc, bennett):
    motion = freecad_rl.make_mechanism(bennett, doc, scale=SCALE)
    mechanism = motion.Proxy.mechanism(motion)
    rng = np.random.default_rng(15)
    frame = _tool_frame(doc, motion)
    for angle in rng.uniform(0, 360, 5):
        target = pose_placement(mechanism.tool_pose(mechanism.t_from_angle(
            math.radians(angle))), SCALE)
        found = go_to_pose(doc, target)
        assert found.distance < 1e-9
        assert math.degrees(found.angle) == pytest.approx(angle, abs=1e-7)
        assert (frame.Placement.Base - target.Base).Length < 1e-7 * SCALE
        assert float(motion.Angle) == pytest.approx(angle, abs=1e-7)
    # 5 mm beside the motion: the nearest pose is found, about 5 mm away
    target = pose_placement(mechanism.tool_pose(mechanism.t_from_angle(1.0)), SCALE)
    target.Base = target.Base + App.Vector(0, 0, 5)
    found = nearest_motion_pose(doc, target)
    assert 0 < found.translation_distance <= 5.0 + 1e-9

    def metric(placement):   # the documented one: 4 sin^2(phi / 2) + (dx / length)^2
        phi = target.Rotation.inverted().multiply(placement.Rotation).Angle
        dx = (placement.Base - target.Base).Length / found.length
        return math.sqrt(4 * math.sin(phi / 2) ** 2 + dx ** 2)
    sampled = [metric(pose_placement(mechanism.tool_pose(mechanism.t_from_angle(a)), SCALE))
               for a in np.linspace(0, 2 * math.pi, 2001)]
    assert found.distance <= min(sampled) + 1e-12
    assert found.distance == pytest.approx(metric(pose_placement(found.pose, SCALE)), rel=1e-9)
