# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI commands of the workbench.  Each one collects input (a file dialog or a task panel,
see task_panels) and calls a macro-API function (freecad_rl.workflow, make_mechanism,
files, export); errors are shown in a message box, never as a bare traceback.

Every Activated takes optional arguments so that tests and macros can drive it without
dialogs: a path or folder for the file commands; the panel commands return their task panel,
whose accept()/reject() do what OK/Cancel do.
"""

import os

import FreeCAD as App
import FreeCADGui as Gui

from . import export, mechanism_document, resources, task_panels, undo, workflow
from . import synthesis as rl_synthesis
from .files import open_mechanism_file, save_mechanism_file
from .proxies import proxy_type
from .task_panels import widgets
from .task_panels.animation_export import AnimationExportPanel

MECHANISM_FILTER = "Mechanism files (*.json);;All files (*)"


def _main_window():
    return Gui.getMainWindow()


def _show_error(title, message):
    widgets.show_error(title, message)


def _has_mechanism():
    return bool(mechanism_document.motions(App.ActiveDocument))


def _chosen_motion(doc, title):
    """The Motion driver a command acts on: the selected mechanism's or the document's only
    one; None (after a message box saying why) when there is none or the choice is open."""
    try:
        motion = workflow.find_motion(doc)
    except ValueError as exc:
        _show_error(title, str(exc))
        return None
    if motion is None:
        _show_error(title, "The active document has no Rational Linkages mechanism.")
    return motion


def _document_and_motion(doc, motion, title):
    """(document, Motion driver) a command acts on: the given ones, else the active
    document and its chosen mechanism (_chosen_motion); motion None after a message."""
    doc = doc or App.ActiveDocument
    return doc, motion or _chosen_motion(doc, title)


def _act_busy(title, doc, motion, act):
    """act(doc, motion) on the chosen mechanism (_document_and_motion) with the busy cursor:
    its result, or None after an error (shown in a message box titled `title`)."""
    from PySide import QtCore, QtGui
    doc, motion = _document_and_motion(doc, motion, title)
    if motion is None:
        return None
    QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
    try:
        return act(doc, motion)
    except Exception as exc:  # noqa: BLE001 - shown to the user
        _show_error(title, task_panels.error_text(exc))
        return None
    finally:
        QtGui.QApplication.restoreOverrideCursor()


def _no_panel_open():
    return not Gui.Control.activeDialog()


def _document(doc):
    """`doc`, else the active document; with no document open a new one (as FreeCAD's own
    create commands do), None while a panel is open."""
    if doc is not None or App.ActiveDocument is not None or not _no_panel_open():
        return doc
    return App.newDocument("Mechanism")


def selected_line_model():
    """What 'Save mechanism file' writes (kept for compatibility): see
    workflow.mechanism_source."""
    return workflow.mechanism_source(App.ActiveDocument, Gui.Selection.getSelection())


class _PanelCommand:
    """A command that opens a task panel (one undo step, taken when the panel closes).
    MenuText has an accelerator (&), unique in the workbench's menu."""

    PANEL = None
    NAME = ""

    def _open(self, *args, **kwargs):
        try:
            return task_panels.show_panel(self.PANEL(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - shown to the user
            _show_error(self.NAME, task_panels.error_text(exc))
            return None


# --- new mechanisms ---------------------------------------------------------------------------

class NewFromPolynomialCommand(_PanelCommand):
    """Paste the eight polynomials of C(t); check, factorize, build the mechanism."""

    PANEL = task_panels.PolynomialPanel
    NAME = "New mechanism from a motion polynomial"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("NewFromPolynomial.svg"),
                "MenuText": "New mechanism from a motion &polynomial...",
                "ToolTip": "Type or paste the eight Study parameters of a motion polynomial "
                           "C(t) (or a coefficient table); the Study-quadric check and the "
                           "factorization are shown before the mechanism is built"}

    def IsActive(self):
        return _no_panel_open()

    def Activated(self, polynomials=None, doc=None):
        """Open the panel (returned); without a document, in a new one."""
        return self._open(doc=_document(doc), polynomials=polynomials)


class NewFromPosesCommand(_PanelCommand):
    """2, 3 or 4 poses -> interpolated motion (previewed) -> mechanism."""

    PANEL = task_panels.PosesPanel
    NAME = "New mechanism from poses"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("NewFromPoses.svg"),
                "MenuText": "New mechanism from pos&es...",
                "ToolTip": "Interpolate 2 or 3 poses (Bennett) or 4 poses (6R), typed as Study "
                           "parameters or taken from the selected objects' Placements; "
                           "preview the tool path, pick a solution, build the mechanism"}

    def IsActive(self):
        return _no_panel_open()

    def Activated(self, poses_text=None, doc=None):
        """Open the panel (returned); without a document, in a new one."""
        return self._open(doc=_document(doc), poses_text=poses_text)


