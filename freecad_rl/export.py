# SPDX-License-Identifier: GPL-3.0-or-later
"""Print-ready export: one STL and one STEP per printed part (links and pins) in its print
orientation (freecad_rl.printing: on z = 0, on a flat base, fitted to the bed), the plates
(all parts laid out on the bed, one 3MF or STL per plate), the parts list, and the design
table as CSV.  Meshes are checked to be closed and manifold; every file is written
atomically (freecad_rl.writing: a failed write leaves the old file intact, an OSError names
the path and the reason).  Every function refuses (ValueError) a mechanism that is
incomplete or out of date (mechanism_document.current_mechanism), and acts on the
mechanism of `motion` (or of `job`) if given, else on the document's only (or selected) one.
"""

import csv
import json
import math
import os
import re
from concurrent.futures import ThreadPoolExecutor, TimeoutError as FutureTimeout

import FreeCAD as App
import Mesh

from kinematics.atomic_file import read_text_file
from kinematics.bodies import LAP_SCREW, MEMBRANE, PHYSICAL_DEFAULTS
from kinematics.slicer import find_slicer, slice_stl

from .mechanism_document import BED_DEFAULTS, current_mechanism
from .printing import prepare_print
from .writing import prepare_folder, write_file

__all__ = ["export_mechanism", "MechanismExport", "earlier_export", "prepare_folder",
           "export_stl",
           "export_step", "export_plates", "export_parts_list", "export_design_csv",
           "slice_parts",
           "placed_mesh", "placed_shape", "PLATE_FORMATS"]

#: File formats of the plates.
PLATE_FORMATS = ("3mf", "stl")
#: The file in an export folder that lists what export_mechanism wrote there: versioned
#: JSON {"version": 1, "files": [names in the folder]}.
MANIFEST = "export.json"
MANIFEST_VERSION = 1
MANIFEST_MAX_BYTES = 1 << 20
#: The files of an export made before manifests (a folder with parts.csv and no manifest).
_UNLISTED_EXPORT = re.compile(r"^((Link\d+[ab]?|Pin\d+)\.(stl|step)|plate_\d+\.(3mf|stl)|"
                              r"parts\.csv|parts\.txt|design\.csv)$")


def _job(doc, job, motion):
    return job if job is not None else prepare_print(doc, motion=motion)


def export_stl(doc, folder, job=None, motion=None):
    """Write <Label>.stl for every printed part in print orientation; returns the paths.
    `job` a printing.PrintJob of the document (prepared if not given; it warns in the report
    view about parts that do not fit the bed).  Those parts are written too.  ValueError if
    a mesh is not a closed manifold."""
    job = _job(doc, job, motion)
    folder = prepare_folder(folder)
    return [write_file(os.path.join(folder, f"{part.label}.stl"),
                       lambda tmp, m=part.mesh: m.write(tmp, "STL"))
            for part in job.parts]


def export_step(doc, folder, job=None, motion=None):
    """Write <Label>.step for every printed part (print orientation); returns the paths."""
    job = _job(doc, job, motion)
    folder = prepare_folder(folder)
    return [write_file(os.path.join(folder, f"{part.label}.step"),
                       lambda tmp, shape=part.shape: shape.exportStep(tmp))
            for part in job.parts]


def export_plates(doc, folder, file_format="3mf", job=None, motion=None):
    """Lay every printed part that fits the bed out on plates of the bed's size (no overlap,
    printing.PLATE_GAP apart) and write plate_<k>.3mf (or .stl) per plate; returns the
    paths."""
    if file_format not in PLATE_FORMATS:
        raise ValueError(f"plate format must be one of {', '.join(PLATE_FORMATS)}, got "
                         f"{file_format!r}")
    job = _job(doc, job, motion)
    folder = prepare_folder(folder)
    paths = []
    for number, plate in enumerate(job.plates, start=1):
        meshes = [placed_mesh(job, index, x, y, turned) for index, x, y, turned in plate]
        path = os.path.join(folder, f"plate_{number}.{file_format}")
        paths.append(write_file(path, lambda tmp, ms=meshes: _write_plate(ms, tmp,
                                                                          file_format)))
    job.plate_files = [os.path.basename(p) for p in paths]
    return paths


