# SPDX-License-Identifier: GPL-3.0-or-later
"""The dynamics study as a table and a picture: a versioned CSV file (one row per driving
angle: torque, power, energies, every joint's force across its pin) and a matplotlib plot
(torque, power, joint loads against the driving angle), both written atomically."""

import csv
import io

import numpy as np

from .atomic_file import write_atomically
from .dynamics import InverseDynamics, JointReactions
from .motion_plot import PANEL_SIZE, DPI, _angle_axis, matplotlib_figure, plot_format

__all__ = ["write_dynamics_csv", "plot_dynamics", "draw_dynamics", "DYNAMICS_CSV_FIRST_LINE"]

#: The first line of a dynamics CSV file (its version).
DYNAMICS_CSV_FIRST_LINE = "# rational-linkages dynamics study v1"


def _check(dynamics, reactions):
    if not isinstance(dynamics, InverseDynamics):
        raise ValueError("a dynamics table needs a kinematics.dynamics.InverseDynamics")
    if reactions is not None and not isinstance(reactions, JointReactions):
        raise ValueError("reactions must be a kinematics.dynamics.JointReactions or None")


def write_dynamics_csv(dynamics, path, reactions=None):
    """Write the study: the version line, a header, one row per sample (driving angle in
    degrees, the driver's angle, torque N mm, power W, kinetic and potential energy J and,
    with `reactions`, every joint's force across its pin in N).  Returns the path."""
    _check(dynamics, reactions)
    header = ["angle_deg", f"joint{dynamics.driving_joint}_deg", "torque_Nmm", "power_W",
              "kinetic_J", "potential_J"]
    columns = [dynamics.angles_deg, dynamics.driver_deg, dynamics.torque_Nmm,
               dynamics.power_W, dynamics.kinetic_J, dynamics.potential_J]
    if reactions is not None:
        header += [f"shear{j}_N" for j in range(reactions.shear_N.shape[1])]
        columns += list(reactions.shear_N.T)
    text = io.StringIO()
    text.write(DYNAMICS_CSV_FIRST_LINE + "\n")
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(header)
    for row in np.column_stack(columns):
        writer.writerow([f"{v:.12g}" for v in row])

    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text.getvalue())
    write_atomically(path, write)
    return path


def draw_dynamics(figure, dynamics, reactions=None):
    """Draw torque (N mm), power (W) and, with `reactions`, every joint's force across its
    pin (N) against the driving angle into a matplotlib Figure (cleared first); the loop
    has no dead point (kinematics.dynamics), so none is marked.  Returns the axes."""
    _check(dynamics, reactions)
    figure.clear()
    panels = 3 if reactions is not None else 2
    axes = figure.subplots(panels, 1, sharex=True)
    angle = dynamics.angles_deg
    axes[0].plot(angle, dynamics.torque_Nmm, color="#0072bd", linewidth=1.2)
    axes[0].set_ylabel("torque [N mm]", fontsize=8)
    axes[0].set_title(f"joint {dynamics.driving_joint} driving: peak "
                      f"{dynamics.peak_torque_Nmm:.3g} N mm, RMS "
                      f"{dynamics.rms_torque_Nmm:.3g} N mm; no dead point", fontsize=9)
    axes[1].plot(angle, dynamics.power_W, color="#d95319", linewidth=1.2)
    axes[1].set_ylabel("power [W]", fontsize=8)
    if reactions is not None:
        for j in range(reactions.shear_N.shape[1]):
            axes[2].plot(angle, reactions.shear_N[:, j], linewidth=1.0, label=f"joint {j}")
        axes[2].set_ylabel("force across pin [N]", fontsize=8)
        axes[2].legend(fontsize=7, ncol=3)
    for k, ax in enumerate(axes):
        _angle_axis(ax, label=k == panels - 1)
    figure.tight_layout()
    return axes


def plot_dynamics(dynamics, path, reactions=None):
    """Plot the study (draw_dynamics) into a PNG or SVG file by the extension;
    atomically.  Returns the path."""
    _check(dynamics, reactions)
    kind = plot_format(path)
    figure = matplotlib_figure()
    figure.set_size_inches(PANEL_SIZE[0], PANEL_SIZE[1] * (3 if reactions is not None else 2))
    draw_dynamics(figure, dynamics, reactions)

    def write(tmp):
        figure.savefig(tmp, format=kind, dpi=DPI)
    write_atomically(path, write)
    return path
