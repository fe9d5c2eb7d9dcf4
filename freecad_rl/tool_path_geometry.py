# SPDX-License-Identifier: GPL-3.0-or-later
"""The tool path and tool poses of a mechanism as geometry for other workbenches.

* make_tool_path_curve: a Part::FeaturePython labelled "ToolPathCurve" whose Shape is one
  closed edge, the exact rational B-spline of the tool origin over the full cycle
  (kinematics.tool_path_curve), in mm.  It links to the mechanism's Motion driver and is
  rebuilt on recompute from the driver's kinematics and scale (Motion.MechanismData,
  Motion.Scale: what places the links), so it follows any change of them.
* make_pose_frames: a group labelled "Tool frames" of small coordinate frames (Part::Feature,
  three axis lines x, y, z) whose Placements are the tool frame at equally spaced driving
  angles, in mm; each has its angle in degrees (property Angle) and label ("ToolFrame_030deg").

Both live in the mechanism's Assembly, as the tool path and the tool frame do: their
coordinates are the base link's frame, which is the Assembly's.
"""

import math

import FreeCAD as App
import Part

from kinematics.limits import real_number
from kinematics.tool_path_curve import tool_path_nurbs

from .mechanism_document import (MOTION_TYPE, current_mechanism, home_extent,
                                 invalid_objects, mechanism_assembly, pose_placement,
                                 same_object, tool_frame_shape)
from .proxies import (DesignError, FeatureProxy, IconViewProvider, proxy_type,
                      restore_traceback_limit)
from .undo import transaction

__all__ = ["make_tool_path_curve", "make_pose_frames", "tool_path_curve_of",
           "pose_frames_of", "nurbs_curve", "TOOL_PATH_CURVE_TYPE", "MAX_POSE_FRAMES",
           "FRAME_FRACTION"]

TOOL_PATH_CURVE_TYPE = "RationalLinkages::ToolPathCurve"
#: Most pose frames of one group (one per degree of the driving angle).
MAX_POSE_FRAMES = 360
#: Axis length of a pose frame: this fraction of the linkage's size (its home line model's
#: largest extent, mechanism_document.home_extent, in mm).
FRAME_FRACTION = 0.08
#: The group property that names the Motion driver a "Tool frames" group belongs to.
POSES_OF = "PoseFramesOf"
#: The label of make_pose_frames' group.
TOOL_FRAMES_LABEL = "Tool frames"


def nurbs_curve(nurbs):
    """Part.BSplineCurve of a kinematics.tool_path_curve.ToolPathNurbs (same parameter)."""
    curve = Part.BSplineCurve()
    curve.buildFromPolesMultsKnots([App.Vector(*map(float, p)) for p in nurbs.poles],
                                   [int(m) for m in nurbs.multiplicities],
                                   [float(k) for k in nurbs.knots], nurbs.periodic,
                                   nurbs.degree, [float(w) for w in nurbs.weights])
    return curve


class ViewProviderToolPathCurve(IconViewProvider):
    ICON = "ToolPathCurve.svg"


class ToolPathCurve(FeatureProxy):
    """Proxy of the tool-path curve (Part::FeaturePython): the exact B-spline of the tool
    origin of its Motion driver's mechanism, in the base frame, mm."""

    TYPE = TOOL_PATH_CURVE_TYPE
    VIEW_PROVIDER = ViewProviderToolPathCurve

    @staticmethod
    def add_properties(obj):
        if not hasattr(obj, "Motion"):
            obj.addProperty("App::PropertyLink", "Motion", "ToolPath",
                            "the Motion driver whose tool origin this curve follows")
        obj.setEditorMode("Motion", 1)

    def execute(self, obj):
        """Rebuild the curve when the driver's kinematics or scale changed; a missing
        driver or bad data is a DesignError (one line, the object invalid)."""
        restore_traceback_limit()
        motion = obj.Motion
        try:
            if motion is None or proxy_type(motion) != MOTION_TYPE:
                raise ValueError(f"{obj.Label}: its Motion driver was deleted")
            scale = float(motion.Scale)
            if not (math.isfinite(scale) and scale > 0):
                raise ValueError(f"{obj.Label}: {motion.Label}.Scale must be a positive "
                                 f"number, got {scale}")
            key = (motion.MechanismData, scale)
            if key == getattr(self, "_built_key", None) and not obj.Shape.isNull():
                return      # the angle changed: the path stays
            mechanism = motion.Proxy.mechanism(motion)
            edge = nurbs_curve(tool_path_nurbs(mechanism, scale)).toShape()
        except ValueError as exc:
            raise DesignError(str(exc)) from None
        except Part.OCCError as exc:
            raise DesignError(f"{obj.Label}: OCC could not build the B-spline ({exc})") \
                from None
        placement = obj.Placement
        obj.Shape = edge
        obj.Placement = placement
        self._built_key = key


def _document_and_motion(doc, motion):
    """(doc, motion) of the arguments, checked: the mechanism complete and up to date
    (current_mechanism); ValueError otherwise."""
    if doc is None:
        doc = motion.Document if motion is not None else App.ActiveDocument
    if doc is None:
        raise ValueError("no document is open")
    if motion is not None and getattr(motion, "Document", None) != doc:
        raise ValueError(f"{getattr(motion, 'Label', motion)!r} is not in document "
                         f"{doc.Label!r}")
    motion, _, _ = current_mechanism(doc, motion)
    return doc, motion


