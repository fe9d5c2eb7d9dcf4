# SPDX-License-Identifier: GPL-3.0-or-later
"""Parametric synthesis in the feature tree: Pose objects drive a mechanism.

* make_pose(placement): a Pose (Part::FeaturePython with the attach extension) whose
  Placement is one task pose of the tool frame, in mm, in the base frame; shown as a small
  coordinate frame (x red, y green, z blue) with its number.  It can be moved with the
  Transform dragger or attached to other geometry like any placed object.  Poses live in a
  group labelled "Poses" (numbered from 1 in the group's order).
* make_synthesis(poses): a Synthesis feature (App::FeaturePython) linked to 2, 3 or 4 Poses,
  and the mechanism document it drives (mechanism_document.make_mechanism).  On every
  recompute after a pose, Family, Lambda, CollisionFree or Margin changed it interpolates
  the poses (3: the Bennett motion; 4: member Lambda of cubic family Family), factorizes,
  and writes the new linkage into its mechanism (mechanism_document.apply_design): Design
  sheet, links, Motion, tool path, joint axes.  The mechanism's Scale (mm per unit) is that
  of the poses, fixed at creation: the tool frame passes through the Pose placements.
  Bad poses (no motion through them, no real factorization) make only the Synthesis
  invalid, with the message; the mechanism stays as it was.

Recompute order: the Design sheet's synthesis_family and synthesis_lambda cells are
expressions of the Synthesis, so the sheet (and everything bound to it or to the Motion)
comes after it in every recompute; the Synthesis names its Motion (MotionName) instead of
linking to it, which would close a cycle.
"""

import numpy as np

import FreeCAD as App
import Part

from kinematics.bodies import link_dimensions
from kinematics.collision_free import collision_free_design
from kinematics.solution_explorer import explore_solutions as explore_pose_solutions

from .clearance_doc import sheet_physical_parameters
from .link_geometry import link_solid
from .mechanism_document import (MOTION_TYPE, PREFERENCE, apply_design, design_sheet,
                                 make_mechanism, tool_frame_shape)
from . import preferences
from .proxies import (DesignError, FeatureProxy, IconViewProvider, proxy_type,
                      restore_traceback_limit)
from .undo import transaction
from .workflow import (curve_path, interpolate_poses, mechanism_from_poses,
                       poses_from_placements)

__all__ = ["make_pose", "make_synthesis", "explore_solutions", "poses_group",
           "synthesis_of", "synthesis_motion", "set_preview", "preview_points",
           "tool_path_points", "current_curve", "POSE_TYPE", "SYNTHESIS_TYPE",
           "POSE_FRAME_SIZE"]

POSE_TYPE = "RationalLinkages::Pose"
SYNTHESIS_TYPE = "RationalLinkages::Synthesis"
#: Default axis length (mm) of a Pose's frame.
POSE_FRAME_SIZE = 20.0
#: The label of the group that holds the Poses, and the property that marks it.
POSES_LABEL = "Poses"
POSES_MARKER = "TaskPoses"
#: Colour of a Synthesis's preview of the tool path.
PREVIEW_COLOR = (0.95, 0.55, 0.0)
#: Axis colours of a Pose's frame (x, y, z).
AXIS_COLORS = [(0.85, 0.1, 0.1), (0.1, 0.65, 0.1), (0.1, 0.2, 0.9)]


# --- Pose --------------------------------------------------------------------------------

class ViewProviderPose(IconViewProvider):
    """A Pose's view: its frame with coloured axes, and its number beside the origin
    (shown and hidden with the Pose: under a switch that follows its Visibility)."""

    ICON = "Pose.svg"

    def attach(self, vobj):
        super().attach(vobj)
        from pivy import coin
        self._label = coin.SoSeparator()
        self._offset = coin.SoTranslation()
        color = coin.SoBaseColor()
        color.rgb.setValue(0.1, 0.1, 0.1)
        self._text = coin.SoText2()
        for node in (color, self._offset, self._text):
            self._label.addChild(node)
        self._label_switch = coin.SoSwitch()
        self._label_switch.addChild(self._label)
        vobj.RootNode.addChild(self._label_switch)
        self._update_label(vobj.Object)
        self._show_label(vobj)

    def _show_label(self, vobj):
        if hasattr(self, "_label_switch"):
            self._label_switch.whichChild = 0 if vobj.Visibility else -1

    def onChanged(self, vobj, prop):  # noqa: N802 - FreeCAD's name
        if prop == "Visibility":
            self._show_label(vobj)

    def _update_label(self, obj):
        if not hasattr(self, "_text") or not hasattr(obj, "Index"):
            return
        size = float(obj.FrameSize.Value)
        self._offset.translation.setValue(0.15 * size, 0.15 * size, 0.15 * size)
        self._text.string.setValue(str(obj.Index))

    def updateData(self, obj, prop):
        if prop in ("Index", "FrameSize"):
            self._update_label(obj)
        elif prop == "Shape" and len(obj.Shape.Edges) == 3:
            obj.ViewObject.LineColorArray = AXIS_COLORS