def placed_mesh(job, index, x, y, turned):
    """The mesh of job.parts[index] on its plate: turned by 90 degrees about z if `turned`,
    its footprint's lower-left corner at (x, y)."""
    mesh = job.parts[index].mesh.copy()
    if turned:
        mesh.rotate(0.0, 0.0, math.pi / 2)
    box = mesh.BoundBox
    mesh.translate(x - box.XMin, y - box.YMin, 0.0)
    return mesh


def placed_shape(job, index, x, y, turned):
    """The solid of job.parts[index] where placed_mesh puts its mesh."""
    shape = job.parts[index].shape.copy()
    box = job.parts[index].mesh.copy()
    if turned:
        shape.rotate(App.Vector(0, 0, 0), App.Vector(0, 0, 1), 90)
        box.rotate(0.0, 0.0, math.pi / 2)
    box = box.BoundBox
    shape.translate(App.Vector(x - box.XMin, y - box.YMin, 0))
    return shape


def _write_plate(meshes, path, file_format):
    """One mesh of all the plate's parts (no temporary document: in the GUI one would take
    over the active view)."""
    combined = Mesh.Mesh()
    for mesh in meshes:
        combined.addMesh(mesh)
    combined.write(path, file_format.upper())


PARTS_LIST_COLUMNS = ("part", "kind", "count", "plate", "size_x_mm", "size_y_mm",
                      "size_z_mm", "base_mm2", "volume_cm3", "pla_solid_g", "estimate",
                      "print_time_min", "filament_g", "support_g", "support_mm2",
                      "snap_strain_pct", "push_in_N", "orientation")

#: What the estimate columns of the parts list come from.
SLICER_ESTIMATE = "PrusaSlicer"
OWN_ESTIMATE = "our estimate (prusa-slicer is not installed)"


def slice_parts(job, folder, progress=None):
    """Slice every part's STL in `folder` (written by export_stl) and every plate file
    with PrusaSlicer (kinematics.slicer, two at a time) and keep the results: part.slice
    and job.plate_slices (SliceResult or None per plate).  Returns False (and slices
    nothing) when prusa-slicer is not installed.  progress(fraction, text) as for
    export_mechanism.  SlicerError when the slicer fails on a part."""
    if find_slicer() is None:
        return False
    jobs = [(part, os.path.join(folder, f"{part.label}.stl")) for part in job.parts]
    plates = [os.path.join(folder, name) for name in job.plate_files]
    done = [0]
    total = len(jobs) + len(plates)

    def run(path):
        result = slice_stl(path)
        done[0] += 1
        return result

    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = [pool.submit(run, path) for _, path in jobs]
        plate_futures = [pool.submit(run, path) for path in plates]
        for future in futures + plate_futures:
            while True:
                try:
                    future.result(timeout=0.5)
                    break
                except FutureTimeout:
                    if progress is not None and progress(
                            done[0] / max(total, 1),
                            f"slicing ({done[0]} of {total} files)") is False:
                        for f in futures + plate_futures:
                            f.cancel()
                        raise RuntimeError("cancelled") from None
        for (part, _), future in zip(jobs, futures):
            part.slice = future.result()
        job.plate_slices = [future.result() for future in plate_futures]
    return True


