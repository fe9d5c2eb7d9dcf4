# SPDX-License-Identifier: GPL-3.0-or-later
"""PrusaSlicer on STL files written here (kinematics.slicer): a cube that needs no support, a
table (a slab on one post) whose support must land under the slab, G-code snippets with known
sums, and the failures (missing or broken STL, missing slicer, timeout) as SlicerError.

The slicer is required, not skipped: tools/setup.sh installs it.  PrusaSlicer centres the
part's bounding box on the bed, so the parts are built centred on the bed's centre and keep
their coordinates in the G-code.
"""

import math
import os
import re
import subprocess
import tempfile
import time

import numpy as np
import pytest

from kinematics.slicer import (SLICER_SETTINGS, SUPPORT_TYPES, SlicerError, find_slicer,
                               parse_gcode, slice_stl, slicer_settings)

BED_CENTRE = (110.0, 110.0)
CUBE_SIDE = 20.0
#: The table: a POST_SIDE square post up to SLAB_BOTTOM, then a SLAB_SIDE square slab on it.
POST_SIDE, SLAB_SIDE, SLAB_BOTTOM, SLAB_THICKNESS = 4.0, 30.0, 10.0, 3.0
#: How far (mm) support may reach beyond the slab's edge: PrusaSlicer grows the supported area
#: (by 1.5 mm) and fits its grid to it (measured: 2.1 mm, interface 2.3 mm); on the first layer
#: it adds raft_first_layer_expansion (3 mm by default).
SUPPORT_MARGIN = 2.5
FIRST_LAYER_SUPPORT_MARGIN = SUPPORT_MARGIN + 3.0
PLA_G_PER_MM3 = 1.24e-3


# --- STL files --------------------------------------------------------------------------------

def box_triangles(low, high):
    """The 12 outward triangles (12, 3, 3) of the axis-aligned box from `low` to `high`."""
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    corners = np.array([[(high if i & (1 << axis) else low)[axis] for axis in range(3)]
                        for i in range(8)])            # bit k of the index: high along axis k
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    triangles = corners[[[a, b, c] for a, b, c, d in quads] + [[a, c, d] for a, b, c, d in quads]]
    signed_volume = np.einsum("ij,ij->i", triangles[:, 0],
                              np.cross(triangles[:, 1], triangles[:, 2])).sum() / 6.0
    assert math.isclose(signed_volume, np.prod(high - low))      # closed and outward
    return triangles


def centred_box(side_x, side_y, z_low, z_high):
    x, y = BED_CENTRE
    return box_triangles((x - side_x / 2, y - side_y / 2, z_low),
                         (x + side_x / 2, y + side_y / 2, z_high))


def write_stl(path, *triangle_sets):
    """Write the triangles (each set (T, 3, 3), mm) as a binary STL file."""
    triangles = np.concatenate(triangle_sets)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    records = np.zeros(len(triangles), dtype=[("normal", "<f4", 3), ("vertices", "<f4", (3, 3)),
                                              ("attribute", "<u2")])
    records["normal"], records["vertices"] = normals, triangles
    with open(path, "wb") as stl:
        stl.write(b"binary STL written by test_slicer".ljust(80, b" "))
        stl.write(np.uint32(len(triangles)).tobytes())
        stl.write(records.tobytes())
    return path


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    """(SliceResult, kept G-code path) of a CUBE_SIDE cube standing on the bed."""
    folder = tmp_path_factory.mktemp("cube")
    stl = write_stl(folder / "cube.stl", centred_box(CUBE_SIDE, CUBE_SIDE, 0.0, CUBE_SIDE))
    gcode = folder / "cube.gcode"
    return slice_stl(stl, gcode_path=gcode), gcode


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    """(SliceResult, temporary folder's leftovers) of the table, sliced with the default
    G-code path while tempfile puts its files in a folder of our own."""
    folder = tmp_path_factory.mktemp("table")
    stl = write_stl(folder / "table.stl", centred_box(POST_SIDE, POST_SIDE, 0.0, SLAB_BOTTOM),
                    centred_box(SLAB_SIDE, SLAB_SIDE, SLAB_BOTTOM, SLAB_BOTTOM + SLAB_THICKNESS))
    temporary = folder / "tmp"
    temporary.mkdir()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(tempfile, "tempdir", str(temporary))
        result = slice_stl(stl)
    return result, os.listdir(temporary)