class PoseFeature(FeatureProxy):
    """Proxy of a Pose (Part::FeaturePython, attachable): a task pose of the tool frame."""

    TYPE = POSE_TYPE
    VIEW_PROVIDER = ViewProviderPose

    @staticmethod
    def add_properties(obj):
        if not hasattr(obj, "Index"):
            obj.addProperty("App::PropertyInteger", "Index", "Pose",
                            "number of this pose in its Poses group (from 1)")
        obj.setEditorMode("Index", 1)
        if not hasattr(obj, "FrameSize"):
            obj.addProperty("App::PropertyLength", "FrameSize", "Pose",
                            "axis length of the frame drawn")
            obj.FrameSize = POSE_FRAME_SIZE
        if not obj.hasExtension("Part::AttachExtension"):
            obj.addExtension("Part::AttachExtensionPython")

    def execute(self, obj):
        """The frame's shape; only a FrameSize change rebuilds it (the attacher has placed
        the object already)."""
        size = float(obj.FrameSize.Value)
        if (size,) == getattr(self, "_built_key", None) and not obj.Shape.isNull():
            return
        if not size > 0:
            raise DesignError(f"{obj.Label}: FrameSize must be positive")
        placement = obj.Placement
        obj.Shape = tool_frame_shape(size)
        obj.Placement = placement
        self._built_key = (size,)


def poses_group(doc, create=False):
    """The group (labelled "Poses", marked by its property TaskPoses) that holds the Pose
    objects of `doc` (created if `create`), or None."""
    for obj in doc.Objects:
        if obj.TypeId == "App::DocumentObjectGroup" and hasattr(obj, POSES_MARKER):
            return obj
    if not create:
        return None
    group = doc.addObject("App::DocumentObjectGroup", "Poses")
    group.Label = POSES_LABEL
    group.addProperty("App::PropertyBool", POSES_MARKER, "Poses",
                      "this group holds the task poses of a synthesis")
    setattr(group, POSES_MARKER, True)
    group.setEditorMode(POSES_MARKER, 2)
    return group


def _placement(value):
    """An App.Placement from a Placement, a Matrix or a Pose-like object with a Placement."""
    if isinstance(value, App.Placement):
        return App.Placement(value)
    if isinstance(value, App.Matrix):
        return App.Placement(value)
    placement = getattr(value, "Placement", None)
    if isinstance(placement, App.Placement):
        return App.Placement(placement)
    raise ValueError(f"a pose must be a FreeCAD Placement, a Matrix or an object with a "
                     f"Placement, got {type(value).__name__}")


def make_pose(placement, doc=None, size=None):
    """A Pose object at `placement` (App.Placement or Matrix, mm) in the document's "Poses"
    group, numbered after the poses there; `size` the frame's axis length (mm, default
    POSE_FRAME_SIZE).  One undo step; returns the Pose."""
    placement = _placement(placement)
    size = POSE_FRAME_SIZE if size is None else float(size)
    if not size > 0:
        raise ValueError(f"the frame size must be a positive number of mm, got {size}")
    doc = doc or App.ActiveDocument or App.newDocument("Synthesis")
    with transaction(doc, "Create pose"):
        group = poses_group(doc, create=True)
        pose = doc.addObject("Part::FeaturePython", "Pose")
        PoseFeature(pose)
        number = 1 + sum(1 for o in group.Group if proxy_type(o) == POSE_TYPE)
        pose.Index = number
        pose.Label = f"Pose {number}"
        pose.FrameSize = size
        pose.Placement = placement
        group.addObject(pose)
        pose.Visibility = True
        if App.GuiUp:
            ViewProviderPose(pose.ViewObject)
            pose.ViewObject.LineWidth = 3.0
        doc.recompute()
    return pose


# --- Synthesis ---------------------------------------------------------------------------

