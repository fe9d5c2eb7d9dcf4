# SPDX-License-Identifier: GPL-3.0-or-later
"""Atomic file writes: the new file appears whole or not at all, and a failed write leaves
the old file as it was."""

import os
import tempfile

__all__ = ["write_atomically"]


def write_atomically(path, write):
    """Call write(temporary_path) to write the file (the temporary path ends in the same
    extension), then fsync it and os.replace it onto
    `path` (a temporary file in the same folder, so the replace is atomic).  On any error
    the temporary file is removed and the error raised; OSError names the path."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    # the same extension: writers that go by it (FreeCAD's Mesh) write the right format
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.",
                               suffix=".tmp" + os.path.splitext(path)[1], dir=folder)
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        raise OSError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
    except BaseException:
        _remove(tmp)
        raise
    return path


def _remove(tmp):
    try:
        os.remove(tmp)
    except OSError:
        pass