# --- working with a mechanism -----------------------------------------------------------------

class _MechanismPanelCommand(_PanelCommand):
    def IsActive(self):
        return _has_mechanism() and _no_panel_open()

    def Activated(self, doc=None, motion=None, **options):
        """Open the panel on `motion`'s mechanism (default: the selected one, or the
        document's only one), with the panel's `options`; returns it (None after an error,
        which is shown)."""
        doc, motion = _document_and_motion(doc, motion, self.NAME)
        if motion is None:
            return None
        return self._open(doc, motion=motion, **options)


class AnimateCommand(_MechanismPanelCommand):
    PANEL = task_panels.AnimatePanel
    NAME = "Animate mechanism"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("Animate.svg"),
                "MenuText": "&Animate mechanism...",
                "ToolTip": "Move the mechanism along its motion: angle slider of the driving "
                           "joint (0-360\N{DEGREE SIGN}), play/pause, speed and loop"}


class ExportAnimationCommand(_MechanismPanelCommand):
    """The Export animation panel (GIF or MP4 of one cycle, progress and Cancel); macros
    call animation.export_animation."""

    PANEL = AnimationExportPanel
    NAME = "Export animation"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("ExportAnimation.svg"),
                "MenuText": "Export a&nimation...",
                "ToolTip": "Render one full turn of the driving joint from the 3D view into "
                           "an animated GIF or an MP4 video (frames, frames per second, "
                           "size, view), with progress and Cancel"}

    def Activated(self, doc=None, motion=None, path=None):
        """Open the panel (returned), its file `path` if given (default: <document>.gif
        beside the document); None after an error, which is shown."""
        return super().Activated(doc, motion, path=path)


class CollisionCheckCommand(_MechanismPanelCommand):
    PANEL = task_panels.CollisionPanel
    NAME = "Collision check"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("CollisionCheck.svg"),
                "MenuText": "&Collision check...",
                "ToolTip": "Certified clearance of the printed parts over the full cycle "
                           "(pairs, angles below the margin, a plot) and the line model's "
                           "self-collisions; move the mechanism to a collision to see the "
                           "links involved"}


class DynamicsStudyCommand(_MechanismPanelCommand):
    """The Dynamics study panel; macros call freecad_rl.dynamics_study."""

    PANEL = task_panels.DynamicsPanel
    NAME = "Dynamics study"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("DynamicsStudy.svg"),
                "MenuText": "Dynam&ics study...",
                "ToolTip": "The torque a motor needs to drive the prototype at a constant "
                           "speed (N\N{MIDDLE DOT}mm and kg\N{MIDDLE DOT}cm), its power, "
                           "the pins' loads and safety factors, the best joint to drive, "
                           "and the Exudyn forward check; plot and CSV"}