class ViewProviderSynthesis(IconViewProvider):
    """A Synthesis's view: a preview polyline (orange, dashed) of the tool path of the
    motion through its poses as they are now, redrawn while a pose is dragged (before any
    recompute), or of another member (set_preview)."""

    ICON = "Synthesis.svg"

    def attach(self, vobj):
        super().attach(vobj)
        from pivy import coin
        root = coin.SoSeparator()
        style = coin.SoDrawStyle()
        style.lineWidth = 2.0
        style.linePattern = 0xF0F0
        color = coin.SoBaseColor()
        color.rgb.setValue(*PREVIEW_COLOR)
        self.coordinates = coin.SoCoordinate3()
        self._lines = coin.SoLineSet()
        for node in (style, color, self.coordinates, self._lines):
            root.addChild(node)
        vobj.addDisplayMode(root, "Preview")
        _watch_poses()

    def getDisplayModes(self, vobj):
        return ["Preview"]

    def getDefaultDisplayMode(self):
        return "Preview"

    def setDisplayMode(self, mode):
        return mode

    def show_points(self, points):
        """Draw the polyline through `points` ((M, 3) mm; empty: nothing)."""
        points = [tuple(float(c) for c in p) for p in points]
        self.coordinates.point.setNum(len(points))
        if points:
            self.coordinates.point.setValues(0, len(points), points)
        self._lines.numVertices.setValue(len(points))

    def points(self):
        """The preview polyline's points ((M, 3) mm)."""
        return np.array([tuple(v) for v in self.coordinates.point.getValues()], dtype=float) \
            .reshape(-1, 3)


class SynthesisFeature(FeatureProxy):
    """Proxy of the Synthesis feature (App::FeaturePython): poses -> motion -> mechanism."""

    TYPE = SYNTHESIS_TYPE
    VIEW_PROVIDER = ViewProviderSynthesis

    @staticmethod
    def add_properties(obj):
        props = (("Poses", "App::PropertyLinkList", "Synthesis",
                  "the 2, 3 or 4 Pose objects (in order: the first is reached at home)"),
                 ("Family", "App::PropertyInteger", "Synthesis",
                  "4 poses: which of the (one or two) families of cubic motions, from 0"),
                 ("Lambda", "App::PropertyFloat", "Synthesis",
                  "4 poses: the member of the family (the family parameter lambda)"),
                 ("CollisionFree", "App::PropertyBool", "Synthesis",
                  "search collision-free connection points on every recompute"),
                 ("Margin", "App::PropertyLength", "Synthesis",
                  "clearance every pair of printed parts keeps when CollisionFree"),
                 ("MotionName", "App::PropertyString", "Synthesis",
                  "name of the Motion driver of the mechanism this feature drives"),
                 ("Status", "App::PropertyString", "Synthesis",
                  "what the last recompute did"))
        for name, type_name, group, tooltip in props:
            if not hasattr(obj, name):
                obj.addProperty(type_name, name, group, tooltip)
        for name in ("MotionName", "Status"):
            obj.setEditorMode(name, 1)

    def execute(self, obj):
        """Interpolate, factorize, update the mechanism; ValueError -> DesignError (only
        this object invalid, the mechanism untouched)."""
        restore_traceback_limit()
        try:
            motion = synthesis_motion(obj)
            key = (tuple(tuple(_placement(p).toMatrix().A) for p in obj.Poses),
                   int(obj.Family), float(obj.Lambda), bool(obj.CollisionFree),
                   float(obj.Margin.Value), motion.MechanismData)
            if key == getattr(self, "_built_key", None):
                return
            mechanism, design = synthesize(obj, motion)
            apply_design(motion, mechanism, design)
        except ValueError as exc:
            obj.Status = f"error: {exc}"
            raise DesignError(f"{obj.Label}: {exc}") from None
        obj.Status = status_text(obj, mechanism, design)
        self._built_key = key[:-1] + (motion.MechanismData,)
        set_preview(obj)


def synthesis_motion(obj):
    """The Motion driver a Synthesis feature drives; ValueError if it was deleted."""
    motion = obj.Document.getObject(obj.MotionName) if obj.MotionName else None
    if motion is None or proxy_type(motion) != MOTION_TYPE:
        raise ValueError(f"its mechanism's Motion driver {obj.MotionName!r} was deleted")
    return motion


def _pose_placements(obj):
    poses = list(obj.Poses)
    if len(poses) not in (2, 3, 4):
        raise ValueError(f"needs 2, 3 or 4 poses, has {len(poses)}")
    bad = [p.Label for p in poses if p.isValid() is False]
    if bad:
        raise ValueError(f"invalid pose object(s): {', '.join(bad)}")
    return [_placement(p) for p in poses]


