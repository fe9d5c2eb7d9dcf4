# SPDX-License-Identifier: GPL-3.0-or-later
"""Plots of a solution explorer's table (kinematics.solution_explorer.SolutionTable) with
matplotlib, imported when a plot is drawn.  Figures render with the Agg canvas.

Four stacked panels against the family parameter lambda (symmetric log scale, linear where
the poses' parameters are): size (mm), total rotation of the driving joint (degrees),
fairness (mm^2 per rad^3, log scale) and clearance (mm, where computed; the panel only when
asked or when there is one); one line per family, factorizable members only.
"""

import math

import numpy as np

from .atomic_file import write_atomically
from .motion_plot import DPI, matplotlib_figure, plot_format
from .solution_explorer import SolutionTable

__all__ = ["solution_figure", "plot_solutions", "CRITERIA_PANELS"]

#: (member attribute, axis label, factor from the member's unit to the plotted one).
CRITERIA_PANELS = (("size", "size [mm]", 1.0),
                   ("total_rotation", "rotation [deg]", math.degrees(1.0)),
                   ("fairness", "fairness", 1.0),
                   ("clearance", "clearance [mm]", 1.0))
FAMILY_COLORS = ("#1f4e79", "#c62828")
#: Size of the figure of plot_solutions (inches).
FIGURE_SIZE = (7.0, 7.5)


def _series(table, family, attr, factor, clearances):
    """(lambdas, values) of the factorizable members of a family that have `attr`
    (clearances: {row: mm} computed elsewhere, for members without their own)."""
    lams, values = [], []
    for row, member in enumerate(table):
        if member.family != family or not member.factorizable:
            continue
        value = getattr(member, attr)
        if value is None and attr == "clearance":
            value = clearances.get(row)
        if value is not None:
            lams.append(member.lam)
            values.append(value * factor)
    return np.asarray(lams, dtype=float), np.asarray(values, dtype=float)


def linear_range(table):
    """Half-width of the linear part of the lambda axis: the largest spread of a family's
    pose parameters (where the samples are dense)."""
    spreads = [float(max(f.parameters) - min(f.parameters)) for f in table.families]
    return max([s for s in spreads if s > 0] + [1.0])


def solution_figure(table, figure=None, clearances=None, fontsize=7, with_clearance=None):
    """Draw the criteria panels of `table` into `figure` (cleared; None: a new one of
    FIGURE_SIZE); `clearances` {row: mm} adds clearances computed on demand.  The clearance
    panel is drawn when `with_clearance` (None: when the table or `clearances` has any).
    Returns (figure, axes list) in CRITERIA_PANELS order."""
    if not isinstance(table, SolutionTable):
        raise ValueError(f"a solution plot needs a SolutionTable, got {type(table).__name__}")
    clearances = clearances or {}
    if with_clearance is None:
        with_clearance = bool(clearances) or "clearance" in table.criteria
    panels = CRITERIA_PANELS if with_clearance else CRITERIA_PANELS[:-1]
    if figure is None:
        figure = matplotlib_figure()
        figure.set_size_inches(FIGURE_SIZE[0], FIGURE_SIZE[1] * len(panels) / 4)
    figure.clear()
    axes_list = list(figure.subplots(len(panels), 1, sharex=True))
    for axes, (attr, label, factor) in zip(axes_list, panels):
        axes.set_ylabel(label, fontsize=fontsize)
        axes.tick_params(labelsize=fontsize - 1)
        axes.grid(True, alpha=0.3)
        for family in range(len(table.families)):
            lams, values = _series(table, family, attr, factor, clearances)
            if lams.size:
                axes.plot(lams, values, "o" if attr == "clearance" else "-",
                          color=FAMILY_COLORS[family % 2], markersize=3, linewidth=1.2,
                          label=f"family {family}")
        if attr == "fairness" and any(line.get_ydata().size for line in axes.lines):
            axes.set_yscale("log")
    if len(table):
        axes_list[0].set_xscale("symlog", linthresh=linear_range(table))
    axes_list[-1].set_xlabel("\N{GREEK SMALL LETTER LAMDA} (symmetric log scale)",
                             fontsize=fontsize)
    if len(table.families) > 1:
        axes_list[0].legend(fontsize=fontsize - 1, loc="upper right")
    return figure, axes_list


def plot_solutions(table, path):
    """Write solution_figure(table) as PNG or SVG (by the extension of `path`), atomically.
    Returns the path."""
    file_format = plot_format(path)
    figure, _ = solution_figure(table, fontsize=8)
    figure.tight_layout(pad=0.5)
    return write_atomically(path, lambda tmp: figure.savefig(tmp, format=file_format,
                                                             dpi=DPI))