def tool_path_curve_of(motion):
    """The ToolPathCurve of a Motion driver's mechanism, or None."""
    return next((o for o in motion.Document.Objects if proxy_type(o) == TOOL_PATH_CURVE_TYPE
                 and same_object(o.Motion, motion)), None)


def make_tool_path_curve(doc, motion=None):
    """The exact tool-path B-spline of the mechanism of `motion` (None: the document's only
    or selected one) as a parametric ToolPathCurve feature in its Assembly, one undo step;
    an existing one is returned (recomputed), not duplicated.  ValueError for a mechanism
    that is incomplete or out of date (current_mechanism)."""
    doc, motion = _document_and_motion(doc, motion)
    existing = tool_path_curve_of(motion)
    if existing is not None:
        return existing
    with transaction(doc, "Create tool path curve"):
        obj = doc.addObject("Part::FeaturePython", "ToolPathCurve")
        obj.Label = "ToolPathCurve"
        ToolPathCurve(obj)
        obj.Motion = motion
        _add_to_assembly(motion, obj)
        if App.GuiUp:
            ViewProviderToolPathCurve(obj.ViewObject)
            obj.ViewObject.LineColor = (0.9, 0.3, 0.0)
            obj.ViewObject.LineWidth = 2.0
        doc.recompute()
        _check_valid([obj])
    return obj


def _add_to_assembly(motion, obj):
    """Put obj in the mechanism's Assembly (beside the driver in documents without one)."""
    assembly = mechanism_assembly(motion)
    if assembly is not None:
        assembly.addObject(obj)
    obj.Visibility = True     # headless documents must show it when opened in the GUI


def _check_valid(objects):
    bad = invalid_objects(objects)
    if bad:
        raise ValueError("; ".join(f"{label}: {why}" for label, why in bad))


def pose_frames_of(motion):
    """The "Tool frames" group of a Motion driver's pose frames, or None."""
    return next((o for o in motion.Document.Objects if o.TypeId == "App::DocumentObjectGroup"
                 and same_object(getattr(o, POSES_OF, None), motion)), None)


def _frame_count(count):
    value = real_number(count, "the number of pose frames", 1, MAX_POSE_FRAMES)
    if not value.is_integer():
        raise ValueError(f"the number of pose frames must be a whole number, got {value:g}")
    return int(value)


def _frame_label(angle):
    """"ToolFrame_030deg" for whole degrees, else "ToolFrame_051.43deg" (unique: the angles
    are at least a degree apart)."""
    return (f"ToolFrame_{angle:03.0f}deg" if float(angle).is_integer()
            else f"ToolFrame_{angle:06.2f}deg")


def make_pose_frames(doc, count=12, motion=None):
    """A group labelled "Tool frames" (apart from the task poses' group "Poses") of `count`
    (1 to MAX_POSE_FRAMES) coordinate frames whose
    Placements are the tool frame (mm, base frame) at the driving angles 0, 360/count, ...
    degrees; each frame's axes are FRAME_FRACTION of the linkage's size long.  A second
    call replaces the frames of the group it made before.  One undo step; returns the
    group.  ValueError for a bad count or a mechanism that is incomplete or out of date."""
    count = _frame_count(count)
    doc, motion = _document_and_motion(doc, motion)
    mechanism = motion.Proxy.mechanism(motion)
    scale = float(motion.Scale)
    angles = [360.0 * k / count for k in range(count)]
    poses = mechanism.tool_pose(mechanism.t_from_angle([math.radians(a) for a in angles]))
    placements = [pose_placement(poses[k], scale) for k in range(count)]
    shape = tool_frame_shape(FRAME_FRACTION * home_extent(mechanism) * scale)
    with transaction(doc, "Create pose frames"):
        group = pose_frames_of(motion)
        if group is None:
            group = doc.addObject("App::DocumentObjectGroup", "ToolFrames")
            group.addProperty("App::PropertyLink", POSES_OF, "Poses",
                              "the Motion driver whose tool frame these frames are")
            group.setEditorMode(POSES_OF, 1)
            setattr(group, POSES_OF, motion)
            _add_to_assembly(motion, group)
        group.Label = TOOL_FRAMES_LABEL      # also a group made as "Poses" before
        for old in list(group.Group):
            doc.removeObject(old.Name)
        for angle, placement in zip(angles, placements):
            frame = doc.addObject("Part::Feature", "ToolFrame")
            frame.Label = _frame_label(angle)
            frame.addProperty("App::PropertyAngle", "Angle", "Pose",
                              "the driving angle (joint 0, degrees) of this tool pose")
            frame.Angle = angle
            frame.setEditorMode("Angle", 1)
            frame.Shape = shape
            frame.Placement = placement
            group.addObject(frame)
            frame.Visibility = True
            if App.GuiUp:
                frame.ViewObject.LineColor = (0.0, 0.3, 0.9)
                frame.ViewObject.LineWidth = 2.0
        doc.recompute()
        _check_valid(group.Group)
    return group