def synthesize(obj, motion):
    """(RationalMechanism, MechanismDesign at the Motion's Scale) of a Synthesis feature's
    poses, family and lambda; with CollisionFree, collision-free connection points (the
    Design sheet's joint length and physical cells).  ValueError with the reason."""
    placements = _pose_placements(obj)
    scale = float(motion.Scale)
    poses, _ = poses_from_placements(placements, unit=scale)
    mechanism, _ = mechanism_from_poses(poses, int(obj.Family), float(obj.Lambda))
    sheet = design_sheet(motion)
    joint_length = float(sheet.get("joint_length").Value)
    physical = sheet_physical_parameters(sheet)
    if obj.CollisionFree:
        found = collision_free_design(mechanism, scale, physical,
                                      margin=float(obj.Margin.Value),
                                      joint_length=joint_length)
        mechanism.set_connection_points(found.connection_points / scale)
        design = mechanism.get_design(scale, None)
    else:
        design = mechanism.get_design(scale, joint_length)
    _check_links_build(design, physical)
    return mechanism, design


def _check_links_build(design, physical):
    """ValueError naming the first link whose solid the design would not give (e.g. a bore
    that cuts its arm in two), so that the mechanism is left as it was instead of with a
    broken link."""
    for i, dim in enumerate(link_dimensions(design.dh, design.connection_points, physical)):
        try:
            link_solid(dim)
        except (ValueError, Part.OCCError) as exc:
            raise ValueError(f"with these poses Link{i} would be broken ({exc}); the "
                             "mechanism is left as it was: turn on CollisionFree, or "
                             "move the pose less") from None


def status_text(obj, mechanism, design):
    """One line: what the Synthesis built."""
    what = (f"family {obj.Family}, lambda {obj.Lambda:g}" if len(obj.Poses) == 4
            else "the Bennett motion of 3 poses")
    size = sum(abs(d) + abs(a) for d, a, _ in design.dh)
    return (f"{mechanism.num_joints}R linkage through {len(obj.Poses)} poses ({what}); "
            f"sum of |a_i| + |d_i| {size:.1f} mm"
            + ("; collision-free" if obj.CollisionFree else ""))


def tool_path_points(curve, scale, samples=241):
    """(samples, 3) points (mm) of the tool origin's path under a motion curve over its
    whole parameter range, `scale` mm per unit."""
    return curve_path(curve, samples) * float(scale)


def current_curve(synthesis):
    """The motion curve through a Synthesis's poses as they are now (no recompute), at its
    Family and Lambda; ValueError with the reason."""
    motion = synthesis_motion(synthesis)
    poses, _ = poses_from_placements(_pose_placements(synthesis), unit=float(motion.Scale))
    return interpolate_poses(poses, int(synthesis.Family), float(synthesis.Lambda))


def set_preview(synthesis, points=None):
    """GUI: draw `points` ((M, 3) mm, e.g. tool_path_points of another member) as the
    Synthesis's preview; None: the tool path through its poses as they are now (nothing
    while they admit no motion).  No-op headless."""
    vobj = getattr(synthesis, "ViewObject", None) if App.GuiUp else None
    provider = getattr(vobj, "Proxy", None)
    if not isinstance(provider, ViewProviderSynthesis) or not hasattr(provider, "coordinates"):
        return
    if points is None:
        try:
            points = tool_path_points(current_curve(synthesis),
                                      synthesis_motion(synthesis).Scale)
        except ValueError:
            points = ()
    provider.show_points(points)


def preview_points(synthesis):
    """GUI: the points ((M, 3) mm) the Synthesis's preview draws now; None headless."""
    vobj = getattr(synthesis, "ViewObject", None) if App.GuiUp else None
    provider = getattr(vobj, "Proxy", None)
    if not isinstance(provider, ViewProviderSynthesis) or not hasattr(provider, "coordinates"):
        return None
    return provider.points()


class _PoseWatcher:
    """Document observer (GUI): a Pose's Placement change redraws the previews of the
    Synthesis features that use it, at once (interpolation takes milliseconds)."""

    def slotChangedObject(self, obj, prop):
        if prop != "Placement" or proxy_type(obj) != POSE_TYPE:
            return
        for synthesis in obj.Document.Objects:
            if proxy_type(synthesis) == SYNTHESIS_TYPE and \
                    any(p.Name == obj.Name for p in synthesis.Poses):
                set_preview(synthesis)


_WATCHER = []


