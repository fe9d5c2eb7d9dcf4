# SPDX-License-Identifier: GPL-3.0-or-later
"""The solution explorer's plot (kinematics.solution_plot): one line per family and
criterion through exactly the factorizable members' values, and a PNG written atomically;
the table's CSV round-trips."""

import math

import numpy as np
import pytest
from PIL import Image

from kinematics.solution_explorer import explore_solutions
from kinematics.solution_plot import CRITERIA_PANELS, plot_solutions, solution_figure

EQ4 = [[1, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 1, 1, 0, 1, 0], [1, 2, 0, 0, -2, 1, 0, 0],
       [3, 0, 1, 0, 1, 0, -3, 0]]


@pytest.fixture(scope="module")
def table():
    return explore_solutions(EQ4, samples=12, scale=25.0)


def test_lines_are_the_members_values(table):
    figure, axes_list = solution_figure(table, with_clearance=True)
    assert len(axes_list) == len(CRITERIA_PANELS)
    for axes, (attr, _, factor) in zip(axes_list, CRITERIA_PANELS):
        lines = {line.get_label(): line for line in axes.get_lines()}
        for family in range(len(table.families)):
            members = [m for m in table if m.family == family and m.factorizable
                       and getattr(m, attr) is not None]
            if not members:
                assert f"family {family}" not in lines
                continue
            line = lines[f"family {family}"]
            assert np.array_equal(line.get_xdata(), [m.lam for m in members])
            assert np.allclose(line.get_ydata(), [getattr(m, attr) * factor for m in members])
    # no clearance computed: that panel is empty, and left out unless asked for
    assert axes_list[-1].get_lines() == []
    assert len(solution_figure(table)[1]) == len(CRITERIA_PANELS) - 1
    assert math.isclose(CRITERIA_PANELS[1][2], 180 / math.pi)


def test_clearances_on_demand_are_drawn(table):
    row = next(i for i, m in enumerate(table) if m.factorizable)
    _, axes_list = solution_figure(table, clearances={row: -2.5})
    (line,) = axes_list[-1].get_lines()
    assert list(line.get_ydata()) == [-2.5] and list(line.get_xdata()) == [table[row].lam]


def test_png_and_bad_input(table, tmp_path):
    path = tmp_path / "explorer.png"
    plot_solutions(table, path)
    with Image.open(path) as image:
        assert image.size[0] > 400 and image.size[1] > 400
    before = path.read_bytes()
    with pytest.raises(ValueError, match=".png or .svg"):
        plot_solutions(table, tmp_path / "explorer.jpg")
    with pytest.raises(ValueError, match="SolutionTable"):
        solution_figure([1, 2, 3])
    assert path.read_bytes() == before


def test_csv_round_trip(table, tmp_path):
    import csv
    path = tmp_path / "explorer.csv"
    table.write_csv(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0] == "# rational-linkages solution table v1"
    read = list(csv.DictReader(lines[1:]))
    assert len(read) == len(table)
    for row, member in zip(read, table):
        assert int(row["family"]) == member.family
        assert float(row["lam"]) == member.lam
        assert row["factorizable"] == str(member.factorizable)
        if member.size is None:
            assert row["size"] == ""
        else:
            assert float(row["size"]) == member.size
