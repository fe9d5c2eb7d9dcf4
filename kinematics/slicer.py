# SPDX-License-Identifier: GPL-3.0-or-later
"""Slicing with PrusaSlicer 2.5 (Debian 12's `prusa-slicer`) and reading its G-code, FreeCAD-free.

Units: mm, seconds, grams.  The slicer is run as
`prusa-slicer --export-gcode --load CONFIG.ini PART.stl --output PART.gcode`; it moves the
part so that its bounding box is centred on the bed and its lowest point is on the bed, so
G-code coordinates are those of the moved part.  The settings use relative extrusion (M83):
each G1 E value is the filament length (mm) of that move.

The G-code marks each extrusion with a `;TYPE:` comment ("Perimeter", "Support material",
"Support material interface", ...).  Filament is counted from the extruding moves: G1 with
E > 0 and an X or Y word.  Moves with E alone are retractions (E < 0) and the de-retractions
that push the same filament back (E > 0); they are left out, which gives the same length as
PrusaSlicer's own `; filament used [mm]`.
"""

import math
import os
import re
import shutil
import tempfile
from dataclasses import dataclass

import numpy as np

from .process_group import ProcessGroupTimeout, run_in_group

__all__ = ["SLICER_SETTINGS", "SUPPORT_TYPES", "SliceResult", "SlicerError", "find_slicer",
           "parse_gcode", "slice_stl", "slicer_settings"]

#: PrusaSlicer config keys we set (bed 220 x 220 x 250 mm, 0.4 mm nozzle, PLA).
#: support_material_threshold = 0 lets PrusaSlicer choose the overhang angle (45 deg here).
SLICER_SETTINGS = {
    "bed_shape": "0x0,220x0,220x220,0x220",
    "max_print_height": 250,
    "nozzle_diameter": 0.4,
    "filament_diameter": 1.75,
    "filament_density": 1.24,
    "layer_height": 0.2,
    "first_layer_height": 0.2,
    "perimeters": 2,
    "fill_density": "15%",
    "support_material": 1,
    "support_material_auto": 1,
    "support_material_threshold": 0,
    "use_relative_e_distances": 1,
    "gcode_comments": 0,
    "temperature": 210,
    "first_layer_temperature": 210,
    "bed_temperature": 60,
    "first_layer_bed_temperature": 60,
}

#: The `;TYPE:` names of support extrusions.
SUPPORT_TYPES = ("Support material", "Support material interface")
#: The type of extrusions before the first `;TYPE:` comment.
UNTYPED = "Unknown"
#: Lines of the slicer's output quoted in an error.
ERROR_LINES = 5

_KEY = re.compile(r"[a-z0-9_]+")
_PRINT_TIME = re.compile(r";\s*estimated printing time \(normal mode\)\s*=\s*(.*)")
_DURATION_PART = re.compile(r"(\d+)\s*([dhms])")
_SECONDS = {"d": 86400, "h": 3600, "m": 60, "s": 1}


class SlicerError(RuntimeError):
    """PrusaSlicer is missing, failed, or took longer than allowed."""


def slicer_settings(**overrides):
    """A copy of SLICER_SETTINGS with `overrides` (PrusaSlicer config keys) applied."""
    settings = dict(SLICER_SETTINGS)
    settings.update(overrides)
    return settings


def find_slicer():
    """Path of the `prusa-slicer` executable, or None if it is not on PATH."""
    return shutil.which("prusa-slicer")