def _watch_poses():
    if not _WATCHER:
        _WATCHER.append(_PoseWatcher())
        App.addDocumentObserver(_WATCHER[0])


def synthesis_of(motion):
    """The Synthesis feature that drives a Motion driver, or None."""
    return next((o for o in motion.Document.Objects if proxy_type(o) == SYNTHESIS_TYPE
                 and o.MotionName == motion.Name), None)


def _add_synthesis_cells(sheet, synthesis):
    """Rows "synthesis_family" and "synthesis_lambda" below the sheet's last row: expressions
    of the Synthesis (they show where the design comes from and order the recompute)."""
    row = int("".join(ch for ch in sheet.getCellFromAlias("bed_z") if ch.isdigit())) + 2
    sheet.set(f"A{row}", "Synthesis")
    for k, (alias, prop, text) in enumerate(
            (("synthesis_family", "Family", "family of the motion (the Synthesis feature)"),
             ("synthesis_lambda", "Lambda", "member of the family (the Synthesis feature)"))):
        r = row + 1 + k
        sheet.set(f"A{r}", alias)
        sheet.set(f"B{r}", f"={synthesis.Name}.{prop}")
        sheet.setAlias(f"B{r}", alias)
        sheet.set(f"C{r}", text)


def make_synthesis(poses, family=0, lam=0.0, doc=None, collision_free=False,
                   margin=PREFERENCE, unit=None):
    """A Synthesis feature over `poses` (2, 3 or 4 Pose objects; Placements or Matrices, mm,
    become Pose objects first) and the mechanism it drives, in one undo step.

    The mechanism's scale is `unit` (mm per unit of the kinematics; None: the largest
    distance between two pose origins, poses_from_placements), so that its tool frame
    passes through the placements.  family and lam pick the member for 4 poses (see
    kinematics.interpolation); collision_free=True searches connection points keeping
    `margin` mm (default: the user's preference) on every recompute.  Returns the
    Synthesis; its MotionName names the Motion driver.  ValueError (the document as it
    was) when the poses admit no mechanism."""
    poses = list(poses)
    doc = doc or next((p.Document for p in poses if proxy_type(p) == POSE_TYPE), None) or \
        App.ActiveDocument or App.newDocument("Synthesis")
    margin = preferences.defaults()["margin"] if margin is PREFERENCE else float(margin)
    with transaction(doc, "Create synthesis"):
        pose_objects = [p if proxy_type(p) == POSE_TYPE else make_pose(p, doc)
                        for p in poses]
        placements = [_placement(p) for p in pose_objects]
        if len(placements) not in (2, 3, 4):
            raise ValueError(f"a synthesis needs 2, 3 or 4 poses, got {len(placements)}")
        kinematic_poses, unit = poses_from_placements(placements, unit)
        mechanism, _ = mechanism_from_poses(kinematic_poses, family, lam)
        motion = make_mechanism(mechanism, doc, scale=unit, collision_free=collision_free,
                                margin=margin)
        synthesis = doc.addObject("App::FeaturePython", "Synthesis")
        synthesis.Label = "Synthesis"
        SynthesisFeature(synthesis)
        synthesis.Poses = pose_objects
        synthesis.Family = int(family)
        synthesis.Lambda = float(lam)
        synthesis.CollisionFree = bool(collision_free)
        synthesis.Margin = margin
        synthesis.MotionName = motion.Name
        _add_synthesis_cells(design_sheet(motion), synthesis)
        if App.GuiUp:
            ViewProviderSynthesis(synthesis.ViewObject)
        doc.recompute()
        if synthesis.State and "Invalid" in synthesis.State:
            raise ValueError(synthesis.Status)
    return synthesis


def explore_solutions(poses, samples=200, unit=None, clearance=False):
    """The solution explorer of 4 poses (Pose objects, Placements or Matrices in mm, or a
    Synthesis feature: its poses at its mechanism's scale): `samples` members of both
    families of cubic motions sampled over lambda, with factorizability, size, driving
    rotation and fairness per member (kinematics.solution_explorer.explore_solutions;
    sizes in mm at `unit` mm per unit, default as make_synthesis).  Returns its
    SolutionTable."""
    if proxy_type(poses) == SYNTHESIS_TYPE:
        unit = float(synthesis_motion(poses).Scale)
        poses = list(poses.Poses)
    placements = [_placement(p) for p in poses]
    kinematic_poses, unit = poses_from_placements(placements, unit)
    return explore_pose_solutions(kinematic_poses, samples=samples, scale=unit,
                                  clearance=clearance)