# --- real slicing ----------------------------------------------------------------------------

def test_slicer_is_installed():
    assert find_slicer() is not None, "prusa-slicer is missing: run tools/setup.sh"


def test_cube_needs_no_support(cube):
    result, _ = cube
    assert result.support_mm == 0.0 and result.support_g == 0.0 and result.support_fraction == 0.0
    assert not set(SUPPORT_TYPES) & set(result.extrusion_mm)
    assert result.support_points.shape == (0, 3)
    assert result.total_mm > 0 and result.extrusion_mm["External perimeter"] > 0


def test_cube_mass_time_and_summary(cube):
    result, gcode = cube
    solid_g = CUBE_SIDE ** 3 * PLA_G_PER_MM3
    assert 0.1 * solid_g < result.filament_g < solid_g            # 15 % infill, 2 perimeters
    assert result.print_time_s > 0
    # the length agrees with the slicer's own count (which it rounds to 0.01 mm)
    reported = re.search(r"^; filament used \[mm\] = ([\d.]+)$", gcode.read_text(), re.M)
    assert result.total_mm == pytest.approx(float(reported.group(1)), abs=0.006)
    assert re.fullmatch(r"(\d+ h )?\d+ min, \d+\.\d g filament, 0\.0 g support \(0\.0 %\)",
                        result.text())


def test_table_support_lands_under_the_slab(table):
    result, _ = table
    assert result.support_mm > 0 and 0 < result.support_fraction < 1 and result.support_g > 0
    points = result.support_points
    assert points.shape[1] == 3 and len(points) > 0
    x, y, z = (points - (*BED_CENTRE, 0.0)).T
    assert np.all((z > 0) & (z < SLAB_BOTTOM))
    first_layer = np.isclose(z, SLICER_SETTINGS["first_layer_height"])
    margin = np.where(first_layer, FIRST_LAYER_SUPPORT_MARGIN, SUPPORT_MARGIN)
    assert np.all(np.maximum(abs(x), abs(y)) <= SLAB_SIDE / 2 + margin)
    assert not np.any(np.maximum(abs(x), abs(y)) < POST_SIDE / 2)    # none inside the post
    for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):              # all around the post
        assert np.any((sx * x > POST_SIDE) & (sy * y > POST_SIDE))


def test_default_gcode_is_removed(table):
    _, leftovers = table
    assert leftovers == []


# --- G-code parsing ---------------------------------------------------------------------------

SNIPPET = """\
G21
G90
M83 ; relative extrusion
;TYPE:Perimeter
G1 Z.2 F7800
G1 X10 Y10 E.5
G1 X20 Y10 E0.25
G1 E-.75 F2400 ; retract
G1 X30 Y30 F7800
G1 E.75 F2400 ; de-retract: pushes back the retracted filament, not counted
;TYPE:Support material
G1 X30 Y40 E1.5
G1 X31 E0.125
;TYPE:Support material interface
G1 Z0.4
G1 X32 Y41 E.0625
;TYPE:Perimeter
G1 X40 E2
G0 X50 Y50
; estimated printing time (normal mode) = 1h 2m 3s
"""


def test_snippet_sums_per_type():
    result = parse_gcode(SNIPPET.splitlines())
    assert result.extrusion_mm == {"Perimeter": 2.75, "Support material": 1.625,
                                   "Support material interface": 0.0625}
    assert result.total_mm == 4.4375 and result.support_mm == 1.6875
    assert result.support_fraction == 1.6875 / 4.4375
    assert result.support_points.tolist() == [[30, 40, 0.2], [31, 40, 0.2], [32, 41, 0.4]]
    assert result.print_time_s == 3723