@dataclass
class SliceResult:
    """What a sliced part needs: filament per `;TYPE:` (mm of filament), the estimated
    print time (s, None if the G-code has no estimate) and the end points (x, y, z) in mm
    of the extruding moves of support, shape (K, 3).  Grams use the filament's diameter (mm)
    and density (g/cm^3)."""

    extrusion_mm: dict
    print_time_s: float | None
    support_points: np.ndarray
    filament_diameter_mm: float
    filament_density_g_cm3: float

    @property
    def total_mm(self):
        """Filament length of the whole print (mm)."""
        return sum(self.extrusion_mm.values())

    @property
    def support_mm(self):
        """Filament length of support and support interface (mm)."""
        return sum(self.extrusion_mm.get(kind, 0.0) for kind in SUPPORT_TYPES)

    @property
    def support_fraction(self):
        """support_mm / total_mm (0 when nothing is extruded)."""
        total = self.total_mm
        return self.support_mm / total if total > 0 else 0.0

    def grams(self, kind="total"):
        """Filament mass (g) of `kind`: "total", "support", or one `;TYPE:` name."""
        if kind == "total":
            length = self.total_mm
        elif kind == "support":
            length = self.support_mm
        else:
            length = self.extrusion_mm.get(kind, 0.0)
        cross_section_mm2 = math.pi * (self.filament_diameter_mm / 2.0) ** 2
        return length * cross_section_mm2 / 1000.0 * self.filament_density_g_cm3

    @property
    def filament_g(self):
        """Filament mass of the whole print (g)."""
        return self.grams("total")

    @property
    def support_g(self):
        """Filament mass of support and support interface (g)."""
        return self.grams("support")

    def text(self):
        """One line, e.g. "16 min, 3.5 g filament, 0.0 g support (0.0 %)"."""
        if self.print_time_s is None:
            time = "time unknown"
        else:
            minutes = round(self.print_time_s / 60.0)
            time = (f"{minutes // 60} h {minutes % 60:02d} min" if minutes >= 60
                    else f"{minutes} min")
        return (f"{time}, {self.filament_g:.1f} g filament, {self.support_g:.1f} g support "
                f"({100.0 * self.support_fraction:.1f} %)")


def _print_time_s(text):
    """Seconds of a PrusaSlicer duration such as "1d 2h 3m 4s"."""
    parts = _DURATION_PART.findall(text)
    if not parts or _DURATION_PART.sub("", text).strip():
        raise ValueError(f"unreadable print time {text.strip()!r}")
    return float(sum(int(count) * _SECONDS[unit] for count, unit in parts))


def _words(code, line_number):
    """{letter: value} of the words of a G-code command after its name, e.g. {"X": 1.0}."""
    words = {}
    for word in code[1:]:
        try:
            words[word[0].upper()] = float(word[1:])
        except ValueError:
            raise ValueError(f"G-code line {line_number}: unreadable word {word!r}") from None
    return words


def _parse_lines(lines, filament_diameter_mm, filament_density_g_cm3):
    extrusion_mm = {}
    support_points = []
    kind = UNTYPED
    position = [math.nan, math.nan, math.nan]
    relative_xyz = False
    absolute_e = False
    print_time_s = None
    for line_number, line in enumerate(lines, 1):
        line = line.strip()
        if line.startswith(";TYPE:"):
            kind = line[len(";TYPE:"):].strip()
            continue
        time_match = _PRINT_TIME.match(line)
        if time_match:
            print_time_s = _print_time_s(time_match.group(1))
            continue
        code = line.split(";", 1)[0].split()
        if not code:
            continue
        command = code[0].upper()
        if command == "M82":
            absolute_e = True
        elif command == "M83":
            absolute_e = False
        elif command == "G90":
            relative_xyz = False
        elif command == "G91":
            relative_xyz = True
        elif command in ("G0", "G1"):
            words = _words(code, line_number)
            for axis, name in enumerate("XYZ"):
                if name in words:
                    position[axis] = (position[axis] + words[name] if relative_xyz
                                      else words[name])
            if "E" not in words:
                continue
            if absolute_e:
                raise ValueError(f"G-code line {line_number}: absolute extrusion (M82); "
                                 "slice with use_relative_e_distances = 1")
            if command == "G1" and words["E"] > 0 and ("X" in words or "Y" in words):
                extrusion_mm[kind] = extrusion_mm.get(kind, 0.0) + words["E"]
                if kind in SUPPORT_TYPES:
                    support_points.append(tuple(position))
    return SliceResult(extrusion_mm=extrusion_mm, print_time_s=print_time_s,
                       support_points=np.array(support_points, dtype=float).reshape(-1, 3),
                       filament_diameter_mm=filament_diameter_mm,
                       filament_density_g_cm3=filament_density_g_cm3)