class MakeCollisionFreeCommand(_MechanismPanelCommand):
    PANEL = task_panels.CollisionFreePanel
    NAME = "Make collision-free"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("MakeCollisionFree.svg"),
                "MenuText": "Make collision-&free...",
                "ToolTip": "Search connection points so that every pair of printed parts "
                           "keeps a margin (mm) over the full cycle, certified; the new "
                           "Design cells are applied as one undo step and the clearance of "
                           "every pair is listed"}


class EditPhysicalModelCommand(_MechanismPanelCommand):
    PANEL = task_panels.PhysicalModelPanel
    NAME = "Edit physical model"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("EditPhysicalModel.svg"),
                "MenuText": "Edit physical &model...",
                "ToolTip": "Move the connection points cp0_i, cp1_i of the links along their "
                           "joint axes with sliders; the links and the collision status "
                           "follow live"}


class ExportCommand(_MechanismPanelCommand):
    """The Export for printing panel (joint style, bed, plates, folder, progress); with a
    folder (macros, tests) it exports there directly with the document's settings."""

    PANEL = task_panels.ExportPanel
    NAME = "Export for printing"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("ExportLinks.svg"),
                "MenuText": "E&xport for printing...",
                "ToolTip": "Choose the joint style (printed pins or M3/M4 screws) and the "
                           "printer's bed, then write one STL and one STEP per printed part "
                           "(print orientation, closed manifold meshes), the plates (3MF or "
                           "STL), the parts list and design.csv into a folder, with progress "
                           "and Cancel"}

    def Activated(self, folder=None, doc=None, motion=None, slicer=True):
        """Open the panel (returned); with `folder`, export there at once with plates in
        3MF (and PrusaSlicer's estimates unless slicer=False) and return the paths written
        (None after an error, which is shown)."""
        if folder is None:
            return super().Activated(doc, motion)
        result = _act_busy(self.NAME, doc, motion,
                           lambda d, m: export.export_mechanism(d, folder, motion=m,
                                                                slicer=slicer))
        if result is None:
            return None
        paths = result.paths
        warnings = "".join(f"\nWarning: {w}" for w in result.warnings)
        widgets.show_info(self.NAME, f"Wrote {len(paths)} files into {folder}:\n"
                              + "\n".join(os.path.basename(p) for p in paths) + warnings)
        return paths


# --- the motion as geometry for other workbenches ---------------------------------------------

class _MechanismGeometryCommand:
    """A command that adds geometry of a mechanism's motion to its document at once (the
    make_* function of freecad_rl.tool_path_geometry, one undo step)."""

    NAME = ""

    def IsActive(self):
        return _has_mechanism() and _no_panel_open()



class ToolPathCurveCommand(_MechanismGeometryCommand):
    NAME = "Tool path as BSpline"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("ToolPathCurve.svg"),
                "MenuText": "&Tool path as BSpline",
                "ToolTip": "Add the path of the tool frame's origin over one cycle as an "
                           "exact BSpline curve (a parametric feature in the Assembly that "
                           "follows the mechanism), for use in other workbenches"}

    def Activated(self, doc=None, motion=None):
        """The ToolPathCurve feature (an existing one is kept); None after an error."""
        from .tool_path_geometry import make_tool_path_curve
        return _act_busy(self.NAME, doc, motion,
                         lambda d, m: make_tool_path_curve(d, motion=m))


class PoseFramesCommand(_MechanismGeometryCommand):
    NAME = "Tool frames as placements"
    DEFAULT_COUNT = 12

    def GetResources(self):
        return {"Pixmap": resources.icon_path("PoseFrames.svg"),
                "MenuText": "Tool frames as p&lacements...",
                "ToolTip": "Add a \"Tool frames\" group of small coordinate frames: the tool "
                           "frame at a number of driving angles over one cycle, each a "
                           "Placement for use in other workbenches"}

    def Activated(self, count=None, doc=None, motion=None):
        """The "Tool frames" group of `count` frames (asked in a dialog when None, default
        DEFAULT_COUNT); None when the dialog is cancelled or after an error (shown)."""
        from .tool_path_geometry import MAX_POSE_FRAMES, make_pose_frames
        if count is None:
            from PySide import QtGui
            count, ok = QtGui.QInputDialog.getInt(
                _main_window(), self.NAME, "Number of tool frames, at equal steps of the "
                "driving angle over one turn:", self.DEFAULT_COUNT, 1, MAX_POSE_FRAMES, 1)
            if not ok:
                return None
        return _act_busy(self.NAME, doc, motion,
                         lambda d, m: make_pose_frames(d, count, motion=m))