def test_snippet_from_a_file(tmp_path):
    path = tmp_path / "snippet.gcode"
    path.write_text(SNIPPET)
    assert parse_gcode(path).extrusion_mm == parse_gcode(SNIPPET.splitlines()).extrusion_mm
    assert parse_gcode(str(path)).print_time_s == 3723


def test_grams_from_diameter_and_density():
    lines = ["M83", ";TYPE:Perimeter", "G1 X1 Y0 E1000", ";TYPE:Support material", "G1 X2 E500"]
    result = parse_gcode(lines)
    pla_g_per_mm = math.pi * 0.875 ** 2 * PLA_G_PER_MM3
    assert result.filament_g == pytest.approx(1500 * pla_g_per_mm)
    assert result.support_g == pytest.approx(500 * pla_g_per_mm)
    assert result.grams("Perimeter") == pytest.approx(1000 * pla_g_per_mm)
    assert result.grams("Top solid infill") == 0.0
    denser = parse_gcode(lines, settings=slicer_settings(filament_density=2.48))
    assert denser.filament_g == pytest.approx(2 * result.filament_g)
    assert result.print_time_s is None
    assert result.text() == "time unknown, 4.5 g filament, 1.5 g support (33.3 %)"


def test_absolute_extrusion_is_refused():
    with pytest.raises(ValueError, match="absolute extrusion"):
        parse_gcode(["G90", "M82", "G92 E0", ";TYPE:Perimeter", "G1 X1 Y1 E0.5"])


def test_unreadable_word_is_refused():
    with pytest.raises(ValueError, match="line 2"):
        parse_gcode(["M83", "G1 X1 Yabc E0.5"])


# --- settings and failures --------------------------------------------------------------------

def test_settings_copy_with_overrides():
    settings = slicer_settings(layer_height=0.3, fill_density="20%")
    assert settings["layer_height"] == 0.3 and settings["fill_density"] == "20%"
    assert SLICER_SETTINGS["layer_height"] == 0.2 and SLICER_SETTINGS["fill_density"] == "15%"
    assert settings["use_relative_e_distances"] == 1 and settings["gcode_comments"] == 0


def test_multiline_setting_is_refused(tmp_path):
    stl = write_stl(tmp_path / "cube.stl", centred_box(10, 10, 0, 10))
    with pytest.raises(ValueError, match="one-line"):
        slice_stl(stl, settings=slicer_settings(layer_height="0.2\nfill_density = 100%"))


def test_missing_stl(tmp_path):
    with pytest.raises(SlicerError, match="exit status 1") as error:
        slice_stl(tmp_path / "no such part.stl")
    assert "no such part.stl" in str(error.value)


@pytest.mark.parametrize("content", [b"solid nothing\n", np.random.default_rng(3).bytes(300), b""],
                         ids=["ascii header only", "random bytes", "empty"])
def test_broken_stl(tmp_path, content):
    stl = tmp_path / "broken.stl"
    stl.write_bytes(content)
    with pytest.raises(SlicerError, match="Loading of a model file failed"):
        slice_stl(stl, gcode_path=tmp_path / "broken.gcode")
    assert not (tmp_path / "broken.gcode").exists()


def test_part_larger_than_the_bed(tmp_path):
    stl = write_stl(tmp_path / "wide.stl", centred_box(300, 20, 0, 2))
    with pytest.raises(SlicerError, match="could not fit on the bed"):
        slice_stl(stl)


def test_missing_slicer(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(SlicerError, match="prusa-slicer is not installed"):
        slice_stl(write_stl(tmp_path / "cube.stl", centred_box(10, 10, 0, 10)))


def test_timeout_kills_the_process_group(tmp_path):
    stl = write_stl(tmp_path / "timeout-part.stl", centred_box(150, 150, 0, 150),
                    centred_box(200, 200, 150, 152))
    started = time.monotonic()
    with pytest.raises(SlicerError, match="timed out"):
        slice_stl(stl, timeout=0.01)
    assert time.monotonic() - started < 5.0
    left = subprocess.run(["pgrep", "-f", str(stl)], capture_output=True, text=True)
    assert left.returncode == 1 and left.stdout == "", f"prusa-slicer still running: {left.stdout}"