def parse_gcode(path_or_lines, settings=None):
    """SliceResult of PrusaSlicer G-code: a file path, or an iterable of lines.

    Positions are absolute (G90) unless G91; extrusion must be relative (M83, assumed until
    the file says otherwise): an E value under M82 raises ValueError, as does an unreadable
    word.  Filament diameter and density come from `settings` (default SLICER_SETTINGS)."""
    settings = SLICER_SETTINGS if settings is None else settings
    diameter = float(settings.get("filament_diameter", SLICER_SETTINGS["filament_diameter"]))
    density = float(settings.get("filament_density", SLICER_SETTINGS["filament_density"]))
    if isinstance(path_or_lines, (str, os.PathLike)):
        with open(path_or_lines, encoding="utf-8", errors="replace") as lines:
            return _parse_lines(lines, diameter, density)
    return _parse_lines(path_or_lines, diameter, density)


def _write_config(path, settings):
    """Write `settings` as PrusaSlicer's plain `key = value` lines; ValueError for a key
    or value that would not stay one line."""
    lines = []
    for key, value in settings.items():
        if isinstance(value, bool):
            value = int(value)
        value = str(value)
        if not _KEY.fullmatch(str(key)) or "\n" in value or "\r" in value:
            raise ValueError(f"slicer setting {key!r} = {value!r} is not a one-line key = value")
        lines.append(f"{key} = {value}\n")
    with open(path, "w", encoding="utf-8") as config:
        config.writelines(lines)


def _last_lines(text):
    return "\n".join([line for line in text.splitlines() if line.strip()][-ERROR_LINES:])


def slice_stl(stl_path, gcode_path=None, settings=None, timeout=300):
    """Slice the STL file with PrusaSlicer and return the SliceResult of its G-code.

    settings: PrusaSlicer config keys (default SLICER_SETTINGS).  gcode_path: where to keep
    the G-code; by default it goes to a temporary folder that is removed.  timeout (s): the
    slicer's process group is killed after it.  Raises SlicerError if the slicer is missing,
    fails (with the last lines of its output) or times out."""
    slicer = find_slicer()
    if slicer is None:
        raise SlicerError("prusa-slicer is not installed (Debian: apt-get install prusa-slicer; "
                          "tools/setup.sh installs it)")
    settings = SLICER_SETTINGS if settings is None else settings
    stl_path = os.path.abspath(os.fspath(stl_path))
    with tempfile.TemporaryDirectory(prefix="rl-slicer-") as folder:
        config_path = os.path.join(folder, "config.ini")
        _write_config(config_path, settings)
        output = (os.path.join(folder, "part.gcode") if gcode_path is None
                  else os.path.abspath(os.fspath(gcode_path)))
        command = [slicer, "--export-gcode", "--load", config_path, stl_path, "--output", output]
        try:
            returncode, text = run_in_group(command, timeout=timeout)
        except ProcessGroupTimeout:
            raise SlicerError(f"prusa-slicer timed out after {timeout} s on {stl_path}") \
                from None
        if returncode != 0:
            status = (f"killed by signal {-returncode}" if returncode < 0
                      else f"exit status {returncode}")
            raise SlicerError(f"prusa-slicer failed on {stl_path} ({status}):\n"
                              + _last_lines(text))
        if not os.path.isfile(output):
            raise SlicerError(f"prusa-slicer wrote no G-code for {stl_path}:\n"
                              + _last_lines(text))
        return parse_gcode(output, settings)