# --- parametric synthesis: Pose objects drive a mechanism -------------------------------------

def _document_poses(doc):
    """The Pose objects of the document's "Poses" group, in the group's order."""
    group = rl_synthesis.poses_group(doc) if doc is not None else None
    return [o for o in (group.Group if group is not None else ())
            if proxy_type(o) == rl_synthesis.POSE_TYPE]


def _syntheses(doc):
    return [o for o in (doc.Objects if doc is not None else ())
            if proxy_type(o) == rl_synthesis.SYNTHESIS_TYPE]


def _global_placement(obj):
    getter = getattr(obj, "getGlobalPlacement", None)
    return App.Placement(getter() if getter is not None else obj.Placement)


class AddPoseCommand:
    """A Pose object (freecad_rl.synthesis.make_pose) at each selected object's Placement
    (Poses aside), or, with no such object selected, one beside the last pose (the first at
    the origin); the new Poses are selected, ready for Transform."""

    NAME = "Add pose"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("Pose.svg"),
                "MenuText": "A&dd pose",
                "ToolTip": "Add a Pose (a task pose of the tool frame) to the \"Poses\" "
                           "group: at the Placement of each selected object, or beside the "
                           "last pose; move it with Transform or attach it like any placed "
                           "object"}

    def IsActive(self):
        return _no_panel_open()

    def Activated(self, placements=None, doc=None):
        """The new Poses (one undo step) at `placements` (default: the selected objects'
        global Placements, Poses aside; none: the last pose's moved along x by twice its
        frame size, the first at the origin); None after an error (shown)."""
        doc = _document(doc) or App.ActiveDocument
        if doc is None:  # a task panel is open
            return None
        if placements is None:  # a selected Pose is where the user is: not a target
            placements = [_global_placement(o) for o in Gui.Selection.getSelection(doc.Name)
                          if isinstance(getattr(o, "Placement", None), App.Placement)
                          and proxy_type(o) != rl_synthesis.POSE_TYPE]
        if not placements:
            poses = _document_poses(doc)
            if poses:
                last = poses[-1].Placement
                step = App.Vector(2.0 * float(poses[-1].FrameSize.Value), 0, 0)
                placements = [App.Placement(last.Base + step, last.Rotation)]
            else:
                placements = [App.Placement()]
        try:
            with undo.transaction(doc, self.NAME):
                made = [rl_synthesis.make_pose(p, doc) for p in placements]
        except Exception as exc:  # noqa: BLE001 - shown to the user
            _show_error(self.NAME, task_panels.error_text(exc))
            return None
        Gui.Selection.clearSelection()
        for pose in made:
            Gui.Selection.addSelection(pose)
        return made


