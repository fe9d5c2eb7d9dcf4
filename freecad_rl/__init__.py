# SPDX-License-Identifier: GPL-3.0-or-later
"""Rational Linkages for FreeCAD: document objects, the macro API and GUI commands.

The make_*/export_*/load_*/save_* functions are what GUI commands call and what macros and
the Python console use (freecadcmd works too).
"""

from .animation import export_animation
from .line_model import make_line_model, mechanism_of
from .files import load_mechanism_file, open_mechanism_file, save_mechanism_file
from .mechanism_document import make_mechanism, mechanism_parts, printable_scale
from .export import (export_design_csv, export_mechanism, export_parts_list, export_plates,
                     export_step, export_stl)
from .clearance_doc import (clearance_report, make_collision_free, physical_parts,
                            printed_parts, solid_sweep)
from .mechanism_document import (current_mechanism, find_motion, joint_pins, motion_of,
                                 motions, upgrade_document)
from .motion_study_doc import document_motion_table, export_motion_csv, plot_motion
from .dynamics_doc import dynamics_study, part_masses
from .printing import prepare_print
from .synthesis import explore_solutions, make_pose, make_synthesis
from .tool_path_geometry import make_pose_frames, make_tool_path_curve
from .workflow import (collision_report, make_mechanism_from_polynomials, mechanism_from_sheet,
                       make_mechanism_from_poses, physical_mechanism, poses_from_placements,
                       set_angle, set_connection_point_mm, store_physical_model)

__all__ = ["make_mechanism", "make_line_model", "mechanism_of", "mechanism_parts",
           "printable_scale", "export_stl", "export_step", "export_design_csv",
           "load_mechanism_file", "open_mechanism_file", "save_mechanism_file",
           "make_mechanism_from_polynomials", "make_mechanism_from_poses",
           "poses_from_placements", "physical_mechanism", "set_connection_point_mm",
           "store_physical_model", "collision_report", "set_angle", "export_mechanism",
           "clearance_report", "make_collision_free", "printed_parts", "physical_parts",
           "solid_sweep", "joint_pins", "prepare_print", "export_plates",
           "export_parts_list", "upgrade_document", "motions", "motion_of", "find_motion",
           "current_mechanism", "plot_motion", "export_motion_csv", "document_motion_table",
           "make_tool_path_curve", "make_pose_frames", "export_animation", "make_pose",
           "make_synthesis", "explore_solutions", "mechanism_from_sheet", "dynamics_study",
           "part_masses"]
