# SPDX-License-Identifier: GPL-3.0-or-later
"""Motion study of a mechanism document: its joint angles, tool path and speed, and the
clearance of its printed parts over one cycle of the driving joint, as a CSV table
(kinematics.motion_study) or a plot (kinematics.motion_plot).

The kinematics and scale are the document's (Motion.MechanismData, Motion.Scale), the parts'
capsules those of clearance_doc.clearance_report, from the cells the solids are built from.
The tool point is the origin of the ToolFrame marker.  A mechanism that is incomplete or out
of date is refused (ValueError, mechanism_document.current_mechanism) before anything is
written.
"""

import os

from kinematics.clearance import clearance_by_angle
from kinematics.limits import real_number
from kinematics.motion_plot import plot_format, plot_motion as plot_table
from kinematics.motion_study import motion_table, write_motion_csv

from . import preferences
from .clearance_doc import document_body_model, document_mechanism
from .mechanism_document import current_mechanism
from .writing import check_writable

__all__ = ["document_motion_table", "export_motion_csv", "plot_motion"]


def document_motion_table(doc, samples=361, clearance=True, motion=None):
    """The kinematics.motion_study.MotionTable of the document's mechanism (lengths in mm),
    with the sampled minimum clearance of its printed parts if `clearance`."""
    if not clearance:
        current_mechanism(doc, motion)                  # refuses stale documents
        mechanism, scale = document_mechanism(doc, motion)
        return motion_table(mechanism, samples, scale)
    mechanism, scale, model = document_body_model(doc, motion)
    return motion_table(mechanism, samples, scale, clearance=lambda angles_deg: (
        clearance_by_angle(mechanism, scale, model, angles_deg)))


def export_motion_csv(doc, path, samples=361, motion=None):
    """Write the document's motion table with the clearance as CSV (see
    kinematics.motion_study.write_motion_csv), atomically; returns the path."""
    path = os.fspath(path)
    check_writable(path)
    return write_motion_csv(document_motion_table(doc, samples, motion=motion), path)


def plot_motion(doc, path, samples=361, margin=None, motion=None):
    """Plot the document's motion study (joint angles, tool-point speed, minimum clearance
    with the margin in mm; None: the collision-margin preference) as PNG or SVG by the
    extension of `path` (kinematics.motion_plot.plot_motion), atomically; returns the
    path."""
    path = os.fspath(path)
    plot_format(path)
    check_writable(path)
    margin = preferences.defaults()["margin"] if margin is None else real_number(
        margin, "margin (mm)")
    return plot_table(document_motion_table(doc, samples, motion=motion), path, margin)
