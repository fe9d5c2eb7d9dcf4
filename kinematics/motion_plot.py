# SPDX-License-Identifier: GPL-3.0-or-later
"""Plots of a motion study (kinematics.motion_study.MotionTable) with matplotlib, imported
when a plot is drawn (it is optional for the rest of the kinematics).  Figures render with
the Agg canvas: no GUI, no pyplot state.

Panels against the driving angle (degrees of joint 0, 0 to 360): every joint's angle, the
tool point's speed (mm per degree) and, when the table has it, the minimum clearance (mm)
with the margin drawn.
"""

import os

from .atomic_file import write_atomically
from .limits import real_number
from .motion_study import MotionTable

__all__ = ["plot_motion", "motion_figure", "draw_joint_angles", "plot_format",
           "matplotlib_figure", "PLOT_FORMATS"]

#: File formats by extension.
PLOT_FORMATS = ("png", "svg")
#: Size of a panel (inches) and resolution of a PNG (dots per inch).
PANEL_SIZE = (8.0, 2.6)
DPI = 100
_CURSOR_COLOR = "#f2a900"


def matplotlib_figure():
    """A new matplotlib Figure on an Agg canvas; ImportError naming matplotlib without it."""
    try:
        from matplotlib.figure import Figure
        from matplotlib.backends.backend_agg import FigureCanvasAgg
    except ImportError as exc:
        raise ImportError("plotting a motion study needs matplotlib, which is not "
                          f"installed ({exc}); on Debian: apt install python3-matplotlib") \
            from None
    figure = Figure()
    FigureCanvasAgg(figure)
    return figure


def _check_table(table):
    if not isinstance(table, MotionTable):
        raise ValueError(f"a motion plot needs a MotionTable, got {type(table).__name__}")


def _angle_axis(axes, label=True):
    axes.set_xlim(0.0, 360.0)
    axes.set_xticks(range(0, 361, 60))
    if label:
        axes.set_xlabel("driving angle (joint 0) [deg]", fontsize=8)
    axes.tick_params(labelsize=7)
    axes.grid(True, alpha=0.3)


def draw_joint_angles(axes, table, cursor_deg=None):
    """Draw every joint's angle against the driving angle into a matplotlib Axes (cleared
    first), with a vertical cursor at cursor_deg (degrees; None: hidden at 0).  Returns the
    cursor (a Line2D): move it with cursor.set_xdata([a, a]) and redraw the canvas."""
    _check_table(table)
    cursor_at = 0.0 if cursor_deg is None else real_number(cursor_deg, "the cursor angle "
                                                           "(degrees)")
    axes.clear()
    driving = table.column("driving_angle")
    for j, values in enumerate(table.joint_angles_deg().T):
        axes.plot(driving, values, linewidth=1.3, label=f"joint {j}")
    cursor = axes.axvline(cursor_at, color=_CURSOR_COLOR, linewidth=1.2, label="_cursor")
    cursor.set_visible(cursor_deg is not None)
    _angle_axis(axes)
    axes.set_ylim(-380.0, 380.0)
    axes.set_yticks(range(-360, 361, 120))
    axes.set_ylabel("joint angle [deg]", fontsize=8)
    axes.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0), borderaxespad=0.0)
    return cursor


def motion_figure(table, margin=None, figure=None):
    """Draw the motion study's panels into `figure` (a matplotlib Figure, cleared; None: a
    new one on an Agg canvas, sized PANEL_SIZE per panel): joint angles, tool-point speed,
    and the minimum clearance with `margin` (mm; None: not drawn) when the table has the
    clearance.  Returns the figure.  ValueError for a margin without a clearance column."""
    _check_table(table)
    if margin is not None:
        margin = real_number(margin, "margin (mm)")
        if not table.has_clearance:
            raise ValueError("a margin needs a motion table with the clearance "
                             "(min_clearance)")
    panels = 3 if table.has_clearance else 2
    if figure is None:
        figure = matplotlib_figure()
        figure.set_size_inches(PANEL_SIZE[0], PANEL_SIZE[1] * panels)
    figure.clear()
    axes = figure.subplots(panels, 1, sharex=True)
    driving = table.column("driving_angle")
    draw_joint_angles(axes[0], table)
    axes[0].set_xlabel("")
    axes[0].set_title("Joint angles over one turn of the driving joint", fontsize=9)
    axes[1].plot(driving, table.column("tool_speed"), color="#1f4e79", linewidth=1.5)
    axes[1].set_ylabel("tool-point speed\n[mm/deg]", fontsize=8)
    axes[1].set_ylim(bottom=0.0)
    _angle_axis(axes[1], label=panels == 2)
    if table.has_clearance:
        clearance = axes[2]
        clearance.plot(driving, table.column("min_clearance"), color="#1f4e79",
                       linewidth=1.5, label="min clearance")
        clearance.axhline(0.0, color="#555555", linewidth=0.6)
        if margin is not None:
            clearance.axhline(margin, color="#b00020", linestyle="--", linewidth=1.2,
                              label=f"margin {margin:g} mm")
        clearance.set_ylabel("min clearance\n[mm] (sampled)", fontsize=8)
        clearance.legend(fontsize=7, loc="best")
        _angle_axis(clearance)
    figure.tight_layout(pad=0.5)
    return figure


def plot_format(path):
    """The file format ("png" or "svg") by the extension of `path`; ValueError for another."""
    extension = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if extension not in PLOT_FORMATS:
        raise ValueError(f"cannot plot to {os.fspath(path)}: the file must end in "
                         + " or ".join(f".{f}" for f in PLOT_FORMATS))
    return extension


def plot_motion(table, path, margin=None):
    """Write motion_figure(table, margin) as PNG or SVG (by the extension of `path`; else
    ValueError), atomically: a failed plot leaves the old file as it was.  Returns the path;
    OSError naming it when it cannot be written."""
    file_format = plot_format(path)
    figure = motion_figure(table, margin)
    return write_atomically(path, lambda tmp: figure.savefig(tmp, format=file_format,
                                                             dpi=DPI))
