# SPDX-License-Identifier: GPL-3.0-or-later
"""Task panels of the GUI commands (Qt widgets built in code), one module per panel; what
they share is in `widgets`.

Every panel is thin over freecad_rl.workflow / make_mechanism: it collects input, shows what
the kinematics says about it in a status area at its top, and calls the macro API on OK.
Each panel is one undo step: panels that change the document while open (animation,
collision browsing, physical model) open their transaction at the first change, commit it
on OK and abort it on Cancel, which also puts back every value they changed.  Errors go to
a message box (widgets.show_error) with the message only; bad input never loses what the
user typed.

Tests drive the panels without dialogs: Command.Activated returns the panel, and
accept()/reject() and the methods named in each class's docstring do what the buttons do.
"""

from .animate import AnimatePanel
from .collision import CollisionPanel
from .collision_free import CollisionFreePanel
from .dynamics import DynamicsPanel
from .export import JOINT_STYLE_TIPS, ExportPanel, default_export_folder
from .physical_model import PhysicalModelPanel
from .polynomial import PolynomialPanel
from .poses import PathPreview, PosesPanel
from .solution_explorer import SolutionExplorerPanel
from .widgets import (ERROR_COLOR, HINT_COLOR, OK_COLOR, WARNING_COLOR, active_panel,
                      error_text, show_error, show_info, show_panel)

__all__ = ["show_error", "show_info", "show_panel", "active_panel", "error_text",
           "PolynomialPanel", "PosesPanel", "AnimatePanel", "CollisionPanel",
           "CollisionFreePanel", "DynamicsPanel", "PhysicalModelPanel", "ExportPanel",
           "PathPreview",
           "SolutionExplorerPanel", "default_export_folder", "JOINT_STYLE_TIPS", "OK_COLOR",
           "ERROR_COLOR", "WARNING_COLOR", "HINT_COLOR"]