class SynthesisCommand:
    """A Synthesis feature (freecad_rl.synthesis.make_synthesis) over the selected Poses in
    selection order, or over every Pose of the "Poses" group when none is selected."""

    NAME = "Synthesis from poses"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("Synthesis.svg"),
                "MenuText": "S&ynthesis from poses",
                "ToolTip": "Build the linkage whose tool frame passes through the selected "
                           "2, 3 or 4 Poses (in selection order; none selected: the Poses "
                           "group): a Synthesis feature that updates the mechanism whenever "
                           "a pose moves and the document is recomputed"}

    def IsActive(self):
        return bool(_document_poses(App.ActiveDocument)) and _no_panel_open()

    def Activated(self, poses=None, doc=None, family=0, lam=0.0):
        """The Synthesis over `poses` (default: as the class says), family and lam for 4
        poses; None after an error (shown: bad selection, poses that admit no mechanism)."""
        from PySide import QtCore, QtGui
        doc = doc or (getattr(poses[0], "Document", None) if poses else None) or \
            App.ActiveDocument
        if doc is None:
            _show_error(self.NAME, "Open a document with 2, 3 or 4 Pose objects first.")
            return None
        if poses is None:
            poses = [o for o in Gui.Selection.getSelection(doc.Name)
                     if proxy_type(o) == rl_synthesis.POSE_TYPE] or _document_poses(doc)
        if len(poses) not in (2, 3, 4):
            _show_error(self.NAME, f"Select 2, 3 or 4 Pose objects (selected or in the "
                        f"\"Poses\" group: {len(poses)}); Add pose makes them.")
            return None
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            synthesis = rl_synthesis.make_synthesis(list(poses), family, lam, doc=doc)
        except Exception as exc:  # noqa: BLE001 - shown to the user
            QtGui.QApplication.restoreOverrideCursor()
            _show_error(self.NAME, f"No mechanism through these poses: "
                        f"{task_panels.error_text(exc)}")
            return None
        QtGui.QApplication.restoreOverrideCursor()
        Gui.SendMsgToActiveView("ViewFit")
        return synthesis


class SolutionExplorerCommand(_PanelCommand):
    """The Solution explorer panel of a Synthesis feature (the selected one, or the
    document's only one)."""

    PANEL = task_panels.SolutionExplorerPanel
    NAME = "Solution explorer"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("SolutionExplorer.svg"),
                "MenuText": "Sol&ution explorer...",
                "ToolTip": "For a Synthesis of 4 poses: sample both families of cubic "
                           "motions, compare size, total rotation, fairness and clearance, "
                           "preview a member's tool path and build the chosen one"}

    def IsActive(self):
        return bool(_syntheses(App.ActiveDocument)) and _no_panel_open()

    def Activated(self, synthesis=None, doc=None, samples=None):
        """Open the panel (returned) on `synthesis` (default: the selected one, or the
        document's only one) with `samples` lambda values per family (default 200); None
        after an error (shown)."""
        synthesis = synthesis or self._chosen(doc or App.ActiveDocument)
        if synthesis is None:
            return None
        return self._open(synthesis.Document, synthesis, samples=samples)

    def _chosen(self, doc):
        """The selected Synthesis (or the one that drives the selected mechanism), else the
        document's only one; None after a message box saying why."""
        found = _syntheses(doc)
        if not found:
            _show_error(self.NAME, "The active document has no Synthesis feature: select "
                        "2, 3 or 4 Poses and run Synthesis from poses first.")
            return None
        for obj in Gui.Selection.getSelection(doc.Name):
            if proxy_type(obj) == rl_synthesis.SYNTHESIS_TYPE:
                return obj
            motion = mechanism_document.motion_of(obj)
            chosen = rl_synthesis.synthesis_of(motion) if motion is not None else None
            if chosen is not None:
                return chosen
        if len(found) == 1:
            return found[0]
        _show_error(self.NAME, f"The document holds {len(found)} Synthesis features ("
                    + ", ".join(o.Label for o in found) + "): select one of them.")
        return None


# --- files ------------------------------------------------------------------------------------