def export_parts_list(doc, folder, job=None, motion=None):
    """Write parts.csv and parts.txt: every printed part (size as printed, base, volume,
    grams of PLA printed solid, plate, why it is printed so; the slicer's print time,
    filament and support where slice_parts ran, else our support area; a pin's snap
    strain and push-in force), the plates' estimates and the hardware to buy; returns the
    two paths."""
    job = _job(doc, job, motion)
    folder = prepare_folder(folder)
    sliced = any(part.slice is not None for part in job.parts)
    rows = []
    for k, part in enumerate(job.parts):
        plate = job.plate_of(k)
        cut = part.slice
        rows.append([part.label, part.kind, 1, plate if plate else "none (too large)"]
                    + [f"{v:.1f}" for v in part.size]
                    + [f"{part.base_area:.0f}", f"{part.volume / 1000:.2f}",
                       f"{part.mass:.1f}", SLICER_ESTIMATE if cut else OWN_ESTIMATE,
                       f"{cut.print_time_s / 60:.1f}" if cut and cut.print_time_s else "",
                       f"{cut.filament_g:.2f}" if cut else "",
                       f"{cut.support_g:.2f}" if cut else "",
                       f"{part.support_area:.0f}",
                       f"{100 * part.snap.strain:.2f}" if part.snap else "",
                       f"{part.snap.insertion_force:.1f}" if part.snap else "",
                       part.reason])
    for text, count in job.hardware:
        rows.append([text, "hardware", count] + [""] * (len(PARTS_LIST_COLUMNS) - 3))

    def write_csv(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(PARTS_LIST_COLUMNS)
            writer.writerows(rows)

    bed = " x ".join(f"{v:g}" for v in job.bed)
    source = (f"estimates by {SLICER_ESTIMATE} (0.4 mm nozzle, 0.2 mm layers, 15 % infill, "
              "PLA, automatic supports)" if sliced else OWN_ESTIMATE)
    lines = [f"Parts list of {doc.Label} (bed {bed} mm, {len(job.plates)} plate(s); "
             f"{source})", ""]
    lines += [part.text() + (f", plate {job.plate_of(k)}" if job.plate_of(k) else "")
              for k, part in enumerate(job.parts)]
    if sliced and job.plate_slices:
        lines += [""] + [f"Plate {k}: {cut.text()}" for k, cut in
                         enumerate(job.plate_slices, start=1) if cut is not None]
    lines += ["", "Why each part is printed so:"]
    lines += [f"  {part.label}: {part.reason}" for part in job.parts]
    if any(p.half for p in job.parts):
        lines += ["", f"The lap screws' holes are closed by a {MEMBRANE:g} mm membrane at the "
                  "floor of each head and nut slot (so that those print without support): run a "
                  f"{LAP_SCREW['hole']:g} mm drill or the screw through it."]
    if job.hardware:
        lines += ["", "Hardware:"] + [f"  {count} x {text}" for text, count in job.hardware]
    if job.warnings:
        lines += ["", "Warnings:"] + [f"  {w}" for w in job.warnings]
    total = sum(p.mass for p in job.parts)
    if sliced:
        grams = sum(p.slice.filament_g for p in job.parts)
        lines += ["", f"Total: {len(job.parts)} printed parts, {grams:.0f} g of filament "
                  f"({SLICER_ESTIMATE}), {total:.0f} g if printed solid."]
    else:
        lines += ["", f"Total: {len(job.parts)} printed parts, {total:.0f} g PLA printed "
                  "solid (less with infill)."]

    def write_text(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write("\n".join(lines) + "\n")

    return [write_file(os.path.join(folder, "parts.csv"), write_csv),
            write_file(os.path.join(folder, "parts.txt"), write_text)]


def export_design_csv(doc, path, motion=None):
    """Write the Design sheet's table (mm, degrees) as CSV: i, d, a, alpha, cp0, cp1, then
    the parameter cells (joint_style as text)."""
    _, links, sheet = current_mechanism(doc, motion)
    prepare_folder(os.path.dirname(os.path.abspath(path)))
    rows = [["i", "d_mm", "a_mm", "alpha_deg", "cp0_mm", "cp1_mm"]]
    for i in range(len(links)):
        rows.append([i] + [f"{_value(sheet, f'{key}_{i}'):.9f}"
                           for key in ("d", "a", "alpha", "cp0", "cp1")])
    rows.append(["joint_style", str(sheet.get("joint_style"))
                 if sheet.getCellFromAlias("joint_style") else "pin"])
    for name in ("joint_length", "scale") + tuple(n for n, _, _ in PHYSICAL_DEFAULTS
                                                    + BED_DEFAULTS):
        if sheet.getCellFromAlias(name):
            rows.append([name, f"{_value(sheet, name):.9g}"])

    def write(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            csv.writer(fh).writerows(rows)
    return write_file(path, write)


def _value(sheet, alias):
    value = sheet.get(alias)
    value = getattr(value, "Value", value)
    if isinstance(value, str) or not isinstance(value, (int, float)):
        raise ValueError(f"Design cell {alias} is not a number: {value!r}")
    return float(value)


class MechanismExport:
    """What export_mechanism wrote: paths, job (the printing.PrintJob: parts, plates,
    hardware), removed (the paths of an earlier export's files in the folder that this one
    did not write again, deleted) and warnings (parts that do not fit the bed)."""

    def __init__(self, paths, job, removed=()):
        self.paths = paths
        self.job = job
        self.removed = list(removed)
        self.warnings = list(job.warnings)


def earlier_export(folder):
    """The files (paths) of an earlier export_mechanism in `folder` that are still there:
    those its manifest (MANIFEST) lists, or for an export made before manifests (parts.csv,
    no manifest) the files named as an export names them.  Only plain names inside the
    folder count; a manifest that cannot be read lists nothing."""
    manifest = os.path.join(folder, MANIFEST)
    if os.path.isfile(manifest):
        try:
            data = json.loads(read_text_file(manifest, MANIFEST_MAX_BYTES, "export manifest"))
        except (OSError, ValueError):
            return []
        files = data.get("files") if isinstance(data, dict) and \
            data.get("version") == MANIFEST_VERSION else None
        names = [n for n in files if isinstance(n, str) and n == os.path.basename(n)
                 and n not in ("", ".", "..", MANIFEST)] if isinstance(files, list) else []
    elif os.path.isfile(os.path.join(folder, "parts.csv")):
        names = [n for n in os.listdir(folder) if _UNLISTED_EXPORT.match(n)]
    else:
        names = []
    return [os.path.join(folder, n) for n in sorted(set(names))
            if os.path.isfile(os.path.join(folder, n))]


def _write_manifest(folder, paths):
    text = json.dumps({"version": MANIFEST_VERSION,
                       "files": sorted(os.path.basename(p) for p in paths)}, indent=1)
    return write_file(os.path.join(folder, MANIFEST),
                      lambda tmp: open(tmp, "w", encoding="utf-8").write(text + "\n"))


def export_mechanism(doc, folder, plates=True, plate_format="3mf", progress=None,
                     motion=None, slicer=True):
    """Everything to print the mechanism, into `folder`: one STL and one STEP per printed
    part (print orientation), with plates=True the plates (plate_<k>.3mf or .stl), the
    parts list (parts.csv, parts.txt: with PrusaSlicer's estimates when it is installed
    and `slicer`, see slice_parts) and the design table (design.csv), and a manifest of
    those files (MANIFEST).  The files of an earlier export into the folder
    (earlier_export) that this one does not write again are deleted once it has written
    its own, so two exports never mix; other files stay.  progress(fraction, text) as for
    printing.prepare_print (return False to cancel).  Returns a MechanismExport; its
    warnings name the parts that do not fit the bed."""
    motion, _, _ = current_mechanism(doc, motion)
    folder = prepare_folder(folder)
    old = earlier_export(folder)

    def step(fraction, text):
        if progress is not None and progress(fraction, text) is False:
            raise RuntimeError("cancelled")

    job = prepare_print(doc, progress=None if progress is None
                        else lambda f, t: progress(0.6 * f, t), motion=motion)
    step(0.6, "writing STL files")
    paths = list(export_stl(doc, folder, job))
    step(0.75, "writing STEP files")
    paths += export_step(doc, folder, job)
    if plates:
        step(0.8, "laying out the plates")
        paths += export_plates(doc, folder, plate_format, job)
    if slicer:
        step(0.85, "slicing with PrusaSlicer")
        slice_parts(job, folder, None if progress is None
                    else lambda f, t: progress(0.85 + 0.14 * f, t))
    paths += export_parts_list(doc, folder, job)
    paths.append(export_design_csv(doc, os.path.join(folder, "design.csv"), job.motion))
    # never two exports mixed in one folder: the earlier one's files not written again go
    written = {os.path.abspath(p) for p in paths}
    removed = [p for p in old if os.path.abspath(p) not in written]
    for path in removed:
        try:
            os.remove(path)
        except FileNotFoundError:
            pass
    _write_manifest(folder, paths)
    step(1.0, "done")
    return MechanismExport(paths, job, removed)