class OpenMechanismCommand:
    """Open a mechanism file (JSON) as a full mechanism document."""

    NAME = "Open mechanism file"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("OpenMechanism.svg"),
                "MenuText": "&Open mechanism file...",
                "ToolTip": "Read a mechanism saved as JSON (kinematics of a Bennett or 6R "
                           "linkage) and build its parametric links, Design sheet and Motion "
                           "driver"}

    def IsActive(self):
        return True

    def Activated(self, path=None, doc=None):
        from PySide import QtCore, QtGui
        if path is None:
            path, _ = QtGui.QFileDialog.getOpenFileName(_main_window(), self.NAME, "",
                                                        MECHANISM_FILTER)
        if not path:
            return None
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            motion = open_mechanism_file(path, doc)
        except Exception as exc:  # noqa: BLE001
            QtGui.QApplication.restoreOverrideCursor()
            _show_error(self.NAME, task_panels.error_text(exc))
            return None
        QtGui.QApplication.restoreOverrideCursor()
        Gui.SendMsgToActiveView("ViewFit")
        return motion


class SaveMechanismCommand:
    """Save the mechanism of the active document (its Motion driver) or of the selected line
    model as a JSON file."""

    NAME = "Save mechanism file"

    def GetResources(self):
        return {"Pixmap": resources.icon_path("SaveMechanism.svg"),
                "MenuText": "&Save mechanism file...",
                "ToolTip": "Write the kinematics of the mechanism (with the connection points "
                           "of its physical model) to a versioned JSON file"}

    def IsActive(self):
        return selected_line_model() is not None

    def Activated(self, path=None):
        from PySide import QtGui
        obj = selected_line_model()
        if obj is None:
            several = len(mechanism_document.motions(App.ActiveDocument)) > 1
            _show_error(self.NAME, "The document holds several mechanisms: select one (any "
                        "of its objects) first." if several else "Select a mechanism first.")
            return None
        if path is None:
            path, _ = QtGui.QFileDialog.getSaveFileName(_main_window(), self.NAME,
                                                        obj.Document.Label + ".json",
                                                        MECHANISM_FILTER)
        if not path:
            return None
        try:
            save_mechanism_file(obj, path)
        except Exception as exc:  # noqa: BLE001
            _show_error(self.NAME, task_panels.error_text(exc))
            return None
        return path


COMMANDS = {
    "RL_OpenMechanism": OpenMechanismCommand(),
    "RL_SaveMechanism": SaveMechanismCommand(),
    "RL_NewFromPolynomial": NewFromPolynomialCommand(),
    "RL_NewFromPoses": NewFromPosesCommand(),
    "RL_Animate": AnimateCommand(),
    "RL_CollisionCheck": CollisionCheckCommand(),
    "RL_MakeCollisionFree": MakeCollisionFreeCommand(),
    "RL_EditPhysicalModel": EditPhysicalModelCommand(),
    "RL_DynamicsStudy": DynamicsStudyCommand(),
    "RL_Export": ExportCommand(),
    "RL_ExportAnimation": ExportAnimationCommand(),
    "RL_ToolPathCurve": ToolPathCurveCommand(),
    "RL_PoseFrames": PoseFramesCommand(),
    "RL_AddPose": AddPoseCommand(),
    "RL_Synthesis": SynthesisCommand(),
    "RL_SolutionExplorer": SolutionExplorerCommand(),
}
TOOLBAR_COMMANDS = ["RL_OpenMechanism", "RL_SaveMechanism", "Separator",
                    "RL_NewFromPolynomial", "RL_NewFromPoses", "Separator",
                    "RL_Animate", "RL_ExportAnimation", "RL_CollisionCheck",
                    "RL_MakeCollisionFree", "RL_EditPhysicalModel", "RL_DynamicsStudy",
                    "RL_Export", "Separator",
                    "RL_ToolPathCurve", "RL_PoseFrames", "Separator",
                    "RL_AddPose", "RL_Synthesis", "RL_SolutionExplorer"]
MENU_COMMANDS = TOOLBAR_COMMANDS


def register_commands():
    """Add the commands to FreeCAD's command manager (once)."""
    existing = set(Gui.listCommands())
    for name, command in COMMANDS.items():
        if name not in existing:
            Gui.addCommand(name, command)
